"""The catalogue: every membership-function kind, t-norm, type reducer and expression operator,
written once.

Each entry carries what every layer needs: its arity or coefficients, the float64 reference
evaluation (operation for operation what the C runtime does), the C enumerator or runtime
function it maps to and, for operators, the interval rule that the step IR and the fixed-point
formats use. ``c_runtime/smfc_enums.h`` is generated from :data:`MF_KINDS`, :data:`TNORMS` and
:data:`REDUCERS` (:func:`enums_header`). Adding an operator or an MF kind is one entry here plus
its runtime function (and, for fixed point, its coefficient lowering in
:mod:`smfc_fmi.backends.fixed`).

This module is a leaf: it imports nothing of smfc_fmi but the errors.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from .errors import DescriptionError

Interval = tuple[float, float]
Coeffs = tuple[float, ...]

# -- names ----------------------------------------------------------------------------------
_IDENT = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
#: C keywords and object-like macros of <math.h>/<stdint.h> a generated member must not shadow
C_RESERVED = frozenset(
    "auto break case char const continue default do double else enum extern float for goto if "
    "inline int long register restrict return short signed sizeof static struct switch typedef "
    "union unsigned void volatile while _Bool _Complex _Imaginary "
    "HUGE_VAL HUGE_VALF HUGE_VALL INFINITY NAN FP_INFINITE FP_NAN FP_NORMAL FP_SUBNORMAL FP_ZERO "
    "FP_FAST_FMA FP_FAST_FMAF FP_FAST_FMAL FP_ILOGB0 FP_ILOGBNAN MATH_ERRNO MATH_ERREXCEPT "
    "math_errhandling time".split())  # time: the FMI independent variable


def check_identifier(field: str, name: object) -> str:
    """A name usable as a C identifier in generated code (and as an FMI variable name)."""
    if not isinstance(name, str) or not _IDENT.match(name):
        raise DescriptionError(field, name, "must start with a letter and contain only letters, "
                               "digits and underscores")
    if name in C_RESERVED or name.lower().startswith("smfc_"):
        raise DescriptionError(field, name, "clashes with a C keyword, a C library macro or the "
                               "smfc_ runtime prefix")
    return name


#: discretisations of the state update laws: ``euler`` x_{k+1} = x_k + T rate_k (forward
#: Euler, the book's laws and controllers.md), ``assign`` x_{k+1} = value_k (unit delays,
#: discrete laws such as u(k+1) = u(k) + du(k) of 4.20); both clipped to the state's bounds
DISCRETISATIONS: tuple[str, ...] = ("euler", "assign")


# -- expression operators ---------------------------------------------------------------------
def _sign(x: float) -> float:
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


def _sat(x: float) -> float:
    return 1.0 if x > 1.0 else (-1.0 if x < -1.0 else x)


def _clip(x: float, lo: float, hi: float) -> float:
    return lo if x < lo else (hi if x > hi else x)


def _div(a: float, b: float) -> float:
    """IEEE division: x/0 is +-inf and 0/0 is NaN, as in C (Python raises instead)."""
    try:
        return a / b
    except ZeroDivisionError:
        if a != a or a == 0.0:
            return math.nan
        return math.copysign(math.inf, a) * math.copysign(1.0, b)


def _ieee(fn: Callable[[float], float]) -> Callable[[float], float]:
    """A math function with C's results where Python raises (overflow -> inf, domain -> NaN)."""

    def wrapped(x: float) -> float:
        try:
            return fn(x)
        except OverflowError:
            return math.inf
        except ValueError:
            return math.nan

    wrapped.__name__ = fn.__name__
    return wrapped


def _ieee2(fn: Callable[[float, float], float]) -> Callable[[float, float], float]:
    def wrapped(a: float, b: float) -> float:
        try:
            return fn(a, b)
        except ValueError:
            return math.nan

    wrapped.__name__ = fn.__name__
    return wrapped


_PYCMP: Mapping[str, Callable[[float, float], bool]] = {
    "lt": lambda a, b: a < b, "le": lambda a, b: a <= b, "gt": lambda a, b: a > b,
    "ge": lambda a, b: a >= b, "eq": lambda a, b: a == b, "ne": lambda a, b: a != b}


def _min(a: float, b: float) -> float:
    return a if a < b else b


def _max(a: float, b: float) -> float:
    return a if a > b else b


def _pow(x: float, a: float) -> float:
    """x^a for x >= 0 as C's pow (0^-1 = inf, overflow = inf); NaN for x < 0 (domain)."""
    if not x >= 0.0 or a != a:
        return math.nan
    try:
        return math.pow(x, a)
    except (OverflowError, ValueError):  # overflow, or 0 to a negative power
        return math.inf


def _powi(x: float, n: float) -> float:
    """x^n for an integer 0 <= n <= POWI_MAX by repeated multiplication, left to right (the
    C runtime's order): ((x x) x) ..."""
    r = 1.0 if n == 0 else x
    for _ in range(int(n) - 1):
        r = r * x
    return r


def _spow(x: float, a: float) -> float:
    """|x|^a sign(x), 0 at x = 0: the odd power of terminal surfaces (2.95, 6.120)."""
    if x == 0.0:
        return 0.0
    r = _pow(abs(x), a)
    return -r if x < 0.0 else r


def _log(x: float) -> float:
    """Natural log as C's: log(0) = -inf, NaN below 0."""
    if x > 0.0:
        return math.log(x) if x != math.inf else math.inf
    return -math.inf if x == 0.0 else math.nan


def _floor(x: float) -> float:
    return float(math.floor(x)) if math.isfinite(x) else x


def _round(x: float) -> float:
    """Nearest integer, ties away from zero (C's round): floor(|x|) + (|x| - floor(|x|) >= 1/2)."""
    a = abs(x)
    f = _floor(a)
    r = f + 1.0 if a - f >= 0.5 else f
    return math.copysign(r, x)


def _quantise(x: float, step: float) -> float:
    """step round(x / step): a quantiser of resolution step (encoders, 7.1-7.2)."""
    return step * _round(_div(x, step))


def _pmul(a: float, b: float) -> float:
    """Product for interval bounds: 0 * inf is 0 (the bound of a zero factor)."""
    return 0.0 if a == 0.0 or b == 0.0 else a * b


def _iv_add(a: Interval, b: Interval) -> Interval:
    return a[0] + b[0], a[1] + b[1]


def _iv_sub(a: Interval, b: Interval) -> Interval:
    return a[0] - b[1], a[1] - b[0]


def _iv_mul(a: Interval, b: Interval) -> Interval:
    ps = [_pmul(a[0], b[0]), _pmul(a[0], b[1]), _pmul(a[1], b[0]), _pmul(a[1], b[1])]
    return min(ps), max(ps)


def _iv_div(a: Interval, b: Interval) -> Interval:
    if b[0] <= 0.0 <= b[1]:
        return -math.inf, math.inf
    qs = [a[0] / b[0], a[0] / b[1], a[1] / b[0], a[1] / b[1]]
    return min(qs), max(qs)


def _iv_abs(a: Interval) -> Interval:
    lo = 0.0 if a[0] <= 0.0 <= a[1] else min(abs(a[0]), abs(a[1]))
    return lo, max(abs(a[0]), abs(a[1]))


def _iv_sign(a: Interval) -> Interval:
    return (-1.0 if a[0] < 0 else (0.0 if a[1] >= 0 else -1.0)), (1.0 if a[1] > 0 else 0.0)


#: exp with C's overflow to inf: the reference and (monotone) the bounds of its intervals
_ex = _ieee(math.exp)


def _iv_exp(a: Interval) -> Interval:
    return _ex(a[0]), _ex(a[1])


def _ln(v: float) -> float:
    return math.log(v) if v > 0.0 else -math.inf


def _iv_pow(x: Interval, a: Interval) -> Interval:
    """x^a = exp(a ln x) over x >= 0 (the part of x in the domain): a bilinear exponent, so the
    extremes are at the corners."""
    lo = max(x[0], 0.0)
    if x[1] < 0.0:
        return -math.inf, math.inf  # never in the domain: NaN only
    e = _iv_mul(a, (_ln(lo), _ln(x[1])))
    return _ex(e[0]), _ex(e[1])


def _iv_powi(x: Interval, n: Interval) -> Interval:
    k = int(n[0])
    if k == 0:
        return 1.0, 1.0

    def p(v: float) -> float:
        try:
            return math.pow(v, k)
        except OverflowError:
            return math.copysign(math.inf, v) if k % 2 else math.inf

    if k % 2:
        return p(x[0]), p(x[1])
    m = _iv_abs(x)
    return p(m[0]), p(m[1])


def _iv_spow(x: Interval, a: Interval) -> Interval:
    parts: list[float] = [0.0] if x[0] <= 0.0 <= x[1] else []
    if x[1] > 0.0:
        parts += list(_iv_pow((max(x[0], 0.0), x[1]), a))
    if x[0] < 0.0:
        parts += [-v for v in _iv_pow((max(-x[1], 0.0), -x[0]), a)]
    return min(parts), max(parts)


def _iv_log(a: Interval) -> Interval:
    return _ln(a[0]), _ln(a[1])


def _iv_atan2(y: Interval, x: Interval) -> Interval:
    if x[0] > 0.0:  # atan(y / x), monotone in y / x
        r = _iv_div(y, x)
        return math.atan(r[0]), math.atan(r[1])
    if y[0] > 0.0:
        return 0.0, math.pi
    if y[1] < 0.0:
        return -math.pi, 0.0
    return -math.pi, math.pi


def _iv_hull(a: Interval, b: Interval) -> Interval:
    return min(a[0], b[0]), max(a[1], b[1])


def _iv_quantise(x: Interval, step: Interval) -> Interval:
    if step[0] > 0.0 and step[0] == step[1]:  # a constant step: monotone in x
        return _quantise(x[0], step[0]), _quantise(x[1], step[0])
    if step[0] <= 0.0 <= step[1]:
        return -math.inf, math.inf
    m = 0.5 * max(abs(step[0]), abs(step[1]))  # |quantise(x) - x| <= |step| / 2
    return x[0] - m, x[1] + m


def _iv_clip(x: Interval, lo: Interval, hi: Interval) -> Interval:
    """clip(x, lo, hi) = lo if x < lo, else hi if x > hi, else x (the C and reference order)."""
    if lo[1] <= hi[0]:  # the bounds never cross
        return min(max(x[0], lo[0]), hi[0]), min(max(x[1], lo[1]), hi[1])
    return min(lo[0], hi[0]), max(lo[1], hi[1])


@dataclass(frozen=True)
class Op:
    """An expression operator.

    ``ref`` is the float64 reference evaluation; ``infix`` the C operator of the four arithmetic
    operations (``None`` for a call of the runtime function ``smfc_<c>_f``); ``interval`` maps
    the argument intervals to the result's; ``doc`` cites the book where it has an equation.
    ``domain`` names the check of argument 0 whose failure raises the step flag DOMAIN
    (``pos``: x > 0, ``nonneg``: x >= 0; NaN fails both): every backend and the reference
    test it before the operation. ``int_args`` are the argument positions that must be
    integer literals (printed as C ints). Every operator works on scalars and is elementwise.
    """

    name: str
    arity: int
    ref: Callable[..., float]
    interval: Callable[..., Interval]
    infix: str | None = None
    c: str = ""
    doc: str = ""
    domain: str = ""
    int_args: tuple[int, ...] = ()


#: domain checks of :attr:`Op.domain`: name -> (reference test of a valid argument, meaning)
DOMAINS: Mapping[str, tuple[Callable[[float], bool], str]] = {
    "pos": (lambda x: x > 0.0, "x > 0"),
    "nonneg": (lambda x: x >= 0.0, "x >= 0"),
}
#: the largest integer exponent of ``powi`` (x ** n with an int n lowers to n - 1 products)
POWI_MAX = 16


def _cmp(f: Callable[[float, float], bool]) -> Callable[[float, float], float]:
    return lambda a, b: 1.0 if f(a, b) else 0.0


#: the comparison operators, returning 1 or 0: name -> (Python operator, C operator)
COMPARISONS: Mapping[str, str] = {"lt": "<", "le": "<=", "gt": ">", "ge": ">=", "eq": "==",
                                  "ne": "!="}


OPS: Mapping[str, Op] = {o.name: o for o in (
    Op("add", 2, lambda a, b: a + b, _iv_add, infix="+"),
    Op("sub", 2, lambda a, b: a - b, _iv_sub, infix="-"),
    Op("mul", 2, lambda a, b: a * b, _iv_mul, infix="*"),
    Op("div", 2, _div, _iv_div, infix="/"),
    Op("neg", 1, lambda a: -a, lambda a: (-a[1], -a[0]), infix="-"),
    Op("abs", 1, abs, _iv_abs, c="abs"),
    Op("sign", 1, _sign, _iv_sign, c="sign", doc="sign(x), sign(0) = 0 (2.17)"),
    Op("sat", 1, _sat, lambda a: (max(-1.0, min(a[0], 1.0)), max(-1.0, min(a[1], 1.0))),
       c="sat", doc="sat(x) = clip(x, -1, 1) (2.37)"),
    Op("sin", 1, _ieee(math.sin), lambda a: (-1.0, 1.0), c="sin"),
    Op("cos", 1, _ieee(math.cos), lambda a: (-1.0, 1.0), c="cos"),
    Op("exp", 1, _ex, _iv_exp, c="exp"),
    Op("tanh", 1, math.tanh, lambda a: (math.tanh(a[0]), math.tanh(a[1])), c="tanh"),
    Op("sqrt", 1, _ieee(math.sqrt),
       lambda a: (math.sqrt(max(a[0], 0.0)), math.sqrt(max(a[1], 0.0))), c="sqrt",
       domain="nonneg"),
    Op("log", 1, _log, _iv_log, c="log", doc="natural logarithm", domain="pos"),
    Op("pow", 2, _pow, _iv_pow, c="powr", doc="x^a for x >= 0, a real", domain="nonneg"),
    Op("powi", 2, _powi, _iv_powi, c="powi", int_args=(1,),
       doc=f"x^n, integer 0 <= n <= {POWI_MAX}, by n - 1 exact products"),
    Op("spow", 2, _spow, _iv_spow, c="spow",
       doc="|x|^a sign(x), the terminal surface's e^(q/p) (2.95, 6.120)"),
    Op("atan2", 2, _ieee2(math.atan2), _iv_atan2, c="atan2", doc="atan2(y, x) in [-pi, pi]"),
    Op("floor", 1, _floor, lambda a: (_floor(a[0]), _floor(a[1])), c="floor"),
    Op("round", 1, _round, lambda a: (_round(a[0]), _round(a[1])), c="round",
       doc="nearest integer, ties away from zero"),
    Op("quantise", 2, _quantise, _iv_quantise, c="quantise",
       doc="step round(x / step): quantisation Q = FSR / 2^n (7.1-7.2)"),
    *(Op(name, 2, _cmp(_PYCMP[name]), lambda a, b: (0.0, 1.0), c=name, doc=f"1 if a {op} b else 0")
      for name, op in COMPARISONS.items()),
    Op("where", 3, lambda c, a, b: a if c != 0.0 else b, lambda c, a, b: _iv_hull(a, b),
       c="where", doc="a if cond != 0 else b (both evaluated)"),
    Op("min", 2, _min, lambda a, b: (min(a[0], b[0]), min(a[1], b[1])), c="min"),
    Op("max", 2, _max, lambda a, b: (max(a[0], b[0]), max(a[1], b[1])), c="max"),
    Op("clip", 3, _clip, _iv_clip, c="clip"),
)}


# -- membership functions -----------------------------------------------------------------------
def _clip01(y: float) -> float:
    if y > 1.0:
        y = 1.0
    if y < 0.0:
        y = 0.0
    return y


def _pos(v: float) -> float:
    return v if v > 0.0 else 0.0


def _trap(p: Coeffs, x: float) -> float:
    u = (x - p[0]) * p[2]
    v = (p[1] - x) * p[3]
    return _clip01(u if u < v else v)


def _gauss(p: Coeffs, x: float) -> float:
    d = x - p[0]
    return math.exp(-(d * d) * p[1])  # argument <= 0: never overflows


def _bell(p: Coeffs, x: float) -> float:
    try:  # C gives pow = inf on overflow, so the grade is 1/(1 + inf) = 0
        return 1.0 / (1.0 + math.pow(abs((x - p[0]) * p[1]), p[2]))
    except OverflowError:
        return 0.0


def _sigmoid(p: Coeffs, x: float) -> float:
    try:
        return 1.0 / (1.0 + math.exp(-(p[0] * (x - p[1]))))
    except OverflowError:
        return 0.0


def _it2_gmean(p: Coeffs, x: float) -> Interval:
    m1, m2, mid, k = p
    d_lo = x - m2 if x <= mid else x - m1
    lo = math.exp(-(d_lo * d_lo) * k)
    if x < m1:
        d = x - m1
    elif x > m2:
        d = x - m2
    else:
        return lo, 1.0
    return lo, math.exp(-(d * d) * k)


def _it2_gsigma(p: Coeffs, x: float) -> Interval:
    d = x - p[0]
    dd = d * d
    return math.exp(-dd * p[1]), math.exp(-dd * p[2])


def _it2_twidth(p: Coeffs, x: float) -> Interval:
    a = abs(x - p[0])
    return _pos(1.0 - a * p[1]), _pos(1.0 - a * p[2])


def _it2_tcentre(p: Coeffs, x: float) -> Interval:
    c1, c2, mid, inv_d = p
    lo = _pos(1.0 - abs(x - c2 if x <= mid else x - c1) * inv_d)
    if x < c1:
        return lo, _pos(1.0 - abs(x - c1) * inv_d)
    if x > c2:
        return lo, _pos(1.0 - abs(x - c2) * inv_d)
    return lo, 1.0


def _it2_ellip(p: Coeffs, x: float) -> Interval:
    r = abs(x - p[0]) * p[1]
    if not r < 1.0:
        return 0.0, 0.0
    return math.pow(1.0 - math.pow(r, p[4]), p[5]), math.pow(1.0 - math.pow(r, p[2]), p[3])


@dataclass(frozen=True)
class MFKind:
    """An evaluation kind: ``coeffs`` names its coefficients (c_runtime tables hold them in this
    order), ``grade`` evaluates it (type-1: the grade; IT2: (lower, upper)), ``points`` gives
    the breakpoints a fixed-point input format must represent."""

    name: str
    value: int
    it2: bool
    coeffs: tuple[str, ...]
    grade: Callable[[Coeffs, float], float] | Callable[[Coeffs, float], Interval]
    points: Callable[[Coeffs], list[float]]
    doc: str

    @property
    def enum(self) -> str:
        return f"SMFC_MF_{self.name.upper()}"


MF_KINDS: Mapping[str, MFKind] = {k.name: k for k in (
    MFKind("trap", 0, False, ("a", "d", "ka", "kd"), _trap, lambda c: [c[0], c[1]],
           "trapezoid (and triangle), clip01(min((x-a) ka, (d-x) kd)) (3.9)"),
    MFKind("lshoulder", 1, False, ("b", "k"), lambda p, x: _clip01((p[0] - x) * p[1]),
           lambda c: [c[0], c[0] - 1.0 / c[1]], "left shoulder, clip01((b-x) k)"),
    MFKind("rshoulder", 2, False, ("a", "k"), lambda p, x: _clip01((x - p[0]) * p[1]),
           lambda c: [c[0], c[0] + 1.0 / c[1]], "right shoulder, clip01((x-a) k)"),
    MFKind("gauss", 3, False, ("m", "k"), _gauss, lambda c: [c[0]], "Gaussian, exp(-(x-m)^2 k) (3.7, 6.203)"),
    MFKind("bell", 4, False, ("c", "ia", "2b"), _bell, lambda c: [c[0]],
           "generalised bell, 1 / (1 + |(x-c) ia|^(2b)) (3.8)"),
    MFKind("sigmoid", 5, False, ("a", "m"), _sigmoid, lambda c: [c[1]],
           "sigmoid, 1 / (1 + exp(-a (x-m))) (3.6)"),
    MFKind("it2_gmean", 8, True, ("m1", "m2", "mid", "k"), _it2_gmean, lambda c: [c[0], c[1]],
           "interval type-2 Gaussian with uncertain mean (3.15-3.16)"),
    MFKind("it2_gsigma", 9, True, ("m", "k_lo", "k_hi"), _it2_gsigma, lambda c: [c[0]],
           "interval type-2 Gaussian with uncertain spread"),
    MFKind("it2_twidth", 10, True, ("c", "1/d1", "1/d2"), _it2_twidth,
           lambda c: [c[0] - 1.0 / c[2], c[0] + 1.0 / c[2]],
           "interval type-2 triangle with uncertain width (3.17)"),
    MFKind("it2_tcentre", 11, True, ("c1", "c2", "mid", "1/d"), _it2_tcentre,
           lambda c: [c[0] - 1.0 / c[3], c[1] + 1.0 / c[3]],
           "interval type-2 triangle with uncertain centre (3.17)"),
    MFKind("it2_ellip", 12, True, ("c", "1/d", "a1", "1/a1", "a2", "1/a2"), _it2_ellip,
           lambda c: [c[0] - 1.0 / c[1], c[0] + 1.0 / c[1]], "interval type-2 elliptic (3.18)"),
)}


#: coefficients of a type-1 MF table entry (smfc_mf_f.p) and of an IT2 one (p plus p_ext): the
#: most any kind of each has
T1_COEFFS = max(len(k.coeffs) for k in MF_KINDS.values() if not k.it2)
IT2_COEFFS = max(len(k.coeffs) for k in MF_KINDS.values())


def mf_grade(kind: str, p: Sequence[float], x: float) -> float:
    """Type-1 grade of x (see :data:`MF_KINDS`)."""
    k = MF_KINDS.get(kind)
    if k is None or k.it2:
        raise ValueError(f"unknown type-1 membership function kind {kind!r}")
    return k.grade(tuple(p), x)  # type: ignore[return-value]


def it2_grade(kind: str, p: Sequence[float], x: float) -> Interval:
    """(lower, upper) grade of x; a type-1 kind gives the degenerate interval (mu, mu)."""
    k = MF_KINDS[kind]
    if k.it2:
        return k.grade(tuple(p), x)  # type: ignore[return-value]
    mu = mf_grade(kind, p, x)
    return mu, mu


def _gauss_k(sigma: float, scale: str) -> float:
    s2 = float(sigma) * float(sigma)
    return 1.0 / (2.0 * s2) if scale == "2sigma2" else 1.0 / s2


@dataclass(frozen=True)
class MFShape:
    """A membership function as the user writes it (a describe class) and how its arguments
    become the coefficients of its evaluation kind."""

    name: str
    kind: str
    params: tuple[str, ...]
    to_coeffs: Callable[[Mapping[str, float | str]], Coeffs]

    def coeffs(self, args: Mapping[str, float | str]) -> Coeffs:
        return tuple(float(c) for c in self.to_coeffs(args))


def _f(a: Mapping[str, float | str], k: str) -> float:
    return float(a[k])


MF_SHAPES: Mapping[str, MFShape] = {s.name: s for s in (
    MFShape("Trapezoid", "trap", ("a", "b", "c", "d"),
            lambda a: (_f(a, "a"), _f(a, "d"), 1.0 / (_f(a, "b") - _f(a, "a")),
                       1.0 / (_f(a, "d") - _f(a, "c")))),
    MFShape("Triangle", "trap", ("a", "b", "c"),
            lambda a: (_f(a, "a"), _f(a, "c"), 1.0 / (_f(a, "b") - _f(a, "a")),
                       1.0 / (_f(a, "c") - _f(a, "b")))),
    MFShape("LeftShoulder", "lshoulder", ("a", "b"),
            lambda a: (_f(a, "b"), 1.0 / (_f(a, "b") - _f(a, "a")))),
    MFShape("RightShoulder", "rshoulder", ("a", "b"),
            lambda a: (_f(a, "a"), 1.0 / (_f(a, "b") - _f(a, "a")))),
    MFShape("Gaussian", "gauss", ("mean", "sigma", "scale"),
            lambda a: (_f(a, "mean"), _gauss_k(_f(a, "sigma"), str(a["scale"])))),
    MFShape("Bell", "bell", ("a", "b", "c"),
            lambda a: (_f(a, "c"), 1.0 / _f(a, "a"), 2.0 * _f(a, "b"))),
    MFShape("Sigmoid", "sigmoid", ("a", "m"), lambda a: (_f(a, "a"), _f(a, "m"))),
    MFShape("IT2GaussianMean", "it2_gmean", ("m1", "m2", "sigma", "scale"),
            lambda a: (_f(a, "m1"), _f(a, "m2"), 0.5 * (_f(a, "m1") + _f(a, "m2")),
                       _gauss_k(_f(a, "sigma"), str(a["scale"])))),
    MFShape("IT2GaussianSigma", "it2_gsigma", ("mean", "sigma1", "sigma2", "scale"),
            lambda a: (_f(a, "mean"), _gauss_k(_f(a, "sigma1"), str(a["scale"])),
                       _gauss_k(_f(a, "sigma2"), str(a["scale"])))),
    MFShape("IT2TriangleWidth", "it2_twidth", ("c", "d1", "d2"),
            lambda a: (_f(a, "c"), 1.0 / _f(a, "d1"), 1.0 / _f(a, "d2"))),
    MFShape("IT2TriangleCentre", "it2_tcentre", ("c1", "c2", "d"),
            lambda a: (_f(a, "c1"), _f(a, "c2"), 0.5 * (_f(a, "c1") + _f(a, "c2")),
                       1.0 / _f(a, "d"))),
    MFShape("IT2Elliptic", "it2_ellip", ("c", "d", "a1", "a2"),
            lambda a: (_f(a, "c"), 1.0 / _f(a, "d"), _f(a, "a1"), 1.0 / _f(a, "a1"), _f(a, "a2"),
                       1.0 / _f(a, "a2"))),
)}


# -- t-norms and type reducers ------------------------------------------------------------------
@dataclass(frozen=True)
class Enumerated:
    """A t-norm or a type reducer: its C enumerator and what it computes."""

    name: str
    value: int
    prefix: str
    doc: str

    @property
    def enum(self) -> str:
        return f"{self.prefix}{self.name.upper()}"


TNORMS: Mapping[str, Enumerated] = {t.name: t for t in (
    Enumerated("prod", 0, "SMFC_TNORM_", "product of the antecedent grades"),
    Enumerated("min", 1, "SMFC_TNORM_", "minimum of the antecedent grades"),
)}

@dataclass(frozen=True)
class Method(Enumerated):
    """An inference method of the rule layer (s-norm, Mamdani implication, aggregation,
    defuzzification) with its float64 reference ``ref`` (operation for operation the C
    runtime's, c_runtime/smfc_mam.c)."""

    ref: Callable[..., Any] = _min


def _probor(a: float, b: float) -> float:
    return a + b - a * b


def _prod(a: float, b: float) -> float:
    return a * b


def _sum(a: float, b: float) -> float:
    return a + b


#: s-norms of OR rules (MATLAB OrMethod); AND rules use TNORMS (MATLAB AndMethod)
SNORMS: Mapping[str, Method] = {t.name: t for t in (
    Method("max", 0, "SMFC_SNORM_", "maximum of the antecedent grades", _max),
    Method("probor", 1, "SMFC_SNORM_", "probabilistic or, a + b - a b", _probor),
)}
#: rule connectives: "and" joins the antecedents with the t-norm, "or" with the s-norm
CONNECTIVES: tuple[str, ...] = ("and", "or")

#: Mamdani implication of a rule firing f and an output grade g (MATLAB ImplicationMethod)
IMPLICATIONS: Mapping[str, Method] = {t.name: t for t in (
    Method("min", 0, "SMFC_IMP_", "min(f, g): the output set clipped at the firing", _min),
    Method("prod", 1, "SMFC_IMP_", "f g: the output set scaled by the firing", _prod),
)}
#: aggregation of the implied output sets of the rules (MATLAB AggregationMethod)
AGGREGATIONS: Mapping[str, Method] = {t.name: t for t in (
    Method("max", 0, "SMFC_AGG_", "maximum over the rules", _max),
    Method("sum", 1, "SMFC_AGG_", "sum over the rules", _sum),
    Method("probor", 2, "SMFC_AGG_", "probabilistic or over the rules, a + b - a b", _probor),
)}


def _centroid(mu: Sequence[float]) -> tuple[float, float]:
    num = 0.0
    den = 0.0
    for k, m in enumerate(mu):
        num = num + float(k) * m
        den = den + m
    return num, den


def _bisector(mu: Sequence[float]) -> tuple[float, float]:
    total = 0.0
    for m in mu:
        total = total + m
    acc = 0.0
    for k, m in enumerate(mu):
        acc = acc + m
        if acc >= 0.5 * total:
            return float(k), 1.0
    return float(len(mu) - 1), 1.0


def _maxima(mu: Sequence[float]) -> tuple[float, int, int, float, float]:
    """(max mu, first and last index of the maximum, sum of its indices, their count)."""
    top = mu[0]
    first = last = 0
    ksum = 0.0
    count = 0.0
    for k, m in enumerate(mu):
        if m > top:
            top, first, ksum, count = m, k, 0.0, 0.0
        if m == top:
            last = k
            ksum = ksum + float(k)
            count = count + 1.0
    return top, first, last, ksum, count


DEFUZZ: Mapping[str, Method] = {t.name: t for t in (
    Method("centroid", 0, "SMFC_DEFUZZ_", "sum x_k mu_k / sum mu_k", _centroid),
    Method("bisector", 1, "SMFC_DEFUZZ_", "first x_k where the running sum of mu reaches half "
           "of the total", _bisector),
    Method("mom", 2, "SMFC_DEFUZZ_", "mean of the x_k where mu is maximum",
           lambda mu: _maxima(mu)[3:]),
    Method("som", 3, "SMFC_DEFUZZ_", "smallest x_k where mu is maximum",
           lambda mu: (float(_maxima(mu)[1]), 1.0)),
    Method("lom", 4, "SMFC_DEFUZZ_", "largest x_k where mu is maximum",
           lambda mu: (float(_maxima(mu)[2]), 1.0)),
)}
"""Each defuzzification ``ref(mu)`` of the samples mu_0..mu_{N-1} gives a sample position as
a ratio (num, den) of index sums: the output is x = lo + dx num / den, dx = (hi - lo)/(N - 1)
(one formula for every method and arithmetic)."""

#: most output samples of a Mamdani system (signed/unsigned 16-bit sample indices)
MAX_RESOLUTION = 1001

REDUCERS: Mapping[str, Enumerated] = {r.name: r for r in (
    Enumerated("km", 0, "SMFC_TR_", "Karnik-Mendel (3.26-3.35)"),
    Enumerated("ekm", 1, "SMFC_TR_", "enhanced Karnik-Mendel (3.36-3.42)"),
    Enumerated("iasc", 2, "SMFC_TR_", "iterative algorithm with stop condition (Duran et al. 2008)"),
    Enumerated("eiasc", 3, "SMFC_TR_", "enhanced IASC (Wu and Nie 2011, 3.3.3.11)"),
    Enumerated("sortfree", 4, "SMFC_TR_", "sorting-free centre of sets (3.51-3.60)"),
    Enumerated("nt", 5, "SMFC_TR_", "Nie-Tan closed form (3.77)"),
    Enumerated("bmm", 6, "SMFC_TR_", "Begian-Melek-Mendel closed form with weight q (3.61)"),
    Enumerated("first_order", 7, "SMFC_TR_", "first-order approximation of KM (3.83, 3.89)"),
    Enumerated("wm", 8, "SMFC_TR_", "Wu-Mendel uncertainty bounds, midpoints"),
)}
#: the reducers that sort both ends by the consequents (the order of constant consequents is
#: decided at generation: smfc_tr_reduce_ordered_f / _q)
SORTING_REDUCERS = frozenset({"km", "ekm", "iasc", "eiasc"})
#: the reducers that are exact in fixed point: all give the same raw value there (smfc_tr_q.h), so
#: with constant consequents a fixed-point sortfree runs the ordered EIASC (smfc_tr_reduce_ordered_q)
FIXED_EXACT_REDUCERS = SORTING_REDUCERS | {"sortfree"}
#: the reducers a float32 step runs on the consequent orders (sortfree as the ordered EIASC,
#: smfc_tr_reduce_ordered_f): float32 is not the reference bit for bit (float64 is), both give
#: the exact KM end points to float32 rounding, and without an FPU the ordered EIASC costs a
#: fraction of the sortfree sweeps (issue 12)
FLOAT32_ORDERED_REDUCERS = SORTING_REDUCERS | {"sortfree"}


#: return codes of the type reducers (c_runtime/smfc_tr.h, smfc_tr_q.h)
TR_RESULTS: tuple[tuple[str, int, str], ...] = (
    ("OK", 0, "normal result"),
    ("NO_FIRE", 1, "every upper firing is 0: the no_fire values"),
    ("INVALID", -1, "invalid inputs or method: the no_fire values"),
)
#: status flags returned by every generated step (bit values)
FLAGS: tuple[tuple[str, int, str], ...] = (
    ("NO_FIRE", 1, "a fuzzy system had no firing rule and gave its no_fire value"),
    ("NONFINITE", 2, "an output was NaN or infinite (fixed point: saturated, or a "
                    "non-finite input at the double boundary)"),
    ("DOMAIN", 4, "an operation's argument was outside its domain (log, sqrt, pow)"),
)
#: buffer limits of one fuzzy system in the C runtime (the grade buffers' size), checked at
#: render time (codegen/render.py)
LIMITS: tuple[tuple[str, int, str], ...] = (
    ("INPUTS", 4, "inputs of one fuzzy system"),
    ("MFS_PER_INPUT", 16, "membership functions of one input (<= 127: signed char indices)"),
)
MAX_INPUTS = LIMITS[0][1]
MAX_MFS_PER_INPUT = LIMITS[1][1]
FLAG_NO_FIRE = FLAGS[0][1]
FLAG_NONFINITE = FLAGS[1][1]
FLAG_DOMAIN = FLAGS[2][1]


# -- outputs of a fuzzy evaluation ----------------------------------------------------------------
_FUZZY_OUT = re.compile(r"^(y_l|y_r|h|h_lo|h_hi)(\d*)$")
#: system types of a plan (plan.FuzzySystem.type) and the extra outputs each gives
SYSTEM_TYPES: Mapping[str, tuple[str, ...]] = {
    "t1_wavg": ("h",), "it2": ("y_l", "y_r", "h_lo", "h_hi"), "mamdani": (),
    "it2_mamdani": ("y_l", "y_r")}


def check_fuzzy_output(field: str, what: str, system_type: str,
                       n_rules: int) -> tuple[str, int | None]:
    """(kind, rule index) of an extra output of a fuzzy step: y_l, y_r (IT2 kinds), h<i>
    (type-1 TSK normalised firing), h_lo<i>, h_hi<i> (IT2 TSK normalised lower/upper
    firings, 6.204); :data:`SYSTEM_TYPES` says which system type gives which."""
    m = _FUZZY_OUT.match(what)
    if m is None:
        raise DescriptionError(field, what, "unknown output of a fuzzy system")
    kind, idx = m.group(1), m.group(2)
    if kind.startswith("h") and not (idx and int(idx) < n_rules):
        raise DescriptionError(field, what, f"rule index out of range [0, {n_rules - 1}]")
    if kind in ("y_l", "y_r") and idx:
        raise DescriptionError(field, what, "unknown output of a fuzzy system")
    if kind not in SYSTEM_TYPES[system_type]:
        raise DescriptionError(field, what, "not an output of this kind of fuzzy system")
    return kind, (int(idx) if idx else None)


# -- the generated enums header --------------------------------------------------------------------
def enums_header() -> str:
    """Text of ``c_runtime/smfc_enums.h`` (tests/test_catalog.py checks the shipped file)."""
    def block(ctype: str, what: str, items: Sequence[tuple[str, int, str]]) -> list[str]:
        width = max(len(f"{e} = {v},") for e, v, _ in items)
        out = [f"/* {what} */", "typedef enum {"]
        for i, (e, v, doc) in enumerate(items):
            text = f"{e} = {v}" + ("," if i + 1 < len(items) else "")
            out.append(f"    {text.ljust(width)} /* {doc} */")
        return out + [f"}} {ctype};", ""]

    def defines(prefix: str, what: str, items: Sequence[tuple[str, int, str]], fmt: str) -> list[str]:
        texts = [f"#define {prefix}{n} {fmt.format(v) if v >= 0 else f'({v})'}" for n, v, _ in items]
        width = max(len(t) for t in texts)
        return [f"/* {what} */"] + [f"{t.ljust(width)} /* {d} */"
                                    for t, (_, _, d) in zip(texts, items)] + [""]

    lines = [
        "/*",
        " * smfc_enums.h -- the enumerations shared by the float (_f) and the fixed-point (_q) runtime:",
        " * membership function kinds, t-norms, type-reduction methods, the reducer return codes, the",
        " * step flags and the buffer limits of one fuzzy system.",
        " *",
        " * Generated from smfc_fmi/catalog.py (enums_header); do not edit. The code generator prints",
        " * the enumerator NAMES, never their values.",
        " */",
        "#ifndef SMFC_ENUMS_H", "#define SMFC_ENUMS_H", "",
        "#ifdef __cplusplus", 'extern "C" {', "#endif", ""]
    lines += block("smfc_mf_kind", "membership function kinds (coefficients: smfc_fmi/catalog.py MF_KINDS)",
                   [(k.enum, k.value, k.doc) for k in MF_KINDS.values()])
    lines += block("smfc_tnorm", "t-norms of a rule's antecedent grades",
                   [(t.enum, t.value, t.doc) for t in TNORMS.values()])
    for ctype, what, table in (
            ("smfc_snorm", "s-norms of OR rules", SNORMS),
            ("smfc_implication", "Mamdani implication of a firing and an output grade", IMPLICATIONS),
            ("smfc_aggregation", "Mamdani aggregation of the implied output sets", AGGREGATIONS),
            ("smfc_defuzz", "Mamdani defuzzification of the sampled output set", DEFUZZ)):
        lines += block(ctype, what, [(t.enum, t.value, t.doc) for t in table.values()])
    lines += block("smfc_tr_method", "interval type-2 type-reduction methods (smfc_tr.h, smfc_tr_q.h)",
                   [(r.enum, r.value, r.doc) for r in REDUCERS.values()])
    lines += defines("SMFC_TR_", "return codes of the type reducers", TR_RESULTS,
                     "{}")
    lines += defines("SMFC_FLAG_", "status flags returned by every <name>_step", FLAGS, "{}u")
    lines += defines("SMFC_MAX_", "buffer limits of one fuzzy system", LIMITS, "{}")
    lines += ["#ifdef __cplusplus", "}", "#endif", "", "#endif /* SMFC_ENUMS_H */", ""]
    return "\n".join(lines)
