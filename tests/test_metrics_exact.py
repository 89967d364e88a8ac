"""The closed-loop metrics (smfc_fmi/sim/metrics.py) on small hand-made traces, against values
worked out by hand in the comments (README, summary.json: iae = integral of |e| dt by the
trapezoidal rule, reaching_time = first time after which |s| stays below the boundary, chattering
= total variation of u per second of the trace, max_abs_u, final_abs_error)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from smfc_fmi.sim.loop import Trajectory
from smfc_fmi.sim.metrics import chattering, iae, reaching_time, summarize

pytestmark = pytest.mark.unit

A = np.array


def test_iae_trapezoid_uniform_and_uneven() -> None:
    # |e| = 1, 1, 2, 0, 0 at dt = 0.5: 0.5 ((1+1)/2 + (1+2)/2 + (2+0)/2 + 0) = 1.75
    assert iae(A([0.0, 0.5, 1.0, 1.5, 2.0]), A([1.0, -1.0, 2.0, 0.0, 0.0])) == 1.75
    # uneven steps 1 and 2: (2+0)/2 * 1 + (0+1)/2 * 2 = 2; the sign of e does not matter
    assert iae(A([0.0, 1.0, 3.0]), A([-2.0, 0.0, 1.0])) == 2.0
    assert iae(A([5.0, 6.0]), A([-3.0, -3.0])) == 3.0  # from t = 5: the time offset is irrelevant


def test_chattering_is_total_variation_per_second() -> None:
    # |1-0| + |-1-1| + |1+1| + |1-1| = 5 over 2 s (not over 5 samples or 4 steps)
    assert chattering(A([0.0, 0.5, 1.0, 1.5, 2.0]), A([0.0, 1.0, -1.0, 1.0, 1.0])) == 2.5
    # a trace starting at t = 1: 3 over 3 s (not over t[-1] = 4 s)
    assert chattering(A([1.0, 2.0, 4.0]), A([0.0, 2.0, 1.0])) == 1.0
    # 1 ms sampling, 11 samples: u alternates +-1 -> 10 jumps of 2 in 0.01 s = 2000 per second
    t = np.arange(11) * 1e-3
    u = np.array([(-1.0) ** k for k in range(11)])
    assert chattering(t, u) == pytest.approx(20.0 / 0.01, rel=1e-12)
    assert chattering(A([0.0, 1.0, 2.0]), A([3.0, 3.0, 3.0])) == 0.0


def test_reaching_time_boundaries() -> None:
    t = A([0.0, 0.5, 1.0, 1.5, 2.0])
    # |s| >= 0.1 last at index 2 -> the next sample's time
    assert reaching_time(t, A([2.0, 0.5, -0.3, 0.05, 0.01]), 0.1) == 1.5
    # exactly at the boundary counts as outside (|s| stays *below* it)
    assert reaching_time(t, A([0.05, 0.1, 0.05, 0.0, 0.0]), 0.1) == 1.0
    assert reaching_time(t, A([0.05, -0.1, 0.05, 0.0, 0.0]), 0.1) == 1.0
    assert reaching_time(t, A([0.05, 0.0999, 0.05, 0.0, 0.0]), 0.1) == 0.0  # always inside
    assert reaching_time(t, A([0.0, 0.0, 0.0, 0.0, -0.2]), 0.1) is None     # leaves at the end
    assert reaching_time(t, A([0.5, 0.0, 0.0, 0.5, 0.0]), 0.1) == 2.0       # re-enters last
    assert reaching_time(A([3.0, 4.0]), A([0.0, 0.0]), 0.1) == 3.0          # t[0], not 0


def _run(track: dict[str, str], control: list[str], boundary: float = 0.1) -> SimpleNamespace:
    return SimpleNamespace(track=track, surface="s", boundary=boundary, control=control)


def _traj(**cols: list[float]) -> Trajectory:
    return Trajectory({k: np.array(v) for k, v in cols.items()})


def test_summarize_one_output() -> None:
    traj = _traj(time=[0.0, 0.5, 1.0, 1.5, 2.0], y=[1.0, 0.0, 2.0, 1.0, 1.25],
                 r=[0.0, 1.0, 0.0, 1.0, 1.0], s=[1.0, 0.2, 0.05, 0.0, 0.01],
                 u=[0.0, 1.0, -1.0, 1.0, -3.0])
    got = summarize(_run({"y": "r"}, ["u"]), traj)
    # |e| = 1, 1, 2, 0, 0.25: 0.5 (1 + 1.5 + 1 + 0.125) = 1.8125; TV(u) = 1 + 2 + 2 + 4 = 9 / 2 s
    # effort: u^2 = 0, 1, 1, 1, 9: 0.25 (0 + 1 + 1 + 1 + 1 + 1 + 1 + 9) = 3.75
    assert got == {"iae": 1.8125, "final_abs_error": 0.25, "reaching_time": 1.0,
                   "chattering": 4.5, "max_abs_u": 3.0, "effort": 3.75}


def test_summarize_suffixes_and_non_finite() -> None:
    traj = _traj(time=[0.0, 1.0, 2.0], y1=[1.0, 1.0, 1.0], y2=[0.0, -2.0, -4.0],
                 r1=[0.0, 0.0, 0.5], r2=[0.0, 0.0, 0.0], s=[0.0, 0.0, 0.0],
                 u1=[0.0, 1.0, 0.0], u2=[0.0, math.inf, 0.0])
    got = summarize(_run({"y1": "r1", "y2": "r2"}, ["u1", "u2"]), traj)
    assert got == {"iae_y1": 1.75, "final_abs_error_y1": 0.5,  # (1+1)/2 + (1+0.5)/2
                   "iae_y2": 4.0, "final_abs_error_y2": 4.0,   # (0+2)/2 + (2+4)/2
                   "reaching_time": 0.0,
                   "chattering_u1": 1.0, "max_abs_u_u1": 1.0,   # TV 2 over 2 s
                   "effort_u1": 1.0,                            # u1^2 = 0, 1, 0
                   "chattering_u2": None, "max_abs_u_u2": None,  # infinite: null in the JSON
                   "effort_u2": None}
