"""The Furuta pendulum plant (fmus/furuta, plants.md section 15) against the checks of the
spec, and the example campaign (examples/furuta_tune.py): a small seeded NSGA-II run finds a
design that beats the hand-tuned one on every objective."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, load_example

from smfc_fmi.build.fmu import plant_fmu
from smfc_fmi.errors import SimulationError
from smfc_fmi.sim.fmu_component import FmuComponent

pytestmark = pytest.mark.c

STATES = ["theta", "alpha", "dtheta", "dalpha"]
STARTS = ["theta0", "alpha0", "dtheta0", "dalpha0"]


@pytest.fixture(scope="module")
def fmu() -> Path:
    return plant_fmu("furuta")


def _open(fmu: Path, x0, **params: float) -> FmuComponent:
    return FmuComponent(fmu, "furuta", start_values={**dict(zip(STARTS, map(float, x0))), **params})


def _jacobian(fmu: Path, **params: float) -> tuple[np.ndarray, np.ndarray]:
    """A and B at upright by one RK4 step of h from x = eps e_j (error O(h) + O(eps))."""
    eps = h = 1e-7

    def step(x0, v: float) -> np.ndarray:
        c = _open(fmu, x0, dt_max=h, **params)
        try:
            c.set({"V_m": v})
            c.do_step(0.0, h)
            return (np.array(c.get(STATES)) - np.asarray(x0, dtype=float)) / h
        finally:
            c.close()

    a = np.column_stack([step(eps * np.eye(4)[j], 0.0) / eps for j in range(4)])
    return a, step(np.zeros(4), 1.0)


def test_linearisation_matches_quanser(fmu: Path) -> None:
    """D = 0, no back-EMF: Quanser's A32 = 149.2751, A42 = 261.6091, B3 = 49.7275,
    B4 = 49.1493, with A32 and B4 of opposite sign in this alpha convention."""
    a, b = _jacobian(fmu, D_r=0.0, D_p=0.0, k_m=0.0)
    assert a[2, 1] == pytest.approx(-149.2751, abs=2e-4)
    assert a[3, 1] == pytest.approx(261.6091, abs=2e-4)
    assert b[2] == pytest.approx(49.7275, abs=2e-4)
    assert b[3] == pytest.approx(-49.1493, abs=2e-4)
    assert np.allclose(a[:2], np.hstack([np.zeros((2, 2)), np.eye(2)]), atol=3e-5)  # O(h) A


def test_open_loop_eigenvalues(fmu: Path) -> None:
    """With the default damping and back-EMF: 0, -30.05, +10.55, -6.12."""
    a, _ = _jacobian(fmu)
    ev = np.sort(np.linalg.eigvals(a).real)
    assert ev == pytest.approx([-30.05, -6.12, 0.0, 10.55], abs=6e-3)


def test_energy_is_conserved_without_torque_and_damping(fmu: Path) -> None:
    """tau = 0 (k_t = 0) and D = 0: E = 1/2 q'^T M(q) q' + 1/2 m_p g L_p cos alpha."""
    c = _open(fmu, [0.0, 0.5, 1.0, -2.0], k_t=0.0, D_r=0.0, D_p=0.0, dt_max=1e-4)
    p = {k: c.get([k])[0] for k in ("J_r", "L_r", "m_p", "L_p", "J_pc", "g")}
    jp = p["J_pc"] + 0.25 * p["m_p"] * p["L_p"] ** 2
    h = 0.5 * p["m_p"] * p["L_p"] * p["L_r"]

    def energy(x: list[float]) -> float:
        _, al, dth, dal = x
        m11 = p["J_r"] + p["m_p"] * p["L_r"] ** 2 + jp * math.sin(al) ** 2
        kin = 0.5 * (m11 * dth ** 2 + 2 * h * math.cos(al) * dth * dal + jp * dal ** 2)
        return kin + 0.5 * p["m_p"] * p["g"] * p["L_p"] * math.cos(al)

    try:
        e0 = energy(c.get(STATES))
        drift = 0.0
        for k in range(1000):
            c.do_step(k * 2e-3, 2e-3)
            drift = max(drift, abs(energy(c.get(STATES)) - e0))
        assert abs(c.get(["alpha"])[0]) > 0.1  # it moved
    finally:
        c.close()
    assert drift / abs(e0) < 1e-10  # RK4: 1.5e-7 at dt = 1e-3, dt^4 smaller at 1e-4


@pytest.mark.slow
def test_tuned_design_beats_the_hand_tuned_one(tmp_path: Path) -> None:
    """3 generations of 8 (25 closed loops of 5 s, about 10 s)."""
    ft = load_example(ROOT / "examples" / "furuta_tune.py")
    res = ft.tune(tmp_path, generations=3, population=8, seed=1, workers=2, design=False)
    chosen = res.front[res.chosen]
    for name in ft.OBJECTIVES:
        assert chosen[name] < res.baseline[name], name
    assert res.dominates_baseline
    # the hand-tuned balance itself: upright within 0.01 rad in 5 s, well inside 10 V
    assert res.baseline["final_abs_error_alpha"] < 1e-2 and res.baseline["max_abs_u"] < 10.0
    rows = [r for r in csv.DictReader(open(tmp_path / "pareto.csv"))]
    assert len(rows) == len(res.front) and float(rows[res.chosen]["phi"]) == chosen["phi"]


def test_singular_mass_matrix_is_a_discard(fmu: Path) -> None:
    """J_r = J_pc = 0 (m_p = 4, L_p = L_r = 1: every product exact) makes the mass matrix
    singular upright, det = m_p L_r^2 Jp - h^2 = 0: the derivative is NaN, the step is
    discarded with the reason and changes nothing."""
    c = _open(fmu, (0.1, 0.0, 0.0, 0.0), J_r=0.0, J_pc=0.0, m_p=4.0, L_p=1.0, L_r=1.0)
    try:
        with pytest.raises(SimulationError, match="mass matrix singular"):
            c.do_step(0.0, 1e-3)
        assert c.get(STATES) == [0.1, 0.0, 0.0, 0.0]
    finally:
        c.close()
