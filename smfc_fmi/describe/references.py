"""Reference signals with their time derivatives, for the ``references`` of a :class:`Run`.

A tracking controller usually reads a reference and its first derivatives (theta_d, dtheta_d,
ddtheta_d): these helpers return all of them from one set of numbers, so the derivatives can
never disagree with the signal.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from ..errors import DescriptionError
from .checks import finite, identifier

Signal = Callable[[float], float]


def sinusoid(name: str, amplitude: float, omega: float = 1.0, offset: float = 0.0,
             order: int = 2) -> dict[str, Signal]:
    """``{name: r, "d"+name: r', "dd"+name: r'', ...}`` up to derivative ``order`` for
    r(t) = offset + amplitude sin(omega t).

    The k-th derivative is amplitude omega^k times sin, cos, -sin or -cos of omega t; its
    coefficient is computed once, here, so r^(k)(t) is one multiplication of it by the
    trigonometric value (e.g. 0.35 cos t for amplitude 0.35, omega 1).
    """
    identifier("sinusoid.name", name)
    for field, value in (("amplitude", amplitude), ("omega", omega), ("offset", offset)):
        finite(f"sinusoid[{name}].{field}", value)
    if not isinstance(order, int) or isinstance(order, bool) or order < 0:
        raise DescriptionError(f"sinusoid[{name}].order", order, "must be an integer >= 0")
    signals: dict[str, Signal] = {}
    coefficient = amplitude
    for k in range(order + 1):
        signals["d" * k + name] = _derivative(k, coefficient, omega, offset if k == 0 else 0.0)
        coefficient = coefficient * omega
    return signals


def _derivative(k: int, coefficient: float, omega: float, offset: float) -> Signal:
    """c sin(omega t) differentiated k times (the sign and phase folded into the function)."""
    trig = (math.sin, math.cos)[k % 2]
    c = -coefficient if k % 4 >= 2 else coefficient
    if offset != 0.0:
        return lambda t: offset + c * trig(omega * t)
    return lambda t: c * trig(omega * t)
