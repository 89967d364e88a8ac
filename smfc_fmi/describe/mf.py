"""Type-1 membership functions (book eq. 3.6-3.9).

Each class validates its parameters when it is built and lowers to a plan
:class:`~smfc_fmi.plan.MF` holding its class name and arguments as written; the catalogue
(:data:`smfc_fmi.catalog.MF_SHAPES`) turns them into the coefficients of an evaluation kind,
the same constants for every backend (reciprocals are taken once there):

| kind     | coeffs          | value                                                |
|----------|-----------------|------------------------------------------------------|
| trap     | a, d, ka, kd    | max(0, min(1, (x-a) ka, (d-x) kd)), ka=1/(b-a), kd=1/(d-c) |
| lshoulder| b, k            | max(0, min(1, (b-x) k))   (1 left of a, 0 right of b) |
| rshoulder| a, k            | max(0, min(1, (x-a) k))   (0 left of a, 1 right of b) |
| gauss    | m, k            | exp(-(x-m)^2 k), k = 1/(2 sigma^2) or 1/sigma^2      |
| bell     | c, ia, 2b       | 1 / (1 + |(x-c) ia|^(2b)), ia = 1/a                  |
| sigmoid  | a, m            | 1 / (1 + exp(-a (x-m)))                              |
"""

from __future__ import annotations

from dataclasses import dataclass, fields

from ..errors import DescriptionError
from ..plan import MF
from . import checks
from .antecedents import check_param, has_expression
from .expr import Expr, Shaped
from .fuzzy_adaptive import refuse_expression

#: Gaussian scale conventions: "2sigma2" is exp(-d^2/(2 s^2)) (3.7); "sigma2" is exp(-d^2/s^2) (6.203).
GAUSS_SCALES = ("2sigma2", "sigma2")


def finite(field: str, value: object) -> float:
    """An MF parameter: a finite number (a state or other expression is refused, naming the
    later slice of issue 9 that adapts antecedents)."""
    refuse_expression(field, value)
    return checks.finite(field, value)


def positive(field: str, value: object) -> float:
    refuse_expression(field, value)
    return checks.positive(field, value)


def adaptive(field: str, value: object, check: object = checks.finite) -> object:
    """A parameter of an MF kind that may adapt (describe.antecedents.EXPRESSION_MFS): an
    expression of states, parameters and inputs (a spread: one of them), or a number checked
    by ``check``."""
    if isinstance(value, (Expr, Shaped)):
        check_param(field, value, positive=check is checks.positive)
        return value
    return check(field, value)  # type: ignore[operator]


def _lower(mf: object) -> MF:
    """The plan entry: the class name and the arguments as written (the catalogue derives the
    evaluation coefficients from them). An MF with expression parameters has none: its
    system is lowered into expressions (describe.antecedents)."""
    if has_expression(mf):
        raise DescriptionError(f"{type(mf).__name__.lower()}", "expression parameters",
                               "a system with adaptive MF parameters has no plan entry: use it "
                               "in a controller (fs(x, consequents=w), grades, firings, zeta)")
    args = tuple((f.name, v if isinstance(v, str) else float(v))
                 for f in fields(mf) for v in [getattr(mf, f.name)])  # type: ignore[arg-type]
    return MF(type(mf).__name__, args)


class MembershipFunction:
    """Base class of type-1 MFs: ``lower()`` gives the plan's :class:`~smfc_fmi.plan.MF`."""

    def lower(self) -> MF:
        return _lower(self)


def _ordered(name: str, adapts: bool = False, **pts: float) -> list[object]:
    """Parameters in order (``adapts``: expressions allowed, not compared)."""
    vals = [adaptive(f"{name}.{k}", v) if adapts else finite(f"{name}.{k}", v)
            for k, v in pts.items()]
    for (k0, v0), (k1, v1) in zip(list(pts.items()), list(pts.items())[1:]):
        if isinstance(v0, Expr) or isinstance(v1, Expr):
            continue
        if float(v0) > float(v1):
            raise DescriptionError(f"{name}.{k1}", v1, f"must be >= {k0} = {v0!r}")
    return vals


@dataclass(frozen=True)
class Trapezoid(MembershipFunction):
    """Trapezoid a < b <= c < d (eq. 3.9 with its denominators corrected)."""

    a: float
    b: float
    c: float
    d: float

    def __post_init__(self) -> None:
        _ordered("trapezoid", a=self.a, b=self.b, c=self.c, d=self.d)
        if self.a == self.b:
            raise DescriptionError("trapezoid.b", self.b, "must be > a (use LeftShoulder)")
        if self.c == self.d:
            raise DescriptionError("trapezoid.d", self.d, "must be > c (use RightShoulder)")



@dataclass(frozen=True)
class Triangle(MembershipFunction):
    """Triangle a < b < c (trapezoid with b = c)."""

    a: float
    b: float
    c: float

    def __post_init__(self) -> None:
        _ordered("triangle", True, a=self.a, b=self.b, c=self.c)
        if has_expression(self):
            return
        if self.a == self.b:
            raise DescriptionError("triangle.b", self.b, "must be > a (a degenerate triangle)")
        if self.b == self.c:
            raise DescriptionError("triangle.c", self.c, "must be > b (a degenerate triangle)")



@dataclass(frozen=True)
class LeftShoulder(MembershipFunction):
    """1 for x <= a, falling linearly to 0 at b (a < b)."""

    a: float
    b: float

    def __post_init__(self) -> None:
        _ordered("left_shoulder", a=self.a, b=self.b)
        if self.a == self.b:
            raise DescriptionError("left_shoulder.b", self.b, "must be > a")



@dataclass(frozen=True)
class RightShoulder(MembershipFunction):
    """0 for x <= a, rising linearly to 1 at b and staying 1 (a < b)."""

    a: float
    b: float

    def __post_init__(self) -> None:
        _ordered("right_shoulder", a=self.a, b=self.b)
        if self.a == self.b:
            raise DescriptionError("right_shoulder.b", self.b, "must be > a")



@dataclass(frozen=True)
class Gaussian(MembershipFunction):
    """exp(-(x-m)^2/(2 sigma^2)) with scale="2sigma2" (3.7), exp(-(x-m)^2/sigma^2) with "sigma2" (6.203)."""

    mean: float
    sigma: float
    scale: str = "2sigma2"

    def __post_init__(self) -> None:
        adaptive("gaussian.mean", self.mean)
        adaptive("gaussian.sigma", self.sigma, checks.positive)
        if self.scale not in GAUSS_SCALES:
            raise DescriptionError("gaussian.scale", self.scale, f"must be one of {GAUSS_SCALES}")



@dataclass(frozen=True)
class Bell(MembershipFunction):
    """Generalized bell 1/(1 + |(x-c)/a|^(2b)) (3.8), a > 0, b > 0."""

    a: float
    b: float
    c: float

    def __post_init__(self) -> None:
        positive("bell.a", self.a)
        positive("bell.b", self.b)
        finite("bell.c", self.c)



@dataclass(frozen=True)
class Sigmoid(MembershipFunction):
    """1/(1 + exp(-a (x - m))) (3.6), a != 0."""

    a: float
    m: float

    def __post_init__(self) -> None:
        if finite("sigmoid.a", self.a) == 0.0:
            raise DescriptionError("sigmoid.a", self.a, "must be non-zero")
        finite("sigmoid.m", self.m)



# -- interval type-2 membership functions (3.14-3.19, 6.203): each gives [mu_lo(x), mu_hi(x)] --


class IT2MembershipFunction:
    """Base class of interval type-2 MFs; ``lower()`` gives a plan MF like type-1.

    | kind       | coeffs                         | lower / upper                                   |
    |------------|--------------------------------|-------------------------------------------------|
    | it2_gmean  | m1, m2, mid, k                 | upper 1 on [m1, m2], else the nearer Gaussian;  |
    |            |                                | lower the m2-Gaussian left of mid, m1 right     |
    | it2_gsigma | m, k_lo, k_hi                  | exp(-(x-m)^2 k_lo) / exp(-(x-m)^2 k_hi)         |
    | it2_twidth | c, 1/d1, 1/d2                  | max(0, 1 - |x-c|/d) with d1 (lower), d2 (upper) |
    | it2_tcentre| c1, c2, mid, 1/d               | as it2_gmean with triangles of half-width d     |
    | it2_ellip  | c, 1/d, a1, 1/a1, a2, 1/a2     | (1 - |(x-c)/d|^a)^(1/a), a1 upper, a2 lower     |
    """

    def lower(self) -> MF:
        return _lower(self)




def _scale(name: str, scale: str) -> None:
    if scale not in GAUSS_SCALES:
        raise DescriptionError(f"{name}.scale", scale, f"must be one of {GAUSS_SCALES}")


@dataclass(frozen=True)
class IT2GaussianMean(IT2MembershipFunction):
    """Gaussian with uncertain mean m in [m1, m2] and fixed sigma (3.15-3.16, 6.203)."""

    m1: float
    m2: float
    sigma: float
    scale: str = "2sigma2"

    def __post_init__(self) -> None:
        _ordered("it2_gaussian_mean", True, m1=self.m1, m2=self.m2)
        adaptive("it2_gaussian_mean.sigma", self.sigma, checks.positive)
        _scale("it2_gaussian_mean", self.scale)



@dataclass(frozen=True)
class IT2GaussianSigma(IT2MembershipFunction):
    """Gaussian with fixed mean and uncertain spread sigma in [sigma1, sigma2]: lower uses
    sigma1, upper sigma2."""

    mean: float
    sigma1: float
    sigma2: float
    scale: str = "2sigma2"

    def __post_init__(self) -> None:
        finite("it2_gaussian_sigma.mean", self.mean)
        positive("it2_gaussian_sigma.sigma1", self.sigma1)
        positive("it2_gaussian_sigma.sigma2", self.sigma2)
        _ordered("it2_gaussian_sigma", sigma1=self.sigma1, sigma2=self.sigma2)
        _scale("it2_gaussian_sigma", self.scale)



@dataclass(frozen=True)
class IT2TriangleWidth(IT2MembershipFunction):
    """Triangle 1 - |x - c|/d (3.17) with uncertain half-width d in [d1, d2] (lower d1)."""

    c: float
    d1: float
    d2: float

    def __post_init__(self) -> None:
        finite("it2_triangle_width.c", self.c)
        positive("it2_triangle_width.d1", self.d1)
        positive("it2_triangle_width.d2", self.d2)
        _ordered("it2_triangle_width", d1=self.d1, d2=self.d2)



@dataclass(frozen=True)
class IT2TriangleCentre(IT2MembershipFunction):
    """Triangle of half-width d with uncertain centre c in [c1, c2] (3.17)."""

    c1: float
    c2: float
    d: float

    def __post_init__(self) -> None:
        _ordered("it2_triangle_centre", c1=self.c1, c2=self.c2)
        positive("it2_triangle_centre.d", self.d)



@dataclass(frozen=True)
class IT2Elliptic(IT2MembershipFunction):
    """Elliptic MF (3.18): (1 - |(x-c)/d|^a)^(1/a) on |x - c| <= d; upper a1 > 1, lower
    0 < a2 < 1 (a1 = a2 = 1 is the triangle)."""

    c: float
    d: float
    a1: float
    a2: float

    def __post_init__(self) -> None:
        finite("it2_elliptic.c", self.c)
        positive("it2_elliptic.d", self.d)
        if finite("it2_elliptic.a1", self.a1) < 1.0:
            raise DescriptionError("it2_elliptic.a1", self.a1, "must be >= 1")
        a2 = positive("it2_elliptic.a2", self.a2)
        if a2 > 1.0:
            raise DescriptionError("it2_elliptic.a2", self.a2, "must be in (0, 1]")

