"""The controller FMU's sampling convention far from t = 0 (templates/fmu/
fmu_controller_model.c.j2): t counts as the sample instant t0 + kT within
1e-6 T + 8 eps |t|, the relative part dominating at t0 = 1e7 s (8 eps t = 1.8e-8 s = 18 x the
absolute part for T = 1 ms; the grid's own rounding is ulp(1e7) = 1.9e-9 s). A master stepping
h = T from there executes exactly one sample per doStep: a state counting samples
(n_{k+1} = n_k + T) reads k T after k doSteps, and the output u_k = n_k is computed at each
communication point from the state there."""

from __future__ import annotations

from pathlib import Path

import pytest
from fmu_raw import raw

import smfc_fmi as sf
from smfc_fmi.build import fmu as fmub

pytestmark = pytest.mark.c

T = 1e-3
T0 = 1e7


def _plan() -> sf.plan.Plan:
    c = sf.Controller("late", sample_time=T)
    x = c.input("x", range=(-1.0, 1.0))
    n = c.state("n", 0.0, (0.0, 10.0), description="samples executed, times T")
    c.update(n, 1.0)
    c.output("y", c.signal("y", n + x))
    return c.lower()


@pytest.mark.parametrize("version", (2, 3))
def test_one_sample_per_step_at_t0_1e7(version: int, tmp_path: Path) -> None:
    from fmpy import extract

    path = fmub.controller_fmu(_plan(), "float64", version)
    r = raw(version, path, extract(str(path), str(tmp_path / "fmu")))
    try:
        r.init({"x": 0.0}, t0=T0)
        for k in range(200):
            assert r.get(["n", "y"]) == (0, [pytest.approx(k * T, abs=1e-15)] * 2), k
            assert r.step(T0 + k * T, T) == 0
    finally:
        r.free()
