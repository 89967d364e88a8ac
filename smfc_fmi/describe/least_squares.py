"""The guaranteed-cost (least-squares) adaptive law of Section 6.4 (6.184-6.200) as one block.

The consequents Theta of a type-1 fuzzy estimate f_hat = sum h_i Theta_i (6.180) minimise the
cost J = integral of s^2 (6.188) when

    w = lambda h / (p + lambda)        the filtered firings (6.184, 6.187),
    dP/dt = -P w w^T P                 (6.197), P(0) = p0 I,
    dTheta/dt = P w s                  (6.200).

Discretisation at the sample time T (stated, the same in every backend):

* the filter exactly (zero-order hold): w_{k+1} = w_k + a (h_k - w_k), a = 1 - exp(-lambda T);
  w stays in [0, 1] (a convex combination of values in [0, 1]);
* P by forward Euler on its inverse, the information matrix (6.196: d(P^-1)/dt = w w^T):
  P_{k+1} = (P_k^-1 + T w w^T)^-1 = P_k - T v v^T / d, v = P_k w, d = 1 + T w^T v
  (Sherman-Morrison; to first order in T the book's 6.197). d >= 1 for every symmetric
  positive semi-definite P, so d is computed as max(1 + T w.v, 1) (the same value, an interval
  that excludes 0). P stays symmetric bit for bit: v reads the upper triangle only and element
  (j, i) has the expression of (i, j);
* P bounded by covariance resetting: when trace(P_k) < trace_min the next P is p0 I. With the
  update above P_k <= p0 I, so the element bounds [0, p0] on the diagonal and [-p0, p0] off it
  are invariants (they only catch rounding), and a long run can neither overflow P nor let it
  vanish (adaptation never stops);
* Theta by forward Euler, clipped to its bounds: Theta_{k+1} = clip(Theta_k + T v s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..errors import DescriptionError
from .checks import finite, positive
from .expr import Expr, ExprLike, maximum, where
from .matrix import Mat, trace
from .vector import Vec, dot


@dataclass(frozen=True)
class LeastSquares:
    """What :func:`least_squares_law` declared: the estimates ``theta`` (a vector state), the
    matrix state ``P``, the filtered firings ``w`` (a vector state), ``v`` = P w (a vector
    signal) and the estimate ``f_hat`` = h . theta (an expression)."""

    theta: Vec
    P: Mat
    w: Vec
    v: Vec
    f_hat: Expr


def least_squares_law(c: Any, name: str, firings: Vec, driver: ExprLike, *, lam: float,
                      p0: float, trace_min: float, theta0: Any = 0.0,
                      theta_bounds: tuple[Any, Any] = (-100.0, 100.0)) -> LeastSquares:
    """Declare the law of the module docstring on controller ``c``: states ``name`` (Theta,
    initial ``theta0``, box ``theta_bounds``), ``name_P`` (M x M, p0 I) and ``name_w`` (the
    filtered ``firings``, M of them), the signal ``name_v``; ``driver`` is s of 6.200."""
    field = f"least_squares[{name}]"
    if not isinstance(firings, Vec):
        raise DescriptionError(f"{field}.firings", firings, "expected a vector of firings "
                               "(e.g. FuzzySystem.firings(...))")
    lam = positive(f"{field}.lam", lam)
    p0 = positive(f"{field}.p0", p0)
    trace_min = finite(f"{field}.trace_min", trace_min)
    m = len(firings)
    if not 0.0 < trace_min < m * p0:
        raise DescriptionError(f"{field}.trace_min", trace_min,
                               f"must be in (0, trace(p0 I) = {m * p0!r})")
    T = c.sample_time
    a = 1.0 - math.exp(-lam * T)
    theta = c.state(name, theta0, theta_bounds, shape=(m,),
                    description="consequents Theta (6.200)")
    P = c.state(f"{name}_P", [[p0 if i == j else 0.0 for j in range(m)] for i in range(m)],
                ([[0.0 if i == j else -p0 for j in range(m)] for i in range(m)], p0),
                description="P = (integral w w^T)^-1 (6.194)")
    w = c.state(f"{name}_w", 0.0, (0.0, 1.0), shape=(m,),
                description=f"filtered firings lambda h / (p + lambda) (6.187), lambda = {lam!r}")
    upper = Mat([[P[min(i, k), max(i, k)] for k in range(m)] for i in range(m)])
    v = c.signal(f"{name}_v", upper @ w, "v = P w")
    d = c.signal(f"{name}_d", maximum(1.0 + T * dot(w, v), 1.0), "d = 1 + T w^T P w (>= 1)")
    reset = c.signal(f"{name}_reset", trace(P) < trace_min,
                     f"covariance resetting: trace(P) < {trace_min!r}")
    nxt = {(i, j): where(reset, p0 if i == j else 0.0, P[i, j] - T * v[i] * v[j] / d)
           for i in range(m) for j in range(i, m)}
    c.update(P, Mat([[nxt[min(i, j), max(i, j)] for j in range(m)] for i in range(m)]),
             method="assign", description="P - T v v^T / d (Sherman-Morrison), or p0 I")
    c.update(w, w + a * (firings - w), method="assign",
             description=f"w + a (h - w), a = 1 - exp(-lambda T) = {a!r}")
    c.update(theta, v * driver, description="dTheta = P w s (6.200)")
    return LeastSquares(theta, P, w, v, dot(firings, theta))
