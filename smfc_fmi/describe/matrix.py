"""Small matrices of expressions: matrix parameters, states and signals of a controller.

A :class:`Mat` of shape (n, m) is n rows of m scalar expressions; like a
:class:`~smfc_fmi.describe.vector.Vec` every operation on it is resolved at description time
into scalar expressions of its elements (the plan holds the elements ``P[0,0]`` ...
``P[n-1,m-1]``, row-major, of :mod:`smfc_fmi.elements`). So:

* ``+ - * / **``, unary ``-``, ``abs()``, comparisons and every ``sf.*`` function are
  element-wise with numpy's broadcasting: a scalar applies to every element, a vector of m
  elements to every row (``P * v`` scales column j by v_j), a matrix must have the same shape;
* ``A @ B`` (or :func:`matmul`) is the matrix product, ``A @ v`` the matrix-vector and
  ``v @ A`` the vector-matrix product, each entry a dot product folded left to right;
  ``A.T`` (:func:`transpose`), :func:`outer` (a b^T), :func:`trace` (left to right);
* ``A[i, j]`` is an element, ``A[i]`` or ``A[i, :]`` row i and ``A[:, j]`` column j (vectors),
  slices on both axes a sub-matrix; indices are Python integers;
* ``sf.minimum(A)``, ``sf.maximum(A)`` of one matrix are the extreme element.

Whatever cannot be lowered (unequal shapes, an index out of range, a ragged list of rows)
raises :class:`DescriptionError` naming the field and the shapes.
"""

from __future__ import annotations

import operator
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from ..errors import DescriptionError
from .expr import Expr, Shaped, _wrap
from .vector import Vec, dot

Shape = tuple[int, ...]


def _label(x: object) -> str:
    return x.text() if isinstance(x, (Mat, Vec, Expr)) else repr(x)


def shape_of(x: object) -> Shape:
    """() for a scalar, (n,) for a vector, (n, m) for a matrix."""
    if isinstance(x, Mat):
        return x.shape
    return (len(x),) if isinstance(x, Vec) else ()


def _shapes(args: Sequence[object]) -> str:
    return " and ".join(str(shape_of(a)) if shape_of(a) else "scalar" for a in args)


class Mat(Shaped):
    """A matrix of scalar expressions (see the module docstring). ``name`` is the declared
    array it reads (``P`` for ``c.state("P", ..., shape=(4, 4))``), empty for a computed one."""

    __slots__ = ("rows", "name")
    rank = 2

    def __init__(self, rows: Sequence[Sequence[object]], name: str = "",
                 field: str = "matrix") -> None:
        if isinstance(rows, (Expr, Shaped)) and not isinstance(rows, Vec) or not len(rows):
            raise DescriptionError(field, _label(rows), "a matrix needs at least one row")
        width = {len(r) if isinstance(r, (Vec, list, tuple)) else -1 for r in rows}
        if len(width) != 1 or -1 in width:
            raise DescriptionError(field, _label(rows), "expected rows of equal length (a list "
                                   "of lists or of vectors)")
        self.rows: tuple[Vec, ...] = tuple(Vec(r, field=f"{field}[{i}]")
                                           for i, r in enumerate(rows))
        self.name = name

    # -- shape and indexing -------------------------------------------------------------------
    @property
    def shape(self) -> tuple[int, int]:
        return (len(self.rows), len(self.rows[0]))

    def __len__(self) -> int:
        return len(self.rows)

    def __iter__(self) -> Iterator[Vec]:
        return iter(self.rows)

    def elements(self) -> Iterator[tuple[tuple[int, int], Expr]]:
        """((i, j), element) in row-major order."""
        for i, row in enumerate(self.rows):
            for j, x in enumerate(row):
                yield (i, j), x

    @property
    def label(self) -> str:
        return self.name or f"matrix{self.shape}"

    @property
    def T(self) -> Mat:  # noqa: N802 (numpy's name)
        return transpose(self)

    def __getitem__(self, key: object) -> Any:
        if isinstance(key, tuple) and len(key) != 2:
            raise DescriptionError(f"{self.label}[...]", key, "a matrix takes one or two indices")
        rows, cols = key if isinstance(key, tuple) else (key, slice(None))
        n, m = self.shape
        ri, ci = _pick(self.label, "row", n, rows), _pick(self.label, "column", m, cols)
        if isinstance(ri, int):
            return self.rows[ri].items[ci] if isinstance(ci, int) else \
                Vec([self.rows[ri].items[j] for j in ci])
        if isinstance(ci, int):
            return Vec([self.rows[i].items[ci] for i in ri])
        return Mat([[self.rows[i].items[j] for j in ci] for i in ri])

    # -- element-wise operations --------------------------------------------------------------
    @classmethod
    def apply(cls, fn: Callable[..., Expr], args: tuple[object, ...], field: str) -> Any:
        mats = [a for a in args if isinstance(a, Mat)]
        if field in ("min()", "max()") and len(args) == 1:
            items = [x for _, x in mats[0].elements()]
            acc = items[0]
            for x in items[1:]:
                acc = fn(acc, x)
            return acc
        n, m = mats[0].shape
        for a in args:
            if shape_of(a) not in ((), (m,), (n, m)):
                raise DescriptionError(field, _shapes(args), "element-wise operations need "
                                       f"equal shapes, a vector of {m} (one per column) or a "
                                       "scalar")

        def at(a: object, i: int, j: int) -> object:
            if isinstance(a, Mat):
                return a.rows[i].items[j]
            return a.items[j] if isinstance(a, Vec) else a

        return Mat([[fn(*(at(a, i, j) for a in args)) for j in range(m)] for i in range(n)])

    def _zip(self, o: object, fn: Callable[[Any, Any], Any], sym: str, reflected: bool) -> Mat:
        if not isinstance(o, (Shaped, Expr)):
            _wrap(o, f"operand of {sym}")  # a number (kept: ** 2 is an exact power)
        args = (o, self) if reflected else (self, o)
        return self.apply(fn, args, f"operand of {sym}")

    def __add__(self, o: object) -> Mat:
        return self._zip(o, operator.add, "+", False)

    def __radd__(self, o: object) -> Mat:
        return self._zip(o, operator.add, "+", True)

    def __sub__(self, o: object) -> Mat:
        return self._zip(o, operator.sub, "-", False)

    def __rsub__(self, o: object) -> Mat:
        return self._zip(o, operator.sub, "-", True)

    def __mul__(self, o: object) -> Mat:
        return self._zip(o, operator.mul, "*", False)

    def __rmul__(self, o: object) -> Mat:
        return self._zip(o, operator.mul, "*", True)

    def __truediv__(self, o: object) -> Mat:
        return self._zip(o, operator.truediv, "/", False)

    def __rtruediv__(self, o: object) -> Mat:
        return self._zip(o, operator.truediv, "/", True)

    def __pow__(self, o: object) -> Mat:
        return self._zip(o, operator.pow, "**", False)

    def __lt__(self, o: object) -> Mat:
        return self._zip(o, operator.lt, "<", False)

    def __le__(self, o: object) -> Mat:
        return self._zip(o, operator.le, "<=", False)

    def __gt__(self, o: object) -> Mat:
        return self._zip(o, operator.gt, ">", False)

    def __ge__(self, o: object) -> Mat:
        return self._zip(o, operator.ge, ">=", False)

    __hash__ = object.__hash__

    def __neg__(self) -> Mat:
        return Mat([list(-r) for r in self.rows])

    def __pos__(self) -> Mat:
        return self

    def __abs__(self) -> Mat:
        return Mat([list(abs(r)) for r in self.rows])

    def __matmul__(self, o: object) -> Any:
        return matmul(self, o)

    def __rmatmul__(self, o: object) -> Any:
        return matmul(o, self)

    def __bool__(self) -> bool:
        raise DescriptionError(f"matrix {self.label}", "truth value", "a matrix has no truth "
                               "value at description time; use sf.where(cond, a, b) per element")

    def __float__(self) -> float:
        raise DescriptionError(f"matrix {self.label}", "float()", "the DSL cannot lower this "
                               "operation on a matrix")

    def text(self) -> str:
        """Short readable text (for messages)."""
        return f"matrix{self.shape}[{self.rows[0].text()}{', ...' if len(self) > 1 else ''}]"

    def __repr__(self) -> str:
        return f"Mat({self.label}, {self.shape})"


def _pick(label: str, axis: str, n: int, key: object) -> int | list[int]:
    """A constant index (negative from the end) or the indices a slice selects on one axis."""
    if isinstance(key, slice):
        for part in (key.start, key.stop, key.step):
            if part is not None and (isinstance(part, bool) or not isinstance(part, int)):
                raise DescriptionError(f"{label}[...]", _label(part),
                                       "slice bounds must be constant integers")
        picked = list(range(n))[key]
        if not picked:
            raise DescriptionError(f"{label}[{key.start}:{key.stop}]", "empty",
                                   f"the slice selects no {axis} of {n}")
        return picked
    if isinstance(key, bool) or not isinstance(key, int):
        raise DescriptionError(f"{label}[...]", _label(key), "an index must be a constant "
                               "integer (the DSL has no run-time indexing)")
    if not -n <= key < n:
        raise DescriptionError(f"{label}[{key}]", key, f"{axis} index out of range for {n}")
    return key % n


def _matrix(field: str, a: object) -> Mat:
    if isinstance(a, Mat):
        return a
    if isinstance(a, (list, tuple)) and a and isinstance(a[0], (list, tuple, Vec)):
        return Mat(a, field=field)
    raise DescriptionError(field, _label(a), "expected a matrix (a list of rows or a Mat)")


def matrix(rows: Sequence[Sequence[object]]) -> Mat:
    """A matrix of expressions or numbers given as rows (``sf.matrix([[a, b], [c, d]])``)."""
    return _matrix("matrix()", rows)


def transpose(a: object) -> Mat:
    """A^T (also ``a.T``)."""
    m = _matrix("transpose()", a)
    return Mat([[r.items[j] for r in m.rows] for j in range(m.shape[1])])


def outer(a: object, b: object) -> Mat:
    """The outer product a b^T of two vectors: entry (i, j) is a_i b_j."""
    va = a if isinstance(a, Vec) else Vec(a, field="outer() a") if isinstance(a, (list, tuple)) \
        else None
    vb = b if isinstance(b, Vec) else Vec(b, field="outer() b") if isinstance(b, (list, tuple)) \
        else None
    if va is None or vb is None:
        raise DescriptionError("outer() operands", _shapes((a, b)), "needs two vectors")
    return Mat([[x * y for y in vb] for x in va])


def trace(a: object) -> Expr:
    """The sum of the diagonal of a square matrix, left to right."""
    m = _matrix("trace()", a)
    n, k = m.shape
    if n != k:
        raise DescriptionError("trace()", m.shape, "needs a square matrix")
    acc = m.rows[0].items[0]
    for i in range(1, n):
        acc = acc + m.rows[i].items[i]
    return acc


def matmul(a: object, b: object) -> Any:
    """``a @ b``: matrix-matrix (a Mat), matrix-vector or vector-matrix (a Vec), each entry
    one dot product folded left to right."""
    sa, sb = shape_of(a), shape_of(b)
    if len(sa) == 2 and len(sb) == 2 and sa[1] == sb[0]:
        assert isinstance(a, Mat) and isinstance(b, Mat)
        cols = transpose(b).rows
        return Mat([[dot(r, c) for c in cols] for r in a.rows])
    if len(sa) == 2 and sb == (sa[1],):
        assert isinstance(a, Mat)
        return Vec([dot(r, b) for r in a.rows])
    if len(sb) == 2 and sa == (sb[0],):
        return Vec([dot(a, c) for c in transpose(b).rows])
    raise DescriptionError("operand of @", _shapes((a, b)), "the inner dimensions must agree "
                           "(matrix @ matrix, matrix @ vector, vector @ matrix)")


__all__ = ["Mat", "matmul", "matrix", "outer", "shape_of", "trace", "transpose"]
