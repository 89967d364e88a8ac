"""Fuzzy systems lowered into expressions: grades, firings and outputs of systems whose
membership-function parameters are controller states (adaptive antecedents, issue 9 part 2;
book Section 6.5, 6.203-6.204).

A system with an MF parameter given as an expression (a state, a parameter or an input
element) has no plan entry: its grades, rule firings, normalised firings, the zeta of 6.204
and its output are resolved here, at description time, into element-wise vector expressions
of the existing operators (exp, min/max, where, division, ...). The plan, the step IR and
every backend (reference, C float64/float32, Q formats, FMU, target) see ordinary signals;
the fixed-point formats come from the intervals of the MF parameters, so those must be
bounded (:func:`check_bounds`: a state's bounds, a parameter's or an input's declared range;
a spread's lower bound > 0).

Grades (``x`` the argument, ``k`` = 1/sigma^2 for scale "sigma2" (6.203, the book's
exp(-(x - m)^2 / sigma^2)) or 1/(2 sigma^2) for "2sigma2" (3.7): the catalogue's ``gauss``
and ``it2_gmean`` kinds, ``smfc_fmi.catalog``):

* ``Gaussian(m, sigma)``: exp(-(x - m)^2 k);
* ``IT2GaussianMean(m1, m2, sigma)`` (6.203): upper exp(-d_u^2 k), d_u = max(m1 - x, x - m2,
  0) (1 on [m1, m2], else the nearer Gaussian), lower exp(-d_l^2 k), d_l = max(|x - m1|,
  |x - m2|) (the farther Gaussian: the m2 one left of the mid centre, the m1 one right of
  it). For m1 <= m2 these are the catalogue's it2_gmean grades; they stay ordered (lower <=
  upper) if an adaptation ever crosses m1 and m2;
* ``Triangle(a, b, c)``: max(0, min((x - a) / (b - a), (c - x) / (c - b))), each
  denominator at least EPS_FOOT (feet that meet give a vertical edge, never 0/0);
* a type-1 MF in an IT2 system is the interval (mu, mu).

Firings are the t-norm (``prod`` or ``min``) of the used terms' grades (lower and upper
separately, 6.203); normalised firings h_i = min(f_i r, 1) with r = 1 / sum f where sum f > 0,
else 0 (no rule fires: every h_i is 0); zeta_i = q h_lo_i + (1 - q) h_hi_i (6.204), h_hi_i
when every lower firing is 0 (the BMM reducer's rule). Outputs: type 1 sum_i y_i h_i (y_i a
consequent, a first-order row c0 + a.x or a state), IT2 (``reducer="bmm"``) sum_i theta_i
zeta_i with theta the consequents' midpoints (3.61): equal to the system's native evaluation
with constant MFs (tests/test_fel_it2.py checks this on grids).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ..errors import DescriptionError
from ..plan import Quantity
from .expr import Const, Expr, Ref, Shaped, exp, maximum, minimum, where
from .vector import Vec, dot, sum_

#: MF classes whose parameters may be expressions (and whose grades lower to expressions)
EXPRESSION_MFS = ("Gaussian", "IT2GaussianMean", "Triangle")
#: the least denominator b - a, c - b of a triangle with expression feet
EPS_FOOT = 1e-6
#: reference kinds an MF parameter expression may be (their bounds give the formats)
_PARAM_KINDS = {"state": "state", "param": "parameter", "in": "input"}


@dataclass(frozen=True, eq=False)
class MFParam(Expr):
    """An MF parameter given as an expression: transparent in the plan (its tree is the
    inner one), it tells the controller to check the bounds of what it reads."""

    inner: Expr
    field: str
    positive: bool = False

    @property
    def args(self) -> tuple[Expr, ...]:
        return (self.inner,)

    def tree(self) -> tuple:
        return self.inner.tree()


def param(field: str, value: object, positive: bool = False) -> Expr:
    """An MF parameter as an expression (numbers as constants)."""
    if isinstance(value, Expr):
        return MFParam(value, field, positive)
    return Const(float(value))  # type: ignore[arg-type]


def check_param(field: str, value: object, positive: bool = False) -> None:
    """An MF parameter given as an expression: one scalar that reads only states, parameters
    and inputs (their bounds give its formats: :func:`check_bounds`); a spread (``positive``)
    is one state, parameter or input element, its lower bound > 0."""
    if isinstance(value, Shaped):
        raise DescriptionError(field, value.text(),  # type: ignore[attr-defined]
                               "an MF parameter is one element (w[3]), not a vector")
    assert isinstance(value, Expr)
    kinds = {k for k, _ in value.refs()}
    if positive and not (isinstance(value, Ref) and value.kind in _PARAM_KINDS):
        raise DescriptionError(field, value.text(), "a spread given as an expression must be "
                               "a state, a parameter or an input element (its lower bound > 0)")
    if not kinds or not kinds <= set(_PARAM_KINDS):
        raise DescriptionError(field, value.text(),
                               "an MF parameter expression must read only states, parameters "
                               "and inputs (their bounds give the fixed-point formats)")


def check_bounds(field: str, e: Expr, known: Mapping[str, Quantity]) -> None:
    """Every quantity an MF parameter in ``e`` reads is bounded (a spread bounded below by a
    positive number), so every backend has finite formats."""
    if isinstance(e, MFParam):
        for kind, name in sorted(e.inner.refs()):
            q = known[name]
            what = f"{_PARAM_KINDS[kind]}[{name}].{'bounds' if kind == 'state' else 'range'}"
            if not (abs(q.min) < float("inf") and abs(q.max) < float("inf")):
                raise DescriptionError(what, (q.min, q.max), f"is read by the MF parameter "
                                       f"{e.field}: it needs a finite range (the fixed-point "
                                       "formats come from it)")
            if e.positive and not q.min > 0.0:
                raise DescriptionError(what, (q.min, q.max), f"is the spread {e.field}: its "
                                       "lower end must be > 0")
        return
    for a in getattr(e, "args", ()):
        check_bounds(field, a, known)


def has_expression(mf: object) -> bool:
    """Whether an MF has a parameter given as an expression."""
    return any(isinstance(v, Expr) for v in vars(mf).values())


def neg_k(sigma: Expr, scale: str) -> Expr:
    """-k of exp(-d^2 k): k = 1/sigma^2 ("sigma2", 6.203) or 1/(2 sigma^2) ("2sigma2", 3.7)."""
    c = -1.0 if scale == "sigma2" else -0.5
    if isinstance(sigma, Const):
        return Const(c / (sigma.value * sigma.value))
    return c / (sigma * sigma)


def gauss(d: Expr, nk: Expr) -> Expr:
    """exp(d^2 (-k)): the catalogue's gauss kind at distance d."""
    return exp((d * d) * nk)


def gmean_grades(d1: Expr, d2: Expr, nk: Expr) -> tuple[Expr, Expr]:
    """(lower, upper) grade of an IT2 Gaussian with uncertain mean [m1, m2] from the distances
    d1 = x - m1, d2 = x - m2 (6.203; see the module docstring)."""
    upper = gauss(maximum(maximum(-d1, d2), 0.0), nk)
    lower = gauss(maximum(abs(d1), abs(d2)), nk)
    return lower, upper


def gmean_grades_mid(d: Expr, width: float, nk: Expr) -> tuple[Expr, Expr]:
    """The grades of :func:`gmean_grades` from the distance d = x - c to the mid centre of a
    mean interval [c - width, c + width] of constant width >= 0: then max(|x - m1|, |x - m2|)
    = |d| + width and max(m1 - x, x - m2, 0) = max(|d| - width, 0) (four operations fewer)."""
    a = abs(d)
    return gauss(a + width, nk), gauss(maximum(a - width, 0.0), nk)


def grade(mf: object, x: Expr, field: str) -> Expr:
    """The type-1 grade of ``mf`` at ``x`` as an expression."""
    name = type(mf).__name__
    if name == "Gaussian":
        m = param(f"{field}.mean", mf.mean)  # type: ignore[attr-defined]
        s = param(f"{field}.sigma", mf.sigma, positive=True)  # type: ignore[attr-defined]
        return gauss(x - m, neg_k(s, mf.scale))  # type: ignore[attr-defined]
    if name == "Triangle":
        a, b, c = (param(f"{field}.{p}", getattr(mf, p)) for p in "abc")
        up = (x - a) / maximum(b - a, EPS_FOOT)
        down = (c - x) / maximum(c - b, EPS_FOOT)
        return maximum(minimum(up, down), 0.0)
    raise DescriptionError(field, name, f"grades as expressions support the MF kinds "
                           f"{EXPRESSION_MFS} (a type-1 grade)")


def grade_interval(mf: object, x: Expr, field: str) -> tuple[Expr, Expr]:
    """(lower, upper) grade of ``mf`` at ``x`` (a type-1 MF: the same grade twice)."""
    if type(mf).__name__ != "IT2GaussianMean":
        g = grade(mf, x, field)
        return g, g
    m1 = param(f"{field}.m1", mf.m1)  # type: ignore[attr-defined]
    m2 = param(f"{field}.m2", mf.m2)  # type: ignore[attr-defined]
    nk = neg_k(param(f"{field}.sigma", mf.sigma, positive=True), mf.scale)  # type: ignore[attr-defined]
    return gmean_grades(x - m1, x - m2, nk)


# -- systems ----------------------------------------------------------------------------------
def _terms(fs: Any) -> list[list[tuple[int, int]]]:
    """Per rule, the (input, term) pairs it uses; refuses what the lowering does not do."""
    where_ = f"fuzzy_system[{fs.name}]"
    out: list[list[tuple[int, int]]] = []
    for k, (r, ante) in enumerate(zip(fs.rules, fs._antecedents())):
        if getattr(r, "weight", 1.0) != 1.0 or getattr(r, "op", "and") != "and":
            raise DescriptionError(f"{where_}.rules[{k}]", "weight/or", "a system lowered into "
                                   "expressions takes AND rules of weight 1 only")
        if any(i < -1 for i in ante):
            raise DescriptionError(f"{where_}.rules[{k}].when", "Not", "a system lowered into "
                                   "expressions takes no NOT terms")
        out.append([(j, i) for j, i in enumerate(ante) if i >= 0])
    return out


def _combine(tnorm: str, gs: Sequence[Expr]) -> Expr:
    """The t-norm of the grades (catalog.TNORMS: prod or min), left to right."""
    acc = gs[0]
    for g in gs[1:]:
        acc = acc * g if tnorm == "prod" else minimum(acc, g)
    return acc


@dataclass(frozen=True)
class Lowered:
    """Grades (per input, per term; lower and upper) and raw firings of one call."""

    grades_lo: tuple[Vec, ...]
    grades_hi: tuple[Vec, ...]
    f_lo: Vec
    f_hi: Vec


def lower_call(fs: Any, args: Sequence[Expr], it2: bool) -> Lowered:
    """Grades and raw rule firings of ``fs`` at ``args`` (6.203)."""
    lo: list[Vec] = []
    hi: list[Vec] = []
    for v, x in zip(fs.inputs, args):
        pairs = [grade_interval(mf, x, f"fuzzy_system[{fs.name}].inputs[{v.name}].terms[{lab}]")
                 if it2 else (grade(mf, x, f"fuzzy_system[{fs.name}].inputs[{v.name}]"
                                   f".terms[{lab}]"),) * 2
                 for lab, mf in v.terms.items()]
        lo.append(Vec([p[0] for p in pairs]))
        hi.append(Vec([p[1] for p in pairs]))
    return Lowered(tuple(lo), tuple(hi), rule_firings(fs, lo), rule_firings(fs, hi))


def rule_firings(fs: Any, grades: Sequence[Vec]) -> Vec:
    """The rule firings of ``fs`` from per-input grade vectors (its rule order; the t-norm of
    the used terms' grades, 6.203): grades may be signals declared by the caller."""
    return Vec([_combine(fs.tnorm, [grades[j][i] for j, i in r]) for r in _terms(fs)])


def normalised(f: Vec) -> Vec:
    """h_i = min(f_i r, 1), r = 1 / sum f if sum f > 0 else 0 (every h_i 0 when none fires)."""
    total = sum_(f)
    r = where(total > 0.0, 1.0 / total, 0.0)
    return Vec([minimum(x * r, 1.0) for x in f])


def zeta(f_lo: Vec, f_hi: Vec, q: float) -> Vec:
    """zeta_i of 6.204 from the raw firings: q h_lo_i + (1 - q) h_hi_i, h_hi_i when every
    lower firing is 0, computed as min(f_lo_i a_lo + f_hi_i a_hi, 1) with the two scales
    a_lo = q / sum f_lo (0 when sum f_lo = 0) and a_hi = (1 - q) / sum f_hi (1 / sum f_hi
    when sum f_lo = 0; 0 when nothing fires): two divisions for the whole vector."""
    if q == 0.0:
        return normalised(f_hi)
    s_lo, s_hi = sum_(f_lo), sum_(f_hi)
    lower_fires = s_lo > 0.0
    a_lo = where(lower_fires, q / s_lo, 0.0)
    a_hi = where(s_hi > 0.0, where(lower_fires, 1.0 - q, 1.0) / s_hi, 0.0)
    return Vec([minimum(a * a_lo + b * a_hi, 1.0) for a, b in zip(f_lo, f_hi)])


def grid_zeta(lo: Sequence[Vec], hi: Sequence[Vec], q: float) -> Vec:
    """:func:`zeta` of a full two-input grid with the product t-norm (rule k = i J + j fires
    f_k = g1_i g2_j, 6.203) from the grades alone: sum f = (sum g1)(sum g2), and zeta_k =
    min(A_i lo2_j + B_i hi2_j, 1) with A_i = lo1_i a_lo, B_i = hi1_i a_hi (the scales of
    :func:`zeta`); the same numbers as zeta of the firings up to rounding, with no firing
    computed (the FEL block's cost, describe.fel)."""
    (lo1, lo2), (hi1, hi2) = lo, hi
    s_lo, s_hi = sum_(lo1) * sum_(lo2), sum_(hi1) * sum_(hi2)
    lower_fires = s_lo > 0.0
    a_lo = where(lower_fires, q / s_lo, 0.0)
    a_hi = where(s_hi > 0.0, where(lower_fires, 1.0 - q, 1.0) / s_hi, 0.0)
    left, right = lo1 * a_lo, hi1 * a_hi
    return Vec([minimum(a * b + c * d, 1.0) for a, c in zip(left, right)
                for b, d in zip(lo2, hi2)])


def output(consequents: Sequence[object], weights: Vec) -> Expr:
    """sum_i y_i weights_i (y_i a number, an expression or a first-order row already
    evaluated to an expression)."""
    return dot(Vec(list(consequents)), weights)
