"""Parameter overrides, sweeps and pymoo campaigns on the pendulum (2 s runs of the example's
conventional SMC): an override gives the bits of a declared default and of `smfc run --set`;
serial, local processes and Dask give the same rows and the same front; a resumed campaign
gives the front of an uninterrupted one."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from conftest import ROOT

import smfc_fmi as sf
from smfc_fmi import cli
from smfc_fmi.build.fmu import controller_fmu
from smfc_fmi.sim.evaluate import cosimulate_fmus
from smfc_fmi.sim.metrics import summarize
from smfc_fmi.tuning import moo, table
from smfc_fmi.tuning.space import dimension, parse_dimension

pytestmark = pytest.mark.c

SPEC = f'''
import sys
from dataclasses import replace
sys.path.insert(0, {str(ROOT / "examples")!r})
import pendulum_fuzzy_gain as base
from smfc_fmi.describe.experiment import Experiment
EXPERIMENT = Experiment("pendulum_short", runs=[replace(base.EXPERIMENT.run("conventional"), stop_time=2.0)])
'''
OVER = {"lam": 12.5, "K0": 1.1, "plant.m": 1.05}
DIMS = [dimension("lam", 4.0, 25.0), dimension("K0", 0.2, 3.0)]
OBJS = ["iae", "g1", "g2"]


@pytest.fixture(scope="module")
def spec(tmp_path_factory: pytest.TempPathFactory) -> Path:
    p = tmp_path_factory.mktemp("tune") / "short_spec.py"
    p.write_text(SPEC)
    return p


@pytest.fixture(scope="module")
def job(spec: Path) -> object:
    j = sf.make_job(spec, "conventional")
    j.prepare()
    return j


@pytest.fixture(scope="module")
def cluster() -> object:
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(processes=False, n_workers=1, threads_per_worker=2,
                                  dashboard_address=None) as c:
        yield c


def test_override_is_the_declared_default_and_smfc_run_set(job, tmp_path: Path) -> None:
    run, plan = job.load()
    got = sf.evaluate(run, OVER)
    assert got != sf.evaluate(run, {})  # the override changes the run
    assert got == sf.evaluate(run, OVER, master="sil")
    assert got == sf.evaluate(run, OVER, master="c")  # the compiled master (smfc sweep's default)
    # the same values declared (the controller rebuilt, the plant described with m = 1.05)
    tuned = moo.tuned_plan(plan, {"lam": 12.5, "K0": 1.1})
    assert [q.value for q in tuned.parameters if q.name in ("lam", "K0")] == [12.5, 1.1]
    assert tuned.digest != plan.digest
    r = replace(run, plant=replace(run.plant, parameters={**run.plant.parameters, "m": 1.05}))
    assert summarize(r, cosimulate_fmus(r, tuned, controller_fmu(tuned))) == got
    # smfc run --set (FMU co-simulation and SIL float64 with the reference in lockstep)
    res = CliRunner().invoke(cli.main, ["run", job.spec, "--out", str(tmp_path), "--no-plots",
                                        "--numeric", "float64",
                                        *[a for k, v in OVER.items() for a in ("--set", f"{k}={v}")]])
    assert res.exit_code == 0, res.output
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert {k: summary["runs"]["conventional"][k] for k in got} == got
    sil = summary["sil"]["conventional"]["float64"]
    assert sil["metrics"] == got and sil["max_rel_diff"] == 0.0


def test_sweep_serial_processes_and_dask_agree(job, cluster, tmp_path: Path,
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    dims = [parse_dimension("lam=6:18:3"), parse_dimension("plant.m=0.9:1.1:2")]
    res = sf.sweep(job, dims, out=tmp_path, workers=1)
    assert [(r["lam"], r["plant.m"]) for r in res.rows] == \
        [(6.0, 0.9), (6.0, 1.1), (12.0, 0.9), (12.0, 1.1), (18.0, 0.9), (18.0, 1.1)]
    run, _ = job.load()
    assert {k: res.rows[3][k] for k in res.metrics} == sf.evaluate(run, {"lam": 12.0, "plant.m": 1.1})
    assert len({r["iae"] for r in res.rows}) == 6
    back = table.read_csv(tmp_path / "sweep.csv")
    assert [{k: None if v is None else float(v) for k, v in r.items()} for r in res.rows] == back
    assert {p.name for p in res.files} >= {"sweep.csv", "sweep.png", "heatmap_iae.png",
                                           "heatmap_chattering.png"}
    assert sf.sweep(job, dims, workers=2).rows == res.rows
    assert sf.sweep(job, dims, scheduler=cluster.scheduler_address).rows == res.rows
    monkeypatch.setenv("SMFC_DASK_SCHEDULER", cluster.scheduler_address)
    lhs = sf.sweep(job, dims, "lhs", 4, seed=3, workers=1)
    monkeypatch.delenv("SMFC_DASK_SCHEDULER")
    assert lhs.rows == sf.sweep(job, dims, "lhs", 4, seed=3, workers=1).rows


class _Interrupt(Exception):
    pass


def _tune(job, out: Path, generations: int = 3, **kw: object) -> moo.TuneResult:
    return sf.tune(job, DIMS, OBJS, generations, 6, 11, out, workers=1, **kw)


@pytest.fixture(scope="module")
def campaign(job, tmp_path_factory: pytest.TempPathFactory) -> moo.TuneResult:
    return _tune(job, tmp_path_factory.mktemp("campaign"))


def test_campaign_front_design_and_hypervolume(campaign: moo.TuneResult, job) -> None:
    res = campaign
    assert len(res.evaluations) == 18 and len(res.hypervolume) == 3
    assert res.hypervolume == sorted(res.hypervolume) and res.hypervolume[0] > 0
    F = res.front_objectives()
    assert moo.nondominated(F) == list(range(len(F)))
    allF = [[e[n] for n in OBJS] for e in res.evaluations]
    assert all(not (all(a <= b for a, b in zip(f, x)) and f != x) for x in F.tolist() for f in allF)
    assert res.chosen == moo.choose(F, np.array(res.objectives.vector(res.baseline)))
    run, plan = job.load()
    # the design: its plan declares the chosen values and reproduces the front's metrics
    out = next(p for p in res.files if p.name == "design.json").parent
    doc = json.loads((out / "design.json").read_text())
    assert doc["parameters"] == res.chosen_parameters
    tuned = sf.Plan.from_json((out / doc["plan"]).read_text())
    assert {q.name: q.value for q in tuned.parameters if q.name in doc["parameters"]} == \
        res.chosen_parameters
    fmu = out / f"{tuned.name}.fmu"
    m = summarize(run, cosimulate_fmus(run, tuned, fmu))
    assert m == {k: res.front[res.chosen][k] for k in m}
    assert (out / "c" / f"{plan.name}.c").is_file()
    rows = table.read_csv(out.parent / "pareto.csv")
    assert [[r[n] for n in OBJS] for r in rows] == F.tolist()
    assert [r["hypervolume"] for r in table.read_csv(out.parent / "hypervolume.csv")] == \
        res.hypervolume


def test_resume_after_an_interrupted_generation(campaign: moo.TuneResult, job,
                                                tmp_path: Path) -> None:
    seen = {"gens": 0}

    def on_gen(g: int) -> None:
        seen["gens"] = g

    def progress(done: int, total: int) -> None:
        if seen["gens"] == 2 and done == 3:  # half-way through generation 3
            raise _Interrupt

    with pytest.raises(_Interrupt):
        _tune(job, tmp_path, progress=progress, on_generation=on_gen, design=False)
    res = _tune(job, tmp_path, resume=True, design=False)
    assert res.front == campaign.front
    assert res.hypervolume == campaign.hypervolume
    assert res.evaluations == campaign.evaluations
    with pytest.raises(sf.DescriptionError, match="seed"):
        sf.tune(job, DIMS, OBJS, 3, 6, 12, tmp_path, workers=1, resume=True)


def test_dask_campaign_gives_the_same_front(campaign: moo.TuneResult, job, cluster,
                                            tmp_path: Path) -> None:
    res = sf.tune(job, DIMS, OBJS, 3, 6, 11, tmp_path, scheduler=cluster.scheduler_address,
                  design=False)
    assert res.front == campaign.front and res.hypervolume == campaign.hypervolume


def test_cli_sweep_lhs_and_smsemoa_tune(job, tmp_path: Path) -> None:
    r = CliRunner().invoke(cli.main, ["sweep", job.spec, "--run", "conventional", "--param",
                                      "lam=5:20", "--sample", "lhs", "--n", "3", "--workers", "1",
                                      "--out", str(tmp_path / "s"), "--no-plots"])
    assert r.exit_code == 0, r.output
    rows = table.read_csv(tmp_path / "s" / "sweep.csv")
    assert sorted(int((row["lam"] - 5.0) / 15.0 * 3) for row in rows) == [0, 1, 2]
    r = CliRunner().invoke(cli.main, ["tune", job.spec, "--run", "conventional", "--param",
                                      "lam=4:25", "--param", "K0=0.2:3", "--objectives",
                                      "iae,chattering", "--generations", "2", "--population", "4",
                                      "--algorithm", "smsemoa", "--workers", "1", "--out",
                                      str(tmp_path / "t")])
    assert r.exit_code == 0, r.output
    out = json.loads(r.stdout)
    assert len(out["hypervolume"]) == 2 and out["hypervolume"][1] >= out["hypervolume"][0]
    assert {p.name for p in (tmp_path / "t").iterdir()} >= {
        "pareto.csv", "pareto.png", "hypervolume.csv", "hypervolume.png", "checkpoint.json",
        "evaluations.csv", "design"}
