"""Plant-only checks of fmus/hydraulic_servo (Ex. 1.4), fmus/lorenz (Ex. 2.5) and
fmus/lyapunov_2d (Ex. 1.6/1.7), spec/plants.md sections 2, 4 and 8: closed-form equilibria,
linearisations and input gains, the invariants (Lorenz: the flow map's Jacobian determinant is
exp(-(a1 + 1 + a3) t); Ex. 1.6/1.7: V' of V = (x1^2 + x2^2)/2 matches the printed formula),
trajectories against scipy's solve_ivp of the same equations, and the C under the strict flags
(gcc and clang) and under ASan/UBSan."""

from __future__ import annotations

import math
import subprocess
import zipfile
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

import numpy as np
import pytest
from conftest import require_tool
from fmpy import read_model_description
from scipy.integrate import solve_ivp
from scipy.linalg import expm, logm

from smfc_fmi.build import fmu as fmub
from smfc_fmi.build.cc import SANITIZE_FLAGS, compile_objects
from smfc_fmi.sim.fmu_component import FmuComponent

pytestmark = pytest.mark.c

#: plant -> (its state outputs, the start parameters of those states)
STATES = {
    "hydraulic_servo": (("x1", "x2", "x3"), ("x1_0", "x2_0", "x3_0")),
    "lorenz": (("x1", "x2", "x3"), ("x1_0", "x2_0", "x3_0")),
    "lyapunov_2d": (("x1", "x2"), ("x1_0", "x2_0")),
}
#: Table 1.3
HS = {"Jt": 0.03, "qm": 7.96e-7, "Bm": 1.1e-3, "Cf": 0.104, "V0": 1.2e-4, "beta_e": 1.391e9,
      "Cd": 0.61, "Cim": 1.69e-11, "Ps": 1e7, "rho": 850.0, "Tr": 0.01, "Kr": 1.4e-4,
      "Kq": 1.66, "W": 8 * math.pi * 1e-3}
A1, A2, A3 = 10.0, 28.0, 8.0 / 3.0


def trajectory(name: str, x0: Sequence[float], u: float, h: float, steps: int,
               params: Mapping[str, float] | None = None, fmi: int = 2) -> np.ndarray:
    """The states at t = 0, h, ..., steps h from x0 with u held (rows)."""
    outs, starts = STATES[name]
    c = FmuComponent(fmub.plant_fmu(name, fmi), name, {**dict(zip(starts, x0)), **(params or {})})
    try:
        c.set({"u": u})
        rows = [c.get(outs)]
        for k in range(steps):
            c.do_step(k * h, h)
            rows.append(c.get(outs))
    finally:
        c.close()
    return np.array(rows)


def flow_jacobian(name: str, x0: Sequence[float], u: float, h: float, rel: float = 1e-6,
                  params: Mapping[str, float] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """dPhi/dx (columns per state) and dPhi/du of the FMU's flow map over h, central
    differences of relative size ``rel``."""
    cols = []
    for j in range(len(x0) + 1):
        ends = []
        for sgn in (1.0, -1.0):
            x, uu = list(x0), u
            d = rel * max(1.0, abs(x0[j] if j < len(x0) else u))
            if j < len(x0):
                x[j] += sgn * d
            else:
                uu += sgn * d
            ends.append(trajectory(name, x, uu, h, 1, params)[-1])
        cols.append((ends[0] - ends[1]) / (2 * d))
    return np.array(cols[:-1]).T, np.array(cols[-1])


def against_scipy(name: str, rhs: Callable, x0: Sequence[float], u: float, h: float,
                  steps: int, params: Mapping[str, float] | None = None) -> float:
    """max |FMU - solve_ivp (DOP853, rtol 1e-12)| over the samples, relative to max |x|
    per state."""
    got = trajectory(name, x0, u, h, steps, params)
    t = np.arange(steps + 1) * h
    ref = solve_ivp(lambda _t, x: rhs(x, u), (0.0, t[-1]), list(x0), method="DOP853",
                    t_eval=t, rtol=1e-12, atol=1e-12 * np.abs(got).max(axis=0)).y.T
    return float(np.max(np.abs(got - ref) / np.abs(ref).max(axis=0)))


# -- electro-hydraulic velocity servo (Example 1.4) ---------------------------------------------
def hs_rhs(x: np.ndarray, u: float, p: Mapping[str, float] = HS) -> list[float]:
    head = max(p["Ps"] - x[1], 0.0)
    return [(-p["Bm"] * x[0] + p["qm"] * x[1] - p["qm"] * p["Cf"] * p["Ps"]) / p["Jt"],
            2 * p["beta_e"] / p["V0"] * (-p["qm"] * x[0] - p["Cim"] * x[1]
                                         + p["Cd"] * p["W"] * x[2] * math.sqrt(head / p["rho"])),
            (-x[2] + p["Kr"] / p["Kq"] * u) / p["Tr"]]


def hs_trim(x1: float, p: Mapping[str, float] = HS) -> tuple[tuple[float, float, float], float]:
    """The steady state at speed x1 and its valve voltage (plants.md section 2)."""
    x2 = (p["Bm"] * x1 + p["qm"] * p["Cf"] * p["Ps"]) / p["qm"]
    x3 = (p["qm"] * x1 + p["Cim"] * x2) / (p["Cd"] * p["W"] * math.sqrt((p["Ps"] - x2) / p["rho"]))
    return (x1, x2, x3), x3 * p["Kq"] / p["Kr"]


def test_hydraulic_servo_steady_state_and_defaults() -> None:
    """At x1* = 100 rad/s: x2* = 1.178e6 Pa, x3* = 6.37e-5 m, u* = 0.755 V (plants.md 2), the
    FMU's default start; held for 1 s it moves by < 1e-9 relative."""
    x_star, u_star = hs_trim(100.0)
    assert x_star[1] == pytest.approx(1.178e6, rel=1e-3)
    assert x_star[2] == pytest.approx(6.37e-5, rel=1e-3) and u_star == pytest.approx(0.755, rel=1e-3)
    x = trajectory("hydraulic_servo", x_star, u_star, 1e-3, 1000)
    assert np.max(np.abs(x - np.array(x_star)) / np.array(x_star)) < 1e-9
    c = FmuComponent(fmub.plant_fmu("hydraulic_servo"), "defaults", {})
    try:
        assert c.get(STATES["hydraulic_servo"][0]) == pytest.approx(list(x_star), rel=1e-12)
    finally:
        c.close()


def test_hydraulic_servo_linearisation_and_relative_degree() -> None:
    """The flow map's Jacobian over 1 ms at the 100 rad/s trim is expm(A h) with A from
    table-derived f(x) of plants.md (f1 = -27.59 + 2.653e-5 x2 - 0.03667 x1, f2 = 3.554e11
    x3 sqrt(1.176e4 - 1.176e-3 x2) - 391.8 x2 - 1.845e7 x1, f3 = -100 x3; g3 = 0.008434),
    and u reaches x1 only through x1''' (relative degree 3): dx1(h)/du = L_g L_f^2 h h^3/6;
    ad_f g of (1.50) from the same Jacobian."""

    (x1, x2, x3), u = hs_trim(100.0)
    root = math.sqrt(1.176e4 - 1.176e-3 * x2)
    a = np.array([[-0.03667, 2.653e-5, 0.0],
                  [-1.845e7, -391.8 - 3.554e11 * x3 * 1.176e-3 / (2 * root), 3.554e11 * root],
                  [0.0, 0.0, -100.0]])
    b = np.array([0.0, 0.0, 0.008434])
    h = 1e-3
    phi_x, phi_u = flow_jacobian("hydraulic_servo", (x1, x2, x3), u, h)
    want = expm(a * h)
    assert np.max(np.abs(phi_x - want) / np.maximum(np.abs(want), 1e-12)
                  * (np.abs(want) > 1e-9)) < 2e-3  # the rounded table coefficients: 4 digits
    # ad_f g = -(df/dx) g (g constant) = [0, -3.0e9 sqrt(1.176e4 - 1.176e-3 x2), 0.843] (1.50;
    # 3.554e11 * 0.008434 = 2.9975e9, which plants.md rounds to 2.98e9), from the FMU's own
    # Jacobian logm(dPhi/dx) / h (f is affine in x3, so ad_f g does not depend on x3 and
    # [ad_f g, g] = 0: 1.51, involutive)
    a_fmu = np.real(logm(phi_x)) / h
    ad = -a_fmu[:, 2] * b[2]
    assert abs(ad[0]) < 1e-6 * abs(ad[1])
    assert ad[1] == pytest.approx(-3.554e11 * 0.008434 * root, rel=2e-3)
    assert ad[2] == pytest.approx(0.843, rel=1e-3)
    # dPhi/du = (integral of expm(A s) ds over h) B: the corner of one block exponential
    blk = expm(np.block([[a, b[:, None]], [np.zeros((1, 4))]]) * h)[:3, 3]
    assert np.max(np.abs(phi_u - blk) / np.abs(blk)) < 2e-3
    # relative degree 3: over a short step x1 moves by L_g L_f^2 h du h^3 / 6
    lglf2 = 2.653e-5 * 3.554e11 * root * 0.008434
    hs, du = 1e-4, 0.01
    ends = [trajectory("hydraulic_servo", (x1, x2, x3), u + d, hs, 1)[-1] for d in (du, -du)]
    assert (ends[0][0] - ends[1][0]) / (2 * du) == pytest.approx(lglf2 * hs ** 3 / 6, rel=0.05)


def test_hydraulic_servo_against_solve_ivp_and_pressure_guard() -> None:
    """A valve step 0.755 -> 1.2 V from the trim over 0.5 s: the FMU (RK4, dt_max 0.1 ms) is
    within 1e-8 (relative to each state's peak) of solve_ivp; beyond the supply pressure the
    orifice passes nothing (x2 > Ps: the flow term is 0, no NaN)."""
    x_star, _ = hs_trim(100.0)
    err = against_scipy("hydraulic_servo", hs_rhs, x_star, 1.2, 1e-3, 500)
    assert err < 1e-8, err
    over = trajectory("hydraulic_servo", (0.0, 1.2e7, 1e-4), 0.0, 1e-4, 4)
    assert np.all(np.isfinite(over)) and np.all(over[:, 1] > HS["Ps"])
    assert against_scipy("hydraulic_servo", hs_rhs, (0.0, 1.2e7, 1e-4), 0.0, 1e-4, 4) < 1e-7  # 2.0e-8


# -- Lorenz system (Example 2.5) ------------------------------------------------------------------
def lorenz_rhs(x: np.ndarray, u: float) -> list[float]:
    return [A1 * (x[1] - x[0]), x[0] * (A2 - x[2]) - x[1], x[0] * x[1] - A3 * x[2] + u]


def test_lorenz_equilibria() -> None:
    """With u = 0 the equilibria 0 and (+-sqrt(a3 (a2 - 1)), same, a2 - 1) = (+-8.485, +-8.485,
    27) are held (0 exactly, the others to 1e-12 over 0.2 s, the rounding growing slowly);
    u = 2 moves the origin's equilibrium to (0, 0, u / a3)."""
    r = math.sqrt(A3 * (A2 - 1))
    assert r == pytest.approx(8.485, abs=1e-3)
    assert np.all(trajectory("lorenz", (0.0, 0.0, 0.0), 0.0, 1e-3, 200) == 0.0)
    for sgn in (1.0, -1.0):
        x0 = (sgn * r, sgn * r, A2 - 1)
        x = trajectory("lorenz", x0, 0.0, 1e-3, 200)
        assert np.max(np.abs(x - np.array(x0))) < 1e-12
    assert trajectory("lorenz", (0.0, 0.0, 0.75), 2.0, 1e-3, 200)[-1] == pytest.approx(
        [0.0, 0.0, 0.75], abs=1e-14)


def test_lorenz_volume_contraction_and_linearisation() -> None:
    """The divergence is -(a1 + 1 + a3) everywhere, so det(dPhi/dx) over t is exp(-(a1 + 1 +
    a3) t) on any trajectory (Liouville): from (1, 1, 1) and from a chaotic point, over 0.1 s,
    within 1e-6; at the origin dPhi/dx = expm(A h), A = [[-a1, a1, 0], [a2, -1, 0],
    [0, 0, -a3]]; the input gain of x1''' is -a1 x1: dx1(h)/du = -a1 x1 h^3/6."""

    h = 0.1
    for x0 in ((1.0, 1.0, 1.0), (-5.2, 3.1, 30.0)):
        phi_x, phi_u = flow_jacobian("lorenz", x0, 0.0, h)
        assert np.linalg.det(phi_x) == pytest.approx(math.exp(-(A1 + 1 + A3) * h), rel=1e-6)
    a = np.array([[-A1, A1, 0.0], [A2, -1.0, 0.0], [0.0, 0.0, -A3]])
    phi_x, _ = flow_jacobian("lorenz", (0.0, 0.0, 0.0), 0.0, 0.01)
    assert np.max(np.abs(phi_x - expm(a * 0.01))) < 1e-7
    hs = 1e-3
    ends = [trajectory("lorenz", (2.0, 3.0, 20.0), d, hs, 1)[-1][0] for d in (0.1, -0.1)]
    assert (ends[0] - ends[1]) / 0.2 == pytest.approx(-A1 * 2.0 * hs ** 3 / 6, rel=0.05)


def test_lorenz_against_solve_ivp_and_fmi3() -> None:
    """2 s of the chaotic flow from (1, 1, 1) with u = 0.5: within 1e-8 of solve_ivp
    (relative to each state's peak); the FMI 3 build gives the same bits."""
    err = against_scipy("lorenz", lorenz_rhs, (1.0, 1.0, 1.0), 0.5, 1e-3, 2000)
    assert err < 1e-8, err
    a = trajectory("lorenz", (1.0, 1.0, 1.0), 0.5, 1e-2, 100)
    assert np.array_equal(a, trajectory("lorenz", (1.0, 1.0, 1.0), 0.5, 1e-2, 100, fmi=3))
    assert np.max(np.abs(a[-1] - a[0])) > 1.0  # it moved


# -- Examples 1.6 and 1.7 ------------------------------------------------------------------------
EX17 = {"a": 0.0, "b": 0.0, "c": 0.0, "d": 1.0}


def test_example_1_6_lyapunov_function_decreases() -> None:
    """Ex. 1.6 (the defaults): V = (x1^2 + x2^2)/2 decreases along trajectories from four
    starts, V' (central differences of V(t) on 1 ms samples) matches -0.1 x1^2 - x2^2 -
    x2^2 |x1| pointwise (within 1e-3 of max |V'|: the difference's own h^2 error, 1.8e-4 measured
    at (4, 4)) and V falls below 0.3 V(0) within 5 s."""
    for x0 in ((1.0, 1.0), (-2.0, 0.5), (0.3, -3.0), (4.0, 4.0)):
        x = trajectory("lyapunov_2d", x0, 0.0, 1e-3, 5000)
        v = 0.5 * (x[:, 0] ** 2 + x[:, 1] ** 2)
        assert np.all(np.diff(v) < 0.0)
        dv = (v[2:] - v[:-2]) / 2e-3
        xm = x[1:-1]
        want = -0.1 * xm[:, 0] ** 2 - xm[:, 1] ** 2 - xm[:, 1] ** 2 * np.abs(xm[:, 0])
        assert np.max(np.abs(dv - want)) < 1e-3 * np.max(np.abs(want))
        assert v[-1] < 0.3 * v[0]


def test_example_1_7_is_unstable_and_matches_solve_ivp() -> None:
    """Ex. 1.7 (a, b, c, d) = (0, 0, 0, 1): the energy never decreases, V' = x2^2 |x2| >= 0,
    so the origin is unstable: from (0.1, 0) V grows (by > 30 % over 8 s); both systems agree
    with solve_ivp within 1e-9 relative; an input u acts on x2' (V' gains x2 u)."""
    x = trajectory("lyapunov_2d", (0.1, 0.0), 0.0, 1e-3, 8000, EX17)
    v = 0.5 * (x[:, 0] ** 2 + x[:, 1] ** 2)
    assert np.all(np.diff(v) >= -1e-17) and v[-1] > 1.3 * v[0]
    dv = (v[2:] - v[:-2]) / 2e-3
    want = x[1:-1, 1] ** 2 * np.abs(x[1:-1, 1])
    assert np.max(np.abs(dv - want)) < 1e-5 * np.max(np.abs(want))

    def rhs(p: Mapping[str, float]) -> Callable:
        return lambda z, u: [z[1] - p["a"] * z[0],
                             -z[0] - p["b"] * z[1] - p["c"] * z[1] * abs(z[0])
                             + p["d"] * z[1] * abs(z[1]) + u]

    ex16 = {"a": 0.1, "b": 1.0, "c": 1.0, "d": 0.0}
    assert against_scipy("lyapunov_2d", rhs(ex16), (1.0, 1.0), 0.0, 1e-2, 500) < 1e-9
    assert against_scipy("lyapunov_2d", rhs(EX17), (0.1, 0.0), 0.0, 1e-2, 500, EX17) < 1e-9
    assert against_scipy("lyapunov_2d", rhs(ex16), (1.0, 1.0), 0.7, 1e-2, 300) < 1e-9


# -- the C: strict flags and sanitizers -----------------------------------------------------------
@pytest.mark.parametrize("name", sorted(STATES))
def test_strict_clang_and_sanitizers(name: str, tmp_path: Path) -> None:
    """Each plant's model.c compiles with the strict flags on clang (every build uses them, gcc's
    is the cached FMU the other tests run; the FMU core is checked with clang elsewhere), and
    its FMI 2 sources
    linked with tests/harness/fmu_harness.c under -fsanitize=undefined,address run 2000 steps,
    a non-finite and a huge input: no sanitizer report, Error for the NaN, finite outputs."""
    fmu = fmub.plant_fmu(name)
    with zipfile.ZipFile(fmu) as zf:
        zf.extractall(tmp_path / "x")
    src = tmp_path / "x" / "sources"
    compile_objects([src / "model.c"], tmp_path / "clang", include=[src], cc=require_tool("clang"))
    exe = tmp_path / "harness"
    harness = Path(__file__).parent / "harness" / "fmu_harness.c"
    subprocess.run([require_tool("gcc"), "-std=c99", "-g", "-O1", *SANITIZE_FLAGS,
                    "-DHARNESS_FMI=2", f"-I{src}", str(harness),
                    *sorted(str(p) for p in src.glob("*.c")), "-lm", "-o", str(exe)], check=True)
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outs = STATES[name][0]
    script = ["inst 0 0 1 -", "setup 0 0.0 0 0.0", "enter 0", "exit 0",
              f"set 0 f64 1 {vr['u']} 0.5"]
    script += ["step 0 now 0.001"] * 2000
    script += [f"get 0 f64 {len(outs)} " + " ".join(str(vr[o]) for o in outs),
               f"set 0 f64 1 {vr['u']} nan", f"set 0 f64 1 {vr['u']} 1e308",
               "step 0 now 0.001", "free 0"]
    proc = subprocess.run([str(exe)], input="\n".join(script) + "\n", capture_output=True,
                          text=True, timeout=60,
                          env={"ASAN_OPTIONS": "detect_leaks=1:exitcode=90",
                               "UBSAN_OPTIONS": "halt_on_error=1:exitcode=91", "PATH": "/usr/bin"})
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "runtime error" not in proc.stderr and "Sanitizer" not in proc.stderr
    lines = [ln for ln in proc.stdout.splitlines() if not ln.startswith("LOG ")]
    steps = [ln for ln in lines if ln.startswith("step")]
    assert all(ln == "step 0" for ln in steps[:2000])
    got = next(ln for ln in lines if ln.startswith("get")).split()
    assert got[1] == "0" and all(math.isfinite(float(v)) for v in got[2:])
    sets = [ln for ln in lines if ln.split()[0] == "set"]
    assert sets[1] == "set 3"  # NaN refused
    assert lines[-1] == "END"
