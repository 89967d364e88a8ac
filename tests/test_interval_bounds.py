"""Every operator's interval (catalog.OPS[...].interval) holds its reference values, and the
hand-computed cases are exact (the fixed-point formats are chosen from these intervals).

Soundness: at every combination of sample points of the argument intervals (their ends, 0
and interior points), the reference value lies in the interval (NaN: outside the domain, not
bounded); pow and spow bound exp(a ln x) at the corners, which may miss the correctly
rounded x^a by a few ulp (not rounded outwards): they are checked within 8 ulp. Tightness:
interval ends that are reached are asserted exactly.
"""

from __future__ import annotations

import itertools
import math

import pytest

from smfc_fmi import catalog

BOXES = [(-3.0, -0.5), (-2.0, 2.0), (0.0, 0.0), (0.25, 4.0), (-1.0, 0.0), (0.0, 1.5)]


def _points(iv: tuple[float, float]) -> list[float]:
    lo, hi = iv
    return sorted({lo, hi, 0.5 * (lo + hi), lo + 0.25 * (hi - lo), *([0.0] if lo <= 0.0 <= hi else [])})


def _arg_boxes(op: catalog.Op) -> list[tuple[tuple[float, float], ...]]:
    out = []
    for combo in itertools.product(BOXES, repeat=op.arity):
        if op.name == "powi":
            combo = (combo[0], (3.0, 3.0))
        elif op.name == "quantise":
            combo = (combo[0], (0.5, 0.5))
        out.append(combo)
    return out


@pytest.mark.unit
@pytest.mark.parametrize("name", sorted(catalog.OPS))
def test_interval_holds_the_reference(name: str) -> None:
    op = catalog.OPS[name]
    for box in _arg_boxes(op):
        lo, hi = op.interval(*box)
        for pt in itertools.product(*(_points(b) for b in box)):
            v = op.ref(*pt)
            if not math.isnan(v):
                tol = 8 * math.ulp(v) if name in ("pow", "spow") and math.isfinite(v) else 0.0
                assert lo - tol <= v <= hi + tol, (name, box, pt, v, (lo, hi))


@pytest.mark.unit
def test_division_intervals() -> None:
    div = catalog.OPS["div"].interval
    assert div((-1.0, 3.0), (1.0, 2.0)) == (-1.0, 3.0)
    assert div((-1.0, 3.0), (-2.0, -1.0)) == (-3.0, 1.0)
    assert div((1.0, 2.0), (-1.0, 1.0)) == (-math.inf, math.inf)   # the divisor reaches 0
    assert div((1.0, 2.0), (0.0, 1.0)) == (-math.inf, math.inf)


@pytest.mark.unit
def test_clip_intervals() -> None:
    clip = catalog.OPS["clip"].interval
    assert clip((0.0, 0.5), (-1.0, -1.0), (1.0, 1.0)) == (0.0, 0.5)     # x inside: x
    assert clip((-5.0, 0.5), (-1.0, -0.5), (1.0, 2.0)) == (-1.0, 0.5)
    assert clip((0.5, 5.0), (-1.0, 0.0), (1.0, 2.0)) == (0.5, 2.0)
    assert clip((0.0, 0.5), (-1.0, 3.0), (1.0, 2.0)) == (-1.0, 3.0)     # the bounds may cross
