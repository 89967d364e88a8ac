"""Time-varying sliding surfaces of Section 2.6 (sf.time_varying_surface): s(0) = 0 and the
formulas 2.85-2.88 step by step in the reference, the constant surface from the horizon on,
every numeric against the reference, the misuse errors, and the claim (no reaching phase) on a
double integrator."""

from __future__ import annotations

import math

import pytest
from conftest import float32_worst_relative, lockstep

import smfc_fmi as sf
from smfc_fmi.build.cffi_build import build_controller
from smfc_fmi.errors import DescriptionError
from smfc_fmi.reference import ReferenceController

T, LAM, TAU = 1e-3, 4.0, 0.5


def _plan(kind: str, decay: str, horizon: float | None = None):
    c = sf.Controller("tvs", T)
    e, de = c.input("e", range=(-2.0, 2.0)), c.input("de", range=(-5.0, 5.0))
    s = sf.time_varying_surface(c, "sv", e, de, LAM, kind=kind, decay=decay, tau=TAU,
                                horizon=horizon, s_bounds=(-13.0, 13.0), lam_bounds=(-50.0, 50.0))
    c.output("s", c.signal("s", s))
    return c.lower()


def _w(decay: str, t: float) -> float:
    return math.exp(-t / TAU) if decay == "exp" else (2 / math.pi) * (math.pi / 2 - math.atan(t / TAU))


def _inputs(n: int, e0: float = 0.3, de0: float = -0.1) -> list[list[float]]:
    return [[e0 * math.cos(0.7 * k * T) - 0.2 * math.sin(3 * k * T), de0 + 0.4 * math.sin(2 * k * T)]
            for k in range(n)]


@pytest.mark.parametrize("decay", ["exp", "atan"])
@pytest.mark.parametrize("kind", ["intercept", "slope"])
def test_formulas_step_by_step(kind: str, decay: str) -> None:
    """s(0) = 0; then s = de + lam e - alpha_0 w(t) (2.86-2.87) or de + lambda(t) e with
    lambda(t) = lam + (lambda_0 - lam) w(t), lambda_0 = -de(0)/e(0) (2.85); t = k T; reset
    starts over."""
    ref = ReferenceController(_plan(kind, decay))
    ins = _inputs(400)
    e0, de0 = ins[0]
    for _ in range(2):
        ref.reset()
        got = [ref.step(u)[0][0] for u in ins]
        assert abs(got[0]) <= 1e-16
        for k, (e, de) in enumerate(ins):
            w = _w(decay, k * T)
            want = (de + LAM * e - (de0 + LAM * e0) * w if kind == "intercept"
                    else de + (LAM + (-de0 / e0 - LAM) * w) * e)
            assert got[k] == pytest.approx(want, rel=1e-12, abs=1e-14), k


def test_constant_surface_from_the_horizon_on_and_no_ratio_at_e0_zero() -> None:
    """At t >= horizon w = 0: s = de + lam e exactly; e(0) = 0 (slope): lambda_0 = lam, s(0) =
    de(0), the ratio is not formed."""
    ref = ReferenceController(_plan("intercept", "exp", horizon=0.05))
    ins = _inputs(100)
    got = [ref.step(u)[0][0] for u in ins]
    assert all(got[k] == ins[k][1] + LAM * ins[k][0] for k in range(51, 100))
    assert got[49] != ins[49][1] + LAM * ins[49][0]
    ref = ReferenceController(_plan("slope", "exp"))
    assert ref.step([0.0, 0.7])[0][0] == 0.7
    assert ref.step([0.1, 0.7])[0][0] == pytest.approx(0.7 + LAM * 0.1)


@pytest.mark.c
@pytest.mark.parametrize("kind", ["intercept", "slope"])
def test_every_numeric_against_the_reference(kind: str) -> None:
    """float64 bit-identical; float32 within 1e-5 relative (t = sum of T rounded to float32 at
    each step: 3.1e-6 measured over 3 s); q16.16 within 6e-4 (the Q formats of lambda_0 =
    -de/e, bounds +-50, and of t, and the exp/atan2 of the expression runtime)."""
    plan = _plan(kind, "atan" if kind == "slope" else "exp")
    ins = _inputs(3000)
    for (y, f), (yr, fr) in lockstep(build_controller(plan, "float64"), plan, ins):
        assert y == yr and f == fr
    assert float32_worst_relative(build_controller(plan, "float32"), plan, ins) <= 1e-5
    worst = max(abs(y[0] - yr[0]) for (y, _), (yr, _) in
                lockstep(build_controller(plan, "q16.16"), plan, ins))
    assert worst <= 6e-4, worst


def _loop(tv: bool, steps: int = 10000) -> tuple[list[float], float]:
    """x'' = u on a double integrator, x(0) = 1, regulated to 0 by u = -lam x' - K sat(s/phi)
    with a constant (s = x' + lam x) or time-varying intercept surface; returns s per step and
    |x| at the end."""
    c = sf.Controller("di", T)
    e, de = c.input("e", range=(-2.0, 2.0)), c.input("de", range=(-5.0, 5.0))
    s = (sf.time_varying_surface(c, "sv", e, de, 2.0, tau=1.0, s_bounds=(-13.0, 13.0)) if tv
         else de + 2.0 * e)
    c.output("s", c.signal("s", s))
    c.output("u", -2.0 * de - 5.0 * sf.sat(s / 0.05))
    ref = ReferenceController(c.lower())
    x, v, ss = 1.0, 0.0, []
    for _ in range(steps):
        (sk, u), _f = ref.step([x, v])
        ss.append(sk)
        x, v = x + T * v + 0.5 * T * T * u, v + T * u
    return ss, abs(x)


def test_no_reaching_phase_on_a_double_integrator() -> None:
    """The claim of Section 2.6: starting on the surface, |s| stays inside the boundary layer
    phi = 0.05 from the first step (K = 5 exceeds |alpha'| <= alpha_0 / tau = 2), where the
    constant surface starts at s(0) = 2 and needs a reaching phase of about (2 - phi)/K = 0.39 s;
    both regulate x to 0 (by 10 s: alpha(10) = 2 exp(-10))."""
    s_tv, x_tv = _loop(True)
    s_c, x_c = _loop(False)
    assert s_tv[0] == 0.0 and max(map(abs, s_tv)) <= 0.05
    assert s_c[0] == 2.0
    reach = next(k for k, v in enumerate(s_c) if abs(v) <= 0.05) * T
    assert 0.35 <= reach <= 0.42, reach
    assert x_tv < 1e-3 and x_c < 1e-3


@pytest.mark.parametrize("kw, field", [
    ({"kind": "both"}, "time_varying_surface.kind"),
    ({"decay": "linear"}, "time_varying_surface.decay"),
    ({"tau": 0.0}, "time_varying_surface.tau"),
    ({"horizon": 1e-4}, "time_varying_surface.horizon"),
    ({"kind": "slope", "lam_bounds": None}, "time_varying_surface.lam_bounds"),
    ({"kind": "slope", "lam_bounds": (5.0, 9.0)}, "time_varying_surface.lam_bounds"),
    ({"kind": "slope", "e_min": -1.0}, "time_varying_surface.e_min"),
])
def test_misuse_names_the_field(kw: dict, field: str) -> None:
    c = sf.Controller("bad", T)
    e, de = c.input("e", range=(-1.0, 1.0)), c.input("de", range=(-1.0, 1.0))
    args = {"s_bounds": (-5.0, 5.0), "lam_bounds": (-9.0, 9.0), **kw}
    with pytest.raises(DescriptionError) as exc:
        sf.time_varying_surface(c, "sv", e, de, 2.0, **args)
    assert exc.value.field == field
