"""The fixed-point report warns about exactly the declared ranges its Q format cannot hold.

A value's format is frac_for(range), at least Q16.16 (backends/fixed.py); a finite range whose
magnitude exceeds that format's largest value (2^31 - 1) / 2^frac saturates, and numeric.json's
``warnings`` says so once per such value. An infinite declared range means "no range": it gets
the default format and no warning.
"""

from __future__ import annotations

import dataclasses

import pytest
from conftest import load_example

from smfc_fmi.backends.fixed import formats, limit
from smfc_fmi.plan import Plan

EX = load_example()
Q16_MAX = (2**31 - 1) / 2**16  # 32767.9999847...


def _with_range(plan: Plan, name: str, lo: float, hi: float) -> Plan:
    params = tuple(dataclasses.replace(q, min=lo, max=hi, value=min(max(q.value, lo), hi))
                   if q.name == name else q for q in plan.parameters)
    return dataclasses.replace(plan, parameters=params)


def _warning(name: str, lo: float, hi: float) -> str:
    return (f"parameter {name}: declared range [{lo!r}, {hi!r}] exceeds Q16.16; "
            f"saturates at +-32768")


@pytest.mark.unit
@pytest.mark.parametrize("kind", ["fuzzy_gain", "conventional", "adaptive_gain"])
def test_the_example_warns_for_its_two_wide_parameters_only(kind: str) -> None:
    """m_hat and l_hat are declared on [1e-6, 1e6]; every other finite range fits its format
    and g_hat's (-inf, inf) is no range at all."""
    rep = formats(EX.controller(kind).lower())
    assert rep["warnings"] == [_warning("m_hat", 1e-06, 1e6), _warning("l_hat", 1e-06, 1e6)]
    assert rep["parameters"]["g_hat"]["q"] == "Q16.16"


@pytest.mark.unit
@pytest.mark.parametrize(("lo", "hi", "warned"), [
    (0.0, Q16_MAX, False),        # the largest Q16.16 value itself fits
    (0.0, 32768.0, True),         # one step past it saturates
    (-32768.0, 1.0, True),        # the lower end counts as well
    (-Q16_MAX, Q16_MAX, False),
    (-1e300, 1e300, True),        # huge but finite
])
def test_the_warning_starts_one_step_past_the_largest_q16_16_value(lo: float, hi: float,
                                                                    warned: bool) -> None:
    assert limit(16) == Q16_MAX
    rep = formats(_with_range(EX.controller("adaptive_gain").lower(), "lam", lo, hi))
    lam = [_warning("lam", lo, hi)] if warned else []
    assert rep["warnings"] == lam + [_warning("m_hat", 1e-06, 1e6), _warning("l_hat", 1e-06, 1e6)]
