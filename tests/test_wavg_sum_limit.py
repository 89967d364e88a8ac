"""The type-1 weighted average refuses consequents whose exact sums no Q format holds.

smfc_t1_wavg_q / smfc_t1_tsk_q sum n products f_i c_i (f_i <= 2^30, Q2.30) in an int64, which
is exact while n 2^30 (max|c| 2^f + 1) < 2^63 (backends/fixed.py, _wavg_frac). The format
loses bits down to Q31.0 (f = 0); when even f = 0 fails, the description is refused (as the
IT2 reducers' format is), instead of a table whose sums overflow (undefined behaviour in C).
"""

from __future__ import annotations

from fractions import Fraction

import pytest
from test_q_guards import _t1
from test_rounding_ties import T1, half_away

from smfc_fmi import DescriptionError
from smfc_fmi.backends.fixed import fuzzy_system

#: n = 4 rules at f = 0: 4 (max|c| + 1) < 2^33 holds up to max|c| = 2^31 - 2
EDGE = float(2**31 - 2)


@pytest.mark.unit
def test_wavg_format_at_its_last_bit() -> None:
    tab = fuzzy_system(_t1(EDGE, 4).lower())
    assert tab["frac"] == 0 and tab["cons"] == [2**31 - 2, 2**31 - 2, -(2**31 - 2), -(2**31 - 2)]
    assert fuzzy_system(_t1(EDGE / 2, 4).lower())["frac"] == 1
    assert fuzzy_system(_t1(EDGE, 3).lower())["frac"] == 0


@pytest.mark.unit
@pytest.mark.parametrize(("c", "n"), [(EDGE + 1.0, 4), (EDGE, 5), (2.0**20, 2**13)])
def test_wavg_sums_that_overflow_every_format_are_refused(c: float, n: int) -> None:
    with pytest.raises(DescriptionError, match=r"^fuzzy_system\[g\]\.consequents = ") as e:
        fuzzy_system(_t1(c, n).lower())
    assert e.value.value == c and f"{n} rules" in str(e.value)


@pytest.mark.c
def test_the_last_accepted_format_sums_exactly(qrt) -> None:
    """Four rules at 1.0 with max|c| = 2^31 - 2 in Q31.0: the C mean is exact (4 2^30 (2^31 - 2)
    < 2^63)."""
    cons = fuzzy_system(_t1(EDGE, 4).lower())["cons"]
    for cs in (cons, [abs(v) for v in cons], [-abs(v) for v in cons], [cons[0], 1, 1, 0]):
        sys_ = T1(qrt, [[]], [[-1]] * 4, cs)
        want = half_away(Fraction(sum(cs), 4))
        assert sys_.wavg([0]) == (0, want) and sys_.tsk_eval([0])[:2] == (0, want), cs
