"""The FMU-vs-SIL figure of a system entry (smfc_fmi/sim/system_run.max_common_difference):
the largest |a - b| over the columns both trajectories have, on the rows both have, time
excluded, by hand."""

from __future__ import annotations

import numpy as np
import pytest

from smfc_fmi.sim.loop import Trajectory
from smfc_fmi.sim.system_run import max_common_difference

pytestmark = pytest.mark.unit


def _t(**cols: list[float]) -> Trajectory:
    return Trajectory({k: np.array(v) for k, v in cols.items()})


def test_largest_difference_over_shared_columns_and_rows() -> None:
    a = _t(time=[0.0, 1.0, 2.0], x=[1.0, 2.0, 3.0], y=[0.0, 0.0, 0.0], only_a=[9.0, 9.0, 9.0])
    b = _t(time=[0.0, 1.0, 2.0, 3.0], x=[1.0, 2.5, 3.0, 100.0], y=[0.0, -0.75, 0.0, 50.0])
    assert max_common_difference(a, b) == 0.75  # y at t = 1; row 3 and only_a not shared
    assert max_common_difference(b, a) == 0.75


def test_time_is_not_a_difference() -> None:
    a = _t(time=[0.0, 1.0, 2.0], x=[1.0, 2.0, 3.0])
    b = _t(time=[0.0, 1.5, 7.0], x=[1.0, 2.0, 3.125])
    assert max_common_difference(a, b) == 0.125
    assert max_common_difference(a, a) == 0.0
