"""Derivatives of expressions and the type-1 antecedent tuning law of Section 6.3 (6.117).

:func:`derivative` differentiates an expression with respect to one controller state at
description time (the chain rule over the catalogue's operators; signals are differentiated
through their definitions), so a law that needs dh/dalpha is an ordinary expression that
every backend runs. Piecewise operators take the derivative of the branch they select
(min, max, clip, where, abs: sign(x) dx, sign(0) = 0), comparisons, sign, floor and round
have derivative 0; an operator without a rule (sin, cos, tanh, log, sqrt, pow, atan2, ...)
or a native fuzzy call raises :class:`DescriptionError` naming it.

:func:`antecedent_tuning` declares 6.117's d alpha = gamma theta dh/dalpha s for the MF
parameters alpha of an adaptive type-1 TSK system (describe.antecedents): with y = sum_i
theta_i h_i(x | alpha) the law of each parameter is d alpha = gamma s dy/dalpha (forward
Euler, clipped to the state's bounds). Reading: 6.117 writes theta_fi dh_fi/dalpha_fi for
rule i's own parameters; with normalised firings every h_j depends on every alpha, and the
Taylor term of 6.116 it cancels is sum_j theta_j dh_j/dalpha = dy/dalpha, which is what is
used (the two agree when a parameter enters one h only).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..errors import DescriptionError
from .expr import Const, Expr, ExprLike, Op, Ref, _wrap, sign, where
from .vector import Vec

#: operators whose derivative is 0 wherever it exists (piecewise constant)
_FLAT = ("lt", "le", "gt", "ge", "eq", "ne", "sign", "floor", "round", "quantise")


def _zero(e: Expr) -> bool:
    return isinstance(e, Const) and e.value == 0.0


def _add(a: Expr, b: Expr) -> Expr:
    return b if _zero(a) else (a if _zero(b) else a + b)


def _mul(a: Expr, b: Expr) -> Expr:
    if _zero(a) or _zero(b):
        return Const(0.0)
    if isinstance(a, Const) and a.value == 1.0:
        return b
    return b * a if isinstance(b, Const) else a * b


def derivative(e: ExprLike, wrt: Ref, signals: Mapping[str, Expr] | None = None) -> Expr:
    """d e / d wrt (``wrt`` a state; ``signals`` the definitions of the signals ``e`` reads)."""
    sigs = signals or {}
    memo: dict[int, Expr] = {}

    def d(x: Expr) -> Expr:
        key = id(x)
        if key not in memo:
            memo[key] = _d(x)
        return memo[key]

    def _d(x: Expr) -> Expr:
        if isinstance(x, Const):
            return Const(0.0)
        if isinstance(x, Ref):
            if x.kind == "sig":
                if x.name not in sigs:
                    raise DescriptionError("derivative", x.name, "unknown signal")
                return d(sigs[x.name])
            return Const(1.0 if (x.kind, x.name) == (wrt.kind, wrt.name) else 0.0)
        if not isinstance(x, Op):
            inner = getattr(x, "inner", None)  # an MF parameter (describe.antecedents.MFParam)
            if isinstance(inner, Expr):
                return d(inner)
            raise DescriptionError("derivative", x.text(), "has no derivative (a native fuzzy "
                                   "system: give its MF parameters as states)")
        a = x.args
        k = x.op
        if k in _FLAT:
            return Const(0.0)
        if k in ("add", "sub"):
            db = d(a[1])
            return _add(d(a[0]), -db if k == "sub" and not _zero(db) else db)
        if k == "neg":
            da = d(a[0])
            return da if _zero(da) else -da
        if k == "mul":
            return _add(_mul(d(a[0]), a[1]), _mul(a[0], d(a[1])))
        if k == "div":  # (a' b - a b') / b^2 = a'/b - (a/b) b'/b
            da, db = d(a[0]), d(a[1])
            t1 = Const(0.0) if _zero(da) else da / a[1]
            t2 = Const(0.0) if _zero(db) else (x * db) / a[1]
            return _add(t1, -t2 if not _zero(t2) else t2)
        if k == "exp":
            return _mul(d(a[0]), x)
        if k == "abs":
            return _mul(d(a[0]), sign(a[0]))
        if k == "powi":
            n = a[1].value if isinstance(a[1], Const) else 0.0
            if n == 0.0:
                return Const(0.0)
            base = Const(1.0) if n == 1.0 else (n * a[0] if n == 2.0 else n * a[0] ** int(n - 1))
            return _mul(d(a[0]), base)
        if k in ("min", "max"):
            da, db = d(a[0]), d(a[1])
            if _zero(da) and _zero(db):
                return Const(0.0)
            first = (a[0] <= a[1]) if k == "min" else (a[0] >= a[1])
            return where(first, da, db)
        if k == "where":
            da, db = d(a[1]), d(a[2])
            return Const(0.0) if _zero(da) and _zero(db) else where(a[0], da, db)
        if k == "clip":
            dx = d(a[0])
            return Const(0.0) if _zero(dx) else where((a[0] >= a[1]) * (a[0] <= a[2]), dx, 0.0)
        if k == "sat":
            dx = d(a[0])
            return Const(0.0) if _zero(dx) else where(abs(a[0]) <= 1.0, dx, 0.0)
        raise DescriptionError("derivative", k, "no derivative rule for this operator "
                               "(add, sub, mul, div, neg, exp, abs, powi, min, max, where, clip, "
                               "sat; comparisons, sign, floor, round are flat)")

    return d(_wrap(e, "derivative"))


def antecedent_tuning(c: Any, output: ExprLike, params: Vec | Ref, driver: ExprLike,
                      gamma: float, description: str = "") -> None:
    """d alpha = gamma driver dy/dalpha for every state alpha of ``params`` (6.117 with y the
    adaptive system's output sum theta_i h_i and driver the sliding variable s; see the
    module docstring). Forward Euler, clipped to each state's bounds."""
    items: list[Ref] = []
    for p in (list(params) if isinstance(params, Vec) else [params]):
        if not (isinstance(p, Ref) and p.kind == "state"):
            raise DescriptionError("antecedent_tuning.params", p.text(), "expected states")
        items.append(p)
    if isinstance(gamma, bool) or not isinstance(gamma, (int, float)) or not gamma >= 0.0:
        raise DescriptionError("antecedent_tuning.gamma", gamma, "must be a number >= 0")
    signals = {name: e for name, e, _ in c.signals}
    s = _wrap(driver, "antecedent_tuning.driver")
    for p in items:
        grad = derivative(output, p, signals)
        c.update(p, float(gamma) * (s * grad),
                 description=description or f"d{p.name} = gamma s dy/d{p.name} (6.117)")
