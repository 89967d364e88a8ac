"""The 2-DOF helicopter plant FMU ``fmus/heli2dof`` (plants.md section 13, the Quanser stand-in)
checked on its own against analysis: trims, the linearisation, conserved quantities, the
encoders, the drive saturation and motor lag, and the times of the load steps."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import require_tool

from smfc_fmi.build import fmu as fmub
from smfc_fmi.paths import plants_dir
from smfc_fmi.sim.fmu_component import FmuComponent

VERSIONS = (2, 3)
#: the plant's parameter defaults, from its plant.json
DEFAULTS = {v["name"]: v["start"] for v in json.loads(
    (plants_dir() / "heli2dof" / "plant.json").read_text())["variables"]
    if v["causality"] == "parameter"}
STATE = ("theta_exact", "psi_exact", "dtheta", "dpsi")
#: no load steps within a test's horizon
QUIET = {"dm1": 0.0, "dm2": 0.0}


@pytest.fixture(scope="module")
def heli() -> dict[int, Path]:
    return {v: fmub.plant_fmu("heli2dof", v) for v in VERSIONS}


@pytest.fixture(scope="module")
def plant(heli: dict[int, Path]) -> Any:
    """One FMI 2 instance, reset with new start values per use."""
    c = FmuComponent(heli[2], "heli")
    yield c
    c.close()


def _p(**kw: float) -> dict[str, float]:
    return {**DEFAULTS, **kw}


def _inertias(p: dict[str, float], theta: float) -> tuple[float, float]:
    ml2 = p["m"] * p["l"] ** 2
    return p["J_p"] + ml2, p["J_y"] + ml2 * math.cos(theta) ** 2


def trim(p: dict[str, float], theta: float) -> tuple[float, float]:
    """[K_pp K_py; K_yp K_yy] [V_p; V_y] = [m g l cos theta; 0] (plants.md section 13)."""
    k = np.array([[p["K_pp"], p["K_py"]], [p["K_yp"], p["K_yy"]]])
    v = np.linalg.solve(k, [p["m"] * p["g"] * p["l"] * math.cos(theta), 0.0])
    return float(v[0]), float(v[1])


def linearisation(p: dict[str, float], theta: float) -> tuple[np.ndarray, np.ndarray]:
    """A, B (inputs: motor volts) of the model at rest at pitch theta, trimmed."""
    jp, jy = _inertias(p, theta)
    a = np.zeros((4, 4))
    a[0, 2] = a[1, 3] = 1.0
    a[2, 0] = p["m"] * p["g"] * p["l"] * math.sin(theta) / jp
    a[2, 2] = -p["B_p"] / jp
    a[3, 3] = -p["B_y"] / jy
    b = np.zeros((4, 2))
    b[2] = [p["K_pp"] / jp, p["K_py"] / jp]
    b[3] = [p["K_yp"] / jy, p["K_yy"] / jy]
    return a, b


def _simulate(c: FmuComponent, start: dict[str, float], h: float, n: int,
              inputs: dict[str, float] | None = None,
              names: tuple[str, ...] = STATE) -> np.ndarray:
    """Reset ``c`` with ``start``, hold ``inputs`` and record ``names`` at t = 0, h, ..., n h."""
    c.reset(start)
    c.set(inputs or {"pwm_p": 0.0, "pwm_y": 0.0})
    rows = [c.get(list(names))]
    for k in range(n):
        c.do_step(k * h, h)
        rows.append(c.get(list(names)))
    return np.array(rows)


def _pwm(p: dict[str, float], v: tuple[float, float]) -> dict[str, float]:
    return {"pwm_p": v[0] / p["V_full_p"], "pwm_y": v[1] / p["V_full_y"]}


@pytest.mark.parametrize("version", VERSIONS)
def test_builds_and_validates(version: int, heli: dict[int, Path]) -> None:
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(heli[version])) == []
    md = read_model_description(str(heli[version]))
    params = {v.name for v in md.modelVariables if v.causality == "parameter"}
    assert params == set(DEFAULTS)
    assert {v.name for v in md.modelVariables if v.causality == "input"} == {"pwm_p", "pwm_y"}


def test_fmi2_and_fmi3_identical(heli: dict[int, Path]) -> None:
    start = _p(dm1=0.3, t_dist1=0.1, tau_m=0.02)
    runs = []
    for v in VERSIONS:
        c = FmuComponent(heli[v], "heli")
        try:
            runs.append(_simulate(c, start, 0.015, 20, {"pwm_p": 0.45, "pwm_y": -0.1},
                                  (*STATE, "theta", "V_p", "tau_d")))
        finally:
            c.close()
    assert np.array_equal(runs[0], runs[1])


def test_book_numbers(plant: FmuComponent) -> None:
    """The defaults reproduce the figures of plants.md section 13: m g l, the trims at 0 and
    36.5 deg, the linearisation at 0; the initial state is the book's (pitch 36.5, yaw 40 deg)
    and the encoder step 360/4096 deg."""
    p = DEFAULTS
    assert p["m"] * p["g"] * p["l"] == pytest.approx(2.531, abs=5e-4)
    assert trim(p, 0.0) == pytest.approx((12.53, -3.81), abs=5e-3)
    # the spec rounds 12.53 cos(36.5 deg) = 10.071 up to 10.08
    assert trim(p, math.radians(36.5)) == pytest.approx((10.08, -3.06), abs=1e-2)
    a, b = linearisation(p, 0.0)
    assert (a[2, 2], a[3, 3]) == pytest.approx((-9.260, -3.487), abs=5e-4)
    # B31: the spec's 2.3613 is 2.3625 from its own K_pp and inertia (5e-4 relative)
    assert b[2:] == pytest.approx(np.array([[2.3613, 0.0787], [0.2402, 0.7895]]), rel=1e-3)
    plant.reset({})
    assert plant.get(["theta_exact", "psi_exact"]) == pytest.approx(
        [math.radians(36.5), math.radians(40.0)], abs=0, rel=1e-15)
    assert math.degrees(2 * math.pi / p["enc_counts_p"]) == 0.087890625


@pytest.mark.parametrize("theta", [0.0, math.radians(36.5), -0.4])
def test_trim_is_an_equilibrium(plant: FmuComponent, theta: float) -> None:
    """At the trim voltages the plant stays at rest at theta for 3 s: the pitch voltage
    balances gravity, the yaw voltage cancels the pitch motor's yaw torque."""
    p = _p(theta0=theta, psi0=0.2, **QUIET)
    x = _simulate(plant, p, 0.015, 200, _pwm(p, trim(p, theta)))
    assert np.max(np.abs(x[:, 0] - theta)) < 1e-13
    assert np.max(np.abs(x[:, 1] - 0.2)) < 1e-13
    assert np.max(np.abs(x[:, 2:])) < 1e-12
    # 1 % more pitch voltage: the nose rises
    pwm = _pwm(p, trim(p, theta))
    x = _simulate(plant, p, 0.015, 20, {**pwm, "pwm_p": 1.01 * pwm["pwm_p"]})
    assert x[-1, 0] > theta + 1e-4


def _f(plant: FmuComponent, p: dict[str, float], x: np.ndarray, pwm: dict[str, float],
       h: float = 1e-5) -> np.ndarray:
    """x' of the C model at x: single RK4 steps of h and 2 h, Richardson-extrapolated
    (2 D(h) - D(2h), error O(h^2))."""
    start = {**p, "theta0": x[0], "psi0": x[1], "dtheta0": x[2], "dpsi0": x[3], "dt_max": h}
    d = [(y[1] - y[0]) / hh for hh in (h, 2 * h)
         for y in [_simulate(plant, {**start, "dt_max": hh}, hh, 1, pwm)]]
    return 2 * d[0] - d[1]


@pytest.mark.parametrize("theta", [0.0, 0.3])
def test_linearisation_matches_numerical_jacobian(plant: FmuComponent, theta: float) -> None:
    """Central differences of the FMU's x' around the trimmed rest state at pitch theta give
    the analytic A and B (B per PWM unit = B per volt times V_full)."""
    p = _p(**QUIET)
    v = trim(p, theta)
    x0 = np.array([theta, 0.1, 0.0, 0.0])
    pwm0 = _pwm(p, v)
    assert np.max(np.abs(_f(plant, p, x0, pwm0))) < 1e-9  # at rest
    a, b = linearisation(p, theta)
    d = 1e-5
    num_a = np.zeros((4, 4))
    for j in range(4):
        e = np.zeros(4)
        e[j] = d
        num_a[:, j] = (_f(plant, p, x0 + e, pwm0) - _f(plant, p, x0 - e, pwm0)) / (2 * d)
    num_b = np.zeros((4, 2))
    for j, (name, full) in enumerate((("pwm_p", "V_full_p"), ("pwm_y", "V_full_y"))):
        du = d / p[full]
        hi = _f(plant, p, x0, {**pwm0, name: pwm0[name] + du})
        lo = _f(plant, p, x0, {**pwm0, name: pwm0[name] - du})
        num_b[:, j] = (hi - lo) / (2 * du) / p[full]
    assert num_a == pytest.approx(a, abs=2e-5)
    assert num_b == pytest.approx(b, abs=2e-5)
    # the cross-couplings are there: yaw volts move the pitch, pitch volts the yaw
    assert num_b[2, 1] > 0.07 and num_b[3, 0] > 0.2


def test_energy_and_yaw_momentum_conserved(plant: FmuComponent) -> None:
    """No input, no friction, no load: E = 1/2 (J_p + m l^2) theta'^2 + 1/2 (J_y + m l^2
    cos^2 theta) psi'^2 + m g l sin theta and p_psi = (J_y + m l^2 cos^2 theta) psi' stay
    constant over 5 s of a large motion (RK4 at 1 ms: relative drift < 1e-9); with friction E
    only decreases."""
    p = _p(B_p=0.0, B_y=0.0, theta0=0.5, dtheta0=0.3, dpsi0=2.0, **QUIET)
    x = _simulate(plant, p, 0.015, 333)
    jp, _ = _inertias(p, 0.0)
    ml2 = p["m"] * p["l"] ** 2
    jy = p["J_y"] + ml2 * np.cos(x[:, 0]) ** 2
    energy = 0.5 * jp * x[:, 2] ** 2 + 0.5 * jy * x[:, 3] ** 2 + \
        p["m"] * p["g"] * p["l"] * np.sin(x[:, 0])
    momentum = jy * x[:, 3]
    assert np.ptp(x[:, 0]) > 1.0  # a large swing, not a rest
    assert np.max(np.abs(energy - energy[0])) < 1e-9 * abs(energy[0])
    assert np.max(np.abs(momentum - momentum[0])) < 1e-9 * abs(momentum[0])
    x = _simulate(plant, {**p, "B_p": 0.8, "B_y": 0.318}, 0.015, 100)
    jy = p["J_y"] + ml2 * np.cos(x[:, 0]) ** 2
    e = 0.5 * jp * x[:, 2] ** 2 + 0.5 * jy * x[:, 3] ** 2 + \
        p["m"] * p["g"] * p["l"] * np.sin(x[:, 0])
    assert np.all(np.diff(e) < 0)


def test_encoders_quantise_to_whole_counts(plant: FmuComponent) -> None:
    """theta and psi are whole multiples of q = 2 pi / counts, the nearest one to the exact
    angle (|error| <= q/2), on a falling, spinning run; other counts give other steps."""
    for counts in (4096.0, 1000.0):
        q = 2 * math.pi / counts
        p = _p(enc_counts_p=counts, enc_counts_y=counts, dpsi0=1.0, **QUIET)
        x = _simulate(plant, p, 0.015, 60, None, ("theta", "psi", "theta_exact", "psi_exact"))
        for meas, exact in ((x[:, 0], x[:, 2]), (x[:, 1], x[:, 3])):
            assert np.array_equal(meas, q * np.round(exact / q))  # the C's operations
            assert np.max(np.abs(meas / q - np.round(meas / q))) < 1e-9
            assert np.max(np.abs(meas - exact)) <= q / 2
            assert len(np.unique(meas)) > 10
    x = _simulate(plant, _p(theta0=math.radians(0.0879 * 3.4)), 0.015, 0, None, ("theta",))
    assert x[0, 0] == 3 * (2 * math.pi / 4096)


@pytest.mark.parametrize("pwm,volts", [((2.0, 0.8), (24.0, 15.0)), ((-5.0, -0.5), (-24.0, -12.0)),
                                       ((0.25, 1.0), (6.0, 15.0))])
def test_drive_saturation_and_pwm_map(plant: FmuComponent, pwm: tuple[float, float],
                                      volts: tuple[float, float]) -> None:
    """V = clip(V_full clip(pwm, -1, 1), -V_max, V_max): the duty saturates at 100 %, the yaw
    drive at 15 V; the motion is that of the saturated voltage."""
    p = _p(**QUIET)
    names = (*STATE, "V_p", "V_y")
    x = _simulate(plant, p, 0.015, 10, {"pwm_p": pwm[0], "pwm_y": pwm[1]}, names)
    assert (x[0, 4], x[0, 5]) == volts and np.all(x[:, 4:] == volts)
    same = _simulate(plant, p, 0.015, 10, {"pwm_p": volts[0] / 24.0, "pwm_y": volts[1] / 24.0},
                     names)
    assert np.array_equal(x, same)


def test_motor_lag(plant: FmuComponent) -> None:
    """tau_m > 0: V(t) = V_cmd (1 - exp(-t / tau_m)) from V(0) = 0 at every communication
    point; tau_m = 0 applies the voltage at once."""
    tau, h = 0.05, 0.015
    p = _p(tau_m=tau, **QUIET)
    x = _simulate(plant, p, h, 20, {"pwm_p": 0.5, "pwm_y": -0.25}, ("V_p", "V_y"))
    t = h * np.arange(21)
    assert x[:, 0] == pytest.approx(12.0 * (1 - np.exp(-t / tau)), abs=1e-12)
    assert x[:, 1] == pytest.approx(-6.0 * (1 - np.exp(-t / tau)), abs=1e-12)
    lagged = _simulate(plant, p, h, 20, {"pwm_p": 0.5, "pwm_y": -0.25})
    direct = _simulate(plant, _p(**QUIET), h, 20, {"pwm_p": 0.5, "pwm_y": -0.25})
    assert np.all(lagged[1:, 2] < direct[1:, 2])  # the lag slows the pitch up
    # a very short lag: substeps of tau_m / 2 resolve it, the motion is the direct one delayed
    # by about tau_m (rates differ by about acceleration x tau_m = 3e-5 rad/s, angles by that
    # times t; sampling the voltage at the RK4 stages of 1 ms substeps would miss by 4e-3 rad/s)
    fast = _simulate(plant, _p(tau_m=1e-6, **QUIET), h, 20, {"pwm_p": 0.5, "pwm_y": -0.25})
    assert fast[:, :2] == pytest.approx(direct[:, :2], abs=1e-5)
    assert fast[:, 2:] == pytest.approx(direct[:, 2:], abs=5e-5)


def test_load_steps_at_their_times(plant: FmuComponent) -> None:
    """From the trim at pitch 0, nothing moves before t_dist1 (off the 15 ms grid); after it
    the pitch follows theta'' = a - c theta' (a = -dm1 g r / J, c = B_p / J: linear to 1e-4
    here) from the step time exactly; tau_d reports -dm g r cos theta, dm1 + dm2 after t_dist2."""
    t1, t2, h = 0.1037, 0.2501, 0.015
    p = _p(t_dist1=t1, t_dist2=t2, dm1=0.1, dm2=0.05, theta0=0.0, psi0=0.0)
    x = _simulate(plant, p, h, 12, _pwm(p, trim(p, 0.0)), (*STATE, "tau_d"))
    t = h * np.arange(13)
    before = t < t1
    assert np.max(np.abs(x[before, :4])) < 1e-14 and np.all(x[before, 4] == 0.0)
    jp, _ = _inertias(p, 0.0)
    g_r = p["g"] * p["r_dist"]
    a, c = -0.1 * g_r / jp, p["B_p"] / jp
    between = (t >= t1) & (t < t2)
    s = t[between] - t1
    want = a / c * (s - (1 - np.exp(-c * s)) / c)
    assert x[between, 0] == pytest.approx(want, rel=1e-4)
    assert x[between, 2] == pytest.approx(a / c * (1 - np.exp(-c * s)), rel=1e-4)
    assert x[between, 4] == pytest.approx(-0.1 * g_r * np.cos(x[between, 0]), rel=1e-15)
    after = t >= t2
    assert x[after, 4] == pytest.approx(-0.15 * g_r * np.cos(x[after, 0]), rel=1e-15)
    # the split is exact: t1 half a substep later shows in the first sample after it
    late = _simulate(plant, {**p, "t_dist1": t1 + 5e-4}, h, 12, _pwm(p, trim(p, 0.0)))
    k = int(np.argmax(between))
    s_late = s[0] - 5e-4
    assert late[k, 0] == pytest.approx(a / c * (s_late - (1 - np.exp(-c * s_late)) / c), rel=1e-4)
    assert abs(late[k, 0] / x[k, 0] - 1) > 0.5
    # the book's defaults: about 40 s and 80 s
    assert (DEFAULTS["t_dist1"], DEFAULTS["t_dist2"]) == (40.0, 80.0)


def test_strict_build_gcc_and_clang(tmp_path: Path) -> None:
    """The plant builds with the strict flags (-Werror -Wconversion ...) on both compilers."""
    for cc in ("gcc", "clang"):
        fmub.build_plant_fmu("heli2dof", tmp_path / cc, cc=require_tool(cc), fmi_version=3)
