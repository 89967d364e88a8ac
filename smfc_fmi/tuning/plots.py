"""PNG plots of sweeps (metric vs parameter, heat maps of two-parameter grids) and of tuning
campaigns (Pareto front, hypervolume per generation), headless."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _values(rows: Sequence[Mapping[str, Any]], key: str) -> np.ndarray:
    """The column ``key`` as floats (NaN where missing: a failed point or a None metric)."""
    return np.array([float(r[key]) if isinstance(r.get(key), (int, float)) else np.nan
                     for r in rows])


def metric_vs_parameter(rows: Sequence[Mapping[str, Any]], params: Sequence[str],
                        metrics: Sequence[str], path: Path) -> Path:
    """One panel per (metric, parameter): the metric of every point against the parameter."""
    fig, axes = plt.subplots(len(metrics), len(params), squeeze=False,
                             figsize=(4.2 * len(params), 2.4 * len(metrics)))
    for i, m in enumerate(metrics):
        y = _values(rows, m)
        for j, p in enumerate(params):
            ax = axes[i][j]
            x = _values(rows, p)
            if len(params) == 1:
                order = np.argsort(x, kind="stable")
                ax.plot(x[order], y[order], ".-")
            else:
                ax.plot(x, y, ".", alpha=0.7)
            ax.set_xlabel(p)
            ax.set_ylabel(m)
            ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def heat_map(rows: Sequence[Mapping[str, Any]], px: str, py: str, xs: Sequence[float],
             ys: Sequence[float], metric: str, path: Path) -> Path:
    """The metric over a grid of ``px`` x ``py`` (rows in product order, ``px`` slowest)."""
    z = _values(rows, metric).reshape(len(xs), len(ys)).T
    fig, ax = plt.subplots(figsize=(6, 4.5))
    mesh = ax.pcolormesh(np.asarray(xs), np.asarray(ys), np.ma.masked_invalid(z),
                         shading="nearest")
    fig.colorbar(mesh, ax=ax, label=metric)
    ax.set_xlabel(px)
    ax.set_ylabel(py)
    ax.set_title(metric)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def pareto(front: np.ndarray, names: Sequence[str], path: Path, chosen: int | None = None,
           others: np.ndarray | None = None, baseline: np.ndarray | None = None) -> Path:
    """Every pair of objectives: the front (and every evaluated point, the chosen design and
    the baseline design when given)."""
    k = len(names)
    pairs = [(i, j) for i in range(k) for j in range(i + 1, k)] or [(0, 0)]
    fig, axes = plt.subplots(1, len(pairs), squeeze=False, figsize=(4.4 * len(pairs), 4))
    for ax, (i, j) in zip(axes[0], pairs):
        if others is not None and len(others):
            ax.plot(others[:, i], others[:, j], ".", color="0.8", label="evaluated")
        ax.plot(front[:, i], front[:, j], "o", label="Pareto front")
        if chosen is not None:
            ax.plot(front[chosen, i], front[chosen, j], "*", ms=16, color="C3", label="chosen")
        if baseline is not None:
            ax.plot(baseline[i], baseline[j], "s", ms=9, color="k", label="baseline")
        ax.set_xlabel(names[i])
        ax.set_ylabel(names[j])
        ax.grid(True, alpha=0.3)
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def hypervolume(hv: Sequence[float], path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(range(1, len(hv) + 1), hv, "o-")
    ax.set_xlabel("generation")
    ax.set_ylabel("hypervolume")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


__all__ = ["heat_map", "hypervolume", "metric_vs_parameter", "pareto"]
