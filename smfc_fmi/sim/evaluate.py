"""One closed-loop evaluation: ``evaluate(run, overrides) -> metrics``, what sweeps and tuning
call for every point.

The controller and plant are built once (the build caches) and reused for every value: the
overrides (:mod:`.overrides`) are set at run time. A *master* runs the loop; ``"fmu"`` (the
default) co-simulates the controller FMU with the plant FMU exactly as ``smfc run`` does (its
``summary["runs"]`` metrics, bit for bit) on the Python master, ``"c"`` the same FMUs on the
compiled master (:mod:`.cmaster`, the same trajectory bit for bit, ~45x faster), ``"sil"``
steps the cffi build of the controller (float64) without the reference in lockstep. A master is
one entry of :data:`MASTERS`: a function ``(run, plan, controller parameters) -> Trajectory``.

:func:`evaluate_batch` runs many override sets of one run in one call of the compiled master
(the FMUs loaded once), :func:`trajectories` gives their trajectories; ``engine="python"``
runs them one by one on the Python master for debugging.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from ..build.cffi_build import build_controller
from ..build.fmu import controller_fmu
from ..describe.experiment import Run
from ..errors import DescriptionError, SimulationError
from ..plan import Plan
from .cmaster import CompiledMaster, run_compiled
from .fmu_component import FmuComponent
from .loop import Trajectory, closed_loop
from .metrics import summarize
from .overrides import split, split_overrides, with_plant_parameters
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


def _c_master(run: Run, plan: Plan, params: Mapping[str, float]) -> Trajectory:
    path = _CTRL_FMUS.get(plan.digest)
    if path is None or not path.is_file():
        path = _CTRL_FMUS[plan.digest] = controller_fmu(plan)
    traj: Trajectory = run_compiled(run, [dict(params)], controller=path)[0] \
        if params else run_compiled(run, controller=path)
    if isinstance(traj, SimulationError):
        raise traj
    return traj


#: the closed-loop masters by name
MASTERS: dict[str, Master] = {"fmu": _fmu_master, "c": _c_master, "sil": _sil_master}


def prepare(run: Run, plan: Plan, master: str = "fmu") -> None:
    """Build what ``master`` needs for ``run`` into the caches (before evaluations fan out)."""
    plant_fmu_file(run.plant)
    if master in ("fmu", "c"):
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


#: the co-simulation engines of ``smfc run --engine`` and :func:`evaluate_batch`
ENGINES = ("c", "python")


def check_engine(engine: str) -> str:
    if engine not in ENGINES:
        raise DescriptionError("engine", engine, f"must be one of {ENGINES}")
    return engine


def python_trajectory(run: Run, overrides: Mapping[str, float] | None = None,
                      controller: Path | None = None, plant: Path | None = None) -> Trajectory:
    """``run`` with ``overrides`` on the Python master (the controller FMU from the build
    cache unless ``controller`` is given, the plant FMU of the run unless ``plant`` is)."""
    plan = run.controller.lower()
    ctrl_values, plant_values = split_overrides(run, overrides or {})
    ctrl = FmuComponent(controller if controller is not None else controller_fmu(plan),
                        "controller", start_values=ctrl_values)
    try:
        p = plant_component(run.plant, plant, start_values=plant_values)
    except BaseException:
        ctrl.close()
        raise
    try:
        return closed_loop(run, ctrl, p, plan.sample_time)
    finally:
        ctrl.close()
        p.close()


def trajectories(run: Run, overrides: Sequence[Mapping[str, float]], engine: str = "c",
                 controller: Path | None = None, plant: Path | None = None,
                 ) -> list[Trajectory | SimulationError]:
    """One trajectory (or the SimulationError that ended it) per override set."""
    check_engine(engine)
    for ov in overrides:  # bad names or values: a DescriptionError before anything runs
        split_overrides(run, ov)
    if engine == "c":
        with CompiledMaster(run, controller, plant) as m:
            return m.run_overrides(overrides)
    out: list[Trajectory | SimulationError] = []
    for ov in overrides:
        try:
            out.append(python_trajectory(run, ov, controller, plant))
        except SimulationError as exc:
            out.append(exc)
    return out


def _metrics(run: Run, trajs: Sequence[Trajectory | SimulationError]) -> list[dict[str, Any]]:
    return [{"error": str(t)} if isinstance(t, SimulationError) else summarize(run, t)
            for t in trajs]


def evaluate_batch(run: Run, overrides: Sequence[Mapping[str, float]], engine: str = "c",
                   chunk: int = 16) -> list[dict[str, Any]]:
    """The closed-loop metrics of ``run`` per override set; ``{"error": message}`` for a run
    that failed (an FMU error, a non-finite signal). The compiled master loads the FMUs once
    and runs ``chunk`` sets per C call (the trajectories of one chunk are in memory at once)."""
    check_engine(engine)
    for ov in overrides:
        split_overrides(run, ov)
    if engine == "python":
        return _metrics(run, trajectories(run, overrides, engine))
    out: list[dict[str, Any]] = []
    with CompiledMaster(run) as m:
        for i in range(0, len(overrides), max(1, chunk)):
            out += _metrics(run, m.run_overrides(overrides[i:i + max(1, chunk)]))
    return out


__all__ = ["ENGINES", "MASTERS", "Master", "check_engine", "cosimulate_fmus", "evaluate",
           "evaluate_batch", "prepare", "python_trajectory", "trajectories"]
