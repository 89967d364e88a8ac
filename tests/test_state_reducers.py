"""Interval type-2 systems whose consequents are controller states, with every type reducer
(issue 9 part 2, issue 12 part 1; describe/fuzzy_adaptive.py, plan.FuzzyStep.consequents,
c_runtime/smfc_tr_shared.h warm_orders): zero-order interval consequents (lo, hi) and
first-order crisp ones y_i = w_i + a_i x, moving so that they cross each other (the order
the sorting reducers need changes many times over the run). Per reducer and numeric: the C
step against the float64 reference per step, and the reference against the oracle -- the
reducer applied from scratch to the current consequents (smfc_fmi.fuzzy.reducers.type_reduce
on the raw firings).
"""

from __future__ import annotations

import math
import random

import pytest
from conftest import fixed_worst_lsb, float32_worst_relative, lockstep, numeric_builds

import smfc_fmi as sf
from smfc_fmi import catalog
from smfc_fmi.codegen import render_controller
from smfc_fmi.fuzzy.reducers import type_reduce
from smfc_fmi.reference import ReferenceController
from smfc_fmi.reference.fuzzy import system as reference_system

REDUCERS = tuple(r for r in catalog.REDUCERS if r != "bmm")  # bmm: test_adaptive_fuzzy.py
N = 6
STEPS = 500
CENTRES = [-1.0 + 2.0 * i / (N - 1) for i in range(N)]
W0 = [-1.5 + 0.6 * i for i in range(N)]  # ascending at the start; the laws make them cross
WIDTH = 0.2  # hi - lo of the interval consequents (equal laws keep lo <= hi; clipping too)
#: float32 SIL vs the float64 reference: worst |y - y_ref| / max(1, |y_ref|), measured 1.9e-6
#: (the consequent states are float32 sums over 500 Euler steps)
F32_REL = 4e-6
#: q16.16 SIL vs the float64 reference, worst |difference| in LSB of each output's format
#: (measured: interval 16.2, first order 27.4, wm 27.6; mostly the consequent states' Q Euler
#: sums drifting from float64's over 500 steps)
Q_LSB = 40.0


def _system(reducer: str) -> sf.IT2FuzzySystem:
    terms = {f"A{i}": sf.IT2GaussianMean(m - 0.08, m + 0.08, 0.35) for i, m in enumerate(CENTRES)}
    x = sf.Variable("x", (-1.0, 1.0), terms)
    return sf.IT2FuzzySystem(f"f_{reducer}", [x], [sf.Rule((f"A{i}",), None) for i in range(N)],
                             reducer=reducer, q=0.4)


def _controller() -> sf.Controller:
    c = sf.Controller("state_tr", 0.01, description="IT2 state consequents, every reducer")
    x = c.input("x", range=(-1.0, 1.0))
    p = c.input("p", range=(0.0, 50.0), description="phase of the consequent laws")
    g = c.parameter("g", 12.0, range=(0.0, 50.0))
    w = c.state("w", W0, (-2.0, 2.0), shape=(N,), description="first-order offsets")
    a = c.state("a", 0.0, (-1.0, 1.0), shape=(N,), description="first-order slopes")
    lo = c.state("lo", [v - WIDTH / 2 for v in W0], (-2.0, 2.0), shape=(N,))
    hi = c.state("hi", [v + WIDTH / 2 for v in W0], (-2.0, 2.0), shape=(N,))
    law = sf.vector([g * sf.cos(p * (1.0 + 0.23 * i) + 1.7 * i) for i in range(N)])
    c.update(w, law, description="w_i' = g cos(p (1 + 0.23 i) + 1.7 i): crossing offsets")
    c.update(a, sf.vector([0.5 * g * sf.sin(p * (0.7 + 0.31 * i)) for i in range(N)]))
    c.update(lo, law)
    c.update(hi, law)
    for r in REDUCERS:
        fs = _system(r)
        c.output(f"fo_{r}", c.signal(f"fo_{r}", fs(x, consequents=sf.FirstOrder(w, a))))
        c.output(f"iv_{r}", c.signal(f"iv_{r}", fs(x, consequents=(lo, hi))))
        if r == "km":
            c.output("yl_km", c.signal("yl_km", fs.interval_left(x, consequents=(lo, hi))))
            c.output("yr_km", c.signal("yr_km", fs.interval_right(x, consequents=(lo, hi))))
    return c


PLAN = _controller().lower()


def _inputs(n: int = STEPS, seed: int = 5) -> list[list[float]]:
    rng = random.Random(seed)
    return [[rng.uniform(-1.0, 1.0), 20.0 * k / n] for k in range(n)]


def _consequents(states: list[float], x: float) -> dict[str, tuple[list[float], list[float]]]:
    """The consequents the step reads, from the states before it (plan order w, a, lo, hi)."""
    w, a, lo, hi = (states[k * N:(k + 1) * N] for k in range(4))
    fo = [wi + ai * x for wi, ai in zip(w, a)]
    return {"fo": (fo, fo), "iv": (lo, hi)}


def test_the_order_changes_and_the_reference_is_the_reducer_from_scratch() -> None:
    """Oracle: every output equals type_reduce(reducer, current consequents, raw firings);
    the consequents cross (the sorted order of the first-order ends changes often)."""
    ref = ReferenceController(PLAN)
    names = PLAN.names("outputs")
    firings = {r: reference_system(PLAN.system(f"f_{r}")).firings for r in REDUCERS}
    changes = 0
    last: list[int] | None = None
    for u in _inputs():
        cons = _consequents(list(ref.states), u[0])
        order = sorted(range(N), key=lambda i: (cons["fo"][0][i], i))
        changes += last is not None and order != last
        last = order
        y, flags = ref.step(u)
        assert flags == 0
        out = dict(zip(names, y))
        for r in REDUCERS:
            f_lo, f_hi = firings[r]([u[0]])
            for kind in ("fo", "iv"):
                yl, yr = type_reduce(r, *cons[kind], f_lo, f_hi)
                assert out[f"{kind}_{r}"] == 0.5 * (yl + yr), (r, kind)
                if r == "km" and kind == "iv":
                    assert (out["yl_km"], out["yr_km"]) == (yl, yr)
    assert changes >= 50, changes


def test_generated_c_keeps_orders_only_for_the_sorting_reducers() -> None:
    for numeric, ordered in (("float64", catalog.SORTING_REDUCERS),
                             ("q16.16", catalog.FIXED_EXACT_REDUCERS)):
        files = render_controller(PLAN, numeric)
        header, src = files["state_tr.h"], files["state_tr.c"]
        for r in REDUCERS:
            assert (f"order_fo_{r}[{2 * N}];" in header) == (r in ordered), (numeric, r)
        sfx = "_q" if numeric == "q16.16" else "_f"
        assert src.count(f"smfc_tr_warm_orders{sfx}(") == 2 * len(ordered)
        assert "self->x.a[5]" in src and "self->x.hi[0]" in src


# -- C, per numeric ------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def builds(tmp_path_factory: pytest.TempPathFactory) -> dict:
    return numeric_builds(PLAN, tmp_path_factory.mktemp("state_tr_builds"))


@pytest.mark.c
def test_float64_bit_identical(builds) -> None:
    c = builds["float64"]
    for (y, f), (yr, fr) in lockstep(c, PLAN, _inputs()):
        assert (y, f) == (yr, fr)
    ref = ReferenceController(PLAN)
    for u in _inputs():
        ref.step(u)
    assert c.states == ref.states


@pytest.mark.c
def test_float32_within_stated_bound(builds) -> None:
    worst = float32_worst_relative(builds["float32"], PLAN, _inputs())
    assert 0.0 < worst <= F32_REL, worst


@pytest.mark.c
def test_fixed_point_within_stated_lsb(builds) -> None:
    def exact(out: dict) -> None:  # the exact Q reducers: one raw value (smfc_tr_q.h)
        for kind in ("fo", "iv"):
            assert len({out[f"{kind}_{r}"] for r in catalog.FIXED_EXACT_REDUCERS}) == 1

    worst = fixed_worst_lsb(builds["q16.16"], PLAN, _inputs(), exact)
    assert max(worst.values()) <= Q_LSB, worst
    assert min(worst.values()) > 1.0, worst  # the bound is not vacuous


@pytest.mark.c
@pytest.mark.parametrize("numeric", ["float64", "q16.16"])
def test_stale_or_garbage_orders_change_no_value(builds, numeric: str) -> None:
    """The kept orders are a warm start only: reversed (a valid but stale permutation) or
    garbage (not a permutation: out of range, repeated) mid-run, the outputs stay the
    reference's -- what a restored FMU state or a SIL snapshot without them gives."""
    c = builds[numeric]
    ins = _inputs(200)
    c.reset()
    plain = [c.step(u) for u in ins]
    kept = catalog.FIXED_EXACT_REDUCERS if numeric == "q16.16" else catalog.SORTING_REDUCERS
    c.reset()
    for k, u in enumerate(ins):
        if k % 40 == 17:
            for r in kept:
                order = getattr(c.instance, f"order_fo_{r}")
                fill = list(range(N))[::-1] * 2 if k % 80 == 17 else [N + 7] * N + [0] * N
                for i, v in enumerate(fill):
                    order[i] = v
        assert c.step(u) == plain[k], k


@pytest.mark.c
def test_refused_interval_consequents_give_no_fire_as_the_reference(builds) -> None:
    """lo_i > hi_i: the reducer refuses them in the step (C and reference): no_fire, flagged."""
    lo0 = PLAN.names("states").index("lo[0]")
    hi0 = PLAN.names("states").index("hi[0]")
    for numeric in ("float64", "q16.16"):
        c = builds[numeric]
        ref = ReferenceController(PLAN)
        c.reset()
        for i, v in ((lo0, 1.0), (hi0, -1.0)):
            ref.states[i] = v
            c.lib.state_tr_set_state_d(c.instance, i, v)
        (y, f), (yr, fr) = c.step([0.25, 1.0]), ref.step([0.25, 1.0])
        assert f == fr == sf.plan.FLAG_NO_FIRE
        out, rout = dict(zip(PLAN.names("outputs"), y)), dict(zip(PLAN.names("outputs"), yr))
        for r in REDUCERS:
            assert out[f"iv_{r}"] == rout[f"iv_{r}"] == 0.0
            assert math.isclose(out[f"fo_{r}"], rout[f"fo_{r}"], abs_tol=1e-6)
