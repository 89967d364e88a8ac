"""Every rule of ``sf.derivative`` against the hand-computed derivative (describe/gradient.py).

Negation, subtraction (either side), division (numerator, denominator, both), exp, abs,
min/max, where, clip and sat, each at states on both sides of its branch points, and through a
signal's definition. Values from the float64 reference compared with the derivative written
out in Python (a few ulp); a sign error or a wrong branch is a difference of order 1."""

from __future__ import annotations

import math

import pytest

import smfc_fmi as sf
from smfc_fmi.describe.expr import Const
from smfc_fmi.reference import ReferenceController

pytestmark = pytest.mark.unit

X = 0.75  # the input
M = (-1.3, -0.4, 0.2, 0.9, 1.7)  # the state: both sides of every branch point below


def _sgn(v: float) -> float:
    return (v > 0) - (v < 0)


#: name -> (expression of m and x, d/dm written out)
CASES = {
    "neg": (lambda m, x: -m, lambda m, x: -1.0),
    "neg_sq": (lambda m, x: -(m * m), lambda m, x: -2.0 * m),
    "neg_const": (lambda m, x: -x + m * 0.0 + 2.0 * m, lambda m, x: 2.0),
    "sub_right": (lambda m, x: x - m, lambda m, x: -1.0),
    "sub_left": (lambda m, x: m - x, lambda m, x: 1.0),
    "sub_both": (lambda m, x: 3.0 * m - m * m, lambda m, x: 3.0 - 2.0 * m),
    "add": (lambda m, x: x + 2.0 * m, lambda m, x: 2.0),
    "div_num": (lambda m, x: m / x, lambda m, x: 1.0 / x),
    "div_den": (lambda m, x: x / (m + 2.0), lambda m, x: -x / (m + 2.0) ** 2),
    "div_both": (lambda m, x: (m * m) / (m + 2.0),
                 lambda m, x: (2.0 * m * (m + 2.0) - m * m) / (m + 2.0) ** 2),
    "exp_neg": (lambda m, x: sf.exp(-m), lambda m, x: -math.exp(-m)),
    "abs": (lambda m, x: abs(m - 0.3), lambda m, x: _sgn(m - 0.3)),
    "min": (lambda m, x: sf.minimum(-m, x), lambda m, x: -1.0 if -m <= x else 0.0),
    "max": (lambda m, x: sf.maximum(3.0 * m, x), lambda m, x: 3.0 if 3.0 * m >= x else 0.0),
    "where": (lambda m, x: sf.where(m > 0.0, m * m, -m),
              lambda m, x: 2.0 * m if m > 0.0 else -1.0),
    "clip": (lambda m, x: sf.clip(-2.0 * m, -1.0, 1.0),
             lambda m, x: -2.0 if abs(2.0 * m) <= 1.0 else 0.0),
    "sat": (lambda m, x: sf.sat(-2.0 * m), lambda m, x: -2.0 if abs(2.0 * m) <= 1.0 else 0.0),
}


def _outputs(mv: float) -> dict[str, float]:
    c = sf.Controller("rules", 0.01)
    x = c.input("x", range=(-2.0, 2.0))
    m = c.state("m", 0.5, (-2.0, 2.0))
    c.update(m, m, method="assign")
    for name, (f, _) in CASES.items():
        c.output(name, sf.derivative(f(m, x), m))
    u = c.signal("u", x - m * m)
    c.output("signal", sf.derivative(-u, m, {"u": x - m * m}))
    plan = c.lower()
    ref = ReferenceController(plan)
    ref.states = [mv]
    return dict(zip(plan.names("outputs"), ref.step([X])[0]))


@pytest.mark.parametrize("mv", M)
def test_every_rule_matches_the_written_out_derivative(mv: float) -> None:
    out = _outputs(mv)
    for name, (_, df) in CASES.items():
        assert out[name] == pytest.approx(df(mv, X), rel=1e-14, abs=1e-300), (name, mv)
    assert out["signal"] == pytest.approx(2.0 * mv, rel=1e-15), mv  # d/dm -(x - m^2)


def test_derivative_of_a_negated_constant_is_the_constant_zero() -> None:
    """Terms that do not read the state fold to Const(0) (no operation is generated)."""
    c = sf.Controller("z", 0.01)
    x = c.input("x", range=(-2.0, 2.0))
    m = c.state("m", 0.5, (-2.0, 2.0))
    for e in (-x, x - 3.0, -(x * x), x / 2.0):
        d = sf.derivative(e, m)
        assert isinstance(d, Const) and d.value == 0.0, e.text()
