"""MeComponent.do_step refuses a step that does not start at the FMU's time (tolerance
1e-9 x max(1, |t|): absolute below t = 1, relative above) or has no positive finite size
(smfc_fmi/sim/me_component.py)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from plants.builders import me_plant

from smfc_fmi.errors import SimulationError
from smfc_fmi.sim.fmu_component import FmuComponent
from smfc_fmi.sim.me_component import MeComponent

pytestmark = pytest.mark.c


@pytest.fixture(scope="module")
def me_fmu(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return me_plant(tmp_path_factory.mktemp("me_steps"), 2)


def test_the_start_time_tolerance(me_fmu: Path) -> None:
    me = MeComponent(me_fmu, "p", {"g": 0.0})
    try:
        with pytest.raises(SimulationError, match=r"^p: do_step\(1\.5e-09, 0\.01\) at FMU time 0\.0$"):
            me.do_step(1.5e-9, 0.01)
        for h in (0.0, -0.01, math.inf, math.nan):
            with pytest.raises(SimulationError, match=r"do_step\(0\.0, "):
                me.do_step(0.0, h)
        me.do_step(0.5e-9, 0.01)  # within 1e-9 of 0: accepted
        assert me.time == pytest.approx(0.01 + 0.5e-9, abs=1e-15)
    finally:
        me.close()


def test_the_tolerance_is_relative_above_one(me_fmu: Path) -> None:
    me = MeComponent(me_fmu, "p", {"g": 0.0}, start_time=4.0)
    try:
        with pytest.raises(SimulationError, match=r"at FMU time 4\.0$"):
            me.do_step(4.0 + 6e-9, 0.01)  # 1.5e-9 x |t|
        me.do_step(4.0 + 3e-9, 0.01)  # under 4e-9
    finally:
        me.close()


def test_close_is_idempotent(me_fmu: Path) -> None:
    me = MeComponent(me_fmu, "p")
    me.close()
    me.close()  # nothing left to terminate or free


def test_a_model_exchange_fmu_is_no_co_simulation_component(me_fmu: Path) -> None:
    with pytest.raises(SimulationError, match="not an FMI 2.0 or 3.0 co-simulation FMU"):
        FmuComponent(me_fmu, "p")
