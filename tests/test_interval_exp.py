"""The interval bounds of exp and pow (catalog.py) follow the reference up to overflow.

exp's bounds are the reference exp (C's exp: inf only past the float64 overflow at
ln(DBL_MAX) = 709.78...), so an interval near the overflow keeps finite, tight ends; pow's
bounds exp(a ln x) at the corners likewise.
"""

from __future__ import annotations

import math

import pytest

from smfc_fmi import catalog

EXP = catalog.OPS["exp"]
POW = catalog.OPS["pow"]
LN_MAX = math.log(1.7976931348623157e308)


def _ulps(a: float, b: float) -> float:
    return abs(a - b) / math.ulp(b)


@pytest.mark.unit
@pytest.mark.parametrize("x", [-745.0, -1.0, 0.0, 1.0, 699.5, 700.0, 705.0, 709.0, 709.78])
def test_exp_interval_is_the_reference_at_both_ends(x: float) -> None:
    want = math.exp(x)
    assert EXP.ref(x) == want and EXP.interval((x, x)) == (want, want)
    assert EXP.interval((x - 1.0, x)) == (math.exp(x - 1.0), want)


@pytest.mark.unit
def test_exp_overflows_only_past_dbl_max() -> None:
    assert EXP.ref(LN_MAX - 1e-9) < math.inf and EXP.ref(709.79) == math.inf
    assert EXP.interval((700.0, 710.0)) == (math.exp(700.0), math.inf)
    assert EXP.interval((710.0, 800.0)) == (math.inf, math.inf)
    assert EXP.interval((-math.inf, 0.0)) == (0.0, 1.0)


@pytest.mark.unit
def test_pow_interval_near_the_overflow() -> None:
    lo, hi = POW.interval((2.0, 2.0), (1017.0, 1017.0))   # 1017 ln 2 = 704.9
    assert _ulps(lo, 2.0**1017) <= 1024 and _ulps(hi, 2.0**1017) <= 1024
    assert POW.interval((2.0, 2.0), (1025.0, 1025.0)) == (math.inf, math.inf)
    lo, hi = POW.interval((1.0, 2.0), (0.0, 1000.0))
    assert lo == 1.0 and _ulps(hi, 2.0**1000) <= 1024
