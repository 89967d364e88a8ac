"""PNG plots of closed-loop runs (book Fig. 4.4-4.5 style), headless."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..describe.experiment import Run  # noqa: E402
from ..elements import split  # noqa: E402
from .loop import Trajectory  # noqa: E402


def _panels(run: Run, traj: Trajectory) -> list[tuple[str, list[str]]]:
    outs = [o[0] for o in run.controller.outputs]
    panels = [(f"{y} and reference", [y, r]) for y, r in run.track.items()]
    panels += [(f"control {u}", [u]) for u in run.control]
    panels.append((f"sliding variable {run.surface}", [run.surface]))
    rest = [o for o in outs if o not in run.control and o != run.surface and o in traj.columns]
    vectors: dict[str, list[str]] = {}  # the elements of a vector output share one axes
    for o in rest:
        vectors.setdefault(split(o)[0], []).append(o)
    panels += [(base, names) for base, names in vectors.items()]
    return panels


def plot_run(run: Run, traj: Trajectory, path: Path) -> Path:
    """One figure per run: tracked outputs with references, control, s and the other outputs."""
    panels = _panels(run, traj)
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.2 * len(panels)), sharex=True)
    for ax, (title, names) in zip(axes, panels):
        for n in names:
            ax.plot(traj.time, traj[n], lw=0.8, label=n)
        if title.startswith("sliding"):
            for b in (run.boundary, -run.boundary):
                ax.axhline(b, color="grey", lw=0.5, ls="--")
        ax.set_title(title, fontsize=9)
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(f"{run.name}: {run.controller.description}", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_events(run: Run, traj: Trajectory, stem: Path, before: float = 5.0,
                after: float = 15.0) -> list[Path]:
    """Per event of ``run.events`` (a load step), ``<stem>_event<k>.png``: the tracked outputs,
    their references and the controls from ``before`` s before to ``after`` s after it (the
    book's Figs. 6.8-6.9; the control axes are the magnified view of Fig. 6.10)."""
    paths = []
    t = traj.time
    for k, at in enumerate(getattr(run, "events", ()), start=1):
        sel = (t >= at - before) & (t <= at + after)
        names = [[y, r] for y, r in run.track.items()] + [[u] for u in run.control]
        fig, axes = plt.subplots(len(names), 1, figsize=(8, 2.0 * len(names)), sharex=True)
        for ax, group in zip(axes, names):
            for n in group:
                ax.plot(t[sel], traj[n][sel], lw=0.8, label=n)
            ax.axvline(at, color="grey", lw=0.5, ls="--")
            ax.grid(True, lw=0.3)
            ax.legend(fontsize=7, loc="upper right")
        axes[-1].set_xlabel("time [s]")
        fig.suptitle(f"{run.name}: event {k} at {at:g} s", fontsize=10)
        fig.tight_layout()
        path = stem.parent / f"{stem.name}_event{k}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


def plot_comparison(runs: Mapping[str, tuple[Run, Trajectory]], path: Path) -> Path:
    """All runs overlaid: tracking error, control, sliding variable and every other output."""
    first_run, first_traj = next(iter(runs.values()))
    panels = _panels(first_run, first_traj)
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.2 * len(panels)), sharex=True)
    for ax, (title, names) in zip(axes, panels):
        for name, (_, traj) in runs.items():
            if names[0] in traj.columns:
                ax.plot(traj.time, traj[names[0]], lw=0.8, label=name)
        if len(names) == 2:
            ax.plot(first_traj.time, first_traj[names[1]], "k--", lw=0.8, label=names[1])
        ax.set_title(title, fontsize=9)
        ax.grid(True, lw=0.3)
        ax.legend(fontsize=7, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path

