"""A :class:`~smfc_fmi.describe.system.System` entry of ``smfc run``: the FMU
co-simulation with the system's master, a SIL run (float64 controllers, Gauss–Seidel) and
their metrics; and a single :class:`~smfc_fmi.describe.experiment.Run` co-simulated by the
system master (its ``master="jacobi"``), with the run's own column names."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..describe.experiment import Run
from ..describe.system import System
from .loop import Trajectory
from .metrics import summarize_system
from .system_master import run_system

Log = Callable[[str], None]


def max_common_difference(a: Trajectory, b: Trajectory) -> float:
    """Largest |a - b| over the shared columns (rows both have)."""
    n = min(len(a.time), len(b.time))
    common = [k for k in a.columns if k in b.columns and k != "time"]
    return float(max(np.max(np.abs(a[k][:n] - b[k][:n])) for k in common))


def system_entry(system: System, out: Path, fmu_dir: Path, log: Log = print,
                 engine: str = "c") -> tuple[dict, dict]:
    """Run ``system`` as FMUs (CSV ``<name>.csv``; ``engine`` "c": the compiled master when
    it can run the system, else the Python one) and, with a Gauss–Seidel master, as SIL
    float64 (``<name>_sil_float64.csv``); (metrics, sil report)."""
    log(f"[{system.name}] system of {len(system.components)} components, {system.master} "
        f"exchange in the order {' -> '.join(system.order)}")
    traj = run_system(system, "fmu", fmu_dir, engine=engine)
    traj.write_csv(out / f"{system.name}.csv")
    metrics: dict = dict(summarize_system(system, traj))
    if traj.stopped:
        metrics["stopped"] = traj.stopped
    sil: dict = {}
    if system.master == "gauss-seidel":
        s_traj = run_system(system, "sil")
        s_traj.write_csv(out / f"{system.name}_sil_float64.csv")
        sil["float64"] = {"metrics": summarize_system(system, s_traj),
                          "fmu_vs_sil_max_abs_diff": max_common_difference(traj, s_traj)}
        metrics["fmu_vs_sil_max_abs_diff"] = sil["float64"]["fmu_vs_sil_max_abs_diff"]
    else:
        sil["float64"] = {"skipped": "the Jacobi master runs FMU controllers only"}
    return metrics, sil


def run_by_system(run: Run, fmu_dir: Path | None = None,
                  parameters: Mapping[str, float] | None = None, engine: str = "c") -> Trajectory:
    """``run`` co-simulated by the system master (its own ``master``), with the columns of
    :func:`.loop.closed_loop` (time, plant outputs, references, controller outputs);
    ``parameters`` are tunable controller parameters set before initialisation."""
    system = run.system()
    if parameters:
        system = replace(system, parameters={**system.parameters,
                                             **{f"controller.{k}": v for k, v in parameters.items()}})
    traj = run_system(system, "fmu", fmu_dir, engine=engine)
    y_names = list(dict.fromkeys([*run.measure.values(), *run.track]))
    cols = {"time": traj.time, **{y: traj[f"plant.{y}"] for y in y_names},
            **{r: traj[f"references.{r}"] for r in run.references},
            **{o[0]: traj[f"controller.{o[0]}"] for o in run.controller.outputs}}
    return Trajectory(cols, traj.stopped, traj.warnings)


__all__ = ["max_common_difference", "run_by_system", "system_entry"]
