"""Type reducers when the first estimate rounds onto the smallest consequent.

KM starts from y0 = sum(x (f_lo + f_hi)) / sum(f_lo + f_hi); when the smallest x carries
almost all the weight, y0 rounds onto that x, the switch point is 0 and y(0) (every rule at
f_lo) does not decrease y (smfc_fmi/fuzzy/reducers.py, _km_left: ky == 0). Each case below
takes that path; every iterative method must still return the exact optimum
min_k y(k) (3.20), computed in rationals and rounded once, and y_r the mirror image."""

from __future__ import annotations

from fractions import Fraction

import pytest

import smfc_fmi as sf
from smfc_fmi.fuzzy.reducers import ITERATIVE

pytestmark = pytest.mark.unit

#: (x, f_lo, f_hi): the smallest x outweighs the rest by more than 1/eps
CASES = [
    ([3.0, 1.0], [1e-20, 1.0], [1e-20, 1.0]),
    ([1.0, 1.0 + 2.0**-52], [1.0, 0.0], [1.0, 1.0]),
    ([-0.5, 0.25, 4.0], [0.75, 0.0, 2.0**-60], [1.0, 2.0**-58, 2.0**-57]),
    ([2.0, 2.0, 7.0], [0.0, 1.0, 1e-19], [0.5, 1.0, 1e-17]),
    ([5.0, -3.0, 1e3, 2.0], [1e-30, 1.0, 1e-25, 0.0], [1e-29, 1.0, 1e-24, 1e-19]),
]


def _exact_left(x: list[float], fl: list[float], fh: list[float]) -> float:
    """min over the N+1 switch points of y(k) in rationals (x sorted, f_hi below k)."""
    order = sorted(range(len(x)), key=x.__getitem__)
    best = None
    for k in range(len(x) + 1):
        w = [Fraction(fh[i] if j < k else fl[i]) for j, i in enumerate(order)]
        if sum(w) > 0:
            y = sum(Fraction(x[i]) * wj for i, wj in zip(order, w)) / sum(w)
            best = y if best is None or y < best else best
    assert best is not None
    return float(best)


@pytest.mark.parametrize("method", ITERATIVE)
@pytest.mark.parametrize("case", range(len(CASES)))
def test_rounded_start_gives_the_exact_optimum(method: str, case: int) -> None:
    x, fl, fh = CASES[case]
    want = _exact_left(x, fl, fh)
    y_l, _ = sf.type_reduce(method, x, x, fl, fh)
    assert y_l == want
    neg = [-v for v in x]
    _, y_r = sf.type_reduce(method, neg, neg, fl, fh)
    assert y_r == -want
