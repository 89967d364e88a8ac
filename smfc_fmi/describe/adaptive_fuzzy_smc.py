"""The adaptive-law library of Chapter 6 (Lyapunov approach): adaptive fuzzy estimators and the
sliding-mode controllers built on them, each a function that declares states, signals and laws
in a :class:`Controller` (no backend code: the plan, step IR and every backend see ordinary
expressions).

Conventions, shared by every block here:

* e = x - r (measured minus reference) and s = e^(n-1) + lambda_{n-2} e^(n-2) + ... (6.26,
  6.73); ``v`` = r^(n) - sum lambda_i e^(i), the part of -s' that does not depend on the plant
  (for s = de + lambda e: v = r'' - lambda de);
* every law is discretised by forward Euler at the controller's sample time T and clipped to
  its state's bounds, theta_{k+1} = clip(theta_k + T rate_k, lo, hi): the clip is the
  Euclidean projection of the Euler step onto the box, so the bounds are the projection the
  book asks for (theta_g >= theta_g0 > 0 of 7.39, K1 >= 0 of 6.101) and keep a long run,
  a disturbance or bad data from driving a parameter to overflow;
* a fuzzy estimate is y = sum_i theta_i h_i over the normalised firings h of a type-1 system
  (6.28-6.29, 6.122), or, with a pair (h_lo, h_hi) of an interval type-2 system,
  y = 0.5 sum h_lo_i theta_lo_i + 0.5 sum h_hi_i theta_hi_i (6.164) with separate lower and
  upper consequents; when every lower firing is 0 (the far tails) the lower half is undefined
  and y = sum h_hi_i theta_hi_i, the BMM reducer's rule (describe/fuzzy_adaptive.py);
* the robust modifications of 6.3 are options of every consequent law: ``sigma`` adds
  -sigma gamma theta (6.173), ``eps`` adds -eps gamma |s| theta (6.175).

Signs: the book's laws are written for its own error conventions, which differ between
sections; here each law has the sign that makes its Lyapunov function decrease with e = x - r
(the indirect laws of 6.58-6.59 and 6.128 as printed, the direct ones of 6.89 and 6.170 with
theta' = -gamma s h: 6.85 and 6.167 have u - u* = +/- sum h theta~, see each function).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from ..errors import DescriptionError
from .checks import interval, nonnegative, positive
from .controller import Controller
from .expr import Expr, ExprLike, Ref, _wrap, abs_, clip, maximum, pow, sat, sign, spow, where
from .vector import Vec, dot, sum_

Firings = Vec | tuple[Vec, Vec]


@dataclass(frozen=True)
class Estimate:
    """An adaptive fuzzy estimate: its signal, its consequent states and the firings used."""

    value: Ref
    theta: Vec | tuple[Vec, Vec]
    firings: Firings


@dataclass(frozen=True)
class AdaptiveSMC:
    """The control signal of an adaptive fuzzy SMC, the estimates it declared and its sliding
    variable."""

    u: Ref
    estimates: dict[str, Estimate]
    s: Expr


def _gain(field: str, v: ExprLike) -> Expr:
    if not isinstance(v, Expr):
        nonnegative(field, v)
    return _wrap(v, field)


def _is_zero(v: ExprLike) -> bool:
    return not isinstance(v, Expr) and float(v) == 0.0


def _pair_of_firings(field: str, firings: object) -> tuple[Vec, ...]:
    """(h,) of a type-1 system or (h_lo, h_hi) of an IT2 system, checked."""
    if isinstance(firings, Vec):
        return (firings,)
    if isinstance(firings, (tuple, list)) and len(firings) == 2 and all(
            isinstance(h, Vec) for h in firings):
        if len(firings[0]) != len(firings[1]):
            raise DescriptionError(field, f"({len(firings[0])},) and ({len(firings[1])},)",
                                   "lower and upper firings need one element per rule each")
        return (firings[0], firings[1])
    raise DescriptionError(field, getattr(firings, "text", lambda: repr(firings))(),
                           "expected the firing vector of a type-1 system (fs.firings(x)) or "
                           "the pair (fs2.firings_lo(x), fs2.firings_hi(x)) of an IT2 system")


def consequent_rate(theta: Vec, firings: Vec, driver: ExprLike, gamma: ExprLike,
                    s: ExprLike = 0.0, sigma: ExprLike = 0.0, eps: ExprLike = 0.0) -> Vec:
    """theta_i' = gamma h_i driver - sigma gamma theta_i - eps gamma |s| theta_i (6.12/6.58
    with the sigma- and epsilon-modifications 6.173 and 6.175; a literal 0 term is left out)."""
    g = _wrap(gamma)
    rate = g * _wrap(driver) * firings
    if not _is_zero(sigma):
        rate = rate - _wrap(sigma) * g * theta
    if not _is_zero(eps):
        rate = rate - _wrap(eps) * g * abs_(s) * theta
    return rate


def declare_estimate(c: Controller, name: str, firings: Firings,
                     initial: float | Sequence[float], bounds: tuple[Any, Any],
                     description: str = "") -> Estimate:
    """The consequent states and the signal ``name`` of an adaptive fuzzy estimate, without
    its laws (:func:`adapt_estimate` adds them; a law may read signals declared in between,
    as theta_g' = gamma2 h_g s u reads u). See :func:`fuzzy_estimate`."""
    hs = _pair_of_firings(f"fuzzy_estimate[{name}].firings", firings)
    sides = [""] if len(hs) == 1 else ["_lo", "_hi"]
    base = state_name(name)
    thetas = [c.state(f"{base}{side}", initial, bounds, shape=(len(h),),
                      description=description or f"consequents of {name}{side} (6.28, 6.164)")
              for side, h in zip(sides, hs)]
    if len(hs) == 1:
        value: Expr = dot(thetas[0], hs[0])
        what = f"{name} = sum_i theta_i h_i (6.28)"
    else:
        lo, hi = dot(thetas[0], hs[0]), dot(thetas[1], hs[1])
        value = where(sum_(hs[0]) > 0.5, 0.5 * lo + 0.5 * hi, hi)
        what = f"{name} = 0.5 sum h_lo theta_lo + 0.5 sum h_hi theta_hi (6.164)"
    theta: Vec | tuple[Vec, Vec] = thetas[0] if len(thetas) == 1 else (thetas[0], thetas[1])
    return Estimate(c.signal(name, value, what), theta,
                    hs[0] if len(hs) == 1 else (hs[0], hs[1]))


def state_name(name: str) -> str:
    """The consequent state of estimate ``name``: theta_f for f_hat, theta_p for p_hat, ...
    (theta_<name> without a trailing _hat; IT2: with _lo and _hi)."""
    return f"theta_{name.removesuffix('_hat')}"


def adapt_estimate(c: Controller, est: Estimate, driver: ExprLike,
                   gamma: ExprLike | Sequence[ExprLike], *, s: ExprLike = 0.0,
                   sigma: ExprLike = 0.0, eps: ExprLike = 0.0, law: str = "") -> None:
    """The laws of an estimate's consequents: :func:`consequent_rate` per consequent vector
    (``gamma`` one rate, or (gamma_lo, gamma_hi) for an IT2 pair, 6.170), forward Euler,
    clipped to the states' bounds."""
    field = f"fuzzy_estimate[{est.value.name}]"
    thetas = list(est.theta) if isinstance(est.theta, tuple) else [est.theta]
    hs = list(est.firings) if isinstance(est.firings, tuple) else [est.firings]
    gammas = list(gamma) if isinstance(gamma, Sequence) else [gamma] * len(hs)
    if len(gammas) != len(hs):
        raise DescriptionError(f"{field}.gamma", len(gammas),
                               f"one rate per consequent vector ({len(hs)})")
    gs = [_gain(f"{field}.gamma", g) for g in gammas]
    _gain(f"{field}.sigma", sigma)
    _gain(f"{field}.eps", eps)
    if not _is_zero(eps) and _is_zero(s):
        raise DescriptionError(f"{field}.s", s, "the epsilon-modification (6.175) needs s")
    text = (law or f"theta' = gamma h {_text(driver)}") \
        + (" - sigma gamma theta (6.173)" if not _is_zero(sigma) else "") \
        + (" - eps gamma |s| theta (6.175)" if not _is_zero(eps) else "") \
        + ", forward Euler, projected on the bounds"
    for th, h, g in zip(thetas, hs, gs):
        c.update(th, consequent_rate(th, h, driver, g, s, sigma, eps), description=text)


def fuzzy_estimate(c: Controller, name: str, firings: Firings, driver: ExprLike,
                   gamma: ExprLike | Sequence[ExprLike], initial: float | Sequence[float],
                   bounds: tuple[Any, Any], *, s: ExprLike = 0.0, sigma: ExprLike = 0.0,
                   eps: ExprLike = 0.0, description: str = "") -> Estimate:
    """Declare the adaptive estimate ``name`` = sum_i theta_i h_i and its consequent laws.

    ``firings``: the normalised firings h of a type-1 system (state ``theta_f`` for
    ``name="f_hat"``, :func:`state_name`; one element per rule), or the pair (h_lo, h_hi) of
    an IT2 system (states ``theta_f_lo`` and ``theta_f_hi``; the value is the 0.5 (lower +
    upper) sum of 6.164, ``gamma`` may be a pair (gamma_lo, gamma_hi), 6.170). Each law is
    theta' = gamma h driver (- sigma gamma theta, - eps gamma |s| theta), forward Euler,
    clipped to ``bounds`` (shared or per element). ``eps`` needs ``s``.
    """
    est = declare_estimate(c, name, firings, initial, bounds, description)
    adapt_estimate(c, est, driver, gamma, s=s, sigma=sigma, eps=eps)
    return est


def _text(x: ExprLike) -> str:
    return x.text() if isinstance(x, Expr) else repr(x)


def _g_bounds(field: str, bounds: object) -> tuple[float, float]:
    lo, hi = interval(field, bounds)
    if lo <= 0.0 <= hi:
        raise DescriptionError(field, bounds, "the bounds of theta_g must exclude 0 (|theta_g| "
                               ">= theta_g0 > 0, the projection of 7.39 that keeps g_hat away "
                               "from 0): (g0, g_max) or (-g_max, -g0)")
    return lo, hi


def _switching(field: str, switching: ExprLike | None, K: ExprLike | None,
               s: ExprLike) -> Expr:
    if (switching is None) == (K is None):
        raise DescriptionError(f"{field}.switching", (switching, K), "give exactly one of the "
                               "switching term u_r and the gain K (u_r = K sign(s))")
    if K is not None:
        return _gain(f"{field}.K", K) * sign(s)
    return _wrap(switching, f"{field}.switching")


def indirect_adaptive_fuzzy_smc(
        c: Controller, s: ExprLike, v: ExprLike, firings_f: Firings, firings_g: Firings, *,
        gammas: tuple[ExprLike, ExprLike], f_initial: float | Sequence[float],
        f_bounds: tuple[Any, Any], g_initial: float | Sequence[float],
        g_bounds: tuple[float, float], K: ExprLike | None = None,
        switching: ExprLike | None = None, sigma: ExprLike = 0.0, eps: ExprLike = 0.0,
        names: tuple[str, str, str] = ("f_hat", "g_hat", "u")) -> AdaptiveSMC:
    """Indirect adaptive fuzzy SMC (6.1; with firing pairs the IT2 version of 6.2.1):

        f_hat = sum h_f theta_f,  g_hat = sum h_g theta_g               (6.28-6.29, 6.164)
        u = (-f_hat + v - u_r) / clip(g_hat, g0, g_max)                   (6.30, 6.63, 6.98)
        theta_f' = gamma1 h_f s,  theta_g' = gamma2 h_g s u             (6.58-6.59, 6.99-6.100)

    with v = r^(n) - sum lambda_i e^(i) and u_r = K sign(s), or ``switching`` (the adaptive
    K1/K2 term of :func:`fuzzy_switching_gains`, 6.101-6.102, or the PI term of
    :func:`pi_switching`, 6.56-6.61). ``g_bounds`` = (g0, g_max) must exclude 0: every
    theta_g stays in it (forward Euler clipped to the box: the projection of 7.39,
    |theta_g| >= theta_g0), so g_hat, a convex combination of them, does too; the clip in u
    acts only when no rule fires (sum h_g = 0, g_hat = 0). With s' = f - f_hat + (g - g_hat) u
    - u_r the laws make V = s^2/2 + |theta~_f|^2/(2 gamma1) + |theta~_g|^2/(2 gamma2) decrease
    by K |s| less the approximation error (6.43-6.49, lost in the scrape; 6.66).
    ``sigma``/``eps``: the robust modifications 6.173/6.175 of both laws.
    """
    field = "indirect_adaptive_fuzzy_smc"
    g_lo, g_hi = _g_bounds(f"{field}.g_bounds", g_bounds)
    u_r = _switching(field, switching, K, s)
    f_name, g_name, u_name = names
    f = fuzzy_estimate(c, f_name, firings_f, s, gammas[0], f_initial, f_bounds, s=s,
                       sigma=sigma, eps=eps, description=f"consequents of {f_name} (6.28)")
    g = declare_estimate(c, g_name, firings_g, g_initial, (g_lo, g_hi),
                         f"consequents of {g_name} (6.29), projected on |theta| >= g0 (7.39)")
    u = c.signal(u_name, (-f.value + _wrap(v) - u_r) / clip(g.value, g_lo, g_hi),
                 f"{u_name} = (-{f_name} + v - u_r) / clip({g_name}, g0, g_max) (6.30, 7.39)")
    adapt_estimate(c, g, _wrap(s) * u, gammas[1], s=s, sigma=sigma, eps=eps,
                   law="theta_g' = gamma2 h_g s u (6.59)")
    return AdaptiveSMC(u, {f_name: f, g_name: g}, _wrap(s))


def zero_mf(s: ExprLike, psi: ExprLike) -> tuple[Expr, Expr]:
    """(mu_Z(s), mu_N(s)): the zero MF mu_Z = max(0, 1 - |s| / psi) and its complement
    mu_N = 1 - mu_Z (6.37-6.38, 6.101-6.102; the book's definition is lost with 6.1.1-6.1.2,
    the triangle is this library's choice: mu_Z = 0 and mu_N = 1 for |s| >= psi, as 6.52
    needs)."""
    if not isinstance(psi, Expr):
        positive("zero_mf.psi", psi)
    mu_z = maximum(0.0, 1.0 - abs_(s) / _wrap(psi))
    return mu_z, 1.0 - mu_z


def fuzzy_switching_gains(c: Controller, s: ExprLike, psi: ExprLike,
                          gammas: tuple[ExprLike, ExprLike],
                          bounds: tuple[tuple[float, float], tuple[float, float]],
                          initial: tuple[float, float] = (0.0, 0.0),
                          names: tuple[str, str] = ("K1", "K2")) -> Expr:
    """Adaptive switching gains K1, K2 weighted by mu_Z(s), mu_N(s) (:func:`zero_mf`):

        K1' = gamma3 mu_Z(s) s, projected on K1 >= 0          (6.37, 6.101)
        K2' = gamma4 mu_N(s) |s|                               (6.38, 6.102)

    and returns the switching term u_r = K1 mu_Z(s) + K2 mu_N(s) sign(s) (for u_r in
    :func:`indirect_adaptive_fuzzy_smc`). The control law of 6.1.2 is lost in the scrape;
    this u_r is the one for which s s' contains -K1 mu_Z s - K2 mu_N |s| and the laws above
    cancel the gain errors, i.e. exactly the bound 6.50, V' <= eta |s| - K1* mu_Z s -
    K2* mu_N |s|: outside |s| < psi, V' <= -(K2* - eta) |s| (6.52-6.53), inside it s stays
    in a neighbourhood of 0 (6.54). Forward Euler, clipped to ``bounds``; the lower bound of
    K1 must be 0 (the projection of 6.101), K2's must be >= 0.
    """
    (lo1, hi1), (lo2, hi2) = (interval(f"fuzzy_switching_gains.bounds[{i}]", b)
                              for i, b in enumerate(bounds))
    if lo1 != 0.0:
        raise DescriptionError("fuzzy_switching_gains.bounds[0]", bounds[0],
                               "K1 is projected on K1 >= 0 (6.101): its lower bound must be 0")
    if lo2 < 0.0:
        raise DescriptionError("fuzzy_switching_gains.bounds[1]", bounds[1],
                               "K2 must stay >= 0: its lower bound must be >= 0")
    g3, g4 = (_gain(f"fuzzy_switching_gains.gammas[{i}]", g) for i, g in enumerate(gammas))
    mu_z, mu_n = zero_mf(s, psi)
    mz = c.signal(f"mu_Z_{names[0]}", mu_z, "zero MF mu_Z(s) = max(0, 1 - |s|/psi)")
    k1 = c.state(names[0], initial[0], (lo1, hi1), description="adaptive gain K1 (6.101)")
    k2 = c.state(names[1], initial[1], (lo2, hi2), description="adaptive gain K2 (6.102)")
    c.update(k1, g3 * mz * _wrap(s), description="K1' = gamma3 mu_Z(s) s, Euler, K1 >= 0 (6.101)")
    c.update(k2, g4 * (1.0 - mz) * abs_(s), description="K2' = gamma4 mu_N(s) |s|, Euler (6.102)")
    return k1 * mz + k2 * (1.0 - mz) * sign(s)


def pi_switching(c: Controller, s: ExprLike, phi: ExprLike,
                 gammas: tuple[ExprLike, ExprLike],
                 bounds: tuple[tuple[float, float], tuple[float, float]],
                 integral_bounds: tuple[float, float],
                 initial: tuple[float, float] = (0.0, 0.0),
                 names: tuple[str, str, str] = ("K_P", "K_I", "I_s")) -> Expr:
    """The PI part of the PI-type SMFC (6.56-6.61): states I_s = integral(s), K_P, K_I with

        I_s' = s,   K_P' = gamma3 s sat(s/phi),   K_I' = gamma4 s I_s       (6.60-6.61)

    (forward Euler, each clipped to its bounds; those of I_s are its anti-windup), and returns
    u_r = K_P sat(s/phi) + K_I I_s for :func:`indirect_adaptive_fuzzy_smc` (u of 6.56 as
    6.63 gives it: the print of 6.56 has the signs of r^(n) and lambda e^(i) swapped). The
    book's claim (6.70): s ends in |s| <= phi once K_P exceeds the disturbance and the
    approximation error. K_P' = gamma3 |s| |sat(s/phi)| >= 0.
    """
    if not isinstance(phi, Expr):
        positive("pi_switching.phi", phi)
    (lo_p, hi_p), (lo_i, hi_i) = (interval(f"pi_switching.bounds[{i}]", b)
                                  for i, b in enumerate(bounds))
    g3, g4 = (_gain(f"pi_switching.gammas[{i}]", g) for i, g in enumerate(gammas))
    kp_name, ki_name, i_name = names
    integral = c.state(i_name, 0.0, integral_bounds, description="integral of s (6.56)")
    kp = c.state(kp_name, initial[0], (lo_p, hi_p), description="adaptive P gain (6.60)")
    ki = c.state(ki_name, initial[1], (lo_i, hi_i), description="adaptive I gain (6.61)")
    sw = c.signal(f"sat_{kp_name}", sat(_wrap(s) / _wrap(phi)), "sat(s/phi) (6.57)")
    c.update(integral, s, description="I_s' = s, Euler, clipped (anti-windup)")
    c.update(kp, g3 * _wrap(s) * sw, description="K_P' = gamma3 s sat(s/phi) (6.60)")
    c.update(ki, g4 * _wrap(s) * integral, description="K_I' = gamma4 s integral(s) (6.61)")
    return kp * sw + ki * integral


def direct_adaptive_fuzzy_smc(
        c: Controller, s: ExprLike, v: ExprLike, firings: Firings, *, K1: ExprLike,
        K2: ExprLike, gammas: tuple[ExprLike, ExprLike] | Sequence[ExprLike],
        theta1_initial: float | Sequence[float], theta1_bounds: tuple[Any, Any],
        theta2_initial: float | Sequence[float], theta2_bounds: tuple[Any, Any],
        sigma: ExprLike = 0.0, eps: ExprLike = 0.0,
        names: tuple[str, str, str, str] = ("p_hat", "q_hat", "rho", "u")) -> AdaptiveSMC:
    """Direct adaptive fuzzy SMC (6.75-6.89; with firing pairs the IT2 controller of 6.2.2,
    6.162-6.170): no model of f or g, the rules "if x is A_i then u = theta1_i + theta2_i rho"
    give

        rho = -v + K1 sign(s) + K2 s = -r^(n) + sum lambda e^(i) + K1 sign(s) + K2 s  (6.76, 6.163)
        u = p_hat + q_hat rho,  p_hat = sum h theta1,  q_hat = sum h theta2      (6.78, 6.164)
        theta1' = -gamma1 s h,  theta2' = -gamma2 s h rho                          (6.89, 6.170)

    (IT2: ``gammas`` = (gamma1, gamma2, gamma3, gamma4) for theta1_lo, theta1_hi, theta2_lo,
    theta2_hi, or two rates shared by lower and upper). Sign: with e = x - r, s' = g (u - u*)
    - K1 sign(s) - K2 s + d with u* = -(f + rho)/g (6.75, 6.84), so V of 6.86 decreases with
    theta' = -gamma s h (...): the book's 6.89 prints +gamma with the theta~ of 6.85 (6.170
    adapts theta~ = theta* - theta by +gamma, the same law). For g > 0, theta2* = -1/g < 0:
    give theta2 bounds below 0. K1 > D + eta g_u + M_eps, K2 > M_gdot / g_l (6.90).
    """
    field = "direct_adaptive_fuzzy_smc"
    k1, k2 = _gain(f"{field}.K1", K1), _gain(f"{field}.K2", K2)
    hs = _pair_of_firings(f"{field}.firings", firings)
    rates = list(gammas)
    if len(rates) not in (2, 2 * len(hs)):
        raise DescriptionError(f"{field}.gammas", len(rates),
                               f"needs 2 rates{' or 4 (lower and upper)' if len(hs) == 2 else ''}")
    g1 = rates[:1] * len(hs) if len(rates) == 2 else rates[:2]
    g2 = rates[1:2] * len(hs) if len(rates) == 2 else rates[2:]
    p_name, q_name, rho_name, u_name = names
    rho = c.signal(rho_name, -_wrap(v) + k1 * sign(s) + k2 * _wrap(s),
                   "rho = -r^(n) + sum lambda e^(i) + K1 sign(s) + K2 s (6.76)")
    p = declare_estimate(c, p_name, firings, theta1_initial, theta1_bounds,
                         "consequents theta1 (6.77)")
    q = declare_estimate(c, q_name, firings, theta2_initial, theta2_bounds,
                         "consequents theta2 (6.77)")
    u = c.signal(u_name, p.value + q.value * rho, f"{u_name} = sum h (theta1 + theta2 rho) (6.78)")
    adapt_estimate(c, p, -_wrap(s), g1, s=s, sigma=sigma, eps=eps,
                   law="theta1' = -gamma1 s h (6.89)")
    adapt_estimate(c, q, -_wrap(s) * rho, g2, s=s, sigma=sigma, eps=eps,
                   law="theta2' = -gamma2 s h rho (6.89)")
    return AdaptiveSMC(u, {p_name: p, q_name: q}, _wrap(s))


def terminal_surface(e: ExprLike, de: ExprLike, lam: ExprLike, q: int, p: int,
                     e_min: float) -> tuple[Expr, Expr]:
    """(s, ds_e): the terminal surface s = de + lambda |e|^(q/p) sign(e) (6.120) and the part
    of s' that is not e'', lambda (q/p) max(|e|, e_min)^(q/p - 1) de (6.124). p > q > 0 odd
    integers; |e|^(q/p - 1) is singular at e = 0 and is taken at max(|e|, e_min) (e_min > 0,
    this library's guard: the book leaves it open)."""
    for fld, n in (("q", q), ("p", p)):
        if isinstance(n, bool) or not isinstance(n, int) or n <= 0 or n % 2 == 0:
            raise DescriptionError(f"terminal_surface.{fld}", n, "must be a positive odd integer")
    if not q < p:
        raise DescriptionError("terminal_surface.q", q, f"needs q < p = {p} (0 < q/p < 1)")
    positive("terminal_surface.e_min", e_min)
    a, lm = q / p, _wrap(lam)
    s = _wrap(de) + lm * spow(e, a)
    ds = lm * a * pow(maximum(abs_(e), e_min), a - 1.0) * _wrap(de)
    return s, ds


def terminal_adaptive_fuzzy_smc(
        c: Controller, e: ExprLike, de: ExprLike, ddr: ExprLike, firings_f: Firings,
        firings_g: Firings, *, lam: ExprLike, q: int, p: int, e_min: float,
        gammas: tuple[ExprLike, ExprLike], f_initial: float | Sequence[float],
        f_bounds: tuple[Any, Any], g_initial: float | Sequence[float],
        g_bounds: tuple[float, float], K: ExprLike, sigma: ExprLike = 0.0,
        eps: ExprLike = 0.0, names: tuple[str, str, str, str] = ("s", "f_hat", "g_hat", "u"),
        ) -> AdaptiveSMC:
    """Terminal sliding-mode adaptive fuzzy control of x'' = f + g u (6.119-6.128): the
    surface ``names[0]`` = :func:`terminal_surface` and

        u = (-f_hat + r'' - lambda (q/p) |e|^(q/p - 1) de - K sign(s)) / g_hat       (6.123)
        theta_f' = gamma1 s h_f,  theta_g' = gamma2 s h_g u                        (6.128)

    i.e. :func:`indirect_adaptive_fuzzy_smc` with v = r'' - ds_e (the book's 6.128 prints
    gamma1 for both laws; two rates here). K > 2 eta (6.129) gives finite-time reaching,
    then e reaches 0 in finite time on the surface (2.96)."""
    s_name, *rest = names
    s, ds = terminal_surface(e, de, lam, q, p, e_min)
    sref = c.signal(s_name, s, "s = de + lambda |e|^(q/p) sign(e) (6.120)")
    return indirect_adaptive_fuzzy_smc(
        c, sref, _wrap(ddr) - ds, firings_f, firings_g, gammas=gammas, f_initial=f_initial,
        f_bounds=f_bounds, g_initial=g_initial, g_bounds=g_bounds, K=K, sigma=sigma, eps=eps,
        names=(rest[0], rest[1], rest[2]))


__all__ = ["AdaptiveSMC", "Estimate", "adapt_estimate", "consequent_rate", "declare_estimate",
           "direct_adaptive_fuzzy_smc", "fuzzy_estimate", "fuzzy_switching_gains",
           "indirect_adaptive_fuzzy_smc", "pi_switching",
           "terminal_adaptive_fuzzy_smc", "terminal_surface", "zero_mf"]
