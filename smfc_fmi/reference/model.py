"""The reference step function, generated as Python source from the plan and compiled once.

Expressions are evaluated in the plan's order with Python floats (IEEE float64) and the
catalogue's reference operations (the C library's sin/cos/exp through ``math``), so the float64
C backend can agree to the last bits.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from .. import catalog
from ..elements import cident
from ..plan import FLAG_DOMAIN, FLAG_NO_FIRE, FLAG_NONFINITE, REF_KINDS, ExprStep, Plan, Tree
from .fuzzy import system


def _ns_name(op: str) -> str:
    return f"_op_{op}"


def py_expr(t: Tree) -> str:
    """Python source of an expression tree (names are prefixed with v_). Every binary
    operation is parenthesised, as the C backends do; division calls the catalogue's IEEE
    division (Python raises on x/0)."""
    k = t[0]
    if k == "num":
        return repr(float(t[1]))
    if k in REF_KINDS:
        return "v_" + cident(t[1])
    op = catalog.OPS[k]
    if op.domain:  # _dom_<op>(dom, args...): sets dom[0] when argument 0 is outside the domain
        return f"_dom_{k}(dom, {', '.join(py_expr(a) for a in t[1:])})"
    if op.infix is not None and k != "div":
        if op.arity == 1:
            return f"({op.infix}{py_expr(t[1])})"
        return f"({py_expr(t[1])} {op.infix} {py_expr(t[2])})"
    return f"{_ns_name(k)}({', '.join(py_expr(a) for a in t[1:])})"


def py_source(plan: Plan) -> str:
    """Source of ``step(inp, par, st) -> (outputs, flags)``; ``st`` is updated in place."""
    L = ["def step(inp, par, st):"]
    L += [f"    v_{cident(q.name)} = inp[{i}]" for i, q in enumerate(plan.inputs)]
    L += [f"    v_{cident(q.name)} = par[{i}]" for i, q in enumerate(plan.parameters)]
    L += [f"    v_{cident(q.name)} = st[{i}]" for i, q in enumerate(plan.states)]
    L.append("    flags = 0")
    L.append("    dom = [0]")
    for s in plan.steps:
        if isinstance(s, ExprStep):
            L.append(f"    v_{cident(s.target)} = {py_expr(s.expr)}")
        else:
            args = f"({', '.join(py_expr(a) for a in s.args)},)"
            if s.consequents:  # run-time consequents: the lists (c_lo, c_hi) read this step
                args += ", (" + ", ".join(f"[{', '.join(py_expr(p[k]) for p in s.consequents)}]"
                                          for k in (0, 1)) + ")"
            if s.extra:
                L.append(f"    v_{s.target}, nf, ex = _fs[{s.system!r}].full({args})")
                L += [f"    v_{sig} = ex[{what!r}]" for what, sig in s.extra]
            else:
                L.append(f"    v_{s.target}, nf = _fs[{s.system!r}]({args})")
            L.append(f"    if nf: flags |= {FLAG_NO_FIRE}")
    outs = ", ".join(py_expr(o.expr) for o in plan.outputs)
    L.append(f"    out = ({outs},)")
    L.append(f"    if not all(_m.isfinite(y) for y in out): flags |= {FLAG_NONFINITE}")
    T = repr(float(plan.sample_time))
    idx = {q.name: i for i, q in enumerate(plan.states)}
    for u in plan.updates:
        if u.method == "assign":
            L.append(f"    n_{cident(u.state)} = {py_expr(u.rate)}")
        else:
            L.append(f"    n_{cident(u.state)} = v_{cident(u.state)} + {T} * {py_expr(u.rate)}")
    L.append(f"    if dom[0]: flags |= {FLAG_DOMAIN}")
    for u in plan.updates:
        q = plan.states[idx[u.state]]
        n = f"n_{cident(u.state)}"
        L.append(f"    if {n} != {n}: flags |= {FLAG_NONFINITE}")  # a NaN law keeps the state
        L.append(f"    else: st[{idx[u.state]}] = {_ns_name('clip')}({n}, {q.min!r}, {q.max!r})")
    L.append("    return out, flags")
    return "\n".join(L) + "\n"


def _checked(op: catalog.Op) -> Any:
    """``op.ref`` that first tests argument 0 against the op's domain (flag DOMAIN)."""
    valid = catalog.DOMAINS[op.domain][0]

    def run(dom: list[int], *args: float) -> float:
        if not valid(args[0]):
            dom[0] = 1
        return op.ref(*args)

    return run


class ReferenceController:
    """Float64 reference model of a plan: ``step(inputs) -> (outputs, flags)``.

    ``inputs`` follow ``plan.inputs`` order, outputs ``plan.outputs`` order; ``flags``
    is a bit set of :data:`~smfc_fmi.plan.FLAG_NO_FIRE`, :data:`~smfc_fmi.plan.FLAG_NONFINITE`
    and :data:`~smfc_fmi.plan.FLAG_DOMAIN`.
    """

    def __init__(self, plan: Plan) -> None:
        self.plan = plan
        self.source = py_source(plan)
        ns: dict[str, Any] = {_ns_name(k): op.ref for k, op in catalog.OPS.items()}
        ns.update({f"_dom_{k}": _checked(op) for k, op in catalog.OPS.items() if op.domain})
        ns.update(_m=math, _fs={fs.name: system(fs) for fs in plan.fuzzy_systems})
        exec(compile(self.source, f"<reference {plan.name}>", "exec"), ns)  # noqa: S102
        self._step = ns["step"]
        self.params = [p.value for p in plan.parameters]
        self.reset()

    def reset(self) -> None:
        """States back to their initial values (parameters are kept)."""
        self.states = [q.value for q in self.plan.states]

    def set_parameter(self, name: str, value: float) -> None:
        self.params[self.plan.names("parameters").index(name)] = float(value)

    def step(self, inputs: Sequence[float]) -> tuple[tuple[float, ...], int]:
        if len(inputs) != len(self.plan.inputs):
            raise ValueError(f"expected {len(self.plan.inputs)} inputs, got {len(inputs)}")
        return self._step(inputs, self.params, self.states)
