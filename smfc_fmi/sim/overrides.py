"""Parameter overrides of one run, applied at run time (no C is rebuilt).

A name is a tunable controller parameter (``lam``, also written ``controller.lam``) or a plant
parameter prefixed by ``plant.`` (``plant.m``). Controller values are set in the built
controller (FMU start values before initialisation, or ``set_parameter`` of the cffi
build); plant values join the plant's parameters, which are start values of its FMU. The same
values give the same bits as a controller whose declared default is that value (``tests/test_tune.py``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace

from ..describe.experiment import Run
from ..errors import DescriptionError
from ..plan import Plan

#: the prefix of a plant parameter in an override name
PLANT_PREFIX = "plant."
#: the optional prefix of a controller parameter
CONTROLLER_PREFIX = "controller."


@dataclass(frozen=True)
class Overrides:
    """The overrides of a run split by where they go."""

    controller: Mapping[str, float]
    plant: Mapping[str, float]


def split(run: Run, plan: Plan, values: Mapping[str, float] | None) -> Overrides:
    """``values`` checked against ``run`` (DescriptionError naming the parameter): controller
    parameters must be tunable and inside their declared range, plant parameters must be
    parameters of the run's plant."""
    ctrl: dict[str, float] = {}
    plant: dict[str, float] = {}
    params = {q.name: q for q in plan.parameters}
    for name, raw in (values or {}).items():
        where = f"run[{run.name}].parameters[{name}]"
        value = float(raw)
        if not math.isfinite(value):
            raise DescriptionError(where, raw, "must be a finite number")
        if name.startswith(PLANT_PREFIX):
            pname = name[len(PLANT_PREFIX):]
            run.plant._variable(where, pname, ("parameter",))
            plant[pname] = value
            continue
        name = name[len(CONTROLLER_PREFIX):] if name.startswith(CONTROLLER_PREFIX) else name
        q = params.get(name)
        if q is None:
            raise DescriptionError(where, name, f"is not a parameter of controller {plan.name}; "
                                   f"known: {sorted(params)} (plant parameters: "
                                   f"{PLANT_PREFIX}NAME)")
        if not q.tunable:
            raise DescriptionError(where, name, "is a constant, not a tunable parameter")
        if not q.min <= value <= q.max:
            raise DescriptionError(where, value, f"outside the declared range [{q.min}, {q.max}]")
        ctrl[name] = value
    return Overrides(ctrl, plant)


def with_plant_parameters(run: Run, plant: Mapping[str, float]) -> Run:
    """``run`` with ``plant`` joined to its plant's parameters (the plant FMU is the same)."""
    if not plant:
        return run
    return replace(run, plant=replace(run.plant, parameters={**run.plant.parameters, **plant}))


def split_overrides(run: Run, overrides: Mapping[str, float]) -> tuple[dict[str, float], dict[str, float]]:
    """``(controller values, plant start values)`` of one override set for the compiled master:
    :func:`split`, the plant's values joined to its start values
    (:attr:`~smfc_fmi.describe.plant.Plant.start_values`)."""
    ov = split(run, run.controller.lower(), overrides)
    return dict(ov.controller), {**run.plant.start_values, **ov.plant}


__all__ = ["CONTROLLER_PREFIX", "Overrides", "PLANT_PREFIX", "split", "split_overrides",
           "with_plant_parameters"]
