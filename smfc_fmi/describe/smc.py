"""Sliding surfaces and switching terms (book Chapter 2)."""

from __future__ import annotations

from collections.abc import Sequence

from ..errors import DescriptionError
from .checks import finite
from .controller import Controller
from .expr import Expr, ExprLike, _wrap, sat, sign, tanh

#: relative size of an imaginary part left by conjugate roots that still counts as real
_REAL_TOL = 1e-9


def surface_coefficients(poles: Sequence[complex]) -> list[float]:
    """[lambda_0, ..., lambda_{n-2}] of the surface whose characteristic polynomial
    mu^(n-1) + lambda_{n-2} mu^(n-2) + ... + lambda_0 = prod (mu - p_i) has the roots ``poles``
    (2.51-2.54): every root in the open left half-plane, complex roots in conjugate pairs.

    ``(-2, -4, -5)`` gives [40, 38, 11], the s = e''' + 11 e'' + 38 e' + 40 e of Example 2.2;
    ``[-lam] * (n - 1)`` the binomial coefficients of (d/dt + lam)^(n-1).
    """
    if len(poles) < 1:
        raise DescriptionError("surface_coefficients.poles", list(poles), "needs at least one root")
    coef: list[complex] = [1.0 + 0j]  # highest power first
    for i, p in enumerate(poles):
        try:
            root = complex(p)
        except (TypeError, ValueError):
            raise DescriptionError(f"surface_coefficients.poles[{i}]", p, "must be a number") from None
        finite(f"surface_coefficients.poles[{i}].real", root.real)
        finite(f"surface_coefficients.poles[{i}].imag", root.imag)
        if not root.real < 0.0:
            raise DescriptionError(f"surface_coefficients.poles[{i}]", p,
                                   "must have a negative real part (a Hurwitz surface)")
        coef = [a - root * b for a, b in zip([*coef, 0j], [0j, *coef])]
    scale = max(abs(c) for c in coef)
    if any(abs(c.imag) > _REAL_TOL * scale for c in coef):
        raise DescriptionError("surface_coefficients.poles", list(poles),
                               "complex roots must come in conjugate pairs")
    return [c.real for c in reversed(coef[1:])]


def linear_surface(errors: Sequence[ExprLike], lambdas: Sequence[ExprLike] | None = None,
                   poles: Sequence[complex] | None = None) -> Expr:
    """s = e^(n-1) + lambda_{n-2} e^(n-2) + ... + lambda_0 e (2.51, 6.73).

    ``errors`` = [e, de, ..., e^(n-1)]; either ``lambdas`` = [lambda_0, ..., lambda_{n-2}]
    (numbers or expressions) or ``poles``, the n - 1 roots of the surface's characteristic
    polynomial (:func:`surface_coefficients`). Sign convention: the caller's e.
    """
    if (lambdas is None) == (poles is None):
        raise DescriptionError("linear_surface.lambdas/poles", (lambdas, poles),
                               "give exactly one of the coefficients and the roots")
    if poles is not None:
        if len(poles) != len(errors) - 1:
            raise DescriptionError("linear_surface.poles", list(poles),
                                   f"needs len(errors) - 1 = {len(errors) - 1} roots")
        lambdas = surface_coefficients(poles)
    assert lambdas is not None
    if len(errors) < 2 or len(lambdas) != len(errors) - 1:
        raise DescriptionError("linear_surface.lambdas", len(lambdas),
                               f"needs len(errors) - 1 = {len(errors) - 1} coefficients")
    s = _wrap(errors[-1])
    for lam, e in zip(lambdas, errors[:-1]):
        s = s + _wrap(lam) * _wrap(e)
    return s


def integral_surface(c: Controller, name: str, e: ExprLike, de: ExprLike, k1: ExprLike,
                     k2: ExprLike, bounds: tuple[float, float], initial: float = 0.0) -> Expr:
    """s = de + k1 e + k2 integral(e) (2.38-2.39): declares the state ``name`` = integral(e),
    discretised by forward Euler, I_{k+1} = clip(I_k + T e_k, bounds) (the bounds are its
    anti-windup), and returns the surface expression (with I_k, so s is known at sample k)."""
    integral = c.state(name, initial, bounds, description="integral of e (2.38-2.39)")
    c.update(integral, e, description="I' = e, forward Euler, clipped to the bounds (2.39)")
    return _wrap(de) + _wrap(k1) * _wrap(e) + _wrap(k2) * integral


def switching(s: ExprLike, kind: str = "sign", phi: ExprLike | None = None) -> Expr:
    """The switching function of u_r: ``sign`` = sign(s) (2.17, sign(0) = 0), ``sat`` =
    sat(s / phi) (2.37, boundary layer phi) or ``tanh`` = tanh(s / phi) (the smooth sig of 2.7)."""
    if kind == "sign":
        return sign(s)
    if kind in ("sat", "tanh"):
        if phi is None:
            raise DescriptionError("switching.phi", phi, f"the {kind} switching needs a boundary layer phi")
        if not isinstance(phi, Expr) and not float(phi) > 0.0:
            raise DescriptionError("switching.phi", phi, "must be > 0")
        x = _wrap(s) / _wrap(phi)
        return sat(x) if kind == "sat" else tanh(x)
    raise DescriptionError("switching.kind", kind, "must be 'sign', 'sat' or 'tanh'")


__all__ = ["integral_surface", "linear_surface", "surface_coefficients", "switching"]
