"""The adaptive switching terms of describe/adaptive_fuzzy_smc.py start from zero gains when no
``initial`` is given (6.101, 6.102 and 6.60-6.61 start the adaptation from 0), and the first
reference step with s = 0.3 follows forward Euler from those zeros exactly."""
from __future__ import annotations

import pytest

import smfc_fmi as sf
from smfc_fmi.reference import ReferenceController

T = 0.01


def _states(plan) -> dict[str, float]:
    return {q.name: q.value for q in plan.states}


@pytest.mark.unit
def test_k1_k2_default_to_zero() -> None:
    c = sf.Controller("k12", T)
    s = c.input("s", range=(-2.0, 2.0))
    c.output("u_r", sf.fuzzy_switching_gains(c, s, 0.5, (2.0, 3.0),
                                             bounds=((0.0, 5.0), (0.0, 5.0))))
    plan = c.lower()
    assert _states(plan) == {"K1": 0.0, "K2": 0.0}
    ref = ReferenceController(plan)
    (u,), _ = ref.step([0.3])
    assert u == 0.0  # K1 = K2 = 0 in the first step's output
    mu_z = 1.0 - 0.3 / 0.5
    assert ref.states == [T * 2.0 * mu_z * 0.3, T * 3.0 * (1.0 - mu_z) * 0.3]


@pytest.mark.unit
def test_pi_gains_and_integral_default_to_zero() -> None:
    c = sf.Controller("pi", T)
    s = c.input("s", range=(-2.0, 2.0))
    c.output("u_r", sf.pi_switching(c, s, 0.25, (4.0, 1.5), bounds=((0.0, 5.0), (-5.0, 5.0)),
                                    integral_bounds=(-0.5, 0.5)))
    plan = c.lower()
    assert _states(plan) == {"K_P": 0.0, "K_I": 0.0, "I_s": 0.0}
    (u,), _ = ReferenceController(plan).step([0.3])
    assert u == 0.0
