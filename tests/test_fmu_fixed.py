"""Fixed-point (q16.16) controller FMUs: the Q16.16 C behind the FMI 2 / FMI 3 interface, every
value converted at the interface by the host boundary the SIL harness uses, the step flags
exported as the output ``flags``."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import EXAMPLE, ROOT, require_tool

from smfc_fmi.build import fmu as fmub
from smfc_fmi.build.cffi_build import build_controller
from smfc_fmi.sim.fmu_component import FmuComponent
from smfc_fmi.sim.loop import closed_loop
from smfc_fmi.sim.plant import plant_component
from smfc_fmi.sim.sil import sil_controller

VERSIONS = (2, 3)
KINDS = ("adaptive_gain", "fuzzy_gain")


@pytest.fixture(scope="module")
def qfmus(pendulum_plans: dict) -> dict[tuple[str, int], Path]:
    """(run, FMI version) -> the cached q16.16 FMU."""
    return {(k, v): fmub.controller_fmu(pendulum_plans[k], "q16.16", v)
            for k in KINDS for v in VERSIONS}


def _run(pendulum: Any, kind: str, stop: float = 0.4) -> Any:
    run = next(r for r in pendulum.EXPERIMENT.runs if r.name == kind)
    return dataclasses.replace(run, stop_time=stop)


@pytest.mark.parametrize("version", VERSIONS)
def test_validates_and_declares_flags(version: int, qfmus: dict, pendulum_plans: dict) -> None:
    """fmpy validates both versions; ``flags`` is a calculated discrete output with the next
    free value reference, every input among its dependencies; the variables are Float64."""
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    path = qfmus[("adaptive_gain", version)]
    assert validate_fmu(str(path)) == []
    md = read_model_description(str(path))
    plan = pendulum_plans["adaptive_gain"]
    flags = next(v for v in md.modelVariables if v.name == fmub.FLAGS_OUTPUT)
    assert (flags.causality, flags.variability, flags.initial) == ("output", "discrete",
                                                                   "calculated")
    vrs = [q.vr for s in (plan.inputs, plan.outputs, plan.parameters, plan.states) for q in s]
    assert flags.valueReference == max(vrs) + 1
    deps = next(u for u in md.outputs if u.variable.name == fmub.FLAGS_OUTPUT).dependencies
    assert [d.name for d in deps] == plan.names("inputs")
    assert {v.type for v in md.modelVariables if v.causality != "independent"} == {
        "Real" if version == 2 else "Float64"}


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("kind", KINDS)
def test_cosimulation_equals_sil_bit_for_bit(kind: str, version: int, qfmus: dict,
                                             pendulum_plans: dict, pendulum: Any) -> None:
    """The q16.16 FMU against the pendulum plant FMU gives the q16.16 SIL trajectory exactly
    (same host conversions, same C), every column and every sample."""
    run = _run(pendulum, kind)
    plan = pendulum_plans[kind]
    ctrl = FmuComponent(qfmus[(kind, version)], "controller")
    plant = plant_component(run.plant)
    try:
        fmu_traj = closed_loop(run, ctrl, plant, plan.sample_time)
    finally:
        ctrl.close()
        plant.close()
    sil = sil_controller(plan, "q16.16")
    plant = plant_component(run.plant)
    try:
        sil_traj = closed_loop(run, sil, plant, plan.sample_time)
    finally:
        plant.close()
    assert fmu_traj.columns.keys() == sil_traj.columns.keys()
    for name in fmu_traj.columns:
        assert np.array_equal(fmu_traj[name], sil_traj[name]), name
    # not the float64 trajectory: the fixed point is really in the loop
    assert not np.array_equal(fmu_traj["u"], _float_u(run, plan))


def _float_u(run: Any, plan: Any) -> np.ndarray:
    sil = sil_controller(plan, "float64")
    plant = plant_component(run.plant)
    try:
        return closed_loop(run, sil, plant, plan.sample_time)["u"]
    finally:
        plant.close()


def _lockstep(fmu: FmuComponent, c: Any, plan: Any, rows: list[dict[str, float]],
              tune: dict[int, dict[str, float]]) -> list[tuple[list[float], int, list[float],
                                                          int]]:
    """Step the FMU and the cffi q16.16 build over the same inputs, changing parameters (both
    through their double interfaces) before the steps named in ``tune``: per step the FMU's
    outputs and flags and the C's."""
    names = plan.names("outputs")
    out = []
    for k, row in enumerate(rows):
        for name, value in tune.get(k, {}).items():
            fmu.set({name: value})
            c.set_parameter(name, value)
        fmu.set(row)
        got = fmu.get([*names, fmub.FLAGS_OUTPUT])
        y, f = c.step([row[n] for n in plan.names("inputs")])
        out.append((got[:-1], int(got[-1]), list(y), f))
        fmu.do_step(k * plan.sample_time, plan.sample_time)
    return out


def _rows(plan: Any, n: int, seed: int = 7) -> list[dict[str, float]]:
    rng = np.random.default_rng(seed)
    return [{q.name: float(rng.uniform(0.8 * q.min, 0.8 * q.max)) if np.isfinite(q.max)
             else float(rng.normal()) for q in plan.inputs} for _ in range(n)]


@pytest.mark.parametrize("version", VERSIONS)
def test_tuned_parameters_convert_like_sil(version: int, qfmus: dict,
                                           pendulum_plans: dict) -> None:
    """Parameters set through the FMU (at start and between steps, values off the Q grid)
    give the SIL's outputs and flags exactly; a get returns the value set."""
    plan = pendulum_plans["adaptive_gain"]
    start = {"lam": 7.3, "gamma": 2.0 / 3.0}
    fmu = FmuComponent(qfmus[("adaptive_gain", version)], "controller", start_values=start)
    c = build_controller(plan, "q16.16")
    for name, value in start.items():
        c.set_parameter(name, value)
    try:
        assert fmu.get(list(start)) == list(start.values())
        steps = _lockstep(fmu, c, plan, _rows(plan, 60),
                          {20: {"lam": 12.345678}, 40: {"nu": 0.0123, "g_hat": 9.81}})
        assert fmu.get(["lam", "nu"]) == [12.345678, 0.0123]
    finally:
        fmu.close()
    for k, (y_fmu, f_fmu, y_c, f_c) in enumerate(steps):
        assert y_fmu == y_c and f_fmu == f_c, k
    assert fmu.warnings == 0


@pytest.mark.parametrize("version", VERSIONS)
def test_saturation_and_out_of_range_inputs_flag_like_sil(version: int, qfmus: dict,
                                                          pendulum_plans: dict) -> None:
    """An output that saturates sets flag 2 in the FMU as in SIL (the step is OK: a saturated
    value is finite); an input beyond its declared range is clamped with a warning and flags
    as the SIL does with it unclamped (both saturate u)."""
    plan = pendulum_plans["adaptive_gain"]
    fmu = FmuComponent(qfmus[("adaptive_gain", version)], "controller",
                       start_values={"lam": 1000.0})
    c = build_controller(plan, "q16.16")
    c.set_parameter("lam", 1000.0)
    base = {q.name: 0.0 for q in plan.inputs}
    quiet = dict(base, theta=0.01)
    big = dict(base, dtheta=50.0, dtheta_d=-50.0)  # lam de = 1e5 > 32768: u saturates
    try:
        steps = _lockstep(fmu, c, plan, [quiet, big, quiet], {})
        assert fmu.warnings == 0
        fmu.set(dict(base, dtheta=1e4))  # clamped to 50 (range [-50, 50])
        assert fmu.warnings == 1
        got = fmu.get(["u", fmub.FLAGS_OUTPUT, "dtheta"])
    finally:
        fmu.close()
    for k, (y_fmu, f_fmu, y_c, f_c) in enumerate(steps):
        assert y_fmu == y_c and f_fmu == f_c, k
    assert [s[1] for s in steps] == [0, 2, 0]
    assert steps[1][0][0] == -(2**31 - 1) / 2**16  # u at -max of Q16.16
    y_sil, f_sil = c.step([1e4 if q.name == "dtheta" else 0.0 for q in plan.inputs])
    assert got[2] == 50.0 and int(got[1]) == f_sil == 2
    assert got[0] == y_sil[0] == -(2**31 - 1) / 2**16


@pytest.mark.parametrize("version", VERSIONS)
def test_saturated_step_is_ok_and_logged(version: int, qfmus: dict, tmp_path: Path) -> None:
    """A step whose output saturates is OK and says so once under logEvents."""
    from fmpy import extract
    from fmu_raw import raw

    path = qfmus[("adaptive_gain", version)]
    r = raw(version, path, extract(str(path), str(tmp_path / "fmu")))
    try:
        r.init({"lam": 1000.0})
        r.messages.clear()
        assert r.set({"dtheta": 50.0, "dtheta_d": -50.0}) == 0  # lam de = 1e5 > 32768
        assert r.step(0.0, 1e-3) == 0
        assert [(s, c, m) for s, c, m in r.messages if "saturated" in m] == [
            (0, "logEvents", "t = 0: a controller output saturated (fixed point: at +-(2^31 - 1) raw)")]
    finally:
        r.free()


def test_cli_builds_a_q16_fmu(tmp_path: Path) -> None:
    """``smfc fmu SPEC --numeric q16.16`` writes a valid FMU (FMI 3 here)."""
    from fmpy.validation import validate_fmu

    out = tmp_path / "q.fmu"
    proc = subprocess.run([sys.executable, "-m", "smfc_fmi", "fmu", str(EXAMPLE), "--run",
                           "fuzzy_gain", "--numeric", "q16.16", "--fmi", "3", "--out", str(out)],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert validate_fmu(str(out)) == []


def test_strict_build_clang(tmp_path: Path, pendulum_plans: dict) -> None:
    """The q16.16 FMU builds with the strict flags on clang too (gcc: the cached builds)."""
    fmub.build_controller_fmu(pendulum_plans["fuzzy_gain"], tmp_path / "q.fmu",
                              numeric="q16.16", cc=require_tool("clang"), fmi_version=2)
