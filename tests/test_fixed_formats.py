"""Format rules of the fixed-point backend at their exact edges (smfc_fmi/backends/fixed.py).

* frac_for: f = 30 - ceil(log2 max|range|), with ceil(log2 r) exact for every double r (a
  range one ulp above a power of two gets one bit less than the power itself: log2 rounds
  2 + 2^-51 onto 1, the exponent does not), clamped to [16, 30];
* the elliptic IT2 MF keeps its half-width d on the input's grid: d 2^fx rounds (half up) to
  at least 1 or the description is refused, naming d.
"""

from __future__ import annotations

import math

import pytest

import smfc_fmi as sf
from smfc_fmi import DescriptionError
from smfc_fmi.backends.fixed import frac_for, it2_system

pytestmark = pytest.mark.unit


def test_frac_for_is_exact_around_every_power_of_two() -> None:
    for k in range(-14, 15):
        p = 2.0**k
        want = max(16, min(30, 30 - k))  # ceil(log2 2^k) = k
        assert frac_for(-p, 0.0) == want, k
        assert frac_for(0.0, math.nextafter(p, 0.0)) == want, k  # just below: still k
        above = max(16, min(30, 29 - k))  # just above: k + 1
        assert frac_for(0.0, math.nextafter(p, math.inf)) == above, k
        assert frac_for(-1.5 * p, 0.0) == above, k
    assert frac_for(0.0, 2.0 + 2.0**-51) == 28 and frac_for(-(2.0 + 2.0**-51), 2.0) == 28
    assert frac_for(0.0, 1e-300) == 30 and frac_for(0.0, 1e300) == 16
    assert frac_for(-0.0, 0.0) == 30 and frac_for(0.0, 5e-324) == 30
    assert frac_for(float("-inf"), 0.0) == 16
    assert frac_for(0.0, 1e300, floor=20) == 20 and frac_for(0.0, 3.0, floor=20) == 28


def test_frac_for_range_always_fits_with_a_bit_to_spare() -> None:
    """|r| 2^f <= 2^30 for every r in the range whenever f is not clamped at 16."""
    for k in range(-13, 14):
        for r in (2.0**k, math.nextafter(2.0**k, math.inf), 0.75 * 2.0**k, 1.25 * 2.0**k):
            f = frac_for(-r, r)
            assert r * 2.0**f <= 2.0**30, (r, f)
            if f < 30:
                assert r * 2.0 ** (f + 1) > 2.0**30, (r, f)  # and no bit wasted


def _ellip(d: float) -> sf.IT2FuzzySystem:
    return sf.IT2FuzzySystem("g", [sf.Variable("x", (-1.0, 1.0), {
        "A": sf.IT2Elliptic(0.0, d, 2.0, 0.5), "B": sf.IT2TriangleWidth(0.0, 0.5, 1.0)})],
        [sf.Rule(("A",), 1.0), sf.Rule(("B",), -1.0)])


def test_elliptic_half_width_at_the_input_resolution() -> None:
    """Input format Q2.30 (range +-1): d = 2^-31 rounds up to one LSB (accepted), anything
    smaller is refused and the error carries that d."""
    it2_system(_ellip(2.0**-31).lower())
    for d in (math.nextafter(2.0**-31, 0.0), 2.0**-32, 1e-12):
        with pytest.raises(DescriptionError, match="half-width below the input resolution of "
                           "Q2.30") as e:
            it2_system(_ellip(d).lower())
        assert e.value.field == "fuzzy_system[g].inputs[x].mfs[A]"
        assert e.value.value == pytest.approx(d, rel=1e-15), d
