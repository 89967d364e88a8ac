"""The controller FMU's sample grid (templates/fmu/fmu_controller_model.c.j2): one doStep
executes at most 1e6 samples -- exactly 1e6 is accepted, one more refused with the state and
time unchanged -- and, far from t = 0, t counts as the sample instant t0 + kT within
1e-6 T + 8 eps |t|, the relative part dominating at t0 = 1e7 s (8 eps t = 1.8e-8 s = 18 x the
absolute part for T = 1 ms; the grid's own rounding is ulp(1e7) = 1.9e-9 s). A master stepping
h = T from there executes exactly one sample per doStep: a state counting samples
(n_{k+1} = n_k + T) reads k T after k doSteps, and the output u_k = n_k is computed at each
communication point from the state there."""

from __future__ import annotations

from pathlib import Path

import pytest
from fmu_raw import Raw, Raw3, raw

import smfc_fmi as sf
from smfc_fmi.build import fmu as fmub

pytestmark = pytest.mark.c

T = 1e-3
T0 = 1e7


def _plan() -> sf.plan.Plan:
    c = sf.Controller("late", sample_time=T)
    x = c.input("x", range=(-1.0, 1.0))
    n = c.state("n", 0.0, (0.0, 1e4), description="samples executed, times T")
    c.update(n, 1.0)
    c.output("y", c.signal("y", n + x))
    return c.lower()


def _instance(version: int, tmp_path: Path) -> Raw | Raw3:
    from fmpy import extract

    path = fmub.controller_fmu(_plan(), "float64", version)
    return raw(version, path, extract(str(path), str(tmp_path / "fmu")))


@pytest.mark.parametrize("version", (2, 3))
def test_at_most_1e6_samples_per_step(version: int, tmp_path: Path) -> None:
    r = _instance(version, tmp_path)
    try:
        r.init({"x": 0.0})
        assert r.step(0.0, 1e6 * T) == 0  # samples 0 .. 999999; sample 1e6 is at the end
        assert r.get(["n"]) == (0, [pytest.approx(1e6 * T, rel=1e-9)])
        n = r.get(["n"])[1]
        r.messages.clear()
        t, h = 1e6 * T, (1e6 + 1) * T
        assert r.step(t, h) == 3  # 1e6 + 1 samples: refused
        assert [m for _, _, m in r.messages] == [
            f"fmi{version}DoStep({t:.17g}, {h:.17g}) failed: h spans more than 1e6 sample "
            f"periods; the FMU stays at t = {t:.17g}"]
        assert r.get(["n"])[1] == n
        assert r.step(1e6 * T, T) == 0  # still at t = 1e6 T: one more sample
        assert r.get(["n"]) == (0, [pytest.approx(n[0] + T, abs=1e-9)])
    finally:
        r.free()


@pytest.mark.parametrize("version", (2, 3))
def test_one_sample_per_step_at_t0_1e7(version: int, tmp_path: Path) -> None:
    r = _instance(version, tmp_path)
    try:
        r.init({"x": 0.0}, t0=T0)
        for k in range(200):
            assert r.get(["n", "y"]) == (0, [pytest.approx(k * T, abs=1e-15)] * 2), k
            assert r.step(T0 + k * T, T) == 0
    finally:
        r.free()
