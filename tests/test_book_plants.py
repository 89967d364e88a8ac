"""The Chapter 2 plant FMUs (fmus/cartpole, fmus/flexible_joint, fmus/duffing) on their own,
with the checks of shared/spec/plants.md sections 5-7: equilibria, linearisations (the
Jacobian of the FMU's flow map over h is expm(A h), so A = logm(dPhi/dx) / h, against the
analytic A), conservation of energy without input and friction, and the time-dependent
terms (the disturbance step of Ex. 2.3, the Duffing forcing)."""

from __future__ import annotations

import math
import zipfile
from collections.abc import Sequence

import numpy as np
import pytest
from scipy.linalg import expm, logm

from smfc_fmi.build.fmu import build_plant_fmu, plant_fmu
from smfc_fmi.codegen.plant_scaffold import new_plant
from smfc_fmi.errors import SimulationError
from smfc_fmi.paths import runtime_dir
from smfc_fmi.sim.fmu_component import FmuComponent

pytestmark = pytest.mark.c

#: plant -> its state outputs, in state order
STATES = {"cartpole": ("theta", "dtheta"), "flexible_joint": ("q1", "dq1", "q2", "dq2"),
          "duffing": ("x", "dx")}
#: plant -> the start parameters of its states, in state order
STARTS = {"cartpole": ("theta0", "dtheta0"), "flexible_joint": ("q1_0", "dq1_0", "q2_0", "dq2_0"),
          "duffing": ("x0", "dx0")}
MG = 0.1 * 9.8  # cart-pole m g


def simulate(name: str, x0: Sequence[float], u: float = 0.0, stop: float = 1.0, h: float = 1e-3,
             fmi: int = 2, **params: float) -> np.ndarray:
    """States (and time in column 0) of plant ``name`` from ``x0`` with u held, every h."""
    start = {**dict(zip(STARTS[name], x0)), **params}
    fmu = FmuComponent(plant_fmu(name, fmi_version=fmi), name, start_values=start)
    try:
        fmu.set({"u": u})
        n = int(round(stop / h))
        rows = [[0.0, *fmu.get(STATES[name])]]
        for k in range(n):
            fmu.do_step(k * h, h)
            rows.append([(k + 1) * h, *fmu.get(STATES[name])])
    finally:
        fmu.close()
    return np.array(rows)


def flow(name: str, x0: Sequence[float], u: float, h: float, **params: float) -> np.ndarray:
    return simulate(name, x0, u, stop=h, h=h, **params)[-1, 1:]


def linearise(name: str, x0: Sequence[float], u0: float, h: float = 0.01, dx: float = 1e-5,
              **params: float) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) at the equilibrium (x0, u0) from central differences of the flow map over h:
    dPhi/dx = expm(A h), dPhi/du = A^-1 (expm(A h) - I) B."""
    n = len(x0)
    phi_x = np.zeros((n, n))
    for j in range(n):
        xp, xm = list(x0), list(x0)
        xp[j] += dx
        xm[j] -= dx
        phi_x[:, j] = (flow(name, xp, u0, h, **params) - flow(name, xm, u0, h, **params)) / (2 * dx)
    phi_u = (flow(name, x0, u0 + dx, h, **params) - flow(name, x0, u0 - dx, h, **params)) / (2 * dx)
    a = np.real(logm(phi_x)) / h
    b = np.linalg.solve(expm(a * h) - np.eye(n), a @ phi_u)
    return a, b


@pytest.mark.parametrize("name", sorted(STATES))
def test_fmi3_build_equals_fmi2(name: str) -> None:
    x0 = {"cartpole": (0.4, -0.2), "flexible_joint": (0.5, 0.1, -0.3, 0.2), "duffing": (0.7, 0.3)}
    a = simulate(name, x0[name], u=0.3, stop=0.5)
    b = simulate(name, x0[name], u=0.3, stop=0.5, fmi=3)
    assert np.array_equal(a, b)
    assert np.max(np.abs(a[-1, 1:] - a[0, 1:])) > 1e-2  # it moved


# -- cart-pole (plants.md section 5) -------------------------------------------------------------
def cartpole_energy(x: np.ndarray, m: float = 0.1, mc: float = 1.0, half: float = 1.0,
                    g: float = 9.8) -> np.ndarray:
    a = 1.0 / (m + mc)
    return 0.5 * m * half * half * x[:, 1] ** 2 * (4 / 3 - m * a * np.cos(x[:, 0]) ** 2) + \
        m * g * half * np.cos(x[:, 0])


def test_cartpole_equilibria() -> None:
    """Upright is an exact equilibrium with u = 0; hanging down too (to sin(pi) = 1.2e-16)."""
    up = simulate("cartpole", (0.0, 0.0), stop=2.0)
    assert np.all(up[:, 1:] == 0.0)
    down = simulate("cartpole", (math.pi, 0.0), stop=2.0)
    assert np.max(np.abs(down[:, 1:] - [math.pi, 0.0])) < 1e-14


def test_cartpole_linearisation_upright() -> None:
    """x2' = 7.888 x1 + 0.7317 u at upright (plants.md: l = 1, open-loop poles +-2.808)."""
    a_fd, b_fd = linearise("cartpole", (0.0, 0.0), 0.0)
    m, mc, half, g = 0.1, 1.0, 1.0, 9.8
    alpha = 1 / (m + mc)
    den = half * (4 / 3 - m * alpha)
    a_exact = np.array([[0.0, 1.0], [g / den, 0.0]])
    b_exact = np.array([0.0, alpha / den])
    assert a_exact[1, 0] == pytest.approx(7.888, abs=5e-4)
    assert b_exact[1] == pytest.approx(0.7317, abs=5e-5)
    assert np.max(np.abs(a_fd - a_exact)) < 1e-6
    assert np.max(np.abs(b_fd - b_exact)) < 1e-6
    assert sorted(np.linalg.eigvals(a_fd).real) == pytest.approx([-2.8085, 2.8085], abs=1e-4)


def test_cartpole_energy_is_conserved_without_input() -> None:
    """E = 1/2 m l^2 x2^2 (4/3 - m a cos^2 x1) + m g l cos x1 over 10 s of a large swing from
    0.5 rad (RK4 at 1 ms: drift < 1e-10 of m g l)."""
    x = simulate("cartpole", (0.5, 0.0), stop=10.0)[:, 1:]
    assert np.max(np.abs(x[:, 0])) > 3.0  # it fell over and swung through the bottom
    e = cartpole_energy(x)
    assert np.max(np.abs(e - e[0])) < 1e-10 * MG


def test_cartpole_disturbance_steps_at_d_switch() -> None:
    """The output d is d_amp sin(d_freq t) before d_switch and d_amp2 sin(d_freq t) from it on
    (Ex. 2.3: 0.1 sin t, then 0.9 sin t from 80 s; here a switch at 0.05 s)."""
    pars = {"d_amp": 0.1, "d_amp2": 0.9, "d_freq": 1.0, "d_switch": 0.05}
    fmu = FmuComponent(plant_fmu("cartpole"), "cp", start_values=pars)
    try:
        got = []
        for k in range(100):
            got.append(fmu.get(["d"])[0])
            fmu.do_step(k * 1e-3, 1e-3)
    finally:
        fmu.close()
    want = [(0.1 if k < 50 else 0.9) * math.sin(k * 1e-3) for k in range(100)]
    assert got == pytest.approx(want, rel=1e-12, abs=1e-15)


def test_cartpole_disturbance_enters_the_rate() -> None:
    """From rest upright with u = 0 and g = 0, x2 is the integral of d, d_amp (1 - cos t), up
    to the centripetal term m l a x2^2 cos x1 sin x1 (x1, x2 < 1e-3 here)."""
    x = simulate("cartpole", (0.0, 0.0), stop=0.2, d_amp=0.2, g=0.0)
    want = 0.2 * (1 - np.cos(x[:, 0]))
    assert np.max(np.abs(x[:, 2] - want)) < 1e-10
    assert x[-1, 2] > 3e-3


# -- flexible joint (plants.md section 6) --------------------------------------------------------
def flexible_joint_energy(x: np.ndarray, mgl: float = 9.8, inertia: float = 1.0,
                          rotor: float = 1.0, k: float = 1.0) -> np.ndarray:
    return (0.5 * inertia * x[:, 1] ** 2 + 0.5 * rotor * x[:, 3] ** 2
            + 0.5 * k * (x[:, 0] - x[:, 2]) ** 2 + mgl * (1 - np.cos(x[:, 0])))


def test_flexible_joint_equilibrium_with_input() -> None:
    """x1 = q, x3 = q + (M g L / k) sin q, u = M g L sin q holds still (q = 0.7)."""
    q = 0.7
    x = simulate("flexible_joint", (q, 0.0, q + 9.8 * math.sin(q), 0.0), u=9.8 * math.sin(q),
                 stop=5.0)[:, 1:]
    assert np.max(np.abs(x - x[0])) < 1e-12


def test_flexible_joint_linearisation() -> None:
    """At the origin: A = [[0,1,0,0], [-(MgL + k)/I, 0, k/I, 0], [0,0,0,1], [k/J, 0, -k/J, 0]],
    B = [0, 0, 0, 1/J]; here with I = 2, J = 0.5, k = 3 so every entry differs."""
    pars = {"I": 2.0, "J": 0.5, "k": 3.0}
    a_fd, b_fd = linearise("flexible_joint", (0.0, 0.0, 0.0, 0.0), 0.0, **pars)
    mgl = 9.8
    a_exact = np.array([[0, 1, 0, 0], [-(mgl + 3.0) / 2.0, 0, 3.0 / 2.0, 0], [0, 0, 0, 1],
                        [3.0 / 0.5, 0, -3.0 / 0.5, 0]])
    assert np.max(np.abs(a_fd - a_exact)) < 1e-6
    assert np.max(np.abs(b_fd - [0, 0, 0, 2.0])) < 1e-6


def test_flexible_joint_energy_is_conserved_without_input() -> None:
    x = simulate("flexible_joint", (2.0, 0.0, -1.0, 0.5), stop=10.0)[:, 1:]
    e = flexible_joint_energy(x)
    assert np.ptp(x[:, 0]) > 2.0
    assert np.max(np.abs(e - e[0])) < 1e-9 * e[0]


# -- Duffing (plants.md section 7) ---------------------------------------------------------------
def duffing_energy(x: np.ndarray, a0: float = -1.0, a1: float = 1.0) -> np.ndarray:
    return 0.5 * x[:, 1] ** 2 + 0.5 * a0 * x[:, 0] ** 2 + 0.25 * a1 * x[:, 0] ** 4


def test_duffing_equilibria_and_linearisation() -> None:
    """Unforced, a0 = -1, a1 = 1: wells at x = +-sqrt(-a0/a1) = +-1 hold still; the
    linearisation there is [[0, 1], [-a0 - 3 a1 x^2, -a2]] = [[0, 1], [-2, -0.25]]."""
    for well in (1.0, -1.0):
        x = simulate("duffing", (well, 0.0), stop=2.0, f0=0.0)[:, 1:]
        assert np.max(np.abs(x - [well, 0.0])) == 0.0
    a_fd, b_fd = linearise("duffing", (1.0, 0.0), 0.0, f0=0.0)
    assert np.max(np.abs(a_fd - [[0, 1], [-2.0, -0.25]])) < 1e-6
    assert np.max(np.abs(b_fd - [0, 1.0])) < 1e-6


def test_duffing_energy() -> None:
    """E = 1/2 x'^2 + 1/2 a0 x^2 + 1/4 a1 x^4 is conserved without damping, forcing and input;
    with a2 = 0.25, E(t) - E(0) = -a2 int x'^2 dt (Simpson on the 1 ms samples)."""
    x = simulate("duffing", (1.5, 0.0), stop=10.0, a2=0.0, f0=0.0)[:, 1:]
    e = duffing_energy(x)
    assert np.ptp(x[:, 0]) > 2.5  # it crosses between the wells
    assert np.max(np.abs(e - e[0])) < 1e-10
    xd = simulate("duffing", (1.5, 0.0), stop=10.0, f0=0.0)
    e = duffing_energy(xd[:, 1:])
    v2 = xd[:, 2] ** 2
    lost = 0.25 * (1e-3 / 3) * (v2[0] + 4 * v2[1:-1:2].sum() + 2 * v2[2:-1:2].sum() + v2[-1])
    assert e[-1] - e[0] == pytest.approx(-lost, rel=1e-7)
    assert lost > 0.3  # most of E(0) - E(well bottom) = 0.39


def test_duffing_forcing_uses_the_model_time() -> None:
    """a0 = a1 = a2 = 0 from rest: x'' = -f0 cos(omega t), so x = (f0 / omega^2)(cos omega t - 1)."""
    xs = simulate("duffing", (0.0, 0.0), stop=3.0, a0=0.0, a1=0.0, a2=0.0, f0=0.5, omega=2.0)
    want = 0.5 / 4.0 * (np.cos(2.0 * xs[:, 0]) - 1.0)
    assert np.max(np.abs(xs[:, 1] - want)) < 1e-12


def test_plant_with_its_own_helper_header_wins(tmp_path) -> None:
    """A plant folder's own smfc_plant.h replaces c_runtime/plant/'s (the folder's files win):
    the scaffold (which includes it) with a marked copy builds and ships that copy."""
    folder = new_plant("lag", tmp_path)
    mine = b"/* mine */\n" + (runtime_dir() / "plant" / "smfc_plant.h").read_bytes()
    (folder / "smfc_plant.h").write_bytes(mine)
    fmu = build_plant_fmu("lag", folder=folder, out_dir=tmp_path)
    with zipfile.ZipFile(fmu) as zf:
        assert zf.read("sources/smfc_plant.h") == mine


def test_rk4_helper_edges() -> None:
    """smfc_plant.h: a step far shorter than dt_max still takes one substep (the state
    moves by about h x''), and a state that overflows is refused (Discard: the step is not
    committed), even when only the first state does: q1' = dq1 = 1e308 overflows q1 alone."""
    fmu = FmuComponent(plant_fmu("duffing"), "short", start_values={"x0": 1.5, "f0": 0.0})
    try:
        fmu.do_step(0.0, 1e-13)
        assert fmu.get(["dx"])[0] == pytest.approx(-(-1.5 + 1.5 ** 3) * 1e-13, rel=1e-6, abs=0.0)
    finally:
        fmu.close()
    fmu = FmuComponent(plant_fmu("flexible_joint"), "overflow", start_values={"dq1_0": 1e308})
    try:
        with pytest.raises(SimulationError, match="no longer finite"):
            fmu.do_step(0.0, 1e-3)
        assert fmu.get(["q1", "dq1"]) == [0.0, 1e308]  # nothing committed
    finally:
        fmu.close()
