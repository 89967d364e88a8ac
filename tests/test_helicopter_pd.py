"""examples/helicopter_pd.py: the two-loop PD baseline on the 2-DOF helicopter plant, co-simulated
as FMUs with the q16.16 controller (the code that would fly) at T = 15 ms over the book's 120 s
test: both angles settle from (36.5, 40) deg to 0, and each load step leaves the steady offset
the loop gains predict."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from conftest import ROOT, load_example

from smfc_fmi.build.fmu import controller_fmu
from smfc_fmi.sim.fmu_component import FmuComponent
from smfc_fmi.sim.loop import closed_loop
from smfc_fmi.sim.plant import plant_component

pytestmark = pytest.mark.c

Q = 2 * math.pi / 4096  # one encoder count


@pytest.fixture(scope="module")
def example() -> Any:
    return load_example(ROOT / "examples" / "helicopter_pd.py")


@pytest.fixture(scope="module")
def traj(example: Any) -> Any:
    run = example.EXPERIMENT.runs[0]
    plan = run.controller.lower()
    ctrl = FmuComponent(controller_fmu(plan, "q16.16"), "controller")
    plant = plant_component(run.plant)
    try:
        return closed_loop(run, ctrl, plant, plan.sample_time)
    finally:
        ctrl.close()
        plant.close()


def _offsets(example: Any, dm: float) -> tuple[float, float]:
    """Steady (theta, psi) with the extra load dm: K [dV_p; dV_y] = [dm g r; 0] with
    dV_p = -k_P,p theta, dV_y = -k_P,y psi (cos theta = 1: 1e-4 relative here)."""
    k = np.array([[example.K_PP, example.K_PY], [example.K_YP, example.K_YY]])
    dv = np.linalg.solve(k, [dm * 9.81 * 0.19685, 0.0])
    return -dv[0] / example.GAINS["kp_p"], -dv[1] / example.GAINS["kp_y"]


def test_both_angles_settle(traj: Any) -> None:
    """From pitch 36.5 and yaw 40 deg both encoder readings are at 0 within one count from
    10 s until the first load step at 40 s, and the pitch within 1 deg from 3 s."""
    t, theta, psi = traj["time"], traj["theta"], traj["psi"]
    assert theta[0] == pytest.approx(math.radians(36.5), abs=Q) and \
        psi[0] == pytest.approx(math.radians(40.0), abs=Q)
    quiet = (t >= 10.0) & (t < 40.0)
    assert np.max(np.abs(theta[quiet])) <= Q and np.max(np.abs(psi[quiet])) <= Q
    assert np.max(np.abs(theta[(t >= 3.0) & (t < 40.0)])) < math.radians(1.0)
    # the settling is not instantaneous: the test would see a frozen plant
    assert np.max(np.abs(psi[t < 2.0])) > math.radians(20.0)


def test_load_steps_leave_the_predicted_offsets(example: Any, traj: Any) -> None:
    """A PD loop has no integral action: 10 s after each load step (0.1 kg at 40 s, 0.1 kg
    more at 80 s) the readings sit within 1.5 counts of the offsets the gains predict."""
    t, theta, psi = traj["time"], traj["theta"], traj["psi"]
    for dm, window in ((0.1, (50.0, 80.0)), (0.2, (90.0, 120.0))):
        th, ps = _offsets(example, dm)
        sel = (t >= window[0]) & (t <= window[1])
        assert np.max(np.abs(theta[sel] - th)) <= 1.5 * Q, dm
        assert np.max(np.abs(psi[sel] - ps)) <= 1.5 * Q, dm
    assert math.degrees(_offsets(example, 0.1)[0]) == pytest.approx(-1.37, abs=0.01)
