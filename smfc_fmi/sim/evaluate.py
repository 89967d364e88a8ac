"""One closed-loop evaluation: ``evaluate(run, overrides) -> metrics``, what sweeps and tuning
call for every point.

The controller and plant are built once (the build caches) and reused for every value: the
overrides (:mod:`.overrides`) are set at run time. A *master* runs the loop; ``"fmu"`` (the
default) co-simulates the controller FMU with the plant FMU exactly as ``smfc run`` does (its
``summary["runs"]`` metrics, bit for bit), ``"sil"`` steps the cffi build of the controller
(float64) without the reference in lockstep. A faster master is one more entry of
:data:`MASTERS`: a function ``(run, plan, controller parameters) -> Trajectory``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path

from ..build.cffi_build import build_controller
from ..build.fmu import controller_fmu
from ..describe.experiment import Run
from ..errors import DescriptionError
from ..plan import Plan
from .fmu_component import FmuComponent
from .loop import Trajectory, closed_loop
from .metrics import summarize
from .overrides import split, with_plant_parameters
from .plant import plant_component, plant_fmu_file
from .sil import SteppedController

Master = Callable[[Run, Plan, Mapping[str, float]], Trajectory]


def cosimulate_fmus(run: Run, plan: Plan, ctrl_fmu: Path, plant_fmu: Path | None = None,
                    parameters: Mapping[str, float] | None = None,
                    progress: Callable[[float], None] | None = None) -> Trajectory:
    """The controller FMU ``ctrl_fmu`` (tunable ``parameters`` set before initialisation)
    against the run's plant (``plant_fmu``, default its cached FMU) in the closed-loop master."""
    ctrl = FmuComponent(ctrl_fmu, "controller", start_values=dict(parameters or {}))
    try:
        plant = plant_component(run.plant, plant_fmu)
    except BaseException:
        ctrl.close()
        raise
    try:
        return closed_loop(run, ctrl, plant, plan.sample_time, progress)
    finally:
        ctrl.close()
        plant.close()


#: the cached controller FMU of each plan digest (rendering the C to find it costs more than a
#: short run)
_CTRL_FMUS: dict[str, Path] = {}


def _fmu_master(run: Run, plan: Plan, params: Mapping[str, float]) -> Trajectory:
    path = _CTRL_FMUS.get(plan.digest)
    if path is None or not path.is_file():
        path = _CTRL_FMUS[plan.digest] = controller_fmu(plan)
    return cosimulate_fmus(run, plan, path, None, params)


def _sil_master(run: Run, plan: Plan, params: Mapping[str, float]) -> Trajectory:
    impl = build_controller(plan, "float64")
    impl.reset()
    for name, value in params.items():
        impl.set_parameter(name, value)
    plant = plant_component(run.plant)
    try:
        return closed_loop(run, SteppedController(plan, impl), plant, plan.sample_time)
    finally:
        plant.close()


#: the closed-loop masters by name
MASTERS: dict[str, Master] = {"fmu": _fmu_master, "sil": _sil_master}


def prepare(run: Run, plan: Plan, master: str = "fmu") -> None:
    """Build what ``master`` needs for ``run`` into the caches (before evaluations fan out)."""
    plant_fmu_file(run.plant)
    if master == "fmu":
        controller_fmu(plan)
    else:
        build_controller(plan, "float64")


def evaluate(run: Run, overrides: Mapping[str, float] | None = None, master: str = "fmu",
             plan: Plan | None = None) -> dict[str, float | None]:
    """The closed-loop metrics (:func:`.metrics.summarize`) of ``run`` with ``overrides``."""
    if master not in MASTERS:
        raise DescriptionError("master", master, f"unknown; known: {sorted(MASTERS)}")
    plan = plan if plan is not None else run.controller.lower()
    ov = split(run, plan, overrides)
    r = with_plant_parameters(run, ov.plant)
    return summarize(r, MASTERS[master](r, plan, ov.controller))


__all__ = ["MASTERS", "Master", "cosimulate_fmus", "evaluate", "prepare"]
