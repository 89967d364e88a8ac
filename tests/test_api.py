"""The public facade: ``import smfc_fmi as sf`` gives the user API, imports the heavy parts
only when they are used, and its functions are the ones the CLI runs."""

from __future__ import annotations

import inspect
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import EXAMPLE, ROOT

import smfc_fmi as sf
from smfc_fmi import describe
from smfc_fmi.describe import mf

#: what the issue lists for the facade, beyond every name of smfc_fmi.describe
REQUIRED = ("Controller", "FuzzySystem", "IT2FuzzySystem", "Variable", "Rule", "grid_rules",
            "adaptive_gain", "Experiment", "Run", "Plan", "DescriptionError", "BuildError",
            "SimulationError", "SmfcError", "write_c", "build_fmu", "sil", "run_experiment",
            "type_reduce", "c_type_reducer")
#: modules ``import smfc_fmi`` must not load
HEAVY = ("cffi", "fmpy", "matplotlib", "unicorn", "scipy", "jinja2", "smfc_fmi.build",
         "smfc_fmi.codegen", "smfc_fmi.sim", "smfc_fmi.target")


def test_every_public_name_resolves() -> None:
    for name in sf.__all__:
        assert getattr(sf, name) is not None, name
    assert set(REQUIRED) <= set(sf.__all__)
    assert set(describe.__all__) <= set(sf.__all__)
    assert set(sf.__all__) <= set(dir(sf))
    with pytest.raises(AttributeError, match="no_such_name"):
        sf.no_such_name  # noqa: B018


def test_every_membership_function_class() -> None:
    classes = {n for n, c in vars(mf).items() if inspect.isclass(c) and c.__module__ == mf.__name__
               and issubclass(c, (mf.MembershipFunction, mf.IT2MembershipFunction))}
    assert classes and classes <= set(sf.__all__)
    assert sf.Triangle is mf.Triangle and sf.IT2GaussianMean is mf.IT2GaussianMean


def test_facade_names_are_the_implementations() -> None:
    from smfc_fmi.build.fmu import build_plant_fmu
    from smfc_fmi.codegen.render import write_controller
    from smfc_fmi.fuzzy import type_reduce
    from smfc_fmi.sim.run import run_experiment
    from smfc_fmi.sim.sil import batch, sil
    from smfc_fmi.sim.sil_tr import c_type_reducer

    assert sf.write_c is write_controller and sf.sil is sil and sf.sil.batch is batch
    assert sf.run_experiment is run_experiment and sf.type_reduce is type_reduce
    assert sf.c_type_reducer is c_type_reducer and sf.build_plant_fmu is build_plant_fmu
    assert list(inspect.signature(sf.write_c).parameters)[:3] == ["plan", "numeric", "out_dir"]
    assert list(inspect.signature(sf.build_fmu).parameters)[:4] == ["plan", "path", "fmi",
                                                                   "numeric"]


def test_import_is_light() -> None:
    code = ("import sys, smfc_fmi as sf; sf.Controller; sf.Plan; sf.DescriptionError; "
            f"print([m for m in {HEAVY!r} if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"


def _small() -> sf.Plan:
    gain = sf.FuzzySystem("g", [sf.Variable("a", (0.0, 1.0), {
        "Z": sf.Triangle(-1.0, 0.0, 1.0), "L": sf.RightShoulder(0.0, 1.0)})],
        rules=[sf.Rule(("Z",), 0.2), sf.Rule(("L",), 1.0)])
    c = sf.Controller("api_small", 1e-3)
    x = c.input("x", range=(-2.0, 2.0))
    s = c.signal("s", 2.0 * x)
    c.output("u", c.signal("u", -gain(sf.abs_(sf.sat(s))) * sf.sign(s)))
    return c.lower()


def test_description_errors_are_the_facade_errors() -> None:
    with pytest.raises(sf.DescriptionError) as exc:
        sf.Triangle(1.0, 0.0, 2.0)
    assert isinstance(exc.value, sf.SmfcError)


def test_write_c_and_sil(tmp_path: Path) -> None:
    plan = _small()
    files = sf.write_c(plan, "float64", tmp_path)
    assert (tmp_path / "api_small.c") in files
    ctrl = sf.sil(plan, "float64")
    for k in range(50):
        ctrl.set({"x": 1.5 * (k / 50 - 0.5)})
        ctrl.get(["u"])
        ctrl.do_step(k * 1e-3, 1e-3)
    rep = ctrl.lockstep.report()
    assert rep["steps"] == 50 and rep["max_rel_diff"] == 0.0 and rep["flag_mismatches"] == 0


@pytest.mark.parametrize("numeric", ["float64", "float32", "q16.16"])
def test_sil_batch_equals_step_by_step(numeric: str) -> None:
    """sf.sil.batch gives exactly the outputs and flags of as many single steps (one C call),
    and its lockstep equals the per-step Lockstep."""
    plan = _small()
    x = np.linspace(-2.5, 2.5, 401).reshape(-1, 1)  # past the declared range on both sides
    got = sf.sil.batch(plan, x, numeric=numeric, compare=True)
    ctrl = sf.sil(plan, numeric)
    for k, row in enumerate(x):
        ctrl.set({"x": float(row[0])})
        y = ctrl.get(["u"])
        ctrl.do_step(k * 1e-3, 1e-3)
        assert y[0] == got.outputs[k, 0]  # bit for bit
    assert got.flags.dtype == np.uint32 and got.flags.shape == (401,)
    assert got.lockstep is not None
    assert got.lockstep.report() == ctrl.lockstep.report()
    assert got.reference is not None and got.reference.shape == (401, 1)
    if numeric == "float64":
        assert np.array_equal(got.outputs, got.reference)
    with pytest.raises(ValueError, match=r"shape \(steps, 1\)"):
        sf.sil.batch(plan, np.zeros((3, 2)), numeric=numeric)


def test_type_reducers_python_and_c() -> None:
    args = ([0.1, 0.5, 0.9], [0.2, 0.7, 1.0], [0.1, 0.4, 0.2], [0.3, 0.8, 0.5])
    want = sf.type_reduce("eiasc", *args)
    assert sf.c_type_reducer("eiasc")(*args) == pytest.approx(want, abs=1e-15)


@pytest.mark.parametrize("fmi", [2, 3])
def test_build_fmu(fmi: int, tmp_path: Path) -> None:
    from fmpy import read_model_description

    path = sf.build_fmu(_small(), str(tmp_path / "c.fmu"), fmi=fmi, numeric="float32")
    md = read_model_description(str(path))
    assert md.fmiVersion == f"{fmi}.0" and md.coSimulation.modelIdentifier == "api_small"


def test_unknown_numeric_fmu_is_refused_before_compiling(tmp_path: Path) -> None:
    """A numeric that does not exist is refused up front, naming the field and the value."""
    plan = _small()
    for fmi in (2, 3):
        with pytest.raises(sf.DescriptionError) as exc:
            sf.build_fmu(plan, tmp_path / "q.fmu", fmi=fmi, numeric="q8.8")
        assert exc.value.field == "numeric" and exc.value.value == "q8.8"
        assert "numeric = 'q8.8'" in str(exc.value)
    from smfc_fmi.build.fmu import controller_fmu

    with pytest.raises(sf.DescriptionError, match="numeric"):
        controller_fmu(plan, "q8.8")
    assert not (tmp_path / "q.fmu").exists()


def test_cli_refuses_an_unknown_numeric_fmu(tmp_path: Path) -> None:
    proc = subprocess.run([sys.executable, "-m", "smfc_fmi", "fmu", str(EXAMPLE), "--run",
                           "fuzzy_gain", "--numeric", "q8.8", "--out", str(tmp_path / "q.fmu")],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr
    assert "q8.8" in proc.stderr and not (tmp_path / "q.fmu").exists()


def test_cli_plan_is_the_facade_plan() -> None:
    proc = subprocess.run([sys.executable, "-m", "smfc_fmi", "plan", str(EXAMPLE), "--run",
                           "conventional"], cwd=ROOT, capture_output=True, text=True, check=True)
    spec = sf.load_spec(EXAMPLE)
    assert json.loads(proc.stdout) == json.loads(spec.plan("conventional").json)
    assert spec.run_of(spec.plan("conventional")).name == "conventional"


def test_lockstep_in_bulk_equals_step_by_step() -> None:
    """Lockstep.record_many (what SIL records with) gives the per-step rule's figures on a
    trace with growing peaks, an outlier, a flag mismatch and non-finite values."""
    y_ref = np.array([[0.0, 1.0], [2.0, -1.0], [2.0, 4.0], [np.nan, 4.0], [1.0, np.inf]])
    y = y_ref + np.array([[0.0, 0.0], [1e-6, 0.0], [1e-4, 0.0], [0.0, 1e-9], [0.0, 0.0]])
    f, f_ref = np.array([0, 1, 0, 0, 2]), np.array([0, 1, 1, 0, 2])
    bulk = sf.Lockstep(["a", "b"])
    bulk.record_many(y[:2], y_ref[:2], f[:2], f_ref[:2])
    bulk.record_many(y[2:], y_ref[2:], f[2:], f_ref[2:])
    # by hand: peaks a 2 (NaN never sets it), b inf; |d| a: 1e-4 > 1e-5 * 2 at step 3 (outlier),
    # NaN at step 4 (inf); b: inf at step 5 (inf - inf)
    assert bulk.peak == [2.0, math.inf]
    assert bulk.max_abs == [math.inf, math.inf]
    assert bulk.steps == 5 and bulk.flag_mismatches == 1
    # outliers: step 3 (1e-4 > 2e-5), step 4 (inf > 2e-5); step 2: 1e-6 < 1e-5 * 2
    assert bulk.outlier_steps == 2
    one = sf.Lockstep(["a", "b"])
    for k in range(5):
        one.record(list(y[k]), list(y_ref[k]), int(f[k]), int(f_ref[k]))
    assert one.report() == bulk.report()
