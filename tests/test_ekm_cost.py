"""EKM (enhanced Karnik-Mendel, book 3.36-3.42) is the cheaper KM on the target: its running
sums move the switch point by (3.40)-(3.41) instead of recomputing them. The final polish of
either method (polish_k) finds the same switch point from any start, so a wrong running sum
changes no output, only the work: here a step of an IT2 system reduced by EKM costs at most
EKM_OVER_KM times the same step reduced by KM, at every input. Counted on the emulated LPC1768
(deterministic cycle model, smfc_fmi.target.cortex_m3), float32 and q16.16.
"""

from __future__ import annotations

import pytest
from conftest import require_tool, require_unicorn

import smfc_fmi as sf
from smfc_fmi.backends.fixed import formats, q_raw
from smfc_fmi.plan import Plan
from smfc_fmi.target.build import build_target
from smfc_fmi.target.emulate import emulate

pytestmark = pytest.mark.c

K = 5  # MFs per input: 25 rules
POINTS = ((0.0, 0.0), (0.3, -0.2), (0.9, 0.1), (-0.6, 0.7), (0.15, 0.55))
#: measured at most 0.99 (float32) and 0.95 (q16.16); EKM led astray by its sums pays up to 2.9
EKM_OVER_KM = 1.1


def _variable(name: str) -> sf.Variable:
    centres = [-1.0 + 2.0 * i / (K - 1) for i in range(K)]
    return sf.Variable(name, (-1.0, 1.0), {f"A{i}": sf.IT2GaussianMean(m - 0.05, m + 0.05, 0.3)
                                           for i, m in enumerate(centres)})


def _plan(reducer: str) -> Plan:
    c = sf.Controller("ekm_cost", 0.01)
    x = c.input("x", range=(-1.0, 1.0))
    y = c.input("y", range=(-1.0, 1.0))
    rules = [sf.Rule((f"A{i}", f"A{j}"), (i - j) / 4.0 + 0.1 * i)
             for i in range(K) for j in range(K)]
    fs = sf.IT2FuzzySystem("f", [_variable("x"), _variable("y")], rules, reducer=reducer)
    c.output("u", c.signal("u", fs(x, y)))
    return c.lower()


@pytest.mark.parametrize("numeric", ["float32", "q16.16"])
def test_ekm_costs_no_more_than_km(tmp_path, numeric: str) -> None:
    require_tool("arm-none-eabi-gcc")
    require_unicorn()
    runs = {}
    for reducer in ("km", "ekm"):
        plan = _plan(reducer)
        if numeric == "q16.16":
            rep = formats(plan)
            frac = [rep["inputs"][k]["frac"] for k in plan.names("inputs")]
            inputs = [[q_raw(v, f) for v, f in zip(p, frac)] for p in POINTS]
        else:
            inputs = [list(p) for p in POINTS]
        runs[reducer] = emulate(build_target(plan, numeric, tmp_path / reducer), inputs)
    km, ekm = runs["km"], runs["ekm"]
    assert ekm.outputs == km.outputs and ekm.flags == km.flags == [0] * len(POINTS)
    for p, c_km, c_ekm in zip(POINTS, km.cycles, ekm.cycles):
        assert c_ekm <= EKM_OVER_KM * c_km, (numeric, p, km.cycles, ekm.cycles)
