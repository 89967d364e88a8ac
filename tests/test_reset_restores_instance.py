"""NAME_reset returns an instance to what NAME_init gives (parameters aside), byte for byte:
the states and the consequent orders an IT2 system with state consequents keeps between steps
(controller.h: the sorting reducers' warm start, rule order after init). So a reset instance
is a new one -- the same values and the same cost from its first step, as FMU Reset and SIL
reset() promise -- however far a run moved the orders."""

from __future__ import annotations

import pytest
from test_state_reducers import CENTRES

import smfc_fmi as sf
from smfc_fmi.build.cffi_build import build_controller

pytestmark = pytest.mark.c

N = len(CENTRES)
W0 = [-1.0 + 0.4 * i for i in range(N)]  # ascending at the start; the law makes them cross


def _plan() -> sf.plan.Plan:
    c = sf.Controller("reset_orders", 0.01)
    x = c.input("x", range=(-1.0, 1.0))
    p = c.input("p", range=(0.0, 50.0))
    lo = c.state("lo", [v - 0.1 for v in W0], (-2.0, 2.0), shape=(N,))
    hi = c.state("hi", [v + 0.1 for v in W0], (-2.0, 2.0), shape=(N,))
    law = sf.vector([12.0 * sf.cos(p * (1.0 + 0.23 * i) + 1.7 * i) for i in range(N)])
    c.update(lo, law)
    c.update(hi, law)
    terms = {f"A{i}": sf.IT2GaussianMean(m - 0.08, m + 0.08, 0.35) for i, m in enumerate(CENTRES)}
    fs = sf.IT2FuzzySystem("f", [sf.Variable("x", (-1.0, 1.0), terms)],
                           [sf.Rule((f"A{i}",), None) for i in range(N)], reducer="km")
    c.output("y", c.signal("y", fs(x, consequents=(lo, hi))))
    return c.lower()


PLAN = _plan()


@pytest.mark.parametrize("numeric", ["float64", "q16.16"])
def test_reset_after_a_run_is_a_fresh_init(numeric: str, tmp_path) -> None:
    c = build_controller(PLAN, numeric, build_root=tmp_path)
    size = c.ffi.sizeof(c.instance[0])
    fresh = bytes(c.ffi.buffer(c.instance, size))
    order = c.instance.order_y
    assert list(order) == list(range(N)) * 2  # init: rule order, lower then upper
    first = c.step([0.2, 0.0])
    moved = 0
    for k in range(1, 200):
        c.step([0.2, 0.1 * k])
        moved += list(order) != list(range(N)) * 2
    assert moved > 50  # the run left the orders far from rule order
    c.reset()
    assert bytes(c.ffi.buffer(c.instance, size)) == fresh
    assert c.step([0.2, 0.0]) == first
