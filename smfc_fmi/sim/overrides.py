"""Parameter overrides of a run: ``{"lam": 12.0, "plant.m": 1.1}`` split into the values set
on the controller FMU and on the plant FMU before initialisation.

A name is a controller parameter (``lam`` or ``controller.lam``) or a plant variable whose
start value can be set (``m`` or ``plant.m``: a parameter, an input or a variable with
initial exact/approx); a bare name that is both must be qualified. Values must be finite
and, for controller parameters, inside the declared range.
"""

from __future__ import annotations

from collections.abc import Mapping

from ..describe.checks import finite
from ..describe.experiment import Run
from ..errors import DescriptionError

_PREFIXES = ("controller", "plant")


def split_overrides(run: Run, overrides: Mapping[str, float],
                    ) -> tuple[dict[str, float], dict[str, float]]:
    """``(controller values, plant values)``: the plant's are its start values
    (:attr:`~smfc_fmi.describe.plant.Plant.start_values`) with the overrides applied."""
    params = {q.name: q for q in run.controller.parameters}
    plant_vars = {n for n, v in run.plant.interface.variables.items() if v.settable}
    ctrl: dict[str, float] = {}
    plant = dict(run.plant.start_values)
    for key, value in overrides.items():
        where = f"run[{run.name}].overrides[{key}]"
        prefix, _, bare = key.rpartition(".")
        if prefix and prefix not in _PREFIXES:
            raise DescriptionError(where, value, f"unknown component {prefix!r}; write "
                                   "controller.NAME or plant.NAME")
        in_ctrl = bare in params and prefix != "plant"
        in_plant = bare in plant_vars and prefix != "controller"
        if in_ctrl and in_plant:
            raise DescriptionError(where, value, "names a controller parameter and a plant "
                                   f"variable: write controller.{bare} or plant.{bare}")
        if not (in_ctrl or in_plant):
            raise DescriptionError(where, value, f"no such controller parameter "
                                   f"{sorted(params)} or settable plant variable "
                                   f"{sorted(plant_vars)}")
        v = finite(where, value)
        if in_ctrl:
            q = params[bare]
            if not q.min <= v <= q.max:
                raise DescriptionError(where, value, f"outside the parameter's range "
                                       f"{(q.min, q.max)}")
            ctrl[bare] = v
        else:
            plant[bare] = v
    return ctrl, plant


__all__ = ["split_overrides"]
