"""Adaptive laws (book 2.5): the adaptive switching gain with its robust modifications and the
online identification of model parameters (Example 2.4)."""

from __future__ import annotations

from collections.abc import Sequence

from ..errors import DescriptionError
from .checks import nonnegative
from .controller import Controller
from .expr import Expr, ExprLike, Ref, _wrap


def adaptive_gain(c: Controller, name: str, driver: ExprLike, gamma: ExprLike,
                  initial: float, bounds: tuple[float, float], nu: ExprLike = 0.0,
                  eps: ExprLike = 0.0) -> Ref:
    """Declare state ``name`` with dK = gamma |s| - nu gamma K - eps gamma K |s| (2.67, 2.5.3).

    ``driver`` is |s| (or any non-negative signal); nu > 0 is the sigma-modification,
    eps > 0 the epsilon-modification. Discretised by forward Euler and clipped to ``bounds``.
    """
    for field, v in (("gamma", gamma), ("nu", nu), ("eps", eps)):
        if not isinstance(v, Ref):
            nonnegative(f"adaptive_gain[{name}].{field}", v)
    k = c.state(name, initial, bounds, description="adaptive switching gain (2.67)")
    d, g = _wrap(driver), _wrap(gamma)
    rate, law = g * d, "dK = gamma |s|"
    if not _is_zero(nu):
        rate, law = rate - _wrap(nu) * g * k, law + " - nu gamma K"
    if not _is_zero(eps):
        rate, law = rate - _wrap(eps) * g * k * d, law + " - eps gamma K |s|"
    c.update(k, rate, description=f"{law} (2.67, 2.5.3)")
    return k


def parameter_estimates(c: Controller, names: Sequence[str], driver: ExprLike,
                        regressors: Sequence[ExprLike], gammas: Sequence[ExprLike],
                        initial: Sequence[float], bounds: Sequence[tuple[float, float]],
                        descriptions: Sequence[str] | None = None) -> list[Ref]:
    """Online identification of linearly entering model parameters (Example 2.4, 2.75-2.77):
    one state theta_j per name with d theta_j = gamma_j * driver * regressor_j.

    ``driver`` is the sliding variable with the sign the Lyapunov argument asks for (the book's
    a_hat_j' = gamma_j s phi_j with e = r - x; with e = x - r pass -s). Discretised by forward
    Euler and clipped to the box ``bounds`` (the clip is the Euclidean projection of the Euler
    step onto the box): theta_j,k+1 = clip(theta_j,k + T gamma_j driver_k phi_j,k, bounds_j).
    """
    n = len(names)
    for field, seq in (("regressors", regressors), ("gammas", gammas), ("initial", initial),
                       ("bounds", bounds), *((("descriptions", descriptions),) if descriptions else ())):
        if len(seq) != n:
            raise DescriptionError(f"parameter_estimates.{field}", len(seq),
                                   f"needs one entry per name ({n}: {list(names)})")
    if n == 0:
        raise DescriptionError("parameter_estimates.names", list(names), "declares no parameter")
    d = _wrap(driver)
    out = []
    for j, name in enumerate(names):
        if not isinstance(gammas[j], Ref):
            nonnegative(f"parameter_estimates[{name}].gamma", gammas[j])
        text = descriptions[j] if descriptions else f"online estimate of {name} (Example 2.4)"
        theta = c.state(name, initial[j], bounds[j], description=text)
        c.update(theta, _wrap(gammas[j]) * d * _wrap(regressors[j]),
                 description=f"d {name} = gamma s phi, Euler, projected on the box (2.75-2.77)")
        out.append(theta)
    return out


def _is_zero(v: ExprLike) -> bool:
    """A literal 0 term is left out of the law (an expression is always kept)."""
    return not isinstance(v, Expr) and float(v) == 0.0
