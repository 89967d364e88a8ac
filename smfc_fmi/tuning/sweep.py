"""``smfc sweep``: every closed-loop metric of a run over a grid or a seeded sample of its
tunable controller and plant parameters, one build reused for every point.

Writes ``sweep.csv`` (``sweep.parquet`` with pyarrow): one row per point (``point``, the
parameter values, every metric of :func:`smfc_fmi.sim.metrics.summarize`, ``error`` when the
simulation failed), ``sweep.png`` (each metric against each parameter) and, for a grid of two
parameters, ``heatmap_<metric>.png``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from . import plots, table
from .executor import Job, Progress, executor
from .space import Dimension, check, sample


@dataclass
class SweepResult:
    """The rows of a sweep, their columns and the files written."""

    rows: list[dict[str, Any]]
    columns: list[str]
    params: list[str]
    metrics: list[str]
    files: list[Path] = field(default_factory=list)


def sweep(job: Job, dims: Sequence[Dimension], method: str = "grid", n: int | None = None,
          seed: int = 0, out: str | Path | None = None, scheduler: str | None = None,
          workers: int | None = None, progress: Progress | None = None,
          plot: bool = True) -> SweepResult:
    """Evaluate ``job`` at every point of ``dims`` (:func:`.space.sample`); write the table and
    the plots to ``out`` when given."""
    points = sample(dims, method, n, seed)
    run, plan = job.load()
    check(run, plan, dims)  # every name and interval checked before anything runs
    job.prepare()
    with executor(scheduler, workers) as ex:
        results = ex.map(job, points, progress)
    params = [d.name for d in dims]
    rows = [{"point": i, **p, **m} for i, (p, m) in enumerate(zip(points, results))]
    cols = table.columns(rows, ["point", *params])
    if "error" in cols:  # last
        cols.remove("error")
        cols.append("error")
    metrics = [c for c in cols if c not in ("point", "error", *params)]
    res = SweepResult(rows, cols, params, metrics)
    if out is not None:
        res.files = write(res, dims, method, Path(out), plot)
    return res


def write(res: SweepResult, dims: Sequence[Dimension], method: str, out: Path,
          plot: bool = True) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    files = table.write(out / "sweep", res.rows, res.columns)
    if plot and res.metrics:
        files.append(plots.metric_vs_parameter(res.rows, res.params, res.metrics,
                                               out / "sweep.png"))
        if method == "grid" and len(dims) == 2:
            files += [plots.heat_map(res.rows, dims[0].name, dims[1].name, dims[0].grid(),
                                     dims[1].grid(), m, out / f"heatmap_{m}.png")
                      for m in res.metrics]
    return files


__all__ = ["SweepResult", "sweep", "write"]
