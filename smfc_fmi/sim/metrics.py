"""Closed-loop figures of merit written to summary.json."""

from __future__ import annotations

import math

import numpy as np

from ..describe.experiment import Run
from ..describe.system import System
from .loop import Trajectory


def reaching_time(t: np.ndarray, s: np.ndarray, boundary: float) -> float | None:
    """First time after which |s| stays below ``boundary`` to the end; None if it never does."""
    outside = np.nonzero(np.abs(s) >= boundary)[0]
    if outside.size == 0:
        return float(t[0])
    last = int(outside[-1])
    return None if last == len(t) - 1 else float(t[last + 1])


def iae(t: np.ndarray, e: np.ndarray) -> float:
    """Integral of |e| by the trapezoidal rule."""
    return float(np.trapezoid(np.abs(e), t))


def chattering(t: np.ndarray, u: np.ndarray) -> float:
    """Total variation of u per second."""
    return float(np.sum(np.abs(np.diff(u))) / (t[-1] - t[0]))


def _finite(out: dict[str, float | None]) -> dict[str, float | None]:
    return {k: None if v is not None and not math.isfinite(v) else v for k, v in out.items()}


def summarize_system(system: System, traj: Trajectory) -> dict[str, float | None]:
    """The metrics of :func:`summarize` for every labelled track, surface and control of a
    system, each suffixed ``_<label>`` (``iae_theta1``, ``reaching_time_s2``, ...)."""
    t = traj.time
    out: dict[str, float | None] = {}
    for label, (y, r) in system.tracks().items():
        e = traj[y] - traj[r]
        out[f"iae_{label}"] = iae(t, e)
        out[f"final_abs_error_{label}"] = float(abs(e[-1]))
    for label, port in system.ports_of("surfaces").items():
        out[f"reaching_time_{label}"] = reaching_time(t, traj[port], system.boundary_of(label))
    for label, port in system.ports_of("control").items():
        out[f"chattering_{label}"] = chattering(t, traj[port])
        out[f"max_abs_u_{label}"] = float(np.max(np.abs(traj[port])))
    return _finite(out)


def summarize(run: Run, traj: Trajectory) -> dict[str, float | None]:
    """iae, final_abs_error, reaching_time, chattering and max_abs_u; suffixed with the output
    name when a run tracks several outputs or has several control signals."""
    t = traj.time
    out: dict[str, float | None] = {}
    several_y = len(run.track) > 1
    for y, r in run.track.items():
        e = traj[y] - traj[r]
        sfx = f"_{y}" if several_y else ""
        out["iae" + sfx] = iae(t, e)
        out["final_abs_error" + sfx] = float(abs(e[-1]))
    out["reaching_time"] = reaching_time(t, traj[run.surface], run.boundary)
    several_u = len(run.control) > 1
    for u in run.control:
        sfx = f"_{u}" if several_u else ""
        out["chattering" + sfx] = chattering(t, traj[u])
        out["max_abs_u" + sfx] = float(np.max(np.abs(traj[u])))
    for k, v in out.items():
        if v is not None and not math.isfinite(v):
            out[k] = None
    return out
