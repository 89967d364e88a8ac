"""The book's claims on the co-simulated FMUs (controller FMU + plant FMU, the project's master):
Example 1.3 (maglev, fuzzy adaptive boundary layer vs sign), Section 4.3's double inverted
pendulum (IT2, Table 4.4, sorting-free, spring feedforward) and the direct incremental fuzzy
SMC (Table 4.3) on the pendulum. Each run is co-simulated once per module; where the book
gives no number the example chose one and the test asserts the claim with a bound."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from conftest import ROOT, load_example

from smfc_fmi.sim.loop import Trajectory
from smfc_fmi.sim.metrics import chattering, reaching_time, summarize
from smfc_fmi.sim.run import cosimulate

pytestmark = pytest.mark.c

#: example -> the horizon the test co-simulates (the double pendulum's 100 s cut to 30 s)
HORIZON = {"maglev_fuzzy_boundary": 2.0, "pendulum_incremental_fuzzy": 10.0,
           "double_pendulum_it2": 30.0}


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[Trajectory, dict]]:
    """"<example>/<run>" -> (co-simulated trajectory, its summary metrics)."""
    out = tmp_path_factory.mktemp("book_examples_b")
    got = {}
    for stem, stop in HORIZON.items():
        mod = load_example(ROOT / "examples" / f"{stem}.py")
        for run in mod.EXPERIMENT.runs:
            run = replace(run, stop_time=stop)
            d = out / f"{stem}_{run.name}"
            d.mkdir()
            traj = cosimulate(run, run.controller.lower(), d, log=lambda _: None)
            got[f"{stem}/{run.name}"] = (traj, summarize(run, traj))
    return got


def _after(traj: Trajectory, t0: float, *names: str) -> list[np.ndarray]:
    keep = np.asarray(traj["time"]) >= t0
    return [np.asarray(traj[n])[keep] for n in names]


def test_maglev_fuzzy_boundary_layer_tracks_with_less_chattering(runs) -> None:
    """Example 1.3 with a 10 % warm coil (matched disturbance): both switching functions hold
    the ball on r = 1 cm +- 1 mm, |x1 - r| < 0.1 mm after 0.5 s (measured 4.9e-5 m sign,
    2.5e-5 m fuzzy), and the fuzzy boundary layer cuts the total variation of u by > 20x
    (772 -> 10.1 V/s): the width grew from 0.005 until the discrete loop stopped chattering."""
    sign, fuzzy = (runs[f"maglev_fuzzy_boundary/{k}"] for k in ("sign", "fuzzy_boundary_layer"))
    for traj, _ in (sign, fuzzy):
        x1, r = _after(traj, 0.5, "x1", "r")
        assert np.abs(x1 - r).max() < 1e-4
    assert fuzzy[1]["chattering"] * 20 < sign[1]["chattering"]
    assert sign[1]["chattering"] > 100.0  # sign really chatters at K T / |s| scale
    (width,) = _after(fuzzy[0], 0.5, "width")
    assert width.min() > 0.01 and width.max() < 0.05  # grew past K T / 2 = 0.015, stays thin


def test_double_pendulum_it2_tracks_both_references(runs) -> None:
    """Fig. 4.8: after the 5 s reaching phase both pendulums follow r1 = 0.1 + 0.5 cos(t/10),
    r2 = -0.1 + 0.5 sin(t/10) within 0.01 rad (measured 0.0032, 0.0033 over 5..30 s) with
    smooth torques (total variation < 1 N.m/s each, measured 0.22, 0.28); s1 is the Run's
    surface, s2's reaching time is computed here from the trajectory: both below 0.05 within
    0.5 s (measured 0.151 s, 0.029 s)."""
    traj, summary = runs["double_pendulum_it2/it2_sortfree"]
    th1, r1, th2, r2, u1, u2, t = _after(traj, 5.0, "theta1", "r1", "theta2", "r2", "u1", "u2",
                                         "time")
    assert np.abs(th1 - r1).max() < 0.01 and np.abs(th2 - r2).max() < 0.01
    assert chattering(t, u1) < 1.0 and chattering(t, u2) < 1.0
    time = np.asarray(traj["time"])
    s2 = (np.asarray(traj["dr2"]) - np.asarray(traj["dtheta2"])
          + 5.0 * (np.asarray(traj["r2"]) - np.asarray(traj["theta2"])))
    assert np.abs(s2 - np.asarray(traj["s2"])).max() < 1e-12  # the output is (4.23)
    rt2 = reaching_time(time, s2, 0.05)
    assert summary["reaching_time"] is not None and summary["reaching_time"] < 0.5
    assert rt2 is not None and rt2 < 0.5


def test_incremental_fuzzy_smc_tracks_and_removes_the_steady_state_error(runs) -> None:
    """Table 4.3's direct incremental SMFC, no model: the sinusoid is tracked within 5e-3 rad
    after 5 s (measured 1.8e-3) and the 0.3 rad set point with no steady-state error (< 1e-9
    at 10 s, measured 3e-15), u having learned the gravity torque -9.8 sin 0.3 = -2.896."""
    track, _ = runs["pendulum_incremental_fuzzy/tracking"]
    theta, theta_d = _after(track, 5.0, "theta", "theta_d")
    assert np.abs(theta - theta_d).max() < 5e-3
    setpoint, summary = runs["pendulum_incremental_fuzzy/setpoint"]
    assert summary["final_abs_error"] < 1e-9
    assert float(np.asarray(setpoint["u"])[-1]) == pytest.approx(-9.8 * np.sin(0.3), abs=1e-6)
