"""NAME_step_batch_d (templates/controller/host.c.j2) steps exactly n_steps times: a counter
state x_{k+1} = x_k + 1 (output x_k) after a batch of 3 rows holds 3, and the next batch of 2
continues at 3 and 4 -- one step more or fewer per call would show in both."""

from __future__ import annotations

import numpy as np
import pytest

from smfc_fmi.build.cffi_build import build_controller
from smfc_fmi.describe import Controller

pytestmark = pytest.mark.c


def _counter():
    c = Controller("batch_count", 0.01)
    u = c.input("u", 0.0, range=(-1.0, 1.0))
    x = c.state("x", 0.0, (0.0, 100.0))
    c.update(x, x + 1.0, method="assign")
    c.output("y", c.signal("y", x + 0.0 * u))
    return c.lower()


@pytest.mark.parametrize("numeric", ["float64", "q16.16"])
def test_batch_runs_exactly_n_steps(numeric: str) -> None:
    ctrl = build_controller(_counter(), numeric)
    ctrl.reset()
    y, flags = ctrl.step_batch(np.zeros((3, 1)))
    assert y[:, 0].tolist() == [0.0, 1.0, 2.0] and flags.tolist() == [0, 0, 0]
    assert ctrl.states == [3.0]
    y, flags = ctrl.step_batch(np.zeros((2, 1)))
    assert y[:, 0].tolist() == [3.0, 4.0] and flags.tolist() == [0, 0]
    assert ctrl.states == [5.0]
