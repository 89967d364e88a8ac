"""The automaton rules of book Section 4.3 (its end; Tzafestas and Rigatos): a model-free
sliding-mode controller that learns the direction of its action from sign(s ds) and shrinks its
magnitude when the error changes sign. Built from the description API (sign, where,
comparisons, unit delays as ``method="assign"`` laws): no backend code of its own.

The book's rules, in words:

* sign(s ds) = -1 (s moving towards 0): keep the previous control action (keep increasing,
  keep decreasing);
* sign(s ds) = +1 (s moving away): reverse it (increasing -> decrease, decreasing -> increase);
* sign(e(k) e(k-1)) < 0 (the error crossed 0): reduce |u(k)|; > 0: maintain |u(k)|.

Reading (the book gives no equations): the action is a direction d in {-1, +1} ("increase" =
+1) applied as u = d U with magnitude U; ds = s_k - s_{k-1} is the change the previous action
produced. Read as increments (u_k = u_{k-1} + d delta) the rules act on s'' rather than s' and
the loop oscillates with a growing amplitude even on the Chapter 4 pendulum (checked in
simulation), so this is the reading used.
"""

from __future__ import annotations

from ..errors import DescriptionError
from .checks import finite, positive
from .controller import Controller
from .expr import Expr, ExprLike, _wrap, maximum, sign, where


def automaton_smc(c: Controller, name: str, s: ExprLike, e: ExprLike, *, gain: float,
                  gain_min: float, shrink: ExprLike = 0.5,
                  s_bounds: tuple[float, float], e_bounds: tuple[float, float],
                  direction: float = 1.0) -> Expr:
    """The signal ``name`` = u_k = d_k U_k of the automaton rules (Section 4.3, end):

        sigma_k = sign(s_k (s_k - s_{k-1}))
        d_k = -d_{k-1} if sigma_k > 0 else d_{k-1}              (reverse / keep the action)
        U_k = max(shrink U_{k-1}, gain_min) if e_k e_{k-1} < 0 else U_{k-1}   (reduce / keep |u|)

    with the states ``<name>_dir`` (d_{-1} = ``direction``, +1 or -1), ``<name>_gain``
    (U_{-1} = ``gain``, bounds [gain_min, gain]), ``<name>_s_prev`` and ``<name>_e_prev``
    (s_{-1} = e_{-1} = 0, clipped to ``s_bounds`` / ``e_bounds``), all unit delays. At k = 0,
    s_{-1} = 0 makes sigma = +1 for s_0 != 0: the first action is -``direction``. Like any
    sliding mode it slides only while gain_min exceeds the drift of s' the plant adds (the
    pendulum: |lam e' + (g/l) sin x1| m l^2); the sign of the input gain need not be known.
    Declares the signals ``<name>_sigma``, ``<name>_d`` and ``<name>_U``."""
    g_hi = positive("automaton_smc.gain", gain)
    g_lo = finite("automaton_smc.gain_min", gain_min)
    if not 0.0 <= g_lo <= g_hi:
        raise DescriptionError("automaton_smc.gain_min", gain_min, f"must be in [0, gain = {gain}]")
    d0 = finite("automaton_smc.direction", direction)
    if d0 not in (-1.0, 1.0):
        raise DescriptionError("automaton_smc.direction", direction, "must be +1 or -1")
    sv, ev = _wrap(s), _wrap(e)
    s_prev = c.state(f"{name}_s_prev", 0.0, s_bounds, description=f"{name}: s(k-1)")
    e_prev = c.state(f"{name}_e_prev", 0.0, e_bounds, description=f"{name}: e(k-1)")
    d = c.state(f"{name}_dir", d0, (-1.0, 1.0),
                description=f"{name}: the previous action (+1 increase, -1 decrease)")
    u_mag = c.state(f"{name}_gain", g_hi, (g_lo, g_hi), description=f"{name}: |u(k-1)|")
    sigma = c.signal(f"{name}_sigma", sign(sv * (sv - s_prev)), "sign(s(k) ds(k)), ds = s(k) - s(k-1)")
    dk = c.signal(f"{name}_d", where(sigma > 0.0, -d, d),
                  "s ds > 0: reverse the previous action; otherwise keep it (4.3)")
    uk = c.signal(f"{name}_U", where(ev * e_prev < 0.0, maximum(_wrap(shrink) * u_mag, g_lo), u_mag),
                  "e(k) e(k-1) < 0: reduce |u(k)|; otherwise maintain it (4.3)")
    c.update(s_prev, sv, method="assign", description="unit delay")
    c.update(e_prev, ev, method="assign", description="unit delay")
    c.update(d, dk, method="assign", description="the action taken")
    c.update(u_mag, uk, method="assign", description="the magnitude used")
    return c.signal(name, dk * uk, "u(k) = d(k) |u(k)| (automaton rules, 4.3)")
