"""Sliding surfaces and switching terms (book Chapter 2)."""

from __future__ import annotations

import math
from collections.abc import Sequence

from ..errors import DescriptionError
from .checks import finite, positive
from .controller import Controller
from .expr import Expr, ExprLike, _wrap, abs_, atan2, clip, exp, sat, sign, tanh, where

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


#: the decays w(t) of a time-varying surface: w(0) = 1, w -> 0 (2.88-2.89, or exponential)
DECAYS = ("atan", "exp")


def _decay(decay: str, t: Expr, tau: float) -> Expr:
    if decay == "atan":  # (2/pi)(pi/2 - atan(t / tau)) = atan2(tau, t) / (pi/2) for t >= 0 (2.88)
        return atan2(tau, t) / (0.5 * math.pi)
    return exp(t * (-1.0 / tau))


def time_varying_surface(c: Controller, name: str, e: ExprLike, de: ExprLike, lam: float, *,
                         kind: str = "intercept", decay: str = "exp", tau: float = 1.0,
                         horizon: float | None = None, s_bounds: tuple[float, float],
                         lam_bounds: tuple[float, float] | None = None,
                         e_min: float = 1e-3) -> Expr:
    """A second-order sliding surface that starts on the system's state, s(0) = 0, so there is
    no reaching phase (Section 2.6), with w(t) = exp(-t / tau) (``decay="exp"``) or the
    (2/pi)(pi/2 - atan(t / tau)) of 2.88 (``"atan"``), w(0) = 1 and w -> 0:

    * ``kind="intercept"`` (2.86-2.87): s = de + lam e - alpha(t), alpha(t) = alpha_0 w(t),
      alpha_0 = de(0) + lam e(0);
    * ``kind="slope"`` (2.85): s = de + lambda(t) e, lambda(t) = lam + (lambda_0 - lam) w(t),
      lambda_0 = clip(-de(0) / e(0), lam_bounds); when |e(0)| < ``e_min`` lambda_0 = lam (the
      ratio is not defined, s(0) = de(0)), and a clipped lambda_0 leaves s(0) != 0.

    The value at the first step (k = 0, 0 the sample the controller starts at, or is reset to)
    is held in the state ``<name>_0`` (an ``assign`` law: held once t > 0); the time since
    then in ``<name>_t`` (forward Euler of t' = 1, clipped to [0, ``horizon``]; default 30 tau
    for exp, 1000 tau for atan, whose w decays as 2 tau / (pi t)). From t = horizon on, w = 0
    (the surface is the constant one: a jump of alpha_0 w(horizon), at most 1e-13 alpha_0 for
    exp, 6.4e-4 alpha_0 for atan with the defaults). ``s_bounds`` bound de + lam e (the
    intercept alpha_0); ``lam_bounds`` bound lambda_0 (``kind="slope"``). Sign convention: the
    caller's e."""
    if kind not in ("intercept", "slope"):
        raise DescriptionError("time_varying_surface.kind", kind, "must be 'intercept' or 'slope'")
    if decay not in DECAYS:
        raise DescriptionError("time_varying_surface.decay", decay, f"must be one of {DECAYS}")
    lam_f = positive("time_varying_surface.lam", lam)
    tau_f = positive("time_varying_surface.tau", tau)
    t_max = positive("time_varying_surface.horizon",
                     horizon if horizon is not None else (30.0 if decay == "exp" else 1000.0) * tau_f)
    if not t_max > c.sample_time:
        raise DescriptionError("time_varying_surface.horizon", horizon,
                               f"must exceed the sample time {c.sample_time}")
    ev, dev = _wrap(e), _wrap(de)
    t = c.state(f"{name}_t", 0.0, (0.0, t_max), description=f"{name}: time since the first step")
    c.update(t, 1.0, description="t' = 1, forward Euler, held at the horizon")
    started = t > 0.0
    w = c.signal(f"{name}_w", where(t >= t_max, 0.0, _decay(decay, t, tau_f)),
                 f"{name}: w(t), 1 at the first step, 0 from the horizon on ({decay}, 2.88-2.89)")
    if kind == "intercept":
        a0 = c.state(f"{name}_0", 0.0, s_bounds, description=f"{name}: alpha_0 = de(0) + lam e(0) (2.87)")
        a_now = c.signal(f"{name}_alpha0", where(started, a0, dev + lam_f * ev),
                         "alpha_0, taken at the first step (2.87)")
        c.update(a0, a_now, method="assign", description="alpha_0 held after the first step")
        return dev + lam_f * ev - a_now * w
    if lam_bounds is None:
        raise DescriptionError("time_varying_surface.lam_bounds", lam_bounds,
                               "kind='slope' needs bounds for lambda_0 = -de(0) / e(0)")
    lo, hi = (finite("time_varying_surface.lam_bounds", b) for b in lam_bounds)
    if not lo <= lam_f <= hi:
        raise DescriptionError("time_varying_surface.lam_bounds", lam_bounds,
                               f"must contain lam = {lam_f}")
    e_eps = positive("time_varying_surface.e_min", e_min)
    l0 = c.state(f"{name}_0", lam_f, (lo, hi), description=f"{name}: lambda_0 = -de(0) / e(0) (2.85)")
    ratio = where(abs_(ev) < e_eps, lam_f, clip(-dev / where(abs_(ev) < e_eps, 1.0, ev), lo, hi))
    l_now = c.signal(f"{name}_lambda0", where(started, l0, ratio),
                     "lambda_0, taken at the first step (2.85)")
    c.update(l0, l_now, method="assign", description="lambda_0 held after the first step")
    lam_t = c.signal(f"{name}_lambda", lam_f + (l_now - lam_f) * w, f"{name}: lambda(t) (2.85)")
    return dev + lam_t * ev


__all__ = ["integral_surface", "linear_surface", "surface_coefficients", "switching",
           "time_varying_surface"]
