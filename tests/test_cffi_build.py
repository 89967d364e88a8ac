"""Compiled C against the float64 reference: cffi CController, sanitized executables, MFs.

Measured on x86-64 (gcc 12, clang 14, glibc): the float64 C is bit-identical to the reference
on every step. Float32 bound (stated): each output within F32_REL * max|y| of the reference on
every step of the 10 s closed loop (measured max 1.3e-6, from the integrated K_hat), except
steps where s is so close to 0 that float32 rounds it to the other sign: there sign(s) flips,
so u may differ by 2 K; such steps must have |s| < F32_SIGN_EPS and be at most F32_SIGN_STEPS.
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Callable, Sequence
from pathlib import Path

import pytest
from conftest import load_example

import smfc_fmi as sf
from smfc_fmi import catalog
from smfc_fmi.backends import FLOAT_NUMERICS as NUMERICS
from smfc_fmi.build.cffi_build import (
    CController,
    build_controller,
    build_executable,
    build_runtime,
    replay,
)
from smfc_fmi.errors import BuildError, DescriptionError, SimulationError
from smfc_fmi.plan import FLAG_NO_FIRE, FLAG_NONFINITE, Plan
from smfc_fmi.reference import ReferenceController
from smfc_fmi.reference.fuzzy import mf_eval

KINDS = ("fuzzy_gain", "conventional", "adaptive_gain")
F64_REL = 1e-12
F32_REL = 4e-6
F32_SIGN_EPS = 1e-6
F32_SIGN_STEPS = 10


EX = load_example()
PLANS = {k: EX.controller(k).lower() for k in KINDS}


@pytest.fixture(scope="session")
def build_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("smfc_cache")


@pytest.fixture(scope="session")
def built(build_root: Path) -> dict[tuple[str, str], CController]:
    return {(k, n): build_controller(PLANS[k], n, build_root=build_root)
            for k in KINDS for n in NUMERICS}


# -- closed loops ----------------------------------------------------------------------------
def _inputs(x: Sequence[float], t: float) -> list[float]:
    r = EX.REFERENCES
    return [x[0], x[1], r["theta_d"](t), r["dtheta_d"](t), r["ddtheta_d"](t)]


def _f(x: Sequence[float], u: float) -> tuple[float, float]:
    return x[1], 9.8 * math.sin(x[0]) + u


def _rk4(x: tuple[float, float], u: float, h: float) -> tuple[float, float]:
    k1 = _f(x, u)
    k2 = _f((x[0] + h / 2 * k1[0], x[1] + h / 2 * k1[1]), u)
    k3 = _f((x[0] + h / 2 * k2[0], x[1] + h / 2 * k2[1]), u)
    k4 = _f((x[0] + h * k3[0], x[1] + h * k3[1]), u)
    return (x[0] + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]),
            x[1] + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]))


def _euler(x: tuple[float, float], u: float, h: float) -> tuple[float, float]:
    dx = _f(x, u)
    return x[0] + h * dx[0], x[1] + h * dx[1]


def closed_loop(plan: Plan, steps: int, integrate: Callable) -> tuple[list, list, list]:
    """Reference in closed loop with the pendulum: (inputs, outputs, flags) of every step."""
    ref = ReferenceController(plan)
    x, h = (0.0, 0.2), plan.sample_time
    ins, outs, flags = [], [], []
    for k in range(steps):
        u = _inputs(x, k * h)
        y, fl = ref.step(u)
        ins.append(u)
        outs.append(y)
        flags.append(fl)
        x = integrate(x, y[0], h)
    return ins, outs, flags


@pytest.fixture(scope="session")
def loops() -> dict[str, tuple[list, list, list]]:
    return {k: closed_loop(PLANS[k], round(EX.STOP / EX.T), _rk4) for k in KINDS}


def _f64_close(a: Sequence[float], b: Sequence[float]) -> bool:
    return all(x == y or abs(x - y) <= F64_REL * abs(y) for x, y in zip(a, b))


def _f32_check(outs: list, ref_outs: list, i_s: int = 1) -> None:
    scale = [max(abs(y[i]) for y in ref_outs) for i in range(len(ref_outs[0]))]
    worst, flips = 0.0, []
    for y, r in zip(outs, ref_outs):
        if (y[i_s] > 0) != (r[i_s] > 0) or (y[i_s] < 0) != (r[i_s] < 0):
            flips.append(abs(r[i_s]))
            continue
        worst = max(worst, *(abs(a - b) / s for a, b, s in zip(y, r, scale) if s > 0))
    assert worst <= F32_REL, worst
    assert len(flips) <= F32_SIGN_STEPS and all(f < F32_SIGN_EPS for f in flips), flips


@pytest.mark.parametrize("kind", KINDS)
def test_cffi_closed_loop_matches_reference(kind: str, built, loops) -> None:
    ins, ref_outs, ref_flags = loops[kind]
    for numeric in NUMERICS:
        c = built[(kind, numeric)]
        c.reset()
        got = [c.step(u) for u in ins]
        assert [f for _, f in got] == ref_flags
        outs = [y for y, _ in got]
        if numeric == "float64":
            bad = [k for k, (y, r) in enumerate(zip(outs, ref_outs)) if not _f64_close(y, r)]
            assert not bad, (bad[:5], outs[bad[0]], ref_outs[bad[0]])
        else:
            _f32_check(outs, ref_outs)


def test_cffi_api(built, build_root: Path) -> None:
    plan = PLANS["adaptive_gain"]
    c, ref = built[("adaptive_gain", "float64")], ReferenceController(plan)
    c.reset()
    assert c.params == ref.params and c.states == ref.states
    u = [0.1, -0.3, 0.15, 0.35, 0.0]
    for obj in (c, ref):
        obj.set_parameter("lam", 5.0)
        obj.set_parameter("gamma", 20.0)
    for _ in range(50):
        assert c.step(u) == ref.step(u)
    assert c.states == ref.states and c.states[0] > 0.0
    c.reset()
    ref.reset()
    assert c.states == ref.states == [0.0] and c.params[0] == 5.0
    assert c.step(u) == ref.step(u)
    with pytest.raises(DescriptionError):
        c.set_parameter("nope", 1.0)
    with pytest.raises(ValueError):
        c.step([0.0])
    again = build_controller(plan, "float64", build_root=build_root)  # cache hit
    assert again.lib is c.lib and again.instance != c.instance
    assert again.ffi.typeof("smfc_real").cname == "double"
    assert built[("adaptive_gain", "float32")].ffi.typeof("smfc_real").cname == "float"
    assert (c.source_dir / f"{plan.name}.c").is_file()
    with pytest.raises(DescriptionError, match="numeric"):
        build_controller(plan, "q15", build_root=build_root)


def test_cffi_sanitize_needs_executable(build_root: Path) -> None:
    with pytest.raises(BuildError, match="build_executable"):
        build_controller(PLANS["conventional"], "float64", sanitize=True, build_root=build_root)


# -- sanitizers --------------------------------------------------------------------------------
@pytest.mark.parametrize("kind", KINDS)
def test_sanitized_executable_replays_reference(kind: str, tmp_path: Path) -> None:
    if shutil.which("gcc") is None:
        pytest.fail("gcc is needed for the sanitizer build")
    ins, ref_outs, ref_flags = closed_loop(PLANS[kind], 2000, _euler)
    env = {"ASAN_OPTIONS": "detect_leaks=1:abort_on_error=1",
           "UBSAN_OPTIONS": "print_stacktrace=1:halt_on_error=1"}
    for numeric in NUMERICS:
        exe = build_executable(PLANS[kind], numeric, tmp_path / numeric, cc="gcc", sanitize=True)
        outs, flags, err = replay(exe, ins, env=env)
        assert err == ""
        assert flags == ref_flags
        if numeric == "float64":
            assert all(_f64_close(y, r) for y, r in zip(outs, ref_outs))
        else:
            _f32_check(outs, ref_outs)


# -- fuzzy corner cases --------------------------------------------------------------------------
def _fuzzy_plan() -> Plan:
    """y = F(x) with one triangle on [0, 1] (no rule fires outside), z = x passed through."""
    fs = sf.FuzzySystem("narrow", [sf.Variable("x", (0.0, 1.0), {"M": sf.Triangle(0.0, 0.5, 1.0)})],
                     [sf.Rule(("M",), 3.0)], no_fire=0.7)
    c = sf.Controller("nofire", 1e-3)
    x = c.input("x", 0.5)
    c.output("y", c.signal("y", fs(x)))
    c.output("z", x)
    return c.lower()


def test_no_fire_and_nonfinite_flags(build_root: Path) -> None:
    plan = _fuzzy_plan()
    ref = ReferenceController(plan)
    cases = {0.25: ((3.0, 0.25), 0), 2.0: ((0.7, 2.0), FLAG_NO_FIRE),
             math.inf: ((0.7, math.inf), FLAG_NO_FIRE | FLAG_NONFINITE)}
    for numeric in NUMERICS:
        c = build_controller(plan, numeric, build_root=build_root)
        for x, (y, fl) in cases.items():
            got, ref_got = c.step([x]), ref.step([x])
            assert ref_got[1] == fl and got[1] == fl
            assert got[0][1] == ref_got[0][1] == y[1]
            assert got[0][0] == pytest.approx(y[0], rel=1e-7) and ref_got[0][0] == y[0]
        (yn, zn), fl = c.step([math.nan])
        assert fl == ref.step([math.nan])[1] == FLAG_NO_FIRE | FLAG_NONFINITE
        assert yn == pytest.approx(0.7) and math.isnan(zn)


def test_min_tnorm_grid_and_any_rules_bit_exact(build_root: Path) -> None:
    terms = {"N": sf.LeftShoulder(-1.0, 0.0), "Z": sf.Triangle(-1.0, 0.0, 1.0),
             "P": sf.RightShoulder(0.0, 1.0)}
    grid = sf.FuzzySystem("table", [sf.Variable("a", (-2.0, 2.0), terms),
                                 sf.Variable("b", (-2.0, 2.0), terms)],
                       sf.grid_rules([[-1.0, -0.5, 0.0], [-0.5, 0.0, 0.5], [0.0, 0.5, 1.0]]),
                       tnorm="min")
    anyr = sf.FuzzySystem("anyr", [sf.Variable("a", (-2.0, 2.0), {"G": sf.Gaussian(0.3, 0.7), "B":
                                                              sf.Bell(0.5, 2.0, -0.2)}),
                                sf.Variable("b", (-2.0, 2.0), {"S": sf.Sigmoid(3.0, 0.1)})],
                       [sf.Rule(("G", None), 1.5), sf.Rule((None, "S"), -2.0), sf.Rule(("B", "S"), 0.25)])
    c = sf.Controller("two_in", 1e-3)
    a, b = c.input("a"), c.input("b")
    c.output("y", c.signal("y", grid(a, b)))
    c.output("w", c.signal("w", anyr(b, a)))
    plan = c.lower()
    ref, cc = ReferenceController(plan), build_controller(plan, "float64", build_root=build_root)
    pts = [-2.5 + 0.173 * i for i in range(30)]
    for x in pts:
        for y in pts:
            assert cc.step([x, y]) == ref.step([x, y])


# -- membership functions ----------------------------------------------------------------------
MFS = [sf.Trapezoid(-1.0, 0.0, 0.5, 2.0), sf.Triangle(-0.3, 0.1, 0.2), sf.LeftShoulder(-1.0, 0.5),
       sf.RightShoulder(0.2, 1.7), sf.Gaussian(0.3, 0.7), sf.Gaussian(-1.0, 2.0, scale="sigma2"),
       sf.Bell(0.5, 2.0, -0.2), sf.Bell(3.0, 0.3, 1.0), sf.Sigmoid(3.0, 0.1), sf.Sigmoid(-0.5, -2.0)]
GRID = ([-5.0 + 0.01 * i for i in range(1001)]
        + [-1e300, -1e30, -1e6, -1e3, 1e3, 1e6, 1e30, 1e300, -math.inf, math.inf, math.nan])


@pytest.mark.parametrize("numeric", NUMERICS)
def test_mf_kinds_match_reference(numeric: str, build_root: Path) -> None:
    rt = build_runtime(numeric, build_root=build_root)
    for mf in MFS:
        low = mf.lower()
        kind = getattr(rt.lib, catalog.MF_KINDS[low.kind].enum)  # the value of smfc_enums.h
        cmf = rt.ffi.new("smfc_mf_f *", {"kind": kind,
                                       "p": list(low.coeffs) + [0.0] * (4 - len(low.coeffs))})
        for x in GRID:
            want, got = mf_eval(low.kind, low.coeffs, x), rt.lib.smfc_mf_eval_f(cmf, x)
            if math.isnan(want):
                assert math.isnan(got), (low, x)
            elif numeric == "float64":
                assert got == want, (low, x, got, want)
            else:
                assert abs(got - want) <= 5e-7, (low, x, got, want)  # measured 1.2e-7


def test_sanitizer_harness_reports_errors(tmp_path: Path) -> None:
    """A driver with an out-of-bounds read must fail: the sanitized build is really checked."""
    plan = PLANS["conventional"]
    name = plan.name
    driver = (f'#include "{name}.h"\n#include <stdio.h>\n'
              "int main(int argc, char **argv)\n{\n"
              f"    {name}_t ctl;\n    smfc_real in[{name}_N_INPUTS] = {{0}};\n"
              f"    smfc_real out[{name}_N_OUTPUTS];\n    (void)argv;\n"
              f"    {name}_init(&ctl);\n"
              f"    (void){name}_step_v(&ctl, in, out);\n"
              "    printf(\"%g\\n\", (double)out[argc + 2]);\n    return 0;\n}\n")
    exe = build_executable(plan, "float64", tmp_path, cc="gcc", sanitize=True, driver=driver)
    with pytest.raises(SimulationError, match="stack-buffer-overflow|out of bounds"):
        replay(exe, [[0.0] * 5])
