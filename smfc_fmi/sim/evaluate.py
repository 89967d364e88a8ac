"""Closed-loop evaluations of a run with parameter overrides, on either master: the batch
entry point of sweeps and tuning.

``evaluate(run, [{"lam": 8.0}, {"lam": 12.0}])`` gives the metrics of :func:`.metrics.summarize`
per override set (``{"error": message}`` for a run that failed); ``master="c"`` (the
default) runs every set in one call of the compiled master (:mod:`.cmaster`), ``"python"``
one :func:`.loop.closed_loop` per set on fmpy's FMU classes. Both give the same
trajectories bit for bit.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from ..build.fmu import controller_fmu
from ..describe.experiment import Run
from ..errors import DescriptionError, SimulationError
from .cmaster import CompiledMaster
from .fmu_component import FmuComponent
from .loop import Trajectory, closed_loop
from .metrics import summarize
from .overrides import split_overrides
from .plant import plant_component

#: the masters ``smfc run --master`` and :func:`evaluate` accept
MASTERS = ("c", "python")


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


def check_master(master: str) -> str:
    if master not in MASTERS:
        raise DescriptionError("master", master, f"must be one of {MASTERS}")
    return master


def trajectories(run: Run, overrides: Sequence[Mapping[str, float]], master: str = "c",
                 controller: Path | None = None, plant: Path | None = None,
                 ) -> list[Trajectory | SimulationError]:
    """One trajectory (or the SimulationError that ended it) per override set."""
    check_master(master)
    for ov in overrides:  # bad names or values: a DescriptionError before anything runs
        split_overrides(run, ov)
    if master == "c":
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


def evaluate(run: Run, overrides: Sequence[Mapping[str, float]], master: str = "c",
             chunk: int = 16) -> list[dict[str, Any]]:
    """The closed-loop metrics of ``run`` per override set; ``{"error": message}`` for a run
    that failed (an FMU error, a non-finite signal). The compiled master loads the FMUs once
    and runs ``chunk`` sets per C call (the trajectories of one chunk are in memory at once)."""
    check_master(master)
    for ov in overrides:
        split_overrides(run, ov)
    if master == "python":
        return _metrics(run, trajectories(run, overrides, master))
    out: list[dict[str, Any]] = []
    with CompiledMaster(run) as m:
        for i in range(0, len(overrides), max(1, chunk)):
            out += _metrics(run, m.run_overrides(overrides[i:i + max(1, chunk)]))
    return out


__all__ = ["MASTERS", "check_master", "evaluate", "python_trajectory", "trajectories"]
