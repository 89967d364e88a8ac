"""MeComponent set/get on an FMI 2 (Real) and an FMI 3 (Float64) Model Exchange FMU
(smfc_fmi/sim/me_component.py: the version picks the setters and getters): start values,
an input set between steps and the derivatives that depend on it, read back exactly.

The FMU is tests/plants/me_pendulum: theta' = dtheta, dtheta' = (g/l) sin theta + u/(m l^2);
with g = 0 and u held over a step, dtheta grows by u h / (m l^2) and theta by dtheta h +
u h^2 / (2 m l^2) (a polynomial: DOP853 integrates it to rounding)."""

from __future__ import annotations

from pathlib import Path

import pytest
from plants.builders import me_plant

from smfc_fmi.errors import SimulationError
from smfc_fmi.sim.me_component import MeComponent

pytestmark = pytest.mark.c


@pytest.fixture(scope="module", params=[2, 3])
def me_fmu(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Path:
    return me_plant(tmp_path_factory.mktemp(f"me{request.param}"), request.param)


def test_start_values_inputs_and_derivatives(me_fmu: Path) -> None:
    me = MeComponent(me_fmu, "p", {"g": 0.0, "m": 2.0, "l": 0.5, "theta0": 0.1,
                                   "dtheta0": -0.4})
    try:
        assert me.get(["theta", "m", "dtheta", "l"]) == [0.1, 2.0, -0.4, 0.5]
        me.set({"u": 1.5})
        assert me.get(["der(dtheta)", "der(theta)", "u"]) == [3.0, -0.4, 1.5]  # 1.5 / 0.5
        h = 0.1
        me.do_step(0.0, h)
        theta, dtheta = me.get(["theta", "dtheta"])
        assert dtheta == pytest.approx(-0.4 + 3.0 * h, abs=1e-14)
        assert theta == pytest.approx(0.1 - 0.4 * h + 1.5 * h * h, abs=1e-14)
        with pytest.raises(SimulationError, match="unknown variable 'v'"):
            me.set({"u": 0.0, "v": 1.0})
    finally:
        me.close()
