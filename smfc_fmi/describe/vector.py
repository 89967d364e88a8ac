"""Vectors of expressions: array inputs, parameters, states and signals of a controller.

A :class:`Vec` is a fixed-size tuple of scalar expressions; every operation on it is resolved
at description time into scalar expressions of its elements (the plan, the step IR and every
backend see only scalars: the elements ``w[0]`` ... of :mod:`smfc_fmi.elements`). So:

* ``+ - * / **``, unary ``-``, ``abs()`` and ``< <= > >= == !=`` are element-wise, a scalar
  (number or expression) is broadcast; every ``sf.*`` function maps over its vector arguments
  (``sf.exp(v)``, ``sf.where(v > 0, v, 0)``, ``sf.clip(v, lo, hi)``);
* ``v[2]`` is element 2 (an expression; negative indices count from the end), ``v[1:3]`` a
  vector; indices are Python integers (there is no run-time indexing);
* reductions fold left to right: :func:`sum_`, :func:`dot` (also ``a @ b``), :func:`norm`
  (1, 2, inf), ``sf.minimum(v)`` and ``sf.maximum(v)`` of one vector; :func:`matvec` is the
  product of a small matrix (rows of numbers or expressions) and a vector.

Whatever cannot be lowered (unequal lengths, an index out of range or not a constant, a
reduction of a scalar, ``%``, ``if v:``) raises :class:`DescriptionError` naming the field
and the value.
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from ..errors import DescriptionError
from .expr import Expr, Shaped, _shaped, _wrap, maximum, sqrt

#: the orders of :func:`norm`
NORM_ORDS = (1, 2, math.inf)


def _scalar(x: object, field: str) -> Expr:
    if isinstance(x, Shaped):
        raise DescriptionError(field, _label(x), "expected a scalar here, got a vector")
    return _wrap(x, field)


def _label(x: object) -> str:
    return x.text() if isinstance(x, (Vec, Expr)) else repr(x)


class Vec(Shaped):
    """A vector of scalar expressions (see the module docstring). ``name`` is the declared
    array it reads (``w`` for ``c.state("w", shape=(25,), ...)``), empty for a computed one."""

    __slots__ = ("items", "name")

    def __init__(self, items: Sequence[object], name: str = "", field: str = "vector") -> None:
        if not len(items):
            raise DescriptionError(field, list(items), "a vector needs at least one element")
        self.items: tuple[Expr, ...] = tuple(_scalar(x, f"{field}[{i}]")
                                             for i, x in enumerate(items))
        self.name = name

    # -- shape and indexing -------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.items)

    def __iter__(self) -> Iterator[Expr]:
        return iter(self.items)

    @property
    def label(self) -> str:
        return self.name or f"vector({len(self)})"

    def __getitem__(self, i: object) -> Any:
        if isinstance(i, slice):
            for part in (i.start, i.stop, i.step):
                if part is not None and (isinstance(part, bool) or not isinstance(part, int)):
                    raise DescriptionError(f"{self.label}[...]", _label(part),
                                           "slice bounds must be constant integers")
            items = self.items[i]
            if not items:
                raise DescriptionError(f"{self.label}[{i.start}:{i.stop}]", "empty",
                                       f"the slice selects no element of {len(self)}")
            return Vec(items)
        if isinstance(i, bool) or not isinstance(i, int):
            raise DescriptionError(f"{self.label}[...]", _label(i), "an index must be a "
                                   "constant integer (the DSL has no run-time indexing)")
        if not -len(self) <= i < len(self):
            raise DescriptionError(f"{self.label}[{i}]", i,
                                   f"index out of range for {len(self)} elements")
        return self.items[i]

    # -- element-wise operations --------------------------------------------------------------
    @classmethod
    def apply(cls, fn: Callable[..., Expr], args: tuple[object, ...], field: str) -> Any:
        vecs = [a for a in args if isinstance(a, Vec)]
        if field in ("min()", "max()") and len(args) == 1:
            return _fold(fn, vecs[0].items)
        n = len(vecs[0])
        for v in vecs:
            if len(v) != n:
                raise DescriptionError(field, _shapes(args),
                                       "element-wise operations need equal lengths (or a scalar)")
        return Vec([fn(*(a.items[i] if isinstance(a, Vec) else a for a in args))
                    for i in range(n)])

    def _zip(self, o: object, fn: Callable[[Any, Any], Any], sym: str, reflected: bool) -> Any:
        if not isinstance(o, (Shaped, Expr)):
            _wrap(o, f"operand of {sym}")  # a number (kept: ** 2 is an exact power)
        args = (o, self) if reflected else (self, o)
        kind = _shaped(args)  # a matrix operand broadcasts this vector over its rows
        assert kind is not None
        return kind.apply(fn, args, f"operand of {sym}")

    def __add__(self, o: object) -> Vec:
        return self._zip(o, operator.add, "+", False)

    def __radd__(self, o: object) -> Vec:
        return self._zip(o, operator.add, "+", True)

    def __sub__(self, o: object) -> Vec:
        return self._zip(o, operator.sub, "-", False)

    def __rsub__(self, o: object) -> Vec:
        return self._zip(o, operator.sub, "-", True)

    def __mul__(self, o: object) -> Vec:
        return self._zip(o, operator.mul, "*", False)

    def __rmul__(self, o: object) -> Vec:
        return self._zip(o, operator.mul, "*", True)

    def __truediv__(self, o: object) -> Vec:
        return self._zip(o, operator.truediv, "/", False)

    def __rtruediv__(self, o: object) -> Vec:
        return self._zip(o, operator.truediv, "/", True)

    def __pow__(self, o: object) -> Vec:
        return self._zip(o, operator.pow, "**", False)

    def __rpow__(self, o: object) -> Vec:
        return self._zip(o, operator.pow, "**", True)

    def __lt__(self, o: object) -> Vec:
        return self._zip(o, operator.lt, "<", False)

    def __le__(self, o: object) -> Vec:
        return self._zip(o, operator.le, "<=", False)

    def __gt__(self, o: object) -> Vec:
        return self._zip(o, operator.gt, ">", False)

    def __ge__(self, o: object) -> Vec:
        return self._zip(o, operator.ge, ">=", False)

    def __eq__(self, o: object) -> Vec:  # type: ignore[override]
        return self._zip(o, operator.eq, "==", False)

    def __ne__(self, o: object) -> Vec:  # type: ignore[override]
        return self._zip(o, operator.ne, "!=", False)

    __hash__ = object.__hash__

    def __neg__(self) -> Vec:
        return Vec([-x for x in self.items])

    def __pos__(self) -> Vec:
        return self

    def __abs__(self) -> Vec:
        return Vec([abs(x) for x in self.items])

    def __matmul__(self, o: object) -> Any:
        return NotImplemented if isinstance(o, Shaped) and o.rank > 1 else dot(self, o)

    def __rmatmul__(self, o: object) -> Any:
        return NotImplemented if isinstance(o, Shaped) and o.rank > 1 else dot(o, self)

    def __bool__(self) -> bool:
        raise DescriptionError(f"vector {self.label}", "truth value", "a vector has no truth "
                               "value at description time; use sf.where(cond, a, b) per element")

    def _unlowerable(self, what: str) -> Any:
        raise DescriptionError(f"vector {self.label}", what, "the DSL cannot lower this "
                               "operation on a vector (element-wise: + - * / ** abs, "
                               "comparisons, sf.*; reductions: sf.sum_, sf.dot, sf.norm, "
                               "sf.minimum, sf.maximum)")

    def __float__(self) -> float:
        return self._unlowerable("float()")

    def __index__(self) -> int:
        return self._unlowerable("index")

    def __mod__(self, o: object) -> Any:
        return self._unlowerable("%")

    def __floordiv__(self, o: object) -> Any:
        return self._unlowerable("//")

    def text(self) -> str:
        """Short readable text (for messages)."""
        inner = ", ".join(x.text() for x in self.items[:4])
        return f"[{inner}{', ...' if len(self) > 4 else ''}]"

    def __repr__(self) -> str:
        return f"Vec({self.label}, {len(self)})"


def _shapes(args: Sequence[object]) -> str:
    return " and ".join(f"({len(a)},)" if isinstance(a, Vec) else "scalar" for a in args)


def _fold(fn: Callable[[Expr, Expr], Expr], items: Sequence[Expr]) -> Expr:
    acc = items[0]
    for x in items[1:]:
        acc = fn(acc, x)
    return acc


def _vector(field: str, v: object) -> Vec:
    if isinstance(v, Vec):
        return v
    if isinstance(v, (list, tuple)):
        return Vec(v, field=field)
    raise DescriptionError(field, _label(v), "expected a vector (a reduction of a scalar is "
                           "the scalar itself)")


def vector(items: Sequence[object]) -> Vec:
    """A vector of expressions or numbers (``sf.vector([e, de, 1.0])``)."""
    return _vector("vector()", items)


def sum_(v: object) -> Expr:
    """Sum of the elements, left to right: ((v0 + v1) + v2) + ..."""
    vec = _vector("sum_()", v)
    return _fold(operator.add, vec.items)


def dot(a: object, b: object) -> Expr:
    """Sum of a_i b_i, left to right (also ``a @ b``)."""
    va, vb = _vector("dot() a", a), _vector("dot() b", b)
    if len(va) != len(vb):
        raise DescriptionError("dot() operands", _shapes((va, vb)), "needs equal lengths")
    return sum_(va * vb)


def norm(v: object, ord: float = 2) -> Expr:  # noqa: A002 (numpy's name)
    """The 1-norm sum |v_i|, the 2-norm sqrt(sum v_i^2) or the inf-norm max |v_i|."""
    vec = _vector("norm()", v)
    if ord not in NORM_ORDS or isinstance(ord, bool):
        raise DescriptionError("norm().ord", ord, f"must be one of {NORM_ORDS}")
    if ord == 1:
        return sum_(abs(vec))
    if ord == 2:
        return sqrt(sum_(vec ** 2))
    return _fold(maximum, abs(vec).items)


def matvec(rows: Sequence[Sequence[object]], x: object) -> Vec:
    """A x for a small matrix given as rows (numbers or expressions): one dot per row."""
    vx = _vector("matvec() x", x)
    if isinstance(rows, Vec) or not isinstance(rows, (list, tuple)) or not rows:
        raise DescriptionError("matvec() rows", _label(rows), "expected a list of rows")
    return Vec([dot(_vector(f"matvec() rows[{i}]", r), vx) for i, r in enumerate(rows)])
