"""smfc_fmi/sim/sil.set_parameters: tunable parameters go to every stepper a controller has
(the compiled build and its reference, or the reference alone: a missing shadow is skipped),
and a stepper that takes no parameters is refused by name."""

from __future__ import annotations

import pytest
from conftest import load_example

from smfc_fmi.reference import ReferenceController
from smfc_fmi.sim.sil import SteppedController, reference_controller, set_parameters

pytestmark = pytest.mark.unit

PLAN = load_example().controller("conventional").lower()
X = [0.3, -0.2, 0.0, 0.1, 0.0][:len(PLAN.inputs)]


def test_a_reference_alone_takes_the_parameters() -> None:
    ctrl = reference_controller(PLAN)
    assert ctrl.shadow is None
    assert set_parameters(ctrl, {"lam": 12.5, "K0": 1.1}) is ctrl
    tuned = ReferenceController(PLAN)
    tuned.set_parameter("lam", 12.5)
    tuned.set_parameter("K0", 1.1)
    assert ctrl.impl.step(X) == tuned.step(X) != ReferenceController(PLAN).step(X)


def test_a_stepper_without_parameters_is_refused() -> None:
    class Fixed:
        def step(self, inputs: object) -> tuple[tuple[float, ...], int]:
            return (0.0,), 0

        def reset(self) -> None:
            pass

    with pytest.raises(TypeError, match="^Fixed takes no parameters$"):
        set_parameters(SteppedController(PLAN, Fixed()), {"lam": 1.0})
    set_parameters(SteppedController(PLAN, Fixed()), {})  # nothing to set: accepted
