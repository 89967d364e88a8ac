"""Plant-only checks of the book's plant FMUs fmus/maglev, double_pendulum, ball_beam and buck
(spec/plants.md sections 1, 3, 10, 14): closed-form equilibria hold, the linearisation taken
numerically from the FMU (the matrix logarithm of its one-step map, by central differences)
equals the spec's matrices, and an energy is conserved where one exists (no input, no friction)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pytest
from scipy.linalg import logm

from smfc_fmi.build.fmu import plant_fmu
from smfc_fmi.errors import SimulationError
from smfc_fmi.sim.fmu_component import FmuComponent

pytestmark = pytest.mark.c

#: plant -> (its state outputs, the start parameters of those states)
STATES = {
    "maglev": (("x1", "x2", "x3"), ("x1_0", "x2_0", "x3_0")),
    "double_pendulum": (("theta1", "dtheta1", "theta2", "dtheta2"),
                        ("theta1_0", "dtheta1_0", "theta2_0", "dtheta2_0")),
    "ball_beam": (("r", "dr", "theta", "dtheta"), ("r0", "dr0", "theta0", "dtheta0")),
    "buck": (("iL", "vC"), ("iL0", "vC0")),
}


@pytest.fixture(scope="module")
def fmus() -> dict[str, object]:
    return {name: plant_fmu(name) for name in STATES}


def trajectory(fmu: object, name: str, x0: Sequence[float], inputs: Mapping[str, float],
               h: float, steps: int, params: Mapping[str, float] | None = None) -> np.ndarray:
    """The states at t = 0, h, ..., steps h from x0 with the inputs held (rows)."""
    outs, starts = STATES[name]
    c = FmuComponent(fmu, name, {**dict(zip(starts, x0)), **(params or {})})
    try:
        c.set(dict(inputs))
        rows = [c.get(outs)]
        for k in range(steps):
            c.do_step(k * h, h)
            rows.append(c.get(outs))
    finally:
        c.close()
    return np.array(rows)


def jacobian(fmu: object, name: str, x0: Sequence[float], inputs: Mapping[str, float],
             h: float = 1e-3, rel: float = 1e-6, params: Mapping[str, float] | None = None,
             ) -> tuple[np.ndarray, np.ndarray]:
    """A and B of x' = A dx + B du at (x0, inputs), from the FMU: the logarithm of its
    central-difference one-step map over h (inputs held) divided by h; B's columns in the
    order of ``inputs``."""
    n, names = len(x0), list(inputs)
    cols = []
    for j in range(n + len(names)):
        d = rel * max(1.0, abs(x0[j] if j < n else inputs[names[j - n]]))
        ends = []
        for sign in (1.0, -1.0):
            x, u = list(x0), dict(inputs)
            if j < n:
                x[j] += sign * d
            else:
                u[names[j - n]] += sign * d
            ends.append(trajectory(fmu, name, x, u, h, 1, params)[-1])
        cols.append((ends[0] - ends[1]) / (2 * d))
    # [[x(h)], [u]] = expm([[A, B], [0, 0]] h) [[x], [u]]: one logarithm gives A and B
    m = len(names)
    step = np.block([[np.array(cols[:n]).T, np.array(cols[n:]).T],
                     [np.zeros((m, n)), np.eye(m)]])
    gen = np.real(logm(step)) / h
    return gen[:n, :n], gen[:n, n:]


# -- magnetic levitation (Example 1.3) ------------------------------------------------------------
MAGLEV_EQ = (0.01, 0.0, 0.7)  # x1* = 1 cm, x3* = x1* sqrt(m g / C) = 0.7 A, u* = R x3* = 0.7 V


def test_maglev_equilibrium_holds(fmus) -> None:
    """u* = R x3* = 0.7 V holds the ball at x1* = 1 cm (plants.md 1): over 0.1 s (the unstable
    pole 31.8/s amplifies rounding by e^3.2) the state moves by < 1e-12."""
    x = trajectory(fmus["maglev"], "maglev", MAGLEV_EQ, {"u": 0.7}, 1e-3, 100)
    assert np.abs(x - np.array(MAGLEV_EQ)).max() < 1e-12


def test_maglev_linearisation_and_open_loop_instability(fmus) -> None:
    """The FMU's numerical Jacobian at the 1 cm equilibrium equals plants.md's
    A = [[0,1,0],[1960,0,-28],[0,140,-100]], B = [0,0,100] (to 1e-4 relative), with the
    eigenvalues +31.83 and -65.92 +- 42.57j."""
    a, b = jacobian(fmus["maglev"], "maglev", MAGLEV_EQ, {"u": 0.7})
    want = np.array([[0, 1, 0], [1960, 0, -28], [0, 140, -100]], dtype=float)
    assert np.abs(a - want).max() < 1e-4 * 1960
    assert np.abs(b[:, 0] - [0, 0, 100]).max() < 1e-2
    ev = sorted(np.linalg.eigvals(a), key=lambda z: z.real)
    assert ev[2].real == pytest.approx(31.83, abs=0.01) and abs(ev[2].imag) < 1e-6
    assert ev[0].real == pytest.approx(-65.92, abs=0.01)
    assert abs(ev[0].imag) == pytest.approx(42.57, abs=0.01)


def test_maglev_ball_at_the_magnet_is_discarded(fmus) -> None:
    """x1 -> 0 (a large voltage pulls the ball up to the magnet): the step that makes the state
    non-finite is discarded and reported, never a silent NaN."""
    with pytest.raises(SimulationError, match="Discard|finite"):
        trajectory(fmus["maglev"], "maglev", (0.001, -1.0, 5.0), {"u": 50.0}, 1e-3, 200)


# -- spring-coupled double inverted pendulum (4.22) -----------------------------------------------
def test_double_pendulum_trim_and_linearisation(fmus) -> None:
    """theta = 0 is held by u1 = -k r (l - b)/2 = -2.5, u2 = +2.5 N.m (plants.md 10), and the
    Jacobian there is A21 = [[7.12, 12.5], [10.0, 9.62]] on (theta1, theta2) with input
    gains 1/J1 = 2 and 1/J2 = 1.6 (the coupling is not reciprocal: no conserved energy)."""
    dp, x0, u = fmus["double_pendulum"], (0.0, 0.0, 0.0, 0.0), {"u1": -2.5, "u2": 2.5}
    assert np.abs(trajectory(dp, "double_pendulum", x0, u, 1e-3, 100)).max() < 1e-13
    moved = trajectory(dp, "double_pendulum", x0, {"u1": 0.0, "u2": 0.0}, 1e-3, 100)[-1]
    assert moved[0] > 0 > moved[2]  # the spring's constant torques push 1 forward, 2 back
    a, b = jacobian(dp, "double_pendulum", x0, u)
    want = np.zeros((4, 4))
    want[0, 1] = want[2, 3] = 1.0
    want[1, 0], want[1, 2], want[3, 0], want[3, 2] = 7.12, 12.5, 10.0, 9.62
    assert np.abs(a - want).max() < 1e-5
    assert np.abs(b - [[0, 0], [2.0, 0], [0, 0], [0, 1.6]]).max() < 1e-5


def test_double_pendulum_uncoupled_energy_is_conserved(fmus) -> None:
    """With the spring removed (k = 0) and no torque each pendulum conserves
    E_i = theta_i'^2 / 2 + (m_i g r / J_i) cos theta_i: over 5 s of a large swing (RK4 at
    dt 1 ms) both drift by < 1e-8 (the sign of the coupling term: theta1'' reads sin theta2)."""
    x = trajectory(fmus["double_pendulum"], "double_pendulum", (0.3, 0.0, -0.2, 0.5),
                   {"u1": 0.0, "u2": 0.0}, 0.01, 500, {"k": 0.0})
    for i, w in ((0, 2.0 * 9.81 * 0.5 / 0.5), (2, 2.5 * 9.81 * 0.5 / 0.625)):
        e = 0.5 * x[:, i + 1] ** 2 + w * np.cos(x[:, i])
        assert np.abs(e - e[0]).max() < 1e-8
        assert np.abs(x[:, i]).max() > 1.0  # it fell over: the test saw large angles


# -- ball and beam (Example 1.5) --------------------------------------------------------------------
def test_ball_beam_equilibrium_linearisation_and_energy(fmus) -> None:
    """r anywhere on a level, resting beam is an equilibrium; the Jacobian at 0 is the chain
    r'' = -B g theta, theta'' = u (B = 5/7 assumed, g = 9.81); on a beam at a fixed tilt
    (theta' = 0, u = 0) E = r'^2/2 + B g sin(theta) r is conserved (< 1e-10 over 2 s)."""
    bb = fmus["ball_beam"]
    assert np.abs(trajectory(bb, "ball_beam", (0.3, 0, 0, 0), {"u": 0.0}, 1e-2, 100)
                  - [0.3, 0, 0, 0]).max() == 0.0
    a, b = jacobian(bb, "ball_beam", (0.0, 0.0, 0.0, 0.0), {"u": 0.0})
    want = np.zeros((4, 4))
    want[0, 1] = want[2, 3] = 1.0
    want[1, 2] = -5.0 / 7.0 * 9.81
    assert np.abs(a - want).max() < 1e-5
    assert np.abs(b[:, 0] - [0, 0, 0, 1]).max() < 1e-5
    x = trajectory(bb, "ball_beam", (0.1, 0.2, 0.05, 0.0), {"u": 0.0}, 1e-2, 200)
    e = 0.5 * x[:, 1] ** 2 + 5.0 / 7.0 * 9.81 * np.sin(x[:, 2]) * x[:, 0]
    assert np.abs(e - e[0]).max() < 1e-10 and abs(x[-1, 0] - x[0, 0]) > 0.1
    # with the beam turning, the centrifugal term x1 x4^2 enters (the only quadratic one)
    spun = trajectory(bb, "ball_beam", (0.5, 0.0, 0.0, 2.0), {"u": 0.0}, 1e-3, 1)[-1]
    # dr(h) = B (x1 w^2 h - g w h^2 / 2) + O(h^3) with w = 2, x1 = 0.5, h = 1e-3
    assert spun[1] == pytest.approx(5.0 / 7.0 * (0.5 * 4.0 * 1e-3 - 9.81 * 2.0 * 0.5e-6),
                                    rel=1e-5)


# -- buck converter (section 5.4 lost: averaged model) ---------------------------------------------
def test_buck_steady_state_and_small_signal_model(fmus) -> None:
    """d = 0.5 of 24 V into 12 Ohm (rL = 0.14): v* = d vin R/(R + rL), i* = v*/R is reached
    from rest (20 ms, 1e-6 relative) and held; the Jacobian is A = [[-rL/L, -1/L], [1/C,
    -1/(R C)]], B_d = [vin/L, 0] (G_vd = vin/(LC s^2 + (L/R + rL C) s + 1 + rL/R))."""
    bk, rl = fmus["buck"], 0.14
    params = {"rL": rl}
    v_star = 0.5 * 24.0 * 12.0 / (12.0 + rl)
    x = trajectory(bk, "buck", (0.0, 0.0), {"d": 0.5}, 1e-5, 2000, params)
    assert x[-1] == pytest.approx([v_star / 12.0, v_star], rel=1e-6)
    assert x[:, 1].max() > 1.5 * v_star  # the underdamped LC (zeta = 0.04) overshoots
    a, b = jacobian(bk, "buck", (v_star / 12.0, v_star), {"d": 0.5}, h=1e-5, params=params)
    want = np.array([[-rl / 1e-4, -1e4], [1e4, -1.0 / (12.0 * 1e-4)]])
    assert np.abs(a - want).max() < 1e-6 * 1e4
    assert np.abs(b[:, 0] - [24.0 / 1e-4, 0.0]).max() < 1e-6 * 24e4


def test_buck_power_balance_and_duty_saturation(fmus) -> None:
    """W = L i^2/2 + C v^2/2: without load (R = 1e30), loss or duty the LC tank rings with W
    conserved up to RK4's own damping, (w dt)^6 / 72 per substep = 1.75e-9 over 20 periods
    (1.74e-9 measured); with d = 0.6, R = 20, rL = 0.1 from rest
    W(t) = integral of (d vin i - v^2/R - rL i^2) (Simpson on 1 us samples, 1e-7 relative
    over 2 ms); a duty beyond [0, 1] acts as 1."""
    bk = fmus["buck"]
    x = trajectory(bk, "buck", (1.0, 5.0), {"d": 0.0, "R": 1e30}, 1e-5, 12566)
    w = 0.5e-4 * x[:, 0] ** 2 + 0.5e-4 * x[:, 1] ** 2
    assert np.abs(w - w[0]).max() == pytest.approx(12566 * 10 * 1e-12 / 72 * w[0], rel=0.02)
    assert x[:, 1].min() < -5.0 + 1e-3  # it rang through a full swing
    h = 1e-6
    x = trajectory(bk, "buck", (0.0, 0.0), {"d": 0.6, "R": 20.0}, h, 2000, {"rL": 0.1})
    i, v = x[:, 0], x[:, 1]
    w = 0.5e-4 * i ** 2 + 0.5e-4 * v ** 2
    p = 0.6 * 24.0 * i - v ** 2 / 20.0 - 0.1 * i ** 2
    simpson = h / 3.0 * (p[0] + p[-1] + 4.0 * p[1:-1:2].sum() + 2.0 * p[2:-1:2].sum())
    assert simpson == pytest.approx(w[-1], rel=1e-7) and w[-1] > 1e-3
    over = trajectory(bk, "buck", (0.0, 0.0), {"d": 1.7}, 1e-5, 50)[-1]
    full = trajectory(bk, "buck", (0.0, 0.0), {"d": 1.0}, 1e-5, 50)[-1]
    assert np.array_equal(over, full)
