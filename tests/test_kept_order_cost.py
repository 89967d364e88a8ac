"""The kept consequent orders of a state-consequent IT2 system pay off on the target: a valid
order from the previous step is taken as the warm start (c_runtime/smfc_tr_shared.h
orders_valid, warm_orders), so the re-sort costs about n comparisons instead of the cold
insertion sort from rule order. With more than 32 rules (orders_valid's marking pass, not the
bit masks) and consequents whose both ends are in reverse rule order, the cold first step
shifts n (n - 1) / 2 entries per end; the later steps, same inputs and consequents, shift none.
Counted on the emulated LPC1768 (deterministic cycle model, smfc_fmi.target.cortex_m3).
"""

from __future__ import annotations

import pytest
from conftest import require_tool, require_unicorn

import smfc_fmi as sf
from smfc_fmi.plan import Plan
from smfc_fmi.target.build import build_target
from smfc_fmi.target.emulate import emulate

pytestmark = pytest.mark.c

N1, N2 = 8, 5
N = N1 * N2  # > 32
STEPS = 4
#: shifts of the cold insertion sort, both ends: n (n - 1) / 2 each
SHIFTS = N * (N - 1)
#: a lower bound of the cycles one shift costs (loads of the order entry and its consequent,
#: the compare, the store, the loop branch); measured 16.9 (q16.16) and 139 (float32,
#: soft-float compares): saved 26,325 and 216,333 cycles of 62,066 and 404,082
CYCLES_PER_SHIFT = 8


def _variable(name: str, k: int) -> sf.Variable:
    centres = [-1.0 + 2.0 * i / (k - 1) for i in range(k)]
    return sf.Variable(name, (-1.0, 1.0), {f"A{i}": sf.IT2GaussianMean(m - 0.05, m + 0.05, 0.5)
                                           for i, m in enumerate(centres)})


def _plan() -> Plan:
    c = sf.Controller("kept_order", 0.01, description="40 rules, state consequents (km)")
    x = c.input("x", range=(-1.0, 1.0))
    y = c.input("y", range=(-1.0, 1.0))
    # c_lo descending and c_hi ascending in rule order: both sort keys (c_lo, -c_hi) reversed
    lo = c.state("lo", [-i / N for i in range(N)], (-2.0, 2.0), shape=(N,))
    hi = c.state("hi", [i / N for i in range(N)], (-2.0, 2.0), shape=(N,))
    c.update(lo, sf.vector([0.0 * x] * N), description="constant consequents")
    c.update(hi, sf.vector([0.0 * x] * N))
    fs = sf.IT2FuzzySystem("f", [_variable("x", N1), _variable("y", N2)],
                           [sf.Rule((f"A{i}", f"A{j}"), None) for i in range(N1)
                            for j in range(N2)], reducer="km")
    c.output("u", c.signal("u", fs(x, y, consequents=(lo, hi))))
    return c.lower()


@pytest.mark.parametrize("numeric", ["q16.16", "float32"])
def test_a_kept_order_skips_the_cold_sort(tmp_path, numeric: str) -> None:
    require_tool("arm-none-eabi-gcc")
    require_unicorn()
    tb = build_target(_plan(), numeric, tmp_path)
    em = emulate(tb, [[0, 0]] * STEPS)
    cold, warm = em.cycles[0], em.cycles[1:]
    assert len(set(em.outputs)) == 1 and em.flags == [0] * STEPS  # the order is a warm start only
    assert len(set(warm)) == 1, em.cycles
    assert cold - warm[0] >= CYCLES_PER_SHIFT * SHIFTS, (numeric, em.cycles)
