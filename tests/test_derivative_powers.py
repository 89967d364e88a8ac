"""``sf.derivative`` of powers against the exact derivative (smfc_fmi/describe/gradient.py).

x ** n with an integer n lowers to ``powi`` (n >= 0) or 1 / powi (n < 0): d/dm m^n = n m^(n-1)
for every n, through the chain rule for (2 m - 1)^n and products; a non-integer exponent (pow)
has no rule and is refused naming the operator. Values from the float64 reference, compared
with n m^(n-1) evaluated in Python (a few ulp)."""

from __future__ import annotations

import pytest

import smfc_fmi as sf
from smfc_fmi import DescriptionError
from smfc_fmi.reference import ReferenceController

pytestmark = pytest.mark.unit

EXPONENTS = (0, 1, 2, 3, 4, 7, 16, -1, -2, -3)
M = (-1.3, -0.5, 0.25, 0.9, 1.7)


def _controller() -> sf.Controller:
    c = sf.Controller("grad", 0.01)
    x = c.input("x", range=(-2.0, 2.0))
    m = c.state("m", 0.5, (-2.0, 2.0))
    c.update(m, m, method="assign")
    for n in EXPONENTS:
        c.output(f"p{n}".replace("-", "m"), sf.derivative(m**n, m))
        c.output(f"c{n}".replace("-", "m"), sf.derivative((2.0 * m - 1.0) ** n, m))
    c.output("xm2", sf.derivative(x * m**2, m))
    c.output("m3m2", sf.derivative(m**3 * m**2, m))
    return c


def test_derivative_of_every_integer_power_is_exact() -> None:
    plan = _controller().lower()
    for mv in M:
        ref = ReferenceController(plan)
        ref.states = [mv]
        out = dict(zip(plan.names("outputs"), ref.step([0.75])[0]))
        for n in EXPONENTS:
            k = f"{n}".replace("-", "m")
            want = 0.0 if n == 0 else n * mv ** (n - 1)
            assert out[f"p{k}"] == pytest.approx(want, rel=1e-14, abs=0.0), (mv, n)
            u = 2.0 * mv - 1.0
            want_c = 0.0 if n == 0 else 2.0 * n * u ** (n - 1)
            assert out[f"c{k}"] == pytest.approx(want_c, rel=1e-13, abs=0.0), (mv, n)
        assert out["xm2"] == pytest.approx(0.75 * 2.0 * mv, rel=1e-15)
        assert out["m3m2"] == pytest.approx(5.0 * mv**4, rel=1e-14)


def test_non_integer_power_has_no_derivative_rule() -> None:
    c = sf.Controller("g", 0.01)
    m = c.state("m", 0.5, (0.1, 2.0))
    for e in (m**0.5, m**2.5, m ** sf.exp(m)):
        with pytest.raises(DescriptionError, match="no derivative rule") as err:
            sf.derivative(e, m)
        assert err.value.field == "derivative" and err.value.value == "pow"
