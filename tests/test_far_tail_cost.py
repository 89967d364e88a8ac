"""The far-tail fallback of a fixed-point type-1 system (c_runtime/smfc_fuzzy_q.c smfc_t1_far_q,
taken when the Q2.30 firings sum to less than 1/2) is bounded on the target: the grades as
mantissa and exponent, one pass over the rules for the smallest exponent, one for the scaled
sums. A step whose systems all take it costs at most FAR_RATIO times a step where none does.
Counted on the emulated LPC1768 (deterministic cycle model, smfc_fmi.target.cortex_m3) for the
3 x 3 Gaussian rule bases of test_far_tails_t1.py, product and minimum t-norms in one step.
"""

from __future__ import annotations

import itertools

import pytest
from conftest import require_tool, require_unicorn

import smfc_fmi as sf
from smfc_fmi.backends.fixed import formats, q_raw
from smfc_fmi.reference.fuzzy import T1System
from smfc_fmi.target.build import build_target
from smfc_fmi.target.emulate import emulate

pytestmark = pytest.mark.c

CENTRES = (-0.5, 0.0, 0.5)
TABLE = [[-1.0, -0.5, 0.0], [-0.5, 0.0, 0.5], [0.0, 0.5, 1.0]]
#: at the centres the firings sum to >= 1/2 (the common path); between and beyond them < 1/2
COMMON = (0.0, 0.0)
FAR = ((0.25, 0.25), (1.0, 1.0), (-1.0, 0.3))
#: measured 2.72 (the worst far point against the common one); each further pass over the
#: rules adds about 0.7 (3.43 with three)
FAR_RATIO = 3.0


def _var(name: str) -> sf.Variable:
    return sf.Variable(name, (-1.0, 1.0), {lab: sf.Gaussian(c, 0.12, scale="sigma2")
                                           for lab, c in zip("NZP", CENTRES)})


def _systems() -> list[sf.FuzzySystem]:
    rules = [sf.Rule((a, b), TABLE[i][j])
             for (i, a), (j, b) in itertools.product(enumerate("NZP"), enumerate("NZP"))]
    return [sf.FuzzySystem(f"t1_{t}", [_var("a"), _var("b")], rules, tnorm=t, no_fire=0.125)
            for t in ("prod", "min")]


def _plan() -> sf.Plan:
    c = sf.Controller("far_cost", 0.01)
    a, b = c.input("a", range=(-1.0, 1.0)), c.input("b", range=(-1.0, 1.0))
    for fs in _systems():
        c.output(f"y_{fs.name}", c.signal(f"y_{fs.name}", fs(a, b)))
    return c.lower()


def test_the_far_tail_fallback_costs_two_passes(tmp_path) -> None:
    require_tool("arm-none-eabi-gcc")
    require_unicorn()
    plan = _plan()
    for fs in plan.fuzzy_systems:  # the points take the paths they are meant to
        ref = T1System(fs)
        assert sum(ref.firings(list(COMMON))) >= 0.5
        assert all(sum(ref.firings(list(x))) < 0.5 for x in FAR)
    rep = formats(plan)
    frac = [rep["inputs"][k]["frac"] for k in plan.names("inputs")]
    points = [COMMON, *FAR]
    em = emulate(build_target(plan, "q16.16", tmp_path),
                 [[q_raw(v, f) for v, f in zip(x, frac)] for x in points])
    assert em.flags == [0] * len(points)
    common, far = em.cycles[0], max(em.cycles[1:])
    assert far <= FAR_RATIO * common, em.cycles
