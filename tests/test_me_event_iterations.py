"""A Model Exchange FMU whose discrete states never settle (smfc_fmi/sim/me_component): the
event iteration gives up after exactly 100 iterations with a message saying so, and one
that settles on the third iteration enters continuous-time mode with its next time event."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest
from plants.builders import me_plant

from smfc_fmi.errors import SimulationError
from smfc_fmi.sim.me_component import MeComponent

pytestmark = pytest.mark.c


@pytest.fixture(scope="module")
def me_fmu(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return me_plant(tmp_path_factory.mktemp("me_events"), 2)


class _Discrete:
    """A stand-in for NewDiscreteStates: ``needed`` for the first ``settle`` calls."""

    def __init__(self, settle: int, t_next: float | None = None) -> None:
        self.calls, self.settle, self.t_next = 0, settle, t_next

    def __call__(self) -> Any:
        self.calls += 1
        defined = self.t_next is not None
        return (self.calls <= self.settle, False, False, False, defined,
                self.t_next if defined else 0.0)


def test_event_iteration_gives_up_after_100(me_fmu: Path) -> None:
    me = MeComponent(me_fmu, "p")
    try:
        stuck = _Discrete(settle=10**6)
        me._new_discrete_states = stuck
        with pytest.raises(SimulationError,
                           match=r"^p: no stable discrete state after 100 event iterations "
                                 r"at t = 0\.0$"):
            me._event_iteration()
        assert stuck.calls == 100
    finally:
        me.close()


@pytest.mark.parametrize(("t_next", "expected"), [(0.25, 0.25), (None, math.inf)])
def test_event_iteration_settles(me_fmu: Path, t_next: float | None, expected: float) -> None:
    me = MeComponent(me_fmu, "p")
    try:
        settles = _Discrete(settle=2, t_next=t_next)
        me._new_discrete_states = settles
        me._fmu.enterEventMode()  # as at an event: the iteration ends in continuous time
        me._event_iteration()
        assert settles.calls == 3 and me._next_event == expected
    finally:
        me.close()
