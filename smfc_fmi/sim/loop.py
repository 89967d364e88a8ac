"""The closed-loop master: one exchange order for SIL and co-simulation (see component.py)."""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..describe.experiment import Run
from ..errors import SimulationError
from .component import Component


@dataclass
class Trajectory:
    """Sampled closed-loop signals: ``time`` and one array per named column.

    ``warnings`` counts the FMI calls of the run that returned Warning (for example a
    controller input outside its declared range, clamped): the get, set, setup and
    initialisation calls of every FMU component, on the compiled master and on the Python
    master alike (a component that reports no FMI status, such as the SIL controller, adds 0).
    It is not a column: the CSV and equality leave it out."""

    columns: dict[str, np.ndarray]
    #: why a system run ended early (a non-finite signal), None when it ran to the end
    stopped: str | None = None
    #: FMI calls of the run that returned Warning (see above)
    warnings: int = field(default=0, compare=False)

    @property
    def time(self) -> np.ndarray:
        return self.columns["time"]

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def write_csv(self, path: Path) -> Path:
        """CSV (RFC 4180 line ends) with a header row; floats in their shortest repr form, so
        the file round-trips exactly. Columns are names of the description (identifiers), so
        nothing needs quoting."""
        names = list(self.columns)
        cols = [np.asarray(self.columns[n], dtype=float).tolist() for n in names]
        with open(path, "w", newline="") as fh:
            fh.write(",".join(names) + "\r\n")
            fh.writelines(",".join(map(repr, row)) + "\r\n" for row in zip(*cols))
        return path

    @classmethod
    def read_csv(cls, path: Path) -> Trajectory:
        with open(path, newline="") as fh:
            rows = list(csv.reader(fh))
        return cls({n: np.array([float(r[i]) for r in rows[1:]]) for i, n in enumerate(rows[0])})


def warning_count(components: Iterable[object]) -> int:
    """The FMI calls that returned Warning, summed over ``components`` (their ``warnings``
    count, as :class:`.fmu_component.FmuComponent` keeps it; 0 for one without)."""
    return sum(int(getattr(c, "warnings", 0)) for c in components)


def closed_loop(run: Run, controller: Component, plant: Component, h: float,
                progress: Callable[[float], None] | None = None,
                delay: Callable[[], float] | None = None) -> Trajectory:
    """Run ``run`` to its stop time with macro step ``h`` (the controller's sample time).

    ``delay``, when given, is asked after each controller step for its computation time d: the
    plant then runs d with the previous actuator values and h - d with the new ones (0 <= d < h;
    a longer computation is an overrun: SimulationError).

    Columns: time, the plant outputs named in ``run.measure``/``run.track``, the references, and
    every controller output (prefixed by nothing; names are unique in a run).
    :attr:`Trajectory.warnings`: :func:`warning_count` of the controller and the plant.
    """
    n = int(round(run.stop_time / h))
    if n <= 0 or not math.isclose(n * h, run.stop_time, rel_tol=1e-9, abs_tol=1e-12):
        raise SimulationError(f"run[{run.name}].stop_time = {run.stop_time!r} is not a whole "
                              f"number of steps of {h!r}")
    y_names = list(dict.fromkeys([*run.measure.values(), *run.track]))
    c_outs = [o[0] for o in run.controller.outputs]
    measure = [(ci, y_names.index(po)) for ci, po in run.measure.items()]
    ref_names = list(run.references)
    ref_fns = list(run.references.values())
    actuate = [(p_in, c_outs.index(c_out)) for p_in, c_out in run.actuate.items()]
    rows: list[tuple[float, ...]] = []
    every = max(1, n // 20)
    isfinite = math.isfinite
    for k in range(n + 1):
        t = k * h
        y = plant.get(y_names)
        r = [float(fn(t)) for fn in ref_fns]
        inputs = {ci: y[j] for ci, j in measure}
        inputs.update(zip(ref_names, r))
        controller.set(inputs)
        u = controller.get(c_outs)
        rows.append((t, *y, *r, *u))
        if not (all(map(isfinite, y)) and all(map(isfinite, u))):
            raise SimulationError(f"run[{run.name}]: non-finite signal at t = {t!r}")
        if k == n:
            break
        d = delay() if delay is not None else 0.0
        if not 0.0 <= d < h:
            raise SimulationError(f"run[{run.name}]: a computation delay of {d!r} s at t = {t!r} "
                                  f"does not fit in the sample time {h!r} s (overrun)")
        if d > 0.0:
            plant.do_step(t, d)  # the previous actuator values while the step computes
        plant.set({p_in: u[j] for p_in, j in actuate})
        controller.do_step(t, h)
        plant.do_step(t + d, h - d)
        if progress is not None and k % every == 0:
            progress(k / n)
    if progress is not None:
        progress(1.0)
    names = ["time", *y_names, *ref_names, *c_outs]
    table = np.array(rows, dtype=float).reshape(len(rows), len(names))
    return Trajectory({name: table[:, i].copy() for i, name in enumerate(names)},
                      warnings=warning_count((controller, plant)))
