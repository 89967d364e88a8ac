"""The ``smfc plant new`` skeleton (templates/plant/) against its closed-form solution: the
first-order lag tau x' = k u - x with u held over each communication step is
x(t) = k u + (x(t_s) - k u) exp(-(t - t_s) / tau) from the last change of u at t_s. Gain,
time constant, initial state and input all away from 1 (so k u, k / u, u / k and the
defaults tell apart), u changed mid-run; RK4 with dt_max = 1e-3 << tau agrees to 1e-11 (measured 3e-13)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from smfc_fmi.codegen.plant_scaffold import new_plant
from smfc_fmi.describe.plant import Plant
from smfc_fmi.sim.plant import plant_component

pytestmark = pytest.mark.c

K, TAU, X0 = 2.5, 0.4, 0.3
H = 0.01  # communication step
#: (from t, u held): the input steps from 0.8 to -0.6 at t = 0.5
INPUTS = ((0.0, 0.8), (0.5, -0.6))


def _exact(t: float) -> float:
    """x(t) from x(0) = X0, piecewise over INPUTS."""
    x, t_s, u = X0, 0.0, INPUTS[0][1]
    for t_u, u_next in INPUTS[1:]:
        if t_u > t:
            break
        x = K * u + (x - K * u) * math.exp(-(t_u - t_s) / TAU)
        t_s, u = t_u, u_next
    return K * u + (x - K * u) * math.exp(-(t - t_s) / TAU)


def test_skeleton_follows_the_closed_form(tmp_path: Path) -> None:
    plant = Plant.dir(new_plant("lag", tmp_path))
    comp = plant_component(plant, start_values={"k": K, "tau": TAU, "x0": X0, "u": INPUTS[0][1]})
    try:
        assert comp.get(["x"])[0] == X0
        worst = 0.0
        for n in range(100):
            t = n * H
            comp.set({"u": next(u for t_u, u in reversed(INPUTS) if t_u <= t + 1e-12)})
            comp.do_step(t, H)
            worst = max(worst, abs(comp.get(["x"])[0] - _exact((n + 1) * H)))
        assert worst <= 1e-11, worst
        # it moved: towards K * 0.8 = 2, then back towards K * -0.6 = -1.5
        assert _exact(0.5) > 1.5 and _exact(1.0) < 0.0
    finally:
        comp.close()
