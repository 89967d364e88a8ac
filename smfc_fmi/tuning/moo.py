"""``smfc tune``: multi-objective tuning of a run's parameters with pymoo (book Chapter 9).

Decision variables are override names with their intervals (:mod:`.space`: the declared
tunable parameters with finite ranges, or ``--param NAME=LO:HI``); objectives, all minimised,
are closed-loop metrics (``iae``, ``chattering``, ``reaching_time``, ...) or the book's
normalised costs (9.1), read here as g1 = 1 - 1/(1 + (H_T/d1)^2) of the reaching time H_T and
g2 = 1 - 1/(1 + (C_H/d2)^2) of the chattering C_H (the text lost the signs; this reading is the
one both are minimised in, 0 at 0 and rising to 1). d1 and d2 default to the baseline design's
reaching time and chattering (the run as described), so g = 1/2 there.

Conventions: a reaching time that never comes counts as the run's stop time (g1 -> 1); a
failed simulation (an unstable design) scores :data:`PENALTY` on every objective. The
hypervolume is that of the objectives divided by the baseline's, reference point
:data:`HV_REFERENCE` (2: twice as bad as the baseline). The Pareto front is the non-dominated
set of every evaluation of the campaign (an archive: its hypervolume never falls). The chosen
design is its compromise (knee) point: the least Euclidean distance to the ideal point after
scaling each objective to [0, 1] over the front (ties: the first), taken among the front's
designs that dominate the baseline when there are any.

Every generation is checkpointed (``checkpoint.json``: the configuration and every evaluation's
point and metrics). ``resume=True`` sets the algorithm up again with the same seed and replays
the checkpointed generations (pymoo asks for the same points, checked, and is told the saved
metrics: nothing is simulated again), then continues: an interrupted campaign ends with the
front of an uninterrupted one, for any pymoo algorithm (a pickled algorithm would not be: SMS-EMOA
holds local functions).
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..api import build_fmu
from ..codegen.render import write_controller
from ..errors import DescriptionError, SimulationError
from ..plan import Plan
from ..sim.overrides import split
from . import plots, table
from .executor import Job, Metrics, Progress, executor, run_job
from .space import ALGORITHMS, Dimension, check

#: the objective of a failed simulation
PENALTY = 1e6
#: the hypervolume's reference point in objectives divided by the baseline's
HV_REFERENCE = 2.0
#: what a checkpoint must agree on to be resumed
_CONFIG_KEYS = ("spec", "run", "master", "params", "objectives", "population", "seed",
                "algorithm", "deltas")


def g(x: float | None, delta: float) -> float:
    """The normalised cost 1 - 1/(1 + (x/delta)^2) of (9.1); 1 for a missing x."""
    if x is None:
        return 1.0
    r = x / delta
    return 1.0 - 1.0 / (1.0 + r * r)


@dataclass(frozen=True)
class Objectives:
    """The objective names and the (9.1) scales d1 (reaching time), d2 (chattering)."""

    names: tuple[str, ...]
    delta1: float
    delta2: float
    stop_time: float

    def vector(self, m: Mapping[str, Any]) -> list[float]:
        """The objectives of one evaluation's metrics (see the module's conventions)."""
        if "error" in m:
            return [PENALTY] * len(self.names)
        out = []
        for n in self.names:
            if n == "g1":
                out.append(g(m.get("reaching_time"), self.delta1))
            elif n == "g2":
                out.append(g(m.get("chattering"), self.delta2))
            else:
                v = m.get(n)
                out.append(float(v) if v is not None else
                           (self.stop_time if n.startswith("reaching_time") else PENALTY))
        return out


def objectives(names: Sequence[str], baseline: Mapping[str, Any], stop_time: float,
               delta1: float | None = None, delta2: float | None = None) -> Objectives:
    """Checked objective names (metrics of ``baseline``, g1, g2) with the (9.1) scales."""
    known = [k for k in baseline if k != "error"] + ["g1", "g2"]
    bad = [n for n in names if n not in known]
    if not names or bad:
        raise DescriptionError("--objectives", ",".join(bad or names) or None,
                               f"unknown objective; known: {known}")
    if len(set(names)) != len(names):
        raise DescriptionError("--objectives", ",".join(names), "an objective is named twice")
    rt, ch = baseline.get("reaching_time"), baseline.get("chattering")
    d1 = delta1 if delta1 is not None else (rt if isinstance(rt, float) and rt > 0 else stop_time)
    d2 = delta2 if delta2 is not None else (ch if isinstance(ch, float) and ch > 0 else 1.0)
    for field_name, d in (("--delta1", d1), ("--delta2", d2)):
        if not (math.isfinite(d) and d > 0):
            raise DescriptionError(field_name, d, "must be > 0")
    return Objectives(tuple(names), float(d1), float(d2), stop_time)


def knee(F: np.ndarray) -> int:
    """The compromise point of a front: least distance to the ideal point after scaling
    every objective to [0, 1] over the front (a constant objective counts 0)."""
    lo, hi = F.min(axis=0), F.max(axis=0)
    span = np.where(hi > lo, hi - lo, 1.0)
    d = np.sqrt((((F - lo) / span) ** 2).sum(axis=1))
    return int(np.argmin(d))


def dominates(f: np.ndarray, g_: np.ndarray) -> bool:
    """``f`` is no worse than ``g_`` in every objective and better in one."""
    return bool(np.all(f <= g_) and np.any(f < g_))


def choose(F: np.ndarray, baseline: np.ndarray) -> int:
    """The chosen design of a front: the :func:`knee` of the designs that dominate the
    baseline, or of the whole front when none does."""
    better = [i for i in range(len(F)) if dominates(F[i], baseline)]
    return better[knee(F[better])] if better else knee(F)


def _algorithm(name: str, population: int) -> Any:
    if name == "nsga2":
        from pymoo.algorithms.moo.nsga2 import NSGA2

        return NSGA2(pop_size=population)
    if name == "smsemoa":
        from pymoo.algorithms.moo.sms import SMSEMOA

        return SMSEMOA(pop_size=population)
    raise DescriptionError("--algorithm", name, f"must be one of {ALGORITHMS}")


def _problem(dims: Sequence[Dimension], n_obj: int) -> Any:
    from pymoo.core.problem import Problem

    return Problem(n_var=len(dims), n_obj=n_obj, xl=np.array([d.lo for d in dims]),
                   xu=np.array([d.hi for d in dims]))


@dataclass
class Campaign:
    """The state of a campaign: the configuration and every evaluation in order, as
    ``{"generation", "point", "metrics"}`` (the checkpoint, JSON), with the rows and the
    hypervolume per generation derived from them."""

    config: dict[str, Any]
    results: list[dict[str, Any]] = field(default_factory=list)
    evaluations: list[dict[str, Any]] = field(default_factory=list)
    hypervolume: list[float] = field(default_factory=list)

    def save(self, path: Path) -> None:
        """Write the checkpoint atomically (a crash mid-write keeps the previous one)."""
        tmp = path.with_suffix(".tmp")
        tmp.write_text(json.dumps({"config": self.config, "results": self.results}))
        os.replace(tmp, path)

    @classmethod
    def load(cls, path: Path) -> Campaign:
        doc = json.loads(path.read_text())
        return cls(doc["config"], doc["results"])


@dataclass
class TuneResult:
    """The Pareto front (decision values, objectives, metrics per point), the chosen point,
    the hypervolumes, the baseline and the files written."""

    params: list[str]
    objectives: Objectives
    front: list[dict[str, Any]]
    chosen: int
    hypervolume: list[float]
    baseline: dict[str, Any]
    evaluations: list[dict[str, Any]]
    files: list[Path] = field(default_factory=list)

    @property
    def dominates_baseline(self) -> bool:
        """The chosen design is no worse than the baseline in every objective, better in one."""
        base = np.array(self.objectives.vector(self.baseline))
        return dominates(self.front_objectives()[self.chosen], base)

    @property
    def chosen_parameters(self) -> dict[str, float]:
        return {p: float(self.front[self.chosen][p]) for p in self.params}

    def front_objectives(self) -> np.ndarray:
        return np.array([[r[n] for n in self.objectives.names] for r in self.front])


def check_resume(saved: Mapping[str, Any], config: Mapping[str, Any], path: Path) -> None:
    """A checkpoint continues only the campaign it was written by (same SPEC, run, master,
    parameters and intervals, objectives, population, seed, algorithm and (9.1) scales)."""
    diff = [k for k in _CONFIG_KEYS if saved.get(k) != config.get(k)]
    if diff:
        raise DescriptionError("--resume", str(path), f"the checkpoint differs in {diff}: "
                               f"{ {k: saved.get(k) for k in diff} }")


def _hypervolume(F: np.ndarray, base: np.ndarray) -> float:
    from pymoo.indicators.hv import HV

    if not len(F):
        return 0.0
    scale = np.where(base > 0, base, 1.0)
    return float(HV(ref_point=np.full(F.shape[1], HV_REFERENCE))(F / scale))


def tune(job: Job, dims: Sequence[Dimension], objective_names: Sequence[str], generations: int,
         population: int, seed: int, out: str | Path, algorithm: str = "nsga2",
         resume: bool = False, scheduler: str | None = None, workers: int | None = None,
         progress: Progress | None = None, delta1: float | None = None,
         delta2: float | None = None, on_generation: Callable[[int], None] | None = None,
         design: bool = True) -> TuneResult:
    """Run (or with ``resume`` continue) a campaign of ``generations`` generations of
    ``population`` individuals; write pareto.csv / .png, hypervolume.csv / .png,
    evaluations.csv, the checkpoint and (``design``) the chosen design under ``out``.
    ``on_generation(n)`` is called after generation n is checkpointed."""
    from pymoo.core.evaluator import Evaluator
    from pymoo.problems.static import StaticProblem

    if generations < 1 or population < 2:
        raise DescriptionError("--generations/--population", (generations, population),
                               "need generations >= 1 and population >= 2")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    run, plan = job.load()
    check(run, plan, dims)
    job.prepare()
    names = [d.name for d in dims]
    baseline = dict(run_job(job, {}))
    if "error" in baseline:
        raise SimulationError(f"run {job.run}: the baseline design fails: {baseline['error']}")
    objs = objectives(objective_names, baseline, run.stop_time, delta1, delta2)
    base_f = np.array(objs.vector(baseline))
    config = {"spec": job.spec, "run": job.run, "master": job.master,
              "params": [[d.name, d.lo, d.hi] for d in dims], "objectives": list(objs.names),
              "population": population, "seed": seed, "algorithm": algorithm,
              "deltas": [objs.delta1, objs.delta2]}
    ckpt = out / "checkpoint.json"
    saved: list[dict[str, Any]] = []
    if resume and ckpt.is_file():
        old = Campaign.load(ckpt)
        check_resume(old.config, config, ckpt)
        saved = old.results
    camp = Campaign(config)
    problem = _problem(dims, len(objs.names))
    alg = _algorithm(algorithm, population)
    alg.setup(problem, termination=("n_gen", generations), seed=seed, verbose=False)
    with executor(scheduler, workers) as ex:
        while alg.has_next():
            gen = len(camp.hypervolume) + 1
            pop = alg.ask()
            points = [dict(zip(names, map(float, x))) for x in pop.get("X")]
            replay = [r for r in saved if r["generation"] == gen]
            if replay:  # a checkpointed generation: the same seed asks for the same points
                if [r["point"] for r in replay] != points:
                    raise SimulationError(f"{ckpt}: generation {gen} does not replay (pymoo "
                                          "asked for other points than the checkpoint holds)")
                results: list[Metrics] = [r["metrics"] for r in replay]
            else:
                results = ex.map(job, points, progress)
            F = np.array([objs.vector(m) for m in results], dtype=float)
            Evaluator().eval(StaticProblem(problem, F=F), pop)
            alg.tell(infills=pop)
            camp.results += [{"generation": gen, "point": p, "metrics": m}
                             for p, m in zip(points, results)]
            camp.evaluations += [{"generation": gen, **p, **dict(zip(objs.names, f)), **m}
                                 for p, f, m in zip(points, F.tolist(), results)]
            front = _front(camp.evaluations, objs)
            camp.hypervolume.append(_hypervolume(
                np.array([[r[n] for n in objs.names] for r in front]).reshape(-1, len(objs.names)),
                base_f))
            if not replay:
                camp.save(ckpt)
                if on_generation is not None:
                    on_generation(gen)
    return _finish(camp, job, plan, names, objs, baseline, base_f, out, design)


def nondominated(F: np.ndarray) -> list[int]:
    """Indices of the rows of ``F`` no other row dominates (<= everywhere, < somewhere); of
    equal rows the first."""
    keep: list[int] = []
    for i in range(len(F)):
        le = np.all(F <= F[i], axis=1)
        lt = np.any(F < F[i], axis=1)
        if not np.any(le & lt) and not any(np.array_equal(F[j], F[i]) for j in keep):
            keep.append(i)
    return keep


def _front(evaluations: Sequence[Mapping[str, Any]], objs: Objectives) -> list[dict[str, Any]]:
    """The non-dominated set of every evaluation so far (the campaign's archive: it never
    loses a point, so its hypervolume never falls) as rows (decision values, objectives,
    metrics), sorted by the objectives."""
    ok = [e for e in evaluations if "error" not in e]
    if not ok:
        return []
    F = np.array([[e[n] for n in objs.names] for e in ok], dtype=float)
    rows = [{k: v for k, v in ok[i].items() if k != "generation"} for i in nondominated(F)]
    rows.sort(key=lambda r: [r[n] for n in objs.names])
    return rows


def tuned_plan(plan: Plan, values: Mapping[str, float]) -> Plan:
    """``plan`` with the controller parameters of ``values`` as their declared values (plant
    parameters, ``plant.NAME``, are left out: they are not the controller's)."""
    params = tuple(replace(q, value=float(values[q.name])) if q.name in values else q
                   for q in plan.parameters)
    return Plan.from_json(replace(plan, parameters=params).json)


def _finish(camp: Campaign, job: Job, plan: Plan, names: list[str], objs: Objectives,
            baseline: dict[str, Any], base_f: np.ndarray, out: Path, design: bool) -> TuneResult:
    front = _front(camp.evaluations, objs)
    if not front:
        raise SimulationError(f"run {job.run}: every design of the campaign failed to simulate")
    F = np.array([[r[n] for n in objs.names] for r in front])
    chosen = choose(F, base_f)
    res = TuneResult(names, objs, front, chosen, list(camp.hypervolume), baseline,
                     camp.evaluations)
    cols = table.columns(front, [*names, *objs.names])
    res.files += table.write(out / "pareto", front, cols)
    res.files += table.write(out / "evaluations", camp.evaluations,
                             table.columns(camp.evaluations, ["generation", *names, *objs.names]))
    hv_rows = [{"generation": i + 1, "hypervolume": v} for i, v in enumerate(camp.hypervolume)]
    res.files.append(table.write_csv(out / "hypervolume.csv", hv_rows,
                                     ["generation", "hypervolume"]))
    allF = np.array([[e[n] for n in objs.names] for e in camp.evaluations
                     if "error" not in e])
    res.files.append(plots.pareto(F, objs.names, out / "pareto.png", chosen, allF, base_f))
    res.files.append(plots.hypervolume(camp.hypervolume, out / "hypervolume.png"))
    if design:
        res.files += write_design(res, job, plan, out / "design")
    return res


def write_design(res: TuneResult, job: Job, plan: Plan, out: Path) -> list[Path]:
    """The chosen design: ``design.json`` (parameters, objectives, metrics, baseline, how it
    was chosen), the tuned controller's plan JSON, its C (float64) and its FMI 2 FMU."""
    out.mkdir(parents=True, exist_ok=True)
    run, _ = job.load()
    ov = split(run, plan, res.chosen_parameters)
    tuned = tuned_plan(plan, ov.controller)
    row = res.front[res.chosen]
    doc = {"spec": job.spec, "run": job.run, "controller": plan.name,
           "parameters": res.chosen_parameters,
           "controller_parameters": dict(ov.controller),
           "plant_parameters": dict(ov.plant),
           "objectives": {n: row[n] for n in res.objectives.names},
           "metrics": {k: v for k, v in row.items()
                       if k not in res.params and k not in res.objectives.names},
           "baseline_metrics": res.baseline,
           "deltas": {"d1_reaching_time": res.objectives.delta1,
                      "d2_chattering": res.objectives.delta2},
           "choice": "knee: least Euclidean distance to the ideal point after scaling each "
                     "objective to [0, 1] over the Pareto front, among the front's designs that "
                     "dominate the baseline (all of the front when none does)",
           "dominates_baseline": res.dominates_baseline,
           "plan": f"{tuned.name}_plan.json"}
    files = [out / "design.json", out / f"{tuned.name}_plan.json"]
    files[0].write_text(json.dumps(doc, indent=2, sort_keys=True) + "\n")
    files[1].write_text(tuned.json)
    files += write_controller(tuned, "float64", out / "c")
    files.append(build_fmu(tuned, out / f"{tuned.name}.fmu"))
    return files


__all__ = ["ALGORITHMS", "Campaign", "HV_REFERENCE", "Objectives", "PENALTY", "TuneResult",
           "check_resume", "choose", "dominates", "g", "knee", "nondominated", "objectives", "tune",
           "tuned_plan", "write_design"]
