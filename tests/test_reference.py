"""The float64 reference model against hand-computed values."""

from __future__ import annotations

import math

import pytest

from smfc_fmi.describe import Bell, Controller, FuzzySystem, Gaussian, Rule, Sigmoid, Variable
from smfc_fmi.plan import FLAG_NO_FIRE, FLAG_NONFINITE
from smfc_fmi.reference import ReferenceController
from smfc_fmi.reference.fuzzy import T1System, mf_eval


def test_gaussian_scale_conventions():
    k, p = Gaussian(1.0, 0.5).lower().kind, Gaussian(1.0, 0.5).lower().coeffs
    assert mf_eval(k, p, 2.0) == pytest.approx(math.exp(-1.0 / (2 * 0.25)), rel=1e-15)
    p2 = Gaussian(1.0, 0.5, scale="sigma2").lower().coeffs
    assert mf_eval(k, p2, 2.0) == pytest.approx(math.exp(-1.0 / 0.25), rel=1e-15)


def test_bell_and_sigmoid():
    b = Bell(2.0, 3.0, 1.0).lower()
    assert mf_eval(b.kind, b.coeffs, 3.0) == pytest.approx(0.5, rel=1e-15)
    assert mf_eval(b.kind, b.coeffs, 5.0) == pytest.approx(1 / (1 + 2.0**6), rel=1e-15)
    s = Sigmoid(2.0, 1.0).lower()
    assert mf_eval(s.kind, s.coeffs, 1.0) == 0.5
    assert mf_eval(s.kind, s.coeffs, 2.0) == pytest.approx(1 / (1 + math.exp(-2)), rel=1e-15)


@pytest.mark.parametrize("abs_s, k", [(0.0, 0.0), (0.2, 0.2), (0.4, 0.4), (0.6, 0.6),
                                      (1.0, 1.4), (1.2, 2.0), (3.0, 2.0)])
def test_fuzzy_gain_schedule(pendulum, abs_s, k):
    """K(|s|) of eq. 4.9 with the example's MFs: K = |s| on [0, 0.8], then towards K_L = 2."""
    system = T1System(pendulum.GAIN.lower())
    value, no_fire = system([abs_s])
    assert not no_fire
    assert value == pytest.approx(k, rel=1e-14, abs=1e-15)


def test_pendulum_step_by_hand(pendulum, pendulum_plans):
    ref = ReferenceController(pendulum_plans["fuzzy_gain"])
    (u, s, k), flags = ref.step([0.1, 0.0, 0.0, 0.0, 0.0])
    assert flags == 0
    assert s == pytest.approx(1.0, rel=1e-15)
    assert k == pytest.approx(1.4, rel=1e-14)
    assert u == pytest.approx(-9.0 * math.sin(0.1) - 1.4, rel=1e-14)


def test_adaptive_gain_forward_euler_and_bounds(pendulum_plans):
    ref = ReferenceController(pendulum_plans["adaptive_gain"])
    T = pendulum_plans["adaptive_gain"].sample_time
    (_, s, k0), _ = ref.step([0.1, 0.0, 0.0, 0.0, 0.0])
    assert k0 == 0.0 and s == pytest.approx(1.0)
    (_, _, k1), _ = ref.step([0.1, 0.0, 0.0, 0.0, 0.0])
    assert k1 == pytest.approx(T * 5.0 * 1.0, rel=1e-14)
    for _ in range(100_000):
        (_, _, k), _ = ref.step([3.0, 40.0, 0.0, 0.0, 0.0])
    assert k == 5.0  # the upper bound holds against a large, persistent |s|
    ref.reset()
    assert ref.states == [0.0]


def test_no_fire_and_nonfinite_flags():
    fs = FuzzySystem("narrow", [Variable("x", (-1, 1), {"A": Gaussian(0.0, 0.01)})],
                     [Rule(("A",), 1.0)], no_fire=-7.0)
    c = Controller("nf", 0.01)
    x = c.input("x")
    y = c.signal("y", fs(x))
    c.output("y", y)
    c.output("z", x / (x - x))
    ref = ReferenceController(c.lower())
    (y0, _), f0 = ref.step([0.0])
    assert y0 == 1.0 and f0 == FLAG_NONFINITE  # 0/0 is NaN, as in C
    (y1, z1), f1 = ref.step([50.0])  # exp underflows to 0: no rule fires
    assert y1 == -7.0 and f1 & FLAG_NO_FIRE
    assert f1 & FLAG_NONFINITE


def test_reference_rejects_wrong_input_count(pendulum_plans):
    with pytest.raises(ValueError):
        ReferenceController(pendulum_plans["conventional"]).step([0.0])
