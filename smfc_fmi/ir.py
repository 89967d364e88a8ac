"""The step IR: a plan lowered to one named value per operation, the same for every numeric.

:func:`lower` walks the plan's step in order and gives a :class:`StepIR`:

* ``body``: the signals in plan order, each expression flattened into :class:`Let` operations
  (one catalogue operator each, its result a temporary -- ``t_<signal>_<k>``,
  ``to_<output>_<k>``, ``tn_<state>_<k>``, names that cannot clash -- or, for the last one,
  the signal itself), :class:`Alias` for a signal that only names another value,
  and :class:`FuzzyEval` for one evaluation of a fuzzy system;
* ``outputs``: the value of every output (after the operations that compute it);
* ``updates``: the operations of every next state ``n_<state> = x + T rate`` (forward Euler)
  or ``n_<state> = value`` (assign), evaluated from the old states before any
  :class:`Commit` clips and stores them.

Every value carries its interval from interval arithmetic on the declared ranges (the
catalogue's rules; unbounded where a range is). An operation computed earlier in the step on
the same operands is not computed again (every operation is pure: the same value in every
numeric). Nothing is folded or specialised per numeric: a backend prints each operation in its
own arithmetic (and may fold literal operands).
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

from . import catalog
from .elements import cident
from .plan import REF_KINDS, ExprStep, FuzzyStep, FuzzySystem, Plan, Tree

Interval = tuple[float, float]
UNBOUNDED: Interval = (-math.inf, math.inf)


@dataclass(frozen=True)
class Val:
    """An operand: a constant (``num``), a named quantity (``in``, ``param``, ``state``,
    ``sig``), a temporary (``tmp``) or a next state (``next``)."""

    kind: str
    name: str
    interval: Interval
    value: float | None = None

    @property
    def is_literal(self) -> bool:
        return self.kind == "num"


@dataclass(frozen=True)
class Let:
    """``result = op(args)``: one catalogue operation."""

    result: Val
    op: str
    args: tuple[Val, ...]
    comment: str = ""


@dataclass(frozen=True)
class Alias:
    """``target = source``: a signal that names a constant or another value."""

    result: Val
    source: Val
    comment: str = ""


@dataclass(frozen=True)
class FuzzyOut:
    """One extra output of a fuzzy evaluation: y_l, y_r, or the normalised firing h, h_lo or
    h_hi of rule ``index``."""

    kind: str
    index: int | None
    result: Val
    used: bool


@dataclass(frozen=True)
class FuzzyEval:
    """One evaluation of ``system`` on ``args``; its crisp output is ``result``.
    ``arg_stmts[j]`` are the operations that compute argument j (each argument in turn)."""

    result: Val
    system: FuzzySystem
    args: tuple[Val, ...]
    extras: tuple[FuzzyOut, ...]
    arg_stmts: tuple[tuple[Let | Alias, ...], ...] = ()
    comment: str = ""
    #: run-time consequents (c_lo, c_hi) per rule, computed by ``cons_stmts`` after the
    #: arguments (empty: the system's constant table)
    cons: tuple[tuple[Val, Val], ...] = ()
    cons_stmts: tuple[Let | Alias, ...] = ()

    @property
    def wants(self) -> frozenset[str]:
        return frozenset(e.kind for e in self.extras)


@dataclass(frozen=True)
class Commit:
    """``state = clip(next, lo, hi)`` after every next state is computed."""

    state: Val
    next: Val
    lo: float
    hi: float
    comment: str = ""


Stmt = Let | Alias | FuzzyEval


@dataclass(frozen=True)
class Signal:
    """A signal's statements, its description and whether the step reads it afterwards."""

    name: str
    stmts: tuple[Stmt, ...]
    used: bool
    description: str


@dataclass(frozen=True)
class OutputIR:
    name: str
    stmts: tuple[Let | Alias, ...]
    value: Val


@dataclass(frozen=True)
class StepIR:
    plan: Plan
    signals: tuple[Signal, ...]
    outputs: tuple[OutputIR, ...]
    updates: tuple[Let | Alias, ...]
    commits: tuple[Commit, ...]

    def statements(self) -> Iterator[Stmt]:
        """Every statement in execution order (signals with the operations of a fuzzy
        evaluation's arguments before it, outputs, next states)."""
        for s in self.signals:
            for st in s.stmts:
                if isinstance(st, FuzzyEval):
                    for lets in st.arg_stmts:
                        yield from lets
                    yield from st.cons_stmts
                yield st
        for o in self.outputs:
            yield from o.stmts
        yield from self.updates

    def vals(self) -> Iterator[Val]:
        """Every value the step defines, in execution order."""
        for st in self.statements():
            yield st.result
            if isinstance(st, FuzzyEval):
                yield from (e.result for e in st.extras)


def fuzzy_interval(fs: FuzzySystem, args: tuple[Val, ...],
                   cons: tuple[tuple[Val, Val], ...] = ()) -> Interval:
    """Range of a fuzzy system's crisp output (and of y_l, y_r): the hull of its rule outputs
    (Mamdani: of its output range; run-time consequents: of their intervals) and its no_fire
    value (a weighted average lies between its rule outputs)."""
    nf = fs.no_fire
    if cons:
        return (min(nf, *(lo.interval[0] for lo, _ in cons)),
                max(nf, *(hi.interval[1] for _, hi in cons)))
    if fs.output is not None:  # Mamdani: the output range (every defuzzified sample is in it)
        return min(fs.output.range[0], nf), max(fs.output.range[1], nf)
    if fs.it2:
        return min((*fs.c_lo, nf)), max((*fs.c_hi, nf))
    if not fs.order:
        return min((*fs.consequents, nf)), max((*fs.consequents, nf))
    lo = hi = nf
    for row in fs.consequents:
        r = (row[0], row[0])
        for a, x in zip(row[1:], args):
            r = catalog.OPS["add"].interval(r, catalog.OPS["mul"].interval((a, a), x.interval))
        lo, hi = min(lo, r[0]), max(hi, r[1])
    return lo, hi


def _weight(t: Tree) -> int:
    """Number of operations in a tree."""
    return 0 if t[0] == "num" or t[0] in REF_KINDS else 1 + sum(_weight(a) for a in t[1:])


#: evaluation orders of an operation's operands (see :func:`lower`)
ORDERS = ("source", "heavy_first")


class _Lowering:
    def __init__(self, plan: Plan, order: str) -> None:
        if order not in ORDERS:
            raise ValueError(f"order = {order!r}: expected one of {ORDERS}")
        self.plan = plan
        self.order = order
        #: (operator, operands) -> the value that computed it (common subexpressions)
        self.computed: dict[tuple[str, tuple[tuple[str, str], ...]], Val] = {}
        self.named: dict[tuple[str, str], Val] = {}
        for kind, qs in (("in", plan.inputs), ("param", plan.parameters), ("state", plan.states)):
            for q in qs:
                self.named[(kind, q.name)] = Val(kind, q.name, (q.min, q.max))
        self.systems = {fs.name: fs for fs in plan.fuzzy_systems}
        self.used = plan.uses("sig")

    def flatten(self, t: Tree, owner: str, final: Val | None, out: list[Let | Alias],
                counter: list[int]) -> Val:
        """The value of tree ``t``; operations append to ``out``. The outermost operation
        writes ``final`` when given (else a fresh temporary)."""
        k = t[0]
        if k == "num":
            v = float(t[1])
            val = Val("num", repr(v), (v, v), v)
        elif k in REF_KINDS:
            val = self.named[(k, t[1])]
        else:
            # operands in source order, or the heavier one first (Sethi-Ullman): every operation
            # is pure, so the order changes no value, only what a compiler keeps live at once
            order = list(range(1, len(t)))
            if self.order == "heavy_first":
                order.sort(key=lambda i: -_weight(t[i]))
            done = {i: self.flatten(t[i], owner, None, out, counter) for i in order}
            args = tuple(done[i] for i in range(1, len(t)))
            key = (k, tuple((a.kind, a.name) for a in args))
            same = self.computed.get(key)
            if same is not None:  # computed earlier in the step: the same value, reused
                if final is None:
                    return same
                res = Val(final.kind, final.name, same.interval)
                out.append(Alias(res, same))
                return res
            iv = catalog.OPS[k].interval(*(a.interval for a in args))
            if final is not None:
                res = Val(final.kind, final.name, iv)
            else:
                counter[0] += 1
                res = Val("tmp", f"{owner}_{counter[0]}", iv)  # owner: t_<sig>, to_<out>, ...
            out.append(Let(res, k, args))
            self.computed[key] = res
            return res
        if final is not None:
            res = Val(final.kind, final.name, val.interval)
            out.append(Alias(res, val))
            return res
        return val

    def expr_signal(self, s: ExprStep) -> Signal:
        stmts: list[Let | Alias] = []
        res = self.flatten(s.expr, f"t_{cident(s.target)}", Val("sig", s.target, UNBOUNDED), stmts, [0])
        self.named[("sig", s.target)] = res
        return Signal(s.target, tuple(stmts), s.target in self.used, s.description)

    def fuzzy_signal(self, s: FuzzyStep) -> Signal:
        fs = self.systems[s.system]
        counter = [0]
        arg_stmts: list[list[Let | Alias]] = [[] for _ in s.args]
        args = tuple(self.flatten(a, f"t_{cident(s.target)}", None, arg_stmts[j], counter)
                     for j, a in enumerate(s.args))
        cons_stmts: list[Let | Alias] = []
        owner = f"t_{cident(s.target)}"
        cons = tuple((self.flatten(lo, owner, None, cons_stmts, counter),
                      self.flatten(hi, owner, None, cons_stmts, counter))
                     for lo, hi in s.consequents)
        iv = fuzzy_interval(fs, args, cons)
        res = Val("sig", s.target, iv)
        self.named[("sig", s.target)] = res
        extras = []
        for what, sig in s.extra:
            kind, idx = catalog.check_fuzzy_output(f"step[{s.target}].extra", what, fs.type,
                                                   fs.n_rules)
            ev = Val("sig", sig, iv if kind in ("y_l", "y_r") else (0.0, 1.0))
            self.named[("sig", sig)] = ev
            extras.append(FuzzyOut(kind, idx, ev, sig in self.used))
        ev_stmt = FuzzyEval(res, fs, args, tuple(extras), tuple(tuple(a) for a in arg_stmts),
                            cons=cons, cons_stmts=tuple(cons_stmts))
        return Signal(s.target, (ev_stmt,), s.target in self.used, s.description)


def lower(plan: Plan, order: str = "source") -> StepIR:
    """The step IR of ``plan`` (see the module docstring). ``order`` is the evaluation order of
    the operands of an operation: ``source`` (left to right, as written) or ``heavy_first``
    (the operand with more operations first); a backend picks the one its compiled code
    prefers -- no value depends on it."""
    lw = _Lowering(plan, order)
    signals = tuple(lw.expr_signal(s) if isinstance(s, ExprStep) else lw.fuzzy_signal(s)
                    for s in plan.steps)
    outputs = []
    for o in plan.outputs:
        stmts: list[Let | Alias] = []
        v = lw.flatten(o.expr, f"to_{cident(o.name)}", None, stmts, [0])
        outputs.append(OutputIR(o.name, tuple(stmts), v))
    updates: list[Let | Alias] = []
    commits = []
    states = {q.name: q for q in plan.states}
    T = ("num", float(plan.sample_time))
    for u in plan.updates:
        q = states[u.state]
        law = u.rate if u.method == "assign" else ("add", ("state", u.state), ("mul", T, u.rate))
        nxt = lw.flatten(law, f"tn_{cident(u.state)}", Val("next", u.state, UNBOUNDED), updates, [0])
        commits.append(Commit(lw.named[("state", u.state)], nxt, q.min, q.max, u.description))
    return StepIR(plan, signals, tuple(outputs), tuple(updates), tuple(commits))
