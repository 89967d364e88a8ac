"""Expressions for control laws and nominal-model terms.

An expression is an immutable tree built with Python operators and the functions below. The
plan serialises it as nested lists; the reference model evaluates it in float64 and the C
renderer prints it with the target's numeric type. Node kinds:

``("num", v)``, ``("in", name)``, ``("param", name)``, ``("state", name)``, ``("sig", name)``,
``("fuzzy", system_name, (args...), what)`` and ``(op, args...)`` for the operators of
:data:`smfc_fmi.catalog.OPS`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Union

from .. import catalog
from ..errors import DescriptionError

#: operator name -> arity (the catalogue defines every operator once)
OPS: dict[str, int] = {name: op.arity for name, op in catalog.OPS.items()}

ExprLike = Union["Expr", int, float]  # noqa: UP007 (a forward reference)


def _wrap(x: ExprLike, field: str = "expression") -> Expr:
    if isinstance(x, Expr):
        return x
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise DescriptionError(field, x, "expected an expression or a number")
    if not math.isfinite(float(x)):
        raise DescriptionError(field, x, "constants must be finite")
    return Const(float(x))


class Expr:
    """Base of all expression nodes; supports + - * / and unary minus."""

    __slots__ = ()

    def tree(self) -> tuple:
        raise NotImplementedError

    def refs(self) -> set[tuple[str, str]]:
        """All (kind, name) references in this expression."""
        out: set[tuple[str, str]] = set()
        _collect(self.tree(), out)
        return out

    def __add__(self, o: ExprLike) -> Expr:
        return Op("add", (self, _wrap(o)))

    def __radd__(self, o: ExprLike) -> Expr:
        return Op("add", (_wrap(o), self))

    def __sub__(self, o: ExprLike) -> Expr:
        return Op("sub", (self, _wrap(o)))

    def __rsub__(self, o: ExprLike) -> Expr:
        return Op("sub", (_wrap(o), self))

    def __mul__(self, o: ExprLike) -> Expr:
        return Op("mul", (self, _wrap(o)))

    def __rmul__(self, o: ExprLike) -> Expr:
        return Op("mul", (_wrap(o), self))

    def __truediv__(self, o: ExprLike) -> Expr:
        return Op("div", (self, _wrap(o)))

    def __rtruediv__(self, o: ExprLike) -> Expr:
        return Op("div", (_wrap(o), self))

    def __neg__(self) -> Expr:
        return Op("neg", (self,))

    def __pos__(self) -> Expr:
        return self

    def __bool__(self) -> bool:
        raise TypeError("an expression has no truth value; use min/max/clip/sign")

    def __repr__(self) -> str:
        return f"Expr({self.tree()!r})"


def _collect(t: tuple, out: set[tuple[str, str]]) -> None:
    kind = t[0]
    if kind in ("in", "param", "state", "sig"):
        out.add((kind, t[1]))
    elif kind == "fuzzy":
        out.add(("fuzzy", t[1]))
        for a in t[2]:
            _collect(a, out)
    elif kind != "num":
        for a in t[1:]:
            _collect(a, out)


@dataclass(frozen=True, eq=False)
class Const(Expr):
    value: float

    def tree(self) -> tuple:
        return ("num", self.value)


@dataclass(frozen=True, eq=False)
class Ref(Expr):
    """A named quantity of the controller: kind is in, param, state or sig."""

    kind: str
    name: str

    def tree(self) -> tuple:
        return (self.kind, self.name)


@dataclass(frozen=True, eq=False)
class Op(Expr):
    op: str
    args: tuple[Expr, ...]

    def __post_init__(self) -> None:
        if OPS.get(self.op) != len(self.args):
            raise DescriptionError("expression.op", self.op, "unknown operator or wrong arity")

    def tree(self) -> tuple:
        return (self.op, *(a.tree() for a in self.args))


@dataclass(frozen=True, eq=False)
class FuzzyCall(Expr):
    """One output of a fuzzy system (see describe.fuzzy) evaluated on argument expressions.

    ``what`` is ``"y"`` (the crisp output), ``"y_l"``/``"y_r"`` (the type-reduced interval of an
    interval type-2 system), ``"h<i>"`` (normalised firing of rule i, type-1) or
    ``"h_lo<i>"``/``"h_hi<i>"`` (normalised lower/upper firing of rule i, type-2, 6.204).
    """

    system: Any  # FuzzySystem or IT2FuzzySystem (describe.fuzzy imports this module)
    args: tuple[Expr, ...]
    what: str = "y"

    def tree(self) -> tuple:
        return ("fuzzy", self.system.name, tuple(a.tree() for a in self.args), self.what)


def _f(op: str):
    def fn(*xs: ExprLike) -> Expr:
        return Op(op, tuple(_wrap(x, f"{op}()") for x in xs))

    fn.__name__ = op
    return fn


sin = _f("sin")
cos = _f("cos")
exp = _f("exp")
tanh = _f("tanh")
sqrt = _f("sqrt")
abs_ = _f("abs")
sign = _f("sign")  # sign(0) = 0 (book 2.17)
sat = _f("sat")  # clip(x, -1, 1) (book 2.37)
minimum = _f("min")
maximum = _f("max")
clip = _f("clip")  # clip(x, lo, hi)
