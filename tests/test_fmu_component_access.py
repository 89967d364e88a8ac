"""FmuComponent (smfc_fmi/sim/fmu_component.py) on an FMI 3 FMU of a float32 controller:

* get/set over names of several FMI types at once: the FMU declares Float32 variables and the
  Float64 independent variable ``time``; one ``get`` over both types returns every value at
  its own position (one call per type), a one-type list comes back whole, in the order asked;
* warnings and errors: each clamped input is counted as a warning, and a refused call raises
  SimulationError carrying the FMU's last five log messages (the refusal itself last)."""

from __future__ import annotations

from pathlib import Path

import pytest

import smfc_fmi as sf
from smfc_fmi.build import fmu as fmub
from smfc_fmi.errors import SimulationError
from smfc_fmi.sim.fmu_component import FmuComponent

pytestmark = pytest.mark.c


@pytest.fixture(scope="module")
def f32_fmu(tmp_path_factory: pytest.TempPathFactory) -> Path:
    c = sf.Controller("mix", 0.25)
    x = c.input("x", start=0.5, range=(-4.0, 4.0))
    n = c.state("n", 0.0, (0.0, 100.0))
    c.update(n, n + 1.0, method="assign")
    c.output("y", c.signal("y", 2.0 * x + n))
    plan = c.lower()
    return fmub.build_controller_fmu(plan, tmp_path_factory.mktemp("mix") / "mix.fmu",
                                     numeric="float32", fmi_version=3)


def test_get_over_float32_and_float64_names(f32_fmu: Path) -> None:
    c = FmuComponent(f32_fmu, "mix", start_values={"x": 1.25})
    try:
        assert (c.types["x"], c.types["y"], c.types["time"]) == ("Float32", "Float32", "Float64")
        assert c.get(["y", "time", "x"]) == [2.5, 0.0, 1.25]
        for k in range(3):
            c.do_step(0.25 * k, 0.25)
            c.set({"x": -0.75 * k})
            t = 0.25 * (k + 1)
            y = 2.0 * (-0.75 * k) + (k + 1)
            assert c.get(["time", "y", "x"]) == [t, y, -0.75 * k], k
            assert c.get(["x", "y"]) == [-0.75 * k, y]
            assert c.get(["time"]) == [t]
    finally:
        c.close()


def test_warnings_counted_and_the_last_five_messages_in_the_error(f32_fmu: Path) -> None:
    c = FmuComponent(f32_fmu, "mix", logging_on=True)
    try:
        for v in range(5, 12):
            c.set({"x": float(v)})
        assert c.warnings == 7 and c.get(["x"]) == [4.0]  # clamped to the declared range
        with pytest.raises(SimulationError) as e:
            c.do_step(3.0, 0.25)  # not the FMU's time
        msg = str(e.value)
        assert msg.startswith("mix: fmi3DoStep(3.0, 0.25) returned Error: ")
        seen = [v for v in range(5, 12) if f"input x = {v} is outside" in msg]
        assert seen == [8, 9, 10, 11]  # with the refusal: the last five messages
        assert msg.endswith("fmi3DoStep: communication point 3 does not match the FMU time 0")
    finally:
        c.close()
