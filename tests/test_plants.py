"""Plants from anywhere: a pythonfmu-built plant FMU given by path (another exporter), the
project's own plant FMU copied elsewhere, an FMI 2 Model Exchange FMU integrated by the master,
an FMI 2 and an FMI 3 Model Exchange FMU (hand-written C) integrated by the master, and the
``smfc plant new`` scaffold built end to end."""

from __future__ import annotations

import math
import shutil
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from conftest import EXAMPLE, ROOT
from plants.builders import me_plant, pythonfmu_plant

from smfc_fmi.build.fmu import plant_fmu
from smfc_fmi.describe.plant import Plant
from smfc_fmi.errors import SimulationError
from smfc_fmi.sim.loop import Trajectory
from smfc_fmi.sim.me_component import MeComponent
from smfc_fmi.sim.plant import plant_component
from smfc_fmi.sim.run import cosimulate


@pytest.fixture(scope="module")
def builds(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("plants")


def _smfc(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    proc = subprocess.run([sys.executable, "-m", "smfc_fmi", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc


def test_pythonfmu_plant_by_path_equals_the_bundled_plant(example_run, builds: Path) -> None:
    """``smfc run --plant pendulum=pypendulum.fmu``: the controller FMU against a pythonfmu
    plant (same equations, same RK4 substeps and operation order in Python floats) gives the
    bundled plant's trajectory bit for bit (bound: 0), in co-simulation and in SIL."""
    fmu = pythonfmu_plant(builds / "pythonfmu")
    out = builds / "run_pythonfmu"
    _smfc("run", str(EXAMPLE), "--out", str(out), "--run", "fuzzy_gain", "--numeric", "float64",
          "--no-plots", "--plant", f"pendulum={fmu}")
    assert (out / "fmus" / "pypendulum.fmu").is_file()
    for csv in ("fuzzy_gain.csv", "fuzzy_gain_sil_float64.csv"):
        ours, theirs = (Trajectory.read_csv(d / csv) for d in (example_run.out, out))
        assert list(ours.columns) == list(theirs.columns)
        for k in ours.columns:
            assert np.array_equal(ours[k], theirs[k]), (csv, k)


def test_copied_plant_fmu_is_bit_identical(pendulum, builds: Path) -> None:
    """The project's pendulum FMU copied to another folder and given by path: every column of
    the chattering fixed-gain run equals ``Plant("pendulum")``'s bit for bit."""
    copy = builds / "elsewhere" / "my_pendulum.fmu"
    copy.parent.mkdir()
    shutil.copyfile(plant_fmu("pendulum"), copy)
    run = pendulum.EXPERIMENT.run("conventional")
    by_path = replace(run, plant=Plant.fmu(copy, pendulum.PLANT.parameters))
    assert by_path.plant.name == "my_pendulum" and by_path.plant.interface.kind == "cs"
    plan = run.controller.lower()
    (builds / "a").mkdir()
    (builds / "b").mkdir()
    a = cosimulate(run, plan, builds / "a", log=lambda _: None)
    b = cosimulate(by_path, plan, builds / "b", log=lambda _: None)
    assert np.max(np.abs(np.diff(a["u"]))) > 0.5  # it chatters: sensitive to any difference
    for k in a.columns:
        assert np.array_equal(a[k], b[k]), k


@pytest.mark.parametrize("fmi", [2, 3])
def test_model_exchange_plant_in_the_loop(pendulum, builds: Path, fmi: int) -> None:
    """An FMI 2 / FMI 3 ME pendulum integrated by the master (DOP853, rtol 1e-10, atol 1e-12, restarted
    at each 1 ms communication point with u held) against the bundled RK4 plant (dt 1 ms):
    max |d theta|, |d dtheta| over 1 s of the fuzzy-gain loop <= 1e-9 (3.2e-13 measured over 2 s; RK4's own
    global error is O(1e-12) here)."""
    fmu = me_plant(builds / f"me{fmi}", fmi)
    run = replace(pendulum.EXPERIMENT.run("fuzzy_gain"), stop_time=1.0)
    me_run = replace(run, plant=Plant.fmu(fmu, pendulum.PLANT.parameters))
    assert me_run.plant.interface.kind == "me"
    plan = run.controller.lower()
    (builds / f"c{fmi}").mkdir()
    (builds / f"d{fmi}").mkdir()
    a = cosimulate(run, plan, builds / f"c{fmi}", log=lambda _: None)
    b = cosimulate(me_run, plan, builds / f"d{fmi}", log=lambda _: None)
    err = max(float(np.max(np.abs(a[k] - b[k]))) for k in ("theta", "dtheta"))
    assert 0 < err <= 1e-9
    assert float(np.max(np.abs(a["u"] - b["u"]))) <= 1e-7


@pytest.mark.parametrize("fmi, t_kick, crossing", [(2, 0.5055, (0.91,)), (2, 0.5, (0.9, 0.91)),
                                                   (3, 0.5055, (0.91,))])
def test_model_exchange_time_and_state_events(builds: Path, fmi: int, t_kick: float,
                                              crossing: tuple[float, ...]) -> None:
    """g = 0, u = 0: theta = theta0 + dtheta0 t, and a time event at t_kick (between the 0.01 s
    communication points, or on one) adds `kick` to dtheta exactly there; the state event
    theta = 0.3 is counted at the first communication point after the crossing (at 0.9033
    resp. 0.9 = a communication point, where rounding decides)."""
    fmu = me_plant(builds / f"me_events_{fmi}_{t_kick}", fmi)
    kick, h = 0.3, 0.01
    me = MeComponent(fmu, "p", {"g": 0.0, "theta0": 0.0, "dtheta0": 0.2, "t_kick": t_kick,
                                "kick": kick})
    try:
        crossed_at = None
        for k in range(100):
            me.do_step(k * h, h)
            theta, dtheta, crossings = me.get(["theta", "dtheta", "crossings"])
            t = (k + 1) * h
            kicked = t >= t_kick - 1e-12
            exact = 0.2 * t + (kick * (t - t_kick) if kicked else 0.0)
            assert theta == pytest.approx(exact, abs=1e-12), t
            assert dtheta == pytest.approx(0.2 + (kick if kicked else 0.0), abs=1e-12)
            if crossings and crossed_at is None:
                crossed_at = t
        assert crossings == 1.0
        assert any(crossed_at == pytest.approx(c) for c in crossing), crossed_at
        with pytest.raises(SimulationError, match="at FMU time 1.0"):
            me.do_step(5.0, h)  # not the FMU's time: refused, nothing changes
        assert me.get(["theta"])[0] == pytest.approx(0.2 + kick * (1.0 - t_kick), abs=1e-12)
    finally:
        me.close()


def test_plant_scaffold_builds_validates_and_runs(builds: Path) -> None:
    """``smfc plant new motor --dir D`` writes a skeleton that ``smfc plant build D/motor`` turns
    into an FMU which fmpy validates; ``Plant.dir`` co-simulates it (x' = (k u - x)/tau: with
    u = 1 from x = 0 the RK4 result at t = 1 is 1 - e^-1 to 1e-12)."""
    from fmpy.validation import validate_fmu

    _smfc("plant", "new", "motor", "--dir", str(builds / "scaffold"))
    folder = builds / "scaffold" / "motor"
    assert {p.name for p in folder.iterdir()} == {"plant.json", "model.c"}
    out = builds / "motor.fmu"
    proc = _smfc("plant", "build", str(folder), "--out", str(out))
    assert proc.stdout.strip() == str(out)
    assert validate_fmu(str(out)) == []
    plant = Plant.dir(folder)
    assert Plant.at(folder) == plant  # what --plant NAME=DIR takes
    assert plant.name == "motor" and sorted(plant.interface.variables) == [
        "dt_max", "k", "tau", "u", "x", "x0"]
    comp = plant_component(plant)
    try:
        comp.set({"u": 1.0})
        for k in range(100):
            comp.do_step(k * 0.01, 0.01)
        assert comp.get(["x"])[0] == pytest.approx(1.0 - math.exp(-1.0), abs=1e-12)
        # a step far below DT_MAX is one substep, not none: x moves by h (k u - x) / tau
        x1 = comp.get(["x"])[0]
        comp.do_step(1.0, 1e-14)
        assert comp.get(["x"])[0] - x1 == pytest.approx(1e-14 * (1.0 - x1), rel=0.05, abs=0.0)  # ~30 ulp
    finally:
        comp.close()
