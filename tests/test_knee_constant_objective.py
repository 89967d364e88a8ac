"""The knee of a front with a constant objective (smfc_fmi/tuning/moo.py).

An objective equal over the whole front (e.g. a saturated g1 = 1 of every design) scales to 0
for every design, so the knee is decided by the other objectives alone: never 0/0 = NaN, which
would make every distance NaN and the knee the first design whatever the front."""

from __future__ import annotations

import numpy as np
import pytest

from smfc_fmi.tuning import moo

pytestmark = pytest.mark.unit


def test_a_constant_objective_does_not_decide_the_knee() -> None:
    # the other objective scaled to [0, 1]: 1, 0.5, 0 -> the last design
    assert moo.knee(np.array([[1.0, 5.0], [0.5, 5.0], [0.0, 5.0]])) == 2
    # (0, 1), (0.25, 0.25), (1, 0) with a third objective constant -> the middle one
    assert moo.knee(np.array([[0.0, 10.0, 7.0], [1.0, 2.5, 7.0], [4.0, 0.0, 7.0]])) == 1
    assert moo.knee(np.array([[7.0, 0.0, 10.0], [7.0, 1.0, 2.5], [7.0, 4.0, 0.0]])) == 1


def test_choose_among_dominating_designs_with_a_constant_objective() -> None:
    front = np.array([[0.0, 10.0, 1.0], [1.0, 2.5, 1.0], [3.0, 0.5, 1.0], [4.0, 0.0, 1.0]])
    # [1], [2], [3] dominate (5, 5, 1): scaled (0, 1), (2/3, 0.2), (1, 0) -> [2]
    assert moo.choose(front, np.array([5.0, 5.0, 1.0])) == 2
    assert moo.choose(front, np.array([0.0, 0.0, 0.0])) == 1  # none does: the front's knee
