"""Closed-loop figures of merit written to summary.json."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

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


def effort(t: np.ndarray, u: np.ndarray) -> float:
    """Integral of u^2 by the trapezoidal rule (the control energy)."""
    return float(np.trapezoid(np.square(u), t))


def _window(t: np.ndarray, start: float, end: float) -> np.ndarray:
    """The samples in [start, end) (to 1e-9 relative: sample times are k T in floating point)."""
    def eps(x: float) -> float:
        return 0.0 if math.isinf(x) else 1e-9 * max(1.0, abs(x))

    return (t >= start - eps(start)) & (t < end - eps(end))


def settling(t: np.ndarray, e: np.ndarray, band: float, start: float, end: float) -> float | None:
    """Time from ``start`` after which |e| stays below ``band`` over the samples in
    [start, end): 0 when it never leaves the band, None when it is outside at the last one."""
    sel = _window(t, start, end)
    if not np.any(sel):
        return None
    if not np.any(np.abs(e[sel]) >= band):
        return 0.0
    r = reaching_time(t[sel], e[sel], band)
    return None if r is None else r - start


def event_metrics(t: np.ndarray, e: np.ndarray, band: float, events: Sequence[float],
                  sfx: str) -> dict[str, float | None]:
    """settling_time (before the first event) and, per event k = 1, 2, ...,
    recovery_time_k (from the event until |e| stays below ``band`` up to the next event or
    the end) and peak_error_k (largest |e| in that window)."""
    ends = [*events, math.inf]
    out: dict[str, float | None] = {f"settling_time{sfx}": settling(t, e, band, float(t[0]), ends[0])}
    for k, (a, b) in enumerate(zip(events, ends[1:]), start=1):
        out[f"recovery_time{sfx}_{k}"] = settling(t, e, band, a, b)
        sel = _window(t, a, b)
        out[f"peak_error{sfx}_{k}"] = float(np.max(np.abs(e[sel]))) if np.any(sel) else None
    return out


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
    """iae, final_abs_error, reaching_time, chattering, max_abs_u and effort; with a ``band``
    the settling time and, per event, the recovery time and peak error (:func:`event_metrics`).
    Suffixed with the output name (or its ``run.labels`` entry) when a run tracks several
    outputs or has several control signals, or when the output has a label."""
    t = traj.time
    out: dict[str, float | None] = {}
    labels: Mapping[str, str] = getattr(run, "labels", {})
    band: float | None = getattr(run, "band", None)

    def suffix(name: str, several: bool) -> str:
        return f"_{labels.get(name, name)}" if several or name in labels else ""

    for y, r in run.track.items():
        e = traj[y] - traj[r]
        sfx = suffix(y, len(run.track) > 1)
        out["iae" + sfx] = iae(t, e)
        out["final_abs_error" + sfx] = float(abs(e[-1]))
        if band is not None:
            out.update(event_metrics(t, e, band, getattr(run, "events", ()), sfx))
    out["reaching_time"] = reaching_time(t, traj[run.surface], run.boundary)
    for u in run.control:
        sfx = suffix(u, len(run.control) > 1)
        out["chattering" + sfx] = chattering(t, traj[u])
        out["max_abs_u" + sfx] = float(np.max(np.abs(traj[u])))
        out["effort" + sfx] = effort(t, traj[u])
    for k, v in out.items():
        if v is not None and not math.isfinite(v):
            out[k] = None
    return out
