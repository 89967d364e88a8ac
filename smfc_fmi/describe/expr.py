"""Expressions for control laws and nominal-model terms.

An expression is an immutable tree built with Python operators and the functions below. The
plan serialises it as nested lists; the reference model evaluates it in float64 and the C
renderer prints it with the target's numeric type. Node kinds:

``("num", v)``, ``("in", name)``, ``("param", name)``, ``("state", name)``, ``("sig", name)``,
``("fuzzy", system_name, (args...), what)`` and ``(op, args...)`` for the operators of
:data:`smfc_fmi.catalog.OPS`.

Python operators: ``+ - * /``, unary ``-``, ``abs()``, ``**`` (an int exponent 0..16 is
exact repeated multiplication, a negative one its reciprocal, any other exponent ``pow``),
``< <= > >= == !=`` (1 or 0, see :func:`where`), ``round()``, ``math.floor()``. Whatever
else Python tries (``%``, ``//``, ``&``, ``if expr:``, ``float(expr)``, ``math.sin(expr)``)
raises :class:`DescriptionError` naming the expression and the operation; an operation that
returns an expression (``%``, ...) is reported by the controller call that receives it, with
its field. Vectors of expressions are :mod:`smfc_fmi.describe.vector` (``Shaped`` here: the
operators and functions of this module defer to it element-wise).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Union

from .. import catalog
from ..errors import DescriptionError

#: operator name -> arity (the catalogue defines every operator once)
OPS: dict[str, int] = {name: op.arity for name, op in catalog.OPS.items()}

ExprLike = Union["Expr", int, float]  # noqa: UP007 (a forward reference)


def _wrap(x: object, field: str = "expression") -> Expr:
    if isinstance(x, Expr):
        return x
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise DescriptionError(field, x, "expected an expression or a number")
    if not math.isfinite(float(x)):
        raise DescriptionError(field, x, "constants must be finite")
    return Const(float(x))


class Shaped:
    """A vector (:class:`smfc_fmi.describe.vector.Vec`) or a matrix
    (:class:`smfc_fmi.describe.matrix.Mat`) of expressions: the operators of
    :class:`Expr` defer to it (``2 * v``, ``s * v``), the ``sf.*`` functions map over it."""

    __slots__ = ()
    #: 1 for vectors, 2 for matrices: an operation on both is resolved by the higher rank
    rank = 1

    @classmethod
    def apply(cls, fn: Callable[..., Expr], args: tuple[object, ...], field: str) -> Any:
        """``fn`` element by element over ``args`` (vectors and scalars, broadcast)."""
        raise NotImplementedError


def _shaped(args: tuple[object, ...]) -> type[Shaped] | None:
    """The array type (of the highest rank) among ``args``, None if all are scalars."""
    return max((type(a) for a in args if isinstance(a, Shaped)), key=lambda t: t.rank,
               default=None)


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

    def __abs__(self) -> Expr:
        return Op("abs", (self,))

    def __pow__(self, o: object) -> Expr:
        return power(self, o)  # type: ignore[arg-type]

    def __rpow__(self, o: object) -> Expr:
        return Op("pow", (_operand(o, "**"), self))

    def __lt__(self, o: object) -> Expr:
        return Op("lt", (self, _operand(o, "<")))

    def __le__(self, o: object) -> Expr:
        return Op("le", (self, _operand(o, "<=")))

    def __gt__(self, o: object) -> Expr:
        return Op("gt", (self, _operand(o, ">")))

    def __ge__(self, o: object) -> Expr:
        return Op("ge", (self, _operand(o, ">=")))

    def __eq__(self, o: object) -> Expr:  # type: ignore[override]
        return Op("eq", (self, _operand(o, "==")))

    def __ne__(self, o: object) -> Expr:  # type: ignore[override]
        return Op("ne", (self, _operand(o, "!=")))

    __hash__ = object.__hash__  # identity: == builds an expression

    def __round__(self, ndigits: int | None = None) -> Expr:
        if ndigits is not None:
            return Unlowerable(f"round(..., {ndigits!r})", (self,))
        return Op("round", (self,))

    def __floor__(self) -> Expr:
        return Op("floor", (self,))

    def __bool__(self) -> bool:
        raise DescriptionError(f"expression {self.text()}", "truth value",
                               "an expression has no truth value at description time (if, and, "
                               "or, not, chained comparisons); use sf.where(cond, a, b), "
                               "sf.minimum/maximum/clip or sign")

    def _no_number(self, what: str) -> Any:
        raise DescriptionError(f"expression {self.text()}", what, "an expression is not a "
                               "number at description time (math.sin(x)? use sf.sin(x); "
                               "every math function has its sf. counterpart: sf.exp, sf.log, "
                               "sf.sqrt, sf.atan2, sf.pow, ...)")

    def __float__(self) -> float:
        return self._no_number("float()")

    def __int__(self) -> int:
        return self._no_number("int()")

    def __index__(self) -> int:
        return self._no_number("index")

    def __complex__(self) -> complex:
        return self._no_number("complex()")

    def __invert__(self) -> Expr:
        return Unlowerable("~", (self,))

    def __trunc__(self) -> Expr:
        return Unlowerable("math.trunc", (self,))

    def __ceil__(self) -> Expr:
        return Unlowerable("math.ceil (use -sf.floor(-x))", (self,))

    def text(self) -> str:
        """Short readable text of the expression (for messages)."""
        return _text(self.tree())

    def __repr__(self) -> str:
        return f"Expr({self.tree()!r})"


def _unlowerable(sym: str, reflected: bool = False) -> Any:
    def op(self: Expr, o: object) -> Expr:
        return Unlowerable(sym, (o, self) if reflected else (self, o))

    return op


def _defer(method: Callable[[Expr, object], Expr]) -> Callable[[Expr, object], Any]:
    def op(self: Expr, o: object) -> Any:
        return NotImplemented if isinstance(o, Shaped) else method(self, o)

    op.__name__ = method.__name__
    return op


#: a vector operand: Python calls the vector's reflected operator (element-wise)
for _n in ("add", "sub", "mul", "truediv", "pow", "lt", "le", "gt", "ge", "eq", "ne"):
    setattr(Expr, f"__{_n}__", _defer(getattr(Expr, f"__{_n}__")))


#: Python operators the DSL cannot lower: they build an Unlowerable (reported with its field)
_UNLOWERABLE = {"mod": "%", "floordiv": "//", "matmul": "@", "and": "&", "or": "|", "xor": "^",
                "lshift": "<<", "rshift": ">>", "divmod": "divmod"}
for _n, _sym in _UNLOWERABLE.items():
    setattr(Expr, f"__{_n}__", _unlowerable(_sym))
    setattr(Expr, f"__r{_n}__", _unlowerable(_sym, reflected=True))


def _operand(o: object, sym: str) -> Expr:
    if isinstance(o, Expr) or (isinstance(o, (int, float)) and not isinstance(o, bool)):
        return _wrap(o, f"operand of {sym}")
    raise DescriptionError(f"operand of {sym}", o, "expected an expression or a number")


def _text(t: tuple) -> str:
    k = t[0]
    if k == "num":
        return repr(t[1])
    if k in ("in", "param", "state", "sig"):
        return str(t[1])
    if k == "fuzzy":
        return f"{t[1]}({', '.join(_text(a) for a in t[2])}).{t[3]}"
    op = catalog.OPS.get(k)
    if op is not None and op.infix is not None and op.arity == 2:
        return f"({_text(t[1])} {op.infix} {_text(t[2])})"
    return f"{k}({', '.join(_text(a) for a in t[1:])})"


def _collect(t: tuple, out: set[tuple[str, str]]) -> None:
    kind = t[0]
    if kind in ("in", "param", "state", "sig"):
        out.add((kind, t[1]))
    elif kind == "unlowerable":
        out.add(("unlowerable", t[1]))
    elif kind == "fuzzy":
        out.add(("fuzzy", t[1]))
        for a in (*t[2], *(e for pair in (t[4] if len(t) > 4 else ()) for e in pair)):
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
    #: consequents read at run time (c_lo, c_hi) per rule (IT2; describe.fuzzy_adaptive)
    consequents: tuple[tuple[Expr, Expr], ...] = ()

    @property
    def operands(self) -> tuple[Expr, ...]:
        """The arguments, then the run-time consequents."""
        return (*self.args, *(e for pair in self.consequents for e in pair))

    def tree(self) -> tuple:
        t = ("fuzzy", self.system.name, tuple(a.tree() for a in self.args), self.what)
        if self.consequents:
            return (*t, tuple(tuple(e.tree() for e in pair) for pair in self.consequents))
        return t


@dataclass(frozen=True, eq=False)
class Unlowerable(Expr):
    """The result of a Python operation the DSL cannot lower (``%``, ``//``, ...): accepted by
    Python, refused with its field by the controller call that receives it."""

    operation: str
    operands: tuple[object, ...]

    def tree(self) -> tuple:
        return ("unlowerable", self.operation, self.text())

    def text(self) -> str:
        parts = [o.text() if isinstance(o, Expr) else repr(o) for o in self.operands]
        if len(parts) == 2:
            return f"({parts[0]} {self.operation} {parts[1]})"
        return f"{self.operation}({', '.join(parts)})"


def find_unlowerable(e: Expr) -> Unlowerable | None:
    """The first operation in ``e`` the DSL cannot lower, if any."""
    if isinstance(e, Unlowerable):
        return e
    for a in e.operands if isinstance(e, FuzzyCall) else getattr(e, "args", ()):
        bad = find_unlowerable(a)
        if bad is not None:
            return bad
    return None


def power(x: ExprLike, a: ExprLike) -> Expr:
    """x ** a: an int exponent 0..POWI_MAX is exact repeated multiplication (``powi``), a
    negative int one the reciprocal 1 / x ** -a, any other exponent ``pow`` (x >= 0)."""
    vec = _shaped((x, a))
    if vec is not None:
        return vec.apply(power, (x, a), "pow()")
    base = _wrap(x, "pow()")
    if isinstance(a, Expr):
        return Op("pow", (base, a))
    if isinstance(a, bool) or not isinstance(a, (int, float)):
        raise DescriptionError("operand of **", a, "expected an expression or a number")
    if float(a).is_integer() and abs(a) <= catalog.POWI_MAX:
        n = int(a)
        p = Op("powi", (base, Const(float(abs(n)))))
        return p if n >= 0 else Op("div", (Const(1.0), p))
    return Op("pow", (base, _wrap(a, "pow()")))


def spow(x: ExprLike, a: ExprLike) -> Expr:
    """|x|^a sign(x) (0 at x = 0): the odd power e^(q/p) of terminal sliding surfaces."""
    vec = _shaped((x, a))
    if vec is not None:
        return vec.apply(spow, (x, a), "spow()")
    return Op("spow", (_wrap(x, "spow()"), _wrap(a, "spow()")))


def _f(op: str):
    def fn(*xs: ExprLike) -> Expr:
        vec = _shaped(xs)
        if vec is not None:  # element-wise over vectors (min/max of one vector: its extreme)
            return vec.apply(fn, xs, f"{op}()")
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
log = _f("log")  # natural log; x <= 0 raises the DOMAIN flag
atan2 = _f("atan2")  # atan2(y, x)
floor = _f("floor")
round_ = _f("round")  # ties away from zero
quantise = _f("quantise")  # quantise(x, step) = step round(x / step)
where = _f("where")  # where(cond, a, b) = a if cond != 0 else b; both are evaluated
lt, le, gt, ge, eq, ne = (_f(n) for n in ("lt", "le", "gt", "ge", "eq", "ne"))


def pow(x: ExprLike, a: ExprLike) -> Expr:  # noqa: A001 (the DSL's name)
    """x^a as ``x ** a`` (see :func:`power`)."""
    return power(x, a)
