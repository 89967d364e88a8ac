"""The Chapter 2 blocks of the description API (describe/smc.py, describe/adaptive.py):
surface coefficients from roots, the integral surface, tanh switching and the online parameter
estimates, in the float64 reference and in C (float64, q16.16) over the same inputs."""

from __future__ import annotations

import math

import numpy as np
import pytest

import smfc_fmi as sf
from smfc_fmi.plan import Plan
from smfc_fmi.sim.sil import batch, reference_controller

T = 0.01


def test_surface_coefficients_from_roots() -> None:
    """(mu + 2)(mu + 4)(mu + 5) = mu^3 + 11 mu^2 + 38 mu + 40 (Example 2.2, 2.60); a triple root
    -3 gives (d/dt + 3)^3 = 27, 27, 9; the conjugate pair -1 +- 2j gives mu^2 + 2 mu + 5."""
    assert sf.surface_coefficients([-2, -4, -5]) == [40.0, 38.0, 11.0]
    assert sf.surface_coefficients([-3.0] * 3) == [27.0, 27.0, 9.0]
    assert sf.surface_coefficients([-1 + 2j, -1 - 2j]) == pytest.approx([5.0, 2.0], abs=1e-15)
    assert sf.surface_coefficients([-0.5]) == [0.5]


def _reference_rows(plan: Plan, rows: list[list[float]]) -> np.ndarray:
    ref = reference_controller(plan)
    names = plan.names("outputs")
    out = []
    for row in rows:
        ref.set(dict(zip(plan.names("inputs"), row)))
        out.append(ref.get(names))
        ref.do_step(0.0, plan.sample_time)
    return np.array(out)


def surface_plan() -> Plan:
    """s_poles with the roots of Example 2.2 on (e, e', e'', e'''); the integral surface
    s_int = de + k1 e + k2 I with I' = e in [-0.05, 0.05]; tanh(s / 0.5)."""
    c = sf.Controller("blocks", sample_time=T)
    errs = [c.input(f"e{i}", range=(-4.0, 4.0)) for i in range(4)]
    s = c.signal("s", sf.linear_surface(errs, poles=(-2.0, -4.0, -5.0)))
    c.output("s_poles", s)
    c.output("s_int", sf.integral_surface(c, "I", errs[0], errs[1], 3.0, 2.0, (-0.05, 0.05)))
    c.output("sw_tanh", sf.switching(errs[0], "tanh", 0.5))
    return c.lower()


def surface_rows() -> list[list[float]]:
    return [[0.5 + 0.5 * math.sin(0.3 * k), 0.2 * math.cos(0.7 * k), 0.1 * k / 40, -0.3] for k in range(40)]


def test_surfaces_in_the_reference() -> None:
    """s_poles = e''' + 11 e'' + 38 e' + 40 e exactly; I_k is the forward-Euler sum of T e,
    clipped to +-0.05 at each step, and s_int uses I_k (known at sample k); sw = tanh(e / 0.5)."""
    rows = surface_rows()
    y = _reference_rows(surface_plan(), rows)
    i_k = 0.0
    for k, (e, de, dde, ddde) in enumerate(rows):
        assert y[k, 0] == ddde + 40.0 * e + 38.0 * de + 11.0 * dde  # summed in this order
        assert y[k, 1] == de + 3.0 * e + 2.0 * i_k
        assert y[k, 2] == pytest.approx(math.tanh(e / 0.5), abs=1e-15)
        i_k = min(max(i_k + T * e, -0.05), 0.05)
    assert i_k == 0.05  # the anti-windup bound was reached


def estimates_plan() -> Plan:
    """Two estimates, d th_j = gamma_j drv phi_j, the first with gamma a parameter."""
    c = sf.Controller("ident", sample_time=T)
    drv, p0, p1 = (c.input(n, range=(-10.0, 10.0)) for n in ("drv", "p0", "p1"))
    g0 = c.parameter("g0", 2.0, range=(0.0, 10.0))
    th = sf.parameter_estimates(c, ["th0", "th1"], drv, [p0, p1], [g0, 0.5], [0.1, 0.0],
                                [(-1.0, 1.0), (-0.2, 0.3)])
    c.output("th0", th[0])
    c.output("th1", th[1])
    return c.lower()


def test_parameter_estimates_in_the_reference() -> None:
    """theta_{k+1} = clip(theta_k + T gamma drv_k phi_k, box): the outputs are theta_k; th1 is
    driven into its upper bound 0.3 and held there (the box projection)."""
    rows = [[1.0 + 0.1 * k, 0.5, 3.0] for k in range(30)]
    y = _reference_rows(estimates_plan(), rows)
    th = [0.1, 0.0]
    for k, (drv, p0, p1) in enumerate(rows):
        assert y[k].tolist() == pytest.approx(th, abs=1e-15)
        th = [min(max(th[0] + T * 2.0 * drv * p0, -1.0), 1.0),
              min(max(th[1] + T * 0.5 * drv * p1, -0.2), 0.3)]
    assert y[-1, 1] == 0.3


@pytest.mark.c
@pytest.mark.parametrize("numeric, tol", [("float64", 0.0), ("float32", 2e-5),
                                          ("q16.16", 2.0 ** -18)])
def test_blocks_in_c_agree_with_the_reference(numeric: str, tol: float) -> None:
    """The same blocks compiled: float64 equal to the reference to the bit (tol 0), float32
    within 2e-5 (outputs up to 40: a few ulp), q16.16 within 2^-18 on every output (0.043 LSB
    of Q16.16 measured: the derived formats are finer)."""
    for plan, rows in ((surface_plan(), surface_rows()),
                       (estimates_plan(), [[1.0 + 0.1 * k, 0.5, 3.0] for k in range(30)])):
        b = batch(plan, np.array(rows), numeric=numeric, compare=True)
        assert b.reference is not None
        assert np.max(np.abs(b.outputs - b.reference)) <= tol, plan.name
