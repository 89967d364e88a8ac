"""steps_of: the macro steps of a compiled run, refused unless a whole positive number."""

from __future__ import annotations

import pytest

from smfc_fmi.errors import SimulationError
from smfc_fmi.sim.cmaster import steps_of


def test_whole_numbers_of_steps() -> None:
    assert steps_of("r", 1.0, 0.01) == 100
    assert steps_of("r", 0.01, 0.01) == 1
    assert steps_of("r", 3 * 0.1, 0.1) == 3  # 0.30000000000000004: within the tolerance


@pytest.mark.parametrize("stop_time", [0.0, 0.004, 0.015, -0.01])
def test_zero_negative_and_fractional_step_counts_are_refused(stop_time: float) -> None:
    """stop_time = 0 is a whole number of steps (0 of them) but not a run."""
    with pytest.raises(SimulationError, match=rf"^run\[r\]\.stop_time = {stop_time!r} is not "
                                              r"a whole number of steps of 0\.01$"):
        steps_of("r", stop_time, 0.01)
