"""The closed-loop figures of merit (smfc_fmi/sim/metrics.py) against values computed by hand."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from smfc_fmi.sim.loop import Trajectory
from smfc_fmi.sim.metrics import chattering, effort, event_metrics, iae, reaching_time, settling, summarize

pytestmark = pytest.mark.unit

T = np.array([0.0, 0.5, 1.0, 2.0])  # uneven steps: a per-sample rule differs from a per-second one


def test_reaching_time_is_the_sample_after_the_last_excursion() -> None:
    assert reaching_time(T, np.array([3.0, -2.0, 0.5, 0.1]), 1.0) == 1.0
    # |s| == boundary is outside: the surface is reached strictly below it
    assert reaching_time(T, np.array([3.0, 1.0, 0.5, 0.1]), 1.0) == 1.0
    assert reaching_time(T, np.array([3.0, 0.9, 0.5, 0.1]), 1.0) == 0.5
    assert reaching_time(T, np.array([0.1, 0.1, 0.1, 0.1]), 1.0) == 0.0  # inside from the start
    assert reaching_time(T, np.array([0.1, 0.1, 0.1, -1.5]), 1.0) is None  # outside at the end


def test_iae_is_the_trapezoid_of_the_absolute_error() -> None:
    # |e| = 1, 1, 0, 2: 0.5 * (1 + 1) / 2 + 0.5 * (1 + 0) / 2 + 1.0 * (0 + 2) / 2 = 1.75
    assert iae(T, np.array([1.0, -1.0, 0.0, -2.0])) == 1.75


def test_chattering_is_total_variation_per_second() -> None:
    # |diff u| = 2, 1, 4 over 2 s; per sample it would be 7 / 3 or 7 / 4
    assert chattering(T, np.array([1.0, -1.0, 0.0, 4.0])) == 3.5
    assert chattering(T + 10.0, np.array([1.0, -1.0, 0.0, 4.0])) == 3.5  # duration, not end time


def _traj(**cols: list[float]) -> Trajectory:
    return Trajectory({"time": T, **{k: np.array(v) for k, v in cols.items()}})


def test_summary_keys_values_and_suffixes() -> None:
    one = SimpleNamespace(track={"y": "r"}, surface="s", boundary=1.0, control=["u"])
    tr = _traj(y=[1.0, 1.0, 2.0, 3.0], r=[0.0, 2.0, 2.0, 1.0], s=[2.0, 0.5, 0.0, 0.0],
               u=[0.0, 1.0, 1.0, -1.0])
    # effort = trapezoid of u^2 = 0, 1, 1, 1: 0.25 + 0.5 + 1.0
    assert summarize(one, tr) == {"iae": 1.75, "final_abs_error": 2.0, "reaching_time": 0.5,
                                  "chattering": 1.5, "max_abs_u": 1.0, "effort": 1.75}
    two = SimpleNamespace(track={"y": "r", "s": "r"}, surface="s", boundary=1.0,
                          control=["u", "y"])
    got = summarize(two, tr)
    assert set(got) == {"iae_y", "iae_s", "final_abs_error_y", "final_abs_error_s",
                        "reaching_time", "chattering_u", "chattering_y", "max_abs_u_u",
                        "max_abs_u_y", "effort_u", "effort_y"}
    assert got["final_abs_error_s"] == 1.0 and got["max_abs_u_y"] == 3.0
    assert got["chattering_y"] == 1.0 and got["iae_y"] == 1.75
    assert got["effort_y"] == 8.25  # y^2 = 1, 1, 4, 9: 0.5 + 1.25 + 6.5


def test_non_finite_figures_become_none() -> None:
    run = SimpleNamespace(track={"y": "r"}, surface="s", boundary=1.0, control=["u"])
    got = summarize(run, _traj(y=[0.0, 0.0, 0.0, math.inf], r=[0.0] * 4, s=[0.0] * 4,
                               u=[0.0, math.nan, 0.0, 0.0]))
    assert got["iae"] is None and got["final_abs_error"] is None and got["chattering"] is None
    assert got["max_abs_u"] is None and got["reaching_time"] == 0.0


def test_settling_and_recovery_times_per_event() -> None:
    """|e| = 3, 0.5, 0.2, 2, 0.5, 0.1, 0.1 at t = 0..6 with events at 2.5 and 5.5, band 1:
    settled at 1 (the sample after the last excursion before 2.5), recovered 4 - 2.5 = 1.5 s
    after the first event (peak 2), never left after the second (0 s, peak 0.1)."""
    t = np.arange(7.0)
    e = np.array([3.0, 0.5, 0.2, -2.0, 0.5, 0.1, -0.1])
    got = event_metrics(t, e, 1.0, (2.5, 5.5), "_x")
    assert got == {"settling_time_x": 1.0, "recovery_time_x_1": 1.5, "peak_error_x_1": 2.0,
                   "recovery_time_x_2": 0.0, "peak_error_x_2": 0.1}
    # outside the band at the last sample of a window: not recovered (None)
    assert settling(t, np.array([0.0, 0.0, 0.0, 2.0, 2.0, 0.0, 0.0]), 1.0, 2.5, 5.0) is None
    # without events the window is the whole run: the excursion at 3 s counts
    assert event_metrics(t, e, 1.0, (), "") == {"settling_time": 4.0}


def test_effort_is_the_trapezoid_of_u_squared() -> None:
    # u^2 = 1, 1, 0, 4: 0.5 (1 + 1) / 2 + 0.5 (1 + 0) / 2 + 1.0 (0 + 4) / 2
    assert effort(T, np.array([1.0, -1.0, 0.0, 2.0])) == 2.75


def test_labels_name_the_suffixes_and_a_band_adds_event_metrics() -> None:
    run = SimpleNamespace(track={"y": "r"}, surface="s", boundary=1.0, control=["u"],
                          labels={"y": "pitch", "u": "pitch"}, band=0.6, events=(0.75,))
    got = summarize(run, _traj(y=[1.0, 1.0, 2.0, 1.5], r=[0.0, 0.5, 2.0, 1.0],
                               s=[0.0] * 4, u=[0.0, 1.0, 1.0, -1.0]))
    assert got["final_abs_error_pitch"] == 0.5 and got["effort_pitch"] == 1.75
    # |e| = 1, 0.5, 0, 0.5: settled at 0.5 before the event at 0.75, never left after it
    assert got["settling_time_pitch"] == 0.5 and got["recovery_time_pitch_1"] == 0.0
    assert got["peak_error_pitch_1"] == 0.5 and "iae" not in got and "chattering_pitch" in got
