"""``smfc run``: every run of an experiment through co-simulation and SIL, with metrics,
CSV results, the FMUs used and plots in one output directory."""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..backends import NUMERICS, get
from ..build.fmu import controller_fmu
from ..describe.experiment import Experiment, Run
from ..describe.system import System
from ..errors import DescriptionError
from ..plan import Plan
from ..target.build import TARGET_NUMERICS
from .cmaster import run_compiled
from .evaluate import check_engine, cosimulate_fmus
from .fuzzy_plots import plot_plan
from .loop import Trajectory, closed_loop
from .metrics import summarize
from .overrides import split, with_plant_parameters
from .pil import pil_summary
from .plant import copy_plant_fmu, plant_component
from .plots import plot_comparison, plot_events, plot_run
from .sil import set_parameters, sil_controller
from .system_run import run_by_system, system_entry

Log = Callable[[str], None]


def _progress(log: Log, label: str) -> Callable[[float], None]:
    marks = iter((0.25, 0.5, 0.75, 1.0))
    nxt: list[float | None] = [next(marks)]

    def cb(frac: float) -> None:
        while nxt[0] is not None and frac >= nxt[0]:
            log(f"  {label}: {int(nxt[0] * 100)} %")
            nxt[0] = next(marks, None)

    return cb


def cosimulate(run: Run, plan: Plan, fmu_dir: Path, log: Log = print,
               parameters: Mapping[str, float] | None = None,
               numeric: str = "float64", engine: str = "c") -> Trajectory:
    """Controller FMU (in ``numeric``: q16.16 runs the fixed-point C) + plant FMU in the
    closed-loop master; both FMUs come from the build cache and are copied to ``fmu_dir``;
    ``parameters`` are tunable controller parameters set before initialisation. ``engine``
    "c" runs the compiled master (:mod:`.cmaster`; a Model Exchange plant falls back to the
    Python master, logged), "python" :func:`.loop.closed_loop` on fmpy's FMU classes (the same
    trajectory bit for bit)."""
    check_engine(engine)
    if run.master == "jacobi":
        if numeric != "float64":
            raise DescriptionError(f"run[{run.name}].master", run.master,
                                   f"a jacobi run co-simulates the float64 FMU, not {numeric}")
        return run_by_system(run, fmu_dir, parameters, engine)
    ctrl_path = fmu_dir / (f"{plan.name}.fmu" if numeric == "float64"
                           else f"{plan.name}-{numeric}.fmu")
    shutil.copyfile(controller_fmu(plan, numeric), ctrl_path)
    plant_path = copy_plant_fmu(run.plant, fmu_dir)
    if engine == "c" and run.plant.interface.kind != "cs":
        log(f"[{run.name}] Model Exchange plant: the Python master integrates it")
    elif engine == "c":
        log("  co-simulation: compiled master")
        if not parameters:
            return run_compiled(run, controller=ctrl_path, plant=plant_path)
        traj = run_compiled(run, [dict(parameters)], controller=ctrl_path, plant=plant_path)[0]
        if isinstance(traj, Exception):
            raise traj
        return traj
    return cosimulate_fmus(run, plan, ctrl_path, plant_path, parameters,
                           _progress(log, "co-simulation"))


def sil(run: Run, plan: Plan, numeric: str, log: Log = print,
        parameters: Mapping[str, float] | None = None) -> tuple[Trajectory, dict]:
    """The cffi-built controller against the plant FMU, the reference in lockstep (both with
    the tunable controller ``parameters`` set)."""
    ctrl = set_parameters(sil_controller(plan, numeric), parameters or {})
    plant = plant_component(run.plant)
    try:
        traj = closed_loop(run, ctrl, plant, plan.sample_time, _progress(log, f"SIL {numeric}"))
    finally:
        plant.close()
    rep = ctrl.lockstep.report()
    rep["no_fire_steps"] = ctrl.no_fire_steps
    return traj, rep


def max_abs_difference(a: Trajectory, b: Trajectory) -> float:
    """Largest |a - b| over the columns the two trajectories share."""
    common = [k for k in a.columns if k in b.columns]
    return float(max(np.max(np.abs(a[k] - b[k])) for k in common))


def unsupported(plan: Plan, numeric: str) -> str | None:
    """Why ``plan`` cannot be built in ``numeric`` (None when it can): the backend's
    ``supports`` (the IR printed in its arithmetic), not a render of every file."""
    try:
        get(numeric).supports(plan)
    except DescriptionError as exc:
        return str(exc)
    return None


def run_experiment(exp: Experiment, out: str | Path, numerics: Sequence[str] = NUMERICS,
                   only: Sequence[str] | None = None, log: Log = print,
                   plots: bool = True, pil: bool = False, master: str | None = None,
                   parameters: Mapping[str, float] | None = None, engine: str = "c") -> dict:
    """Run ``exp`` (or the runs named in ``only``); write everything under ``out`` (the PNG
    plots only with ``plots``). With ``pil`` each run of a target numeric (q16.16, float32) is
    also run processor-in-the-loop (``summary["pil"][run][numeric]``, :func:`.pil.pil_summary`).
    ``engine`` ("c" or "python") runs the co-simulation (:func:`cosimulate`;
    ``summary["engine"]``).

    Each run is co-simulated as FMUs (the metrics of ``summary["runs"]``) and run as SIL in each
    of ``numerics`` the controller supports (``summary["sil"][run][numeric]``, with its own
    metrics); a numeric the controller cannot be rendered in is reported as skipped.
    The plots of every fuzzy system of a run's controller go to ``fuzzy/<run>/``.
    ``master`` ("gauss-seidel" or "jacobi") overrides every run's master; a
    :class:`~smfc_fmi.describe.system.System` entry runs through :func:`.system_run.system_entry`.
    ``parameters`` overrides tunable controller and plant (``plant.NAME``) parameters of every
    run at run time (:mod:`.overrides`; no C is rebuilt).
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    fmu_dir = out / "fmus"
    fmu_dir.mkdir(exist_ok=True)
    runs = [exp.run(n) for n in only] if only else list(exp.runs)
    if master is not None:
        runs = [r.with_master(master) if isinstance(r, System) else replace(r, master=master)
                for r in runs]
    summary: dict = {"experiment": exp.name, "engine": check_engine(engine), "runs": {},
                     "sil": {}, **({"pil": {}} if pil else {})}
    done: dict[str, tuple[Run, Trajectory]] = {}
    for run in runs:
        if isinstance(run, System):
            if parameters:
                raise DescriptionError("parameters", sorted(parameters), f"system {run.name} "
                                       "takes its overrides as System.parameters "
                                       "('component.parameter')")
            summary["runs"][run.name], summary["sil"][run.name] = system_entry(run, out, fmu_dir, log, engine)
            continue
        plan = run.controller.lower()
        ov = split(run, plan, parameters)
        if pil and ov.controller:
            raise DescriptionError("parameters", sorted(ov.controller), "PIL runs the firmware "
                                   "with the declared values: no controller overrides with pil")
        run = with_plant_parameters(run, ov.plant)
        log(f"[{run.name}] controller {plan.name} (plan {plan.digest[:12]})")
        (out / f"{run.name}_plan.json").write_text(plan.json)
        traj = cosimulate(run, plan, fmu_dir, log, ov.controller, engine=engine)
        traj.write_csv(out / f"{run.name}.csv")
        metrics = summarize(run, traj)
        summary["sil"][run.name] = {}
        for numeric in numerics:
            why = unsupported(plan, numeric)
            if why is not None:
                log(f"[{run.name}] SIL {numeric} skipped: {why}")
                summary["sil"][run.name][numeric] = {"skipped": why}
                continue
            s_traj, rep = sil(run, plan, numeric, log, ov.controller)
            s_traj.write_csv(out / f"{run.name}_sil_{numeric}.csv")
            rep["fmu_vs_sil_max_abs_diff"] = max_abs_difference(traj, s_traj)
            rep["metrics"] = summarize(run, s_traj)
            summary["sil"][run.name][numeric] = rep
            metrics[f"sil_{numeric.replace('.', '_')}_max_rel_diff"] = rep["max_rel_diff"]
            if numeric == "float64":
                metrics["fmu_vs_sil_max_abs_diff"] = rep["fmu_vs_sil_max_abs_diff"]
                metrics["no_fire_steps"] = rep["no_fire_steps"]
            if pil and numeric in TARGET_NUMERICS:
                log(f"[{run.name}] PIL {numeric} (emulated Cortex-M3), without and with the "
                    "computation delay")
                p_rep = pil_summary(run, plan, numeric, s_traj, out)
                summary["pil"].setdefault(run.name, {})[numeric] = p_rep
                metrics[f"pil_{numeric.replace('.', '_')}_vs_sil_max_abs_diff"] = \
                    p_rep["vs_sil_trajectory_max_abs_diff"]
        summary["runs"][run.name] = metrics
        if plots:
            plot_run(run, traj, out / f"{run.name}.png")
            plot_events(run, traj, out / run.name)
            if plan.fuzzy_systems:
                plot_plan(plan, out / "fuzzy" / run.name)
        done[run.name] = (run, traj)
        log(f"[{run.name}] " + ", ".join(f"{k} = {v:.6g}" if isinstance(v, float) else
                                         f"{k} = {v}" for k, v in metrics.items()))
    if plots and len(done) > 1:
        plot_comparison(done, out / "comparison.png")
    (out / "summary.json").write_text(json.dumps(summary, indent=2, sort_keys=True) + "\n")
    return summary
