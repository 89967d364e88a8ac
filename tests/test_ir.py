"""The step IR against the reference model and its intervals against sampled values."""

from __future__ import annotations

import math
import random

import pytest
from conftest import example_plans

from smfc_fmi import catalog
from smfc_fmi.ir import ORDERS, Alias, FuzzyEval, Let, lower
from smfc_fmi.reference import ReferenceController
from smfc_fmi.reference.fuzzy import system

PLANS = example_plans()


def _run_ir(ir, inputs, params, states):
    """Evaluate the IR statement by statement with the catalogue's reference operations."""
    env = {}
    plan = ir.plan
    for kind, qs, vals in (("in", plan.inputs, inputs), ("param", plan.parameters, params),
                           ("state", plan.states, states)):
        for q, v in zip(qs, vals):
            env[(kind, q.name)] = v
    systems = {fs.name: system(fs) for fs in plan.fuzzy_systems}

    def get(v):
        return v.value if v.value is not None else env[(v.kind, v.name)]

    seen = []
    for st in ir.statements():
        if isinstance(st, Let):
            val = catalog.OPS[st.op].ref(*(get(a) for a in st.args))
        elif isinstance(st, Alias):
            val = get(st.source)
        else:
            assert isinstance(st, FuzzyEval)
            xs = tuple(get(a) for a in st.args)
            cons = ([get(lo) for lo, _ in st.cons], [get(hi) for _, hi in st.cons])
            val, _, extra = systems[st.system.name].full(xs, *((cons,) if st.cons else ()))
            what = {w: sig for w, sig in next(s.extra for s in plan.steps
                                               if getattr(s, "target", None) == st.result.name)}
            for e in st.extras:
                env[("sig", e.result.name)] = extra[next(w for w, s in what.items()
                                                         if s == e.result.name)]
        env[(st.result.kind, st.result.name)] = val
        seen.append((st.result, val))
    outs = tuple(get(o.value) for o in ir.outputs)
    nxt = [min(max(env[("next", c.state.name)], c.lo), c.hi) for c in ir.commits]
    return outs, nxt, seen


@pytest.mark.parametrize("order", ORDERS)
@pytest.mark.parametrize("key", sorted(PLANS))
def test_ir_equals_the_reference_and_stays_in_its_intervals(key, order):
    plan = PLANS[key]
    ir = lower(plan, order)
    ref = ReferenceController(plan)
    rng = random.Random(7)
    for _ in range(200):
        inputs = [rng.uniform(max(q.min, -5.0), min(q.max, 5.0)) for q in plan.inputs]
        states = [rng.uniform(q.min, q.max) for q in plan.states]
        ref.states = list(states)
        y_ref, _ = ref.step(inputs)
        y, nxt, seen = _run_ir(ir, inputs, ref.params, states)
        assert y == y_ref  # the same operations in the same order: bit for bit
        assert nxt == [ref.states[[q.name for q in plan.states].index(c.state.name)]
                       for c in ir.commits]
        for v, val in seen:
            lo, hi = v.interval
            assert math.isnan(val) or lo <= val <= hi, (v, val)


def test_one_operation_per_let_and_unique_names():
    for plan in PLANS.values():
        ir = lower(plan)
        names = [(v.kind, v.name) for v in ir.vals()]
        assert len(names) == len(set(names))
        for st in ir.statements():
            if isinstance(st, Let):
                assert len(st.args) == catalog.OPS[st.op].arity


@pytest.mark.parametrize("op", sorted(catalog.OPS))
def test_interval_rules_contain_every_sampled_result(op):
    o = catalog.OPS[op]
    rng = random.Random(op)
    for _ in range(300):
        ivs = []
        for _ in range(o.arity):
            a, b = sorted(rng.uniform(-4.0, 4.0) for _ in range(2))
            if op in ("div",) and len(ivs) == 1 and a <= 0.0 <= b:
                a, b = (0.25, b + 0.5) if b > 0 else (a - 0.5, -0.25)
            if len(ivs) in o.int_args:  # an integer literal (the powi exponent)
                a = b = float(rng.randint(0, catalog.POWI_MAX))
            ivs.append((a, b))
        lo, hi = o.interval(*ivs)
        for _ in range(20):
            xs = [rng.uniform(a, b) for a, b in ivs]
            y = o.ref(*xs)
            if math.isnan(y):  # outside the domain (sqrt of a negative): no interval holds NaN
                continue
            assert lo - 1e-12 * abs(lo) <= y <= hi + 1e-12 * abs(hi), (op, ivs, xs, y)


def test_common_subexpressions_are_computed_once():
    import smfc_fmi as sf

    c = sf.Controller("cse", 1e-3)
    a, b = c.input("a", range=(-1.0, 1.0)), c.input("b")
    x = c.signal("x", sf.sin(a) * (a - b))
    y = c.signal("y", (a - b) + sf.sin(a))  # the same sin(a) and a - b
    k = c.state("k", 0.0, (-5.0, 5.0))
    c.update(k, (a - b) - k)  # a - b again, inside the update
    c.output("u", x + y)
    plan = c.lower()
    ir = lower(plan)
    ops = [(st.op, tuple(v.name for v in st.args)) for st in ir.statements() if isinstance(st, Let)]
    assert ops.count(("sin", ("a",))) == 1 and ops.count(("sub", ("a", "b"))) == 1
    ref = ReferenceController(plan)
    for v in ([0.3, -0.2], [-1.0, 2.0]):
        assert _run_ir(ir, v, ref.params, list(ref.states))[0] == ref.step(v)[0]
