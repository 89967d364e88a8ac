"""The claims of Examples 1.4 and 2.5 on the co-simulated FMUs (controller FMU and plant FMU in
the closed-loop master, as ``smfc run`` does), each example's runs once per module:

* Ex. 1.4 (examples/hydraulic_servo_smc.py): on the servo's linearised chain z1''' = v the SMC
  reaches s = 0 at |s(0)| / K (within 5 %), half as long when K doubles, then tracks;
* Ex. 2.5 (examples/lorenz_backstepping.py): the backstepping SMC makes the error converge
  (z3 reaches 0 within |z3(0)| / K, then |e| < 1e-3); a reference that crosses zero gives
  large control values, a lower bound on |x1| in 1/x1 removes them.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, load_example

from smfc_fmi.sim.loop import Trajectory
from smfc_fmi.sim.metrics import reaching_time
from smfc_fmi.sim.run import cosimulate

pytestmark = pytest.mark.c

HYD = load_example(ROOT / "examples" / "hydraulic_servo_smc.py")
LOR = load_example(ROOT / "examples" / "lorenz_backstepping.py")


def _cosimulate(example, out: Path) -> dict[str, Trajectory]:
    trajs = {}
    for run in example.EXPERIMENT.runs:
        trajs[run.name] = cosimulate(run, run.controller.lower(), out, log=lambda *_: None)
    return trajs


@pytest.fixture(scope="module")
def hyd(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Trajectory]:
    return _cosimulate(HYD, tmp_path_factory.mktemp("hyd"))


@pytest.fixture(scope="module")
def lor(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Trajectory]:
    return _cosimulate(LOR, tmp_path_factory.mktemp("lor"))


# -- Example 1.4 ----------------------------------------------------------------------------------
def test_ex14_reaching_time_is_s0_over_k_and_halves(hyd) -> None:
    """s(0) = -2 lam 20 pi = -2513 (from the 100 rad/s steady state); t_r = |s(0)| / K:
    0.5048 s vs 0.5027 (K = 5000), 0.2598 s vs 0.2513 (K = 10000) measured, within 5 %; the
    ratio 1.94 is 2 within 5 %; on the way s(t) = s(0) + K t within 5 % of |s(0)| (4.4 %
    measured at 2 K: the O(T) lag of a held u on the fast poles)."""
    times = {}
    for name, k in HYD.RUNS.items():
        tr = hyd[name]
        t, s = tr.time, tr["s"]
        assert s[0] == pytest.approx(-2 * HYD.LAM * HYD.AMP * HYD.OMEGA, rel=1e-9)
        t_r = reaching_time(t, s, HYD.BOUNDARY)
        assert t_r is not None
        assert t_r == pytest.approx(abs(s[0]) / k, rel=0.05), (name, t_r)
        ramp = t < 0.9 * abs(s[0]) / k
        assert np.max(np.abs(s[ramp] - (s[0] + k * t[ramp]))) <= 0.05 * abs(s[0])
        times[name] = t_r
    assert times["K"] / times["K_doubled"] == pytest.approx(2.0, rel=0.05)


def test_ex14_tracks_on_the_surface(hyd) -> None:
    """Once on s = 0 the error decays with the double pole -lam: |e| <= 1e-3 rad/s from
    t_r + 0.6 s (lam t = 12; measured 4.1e-4 and 3.1e-5 after 1 s), from up to 5.9 rad/s in the
    reaching phase; the valve voltage stays within [0.38, 1.35] V (no saturation needed)."""
    for name in HYD.RUNS:
        tr = hyd[name]
        t, e = tr.time, tr["e"]
        t_r = reaching_time(t, tr["s"], HYD.BOUNDARY)
        assert np.max(np.abs(e[t >= t_r + 0.6])) <= 1e-3, name
        assert np.max(np.abs(e)) > 0.05  # the reaching phase did leave the reference
        assert 0.3 < np.min(tr["u"]) and np.max(tr["u"]) < 1.4


# -- Example 2.5 ----------------------------------------------------------------------------------
def test_ex25_error_converges_in_finite_time(lor) -> None:
    """positive reference (in [1, 3.5], Fig. 2.9): z3' = -z2 - K sign(z3) reaches the layer
    |z3| < 0.05 at 0.54 s <= |z3(0)| / K = 0.555 s (measured); afterwards V = (e^2 + z2^2 +
    z3^2)/2 keeps falling until |e| < 1e-3 (7.9e-4 after 2 s, measured), for good."""
    tr = lor["positive"]
    t, z3, e = tr.time, tr["z3"], tr["e"]
    t_r = reaching_time(t, z3, LOR.BOUNDARY)
    assert t_r is not None and t_r <= abs(z3[0]) / LOR.K * 1.02, (t_r, z3[0])
    assert np.max(np.abs(e[t >= 2.0])) < 1e-3
    assert np.max(np.abs(tr["z2"][t >= 2.0])) < 1e-3
    assert abs(e[0]) == pytest.approx(1.25)


def _crossings(run: str) -> np.ndarray:
    off, amp, _ = LOR.RUNS[run]
    assert off == 0.0
    return np.arange(0, LOR.STOP + 1e-9, math.pi / LOR.OMEGA)


def test_ex25_zero_crossing_reference_needs_a_bound_on_x1(lor) -> None:
    """Fig. 2.10: with r = 2 sin(t/2) crossing zero and no real bound (x1_min = 1e-6) the peak
    |u| is 8.2e5 (about 3000x the 261 of the positive reference); with |x1| >= 0.2 in the
    division it is 404 (> 10x less, asserted), and both still track: |e| < 1e-2 farther than
    1 s from every crossing after the first 3 s (the book's "successful control")."""
    peak = {name: np.max(np.abs(tr["u"])) for name, tr in lor.items()}
    assert peak["crossing"] > 100 * peak["positive"], peak
    assert peak["crossing_bounded"] < peak["crossing"] / 10, peak
    assert peak["crossing_bounded"] < 5 * peak["positive"], peak
    for name in ("crossing", "crossing_bounded"):
        tr = lor[name]
        t = tr.time
        far = (t > 3.0) & (np.min(np.abs(t[:, None] - _crossings(name)[None, :]), axis=1) > 1.0)
        assert np.max(np.abs(tr["e"][far])) < 1e-2, name
        assert np.all(np.isfinite(tr["x3"]))
