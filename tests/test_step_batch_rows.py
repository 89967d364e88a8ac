"""NAME_step_batch_d (templates/controller/host.c.j2) with two inputs and three outputs: row k of
the batch reads input row k and writes output row k, so a batch of 4 rows gives exactly the
outputs and flags of 4 single steps from the same start (a row stride off by the row width
would move or overwrite rows)."""

from __future__ import annotations

import numpy as np
import pytest

from smfc_fmi.build.cffi_build import build_controller
from smfc_fmi.describe import Controller

pytestmark = pytest.mark.c

ROWS = np.array([[0.5, -1.0], [0.25, 2.0], [-0.75, 0.125], [1.5, -0.5]])


def _plan():
    c = Controller("batch_rows", 0.01)
    a = c.input("a", 0.0, range=(-4.0, 4.0))
    b = c.input("b", 0.0, range=(-4.0, 4.0))
    x = c.state("x", 0.0, (-100.0, 100.0))
    c.update(x, x + a, method="assign")
    c.output("p", c.signal("p", a + 2.0 * b))
    c.output("q", c.signal("q", a - b))
    c.output("r", c.signal("r", x + 0.0))
    return c.lower()


@pytest.mark.parametrize("numeric", ["float64", "q16.16"])
def test_batch_rows_match_single_steps(numeric: str) -> None:
    ctrl = build_controller(_plan(), numeric)
    ctrl.reset()
    y, flags = ctrl.step_batch(ROWS)
    ctrl.reset()
    singles = [ctrl.step(list(row)) for row in ROWS]
    assert y.tolist() == [list(s[0]) for s in singles]
    assert flags.tolist() == [s[1] for s in singles] == [0, 0, 0, 0]
    a, b = ROWS[:, 0], ROWS[:, 1]
    assert y[:, 0].tolist() == (a + 2.0 * b).tolist() and y[:, 1].tolist() == (a - b).tolist()
    assert y[:, 2].tolist() == [0.0, 0.5, 0.75, 0.0]  # x_k = a_0 + ... + a_{k-1}
