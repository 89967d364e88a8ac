"""Where the evaluations of a sweep or a campaign run: in this process (``workers=1``), in
local processes (:class:`concurrent.futures.ProcessPoolExecutor`, the default) or on a Dask
cluster when a scheduler address is given (``--scheduler``, or ``SMFC_DASK_SCHEDULER``).

An evaluation is a :class:`Job` (the SPEC file and run name, picklable: every worker loads the
SPEC once) and a mapping of overrides; results come back in submission order whatever the
executor, so a seeded campaign gives the same front everywhere.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

from ..describe.experiment import Run
from ..errors import SimulationError
from ..plan import Plan
from ..sim.evaluate import evaluate, prepare
from ..spec_file import load_spec

#: the environment variable naming a Dask scheduler
SCHEDULER_ENV = "SMFC_DASK_SCHEDULER"

Metrics = dict[str, float | None | str]
Progress = Callable[[int, int], None]


@dataclass(frozen=True)
class Job:
    """What to evaluate: run ``run`` of SPEC ``spec`` with ``master`` (see sim/evaluate.py)."""

    spec: str
    run: str
    master: str = "fmu"

    def load(self) -> tuple[Run, Plan]:
        """The run and its plan (loaded once per process)."""
        key = (self.spec, os.stat(self.spec).st_mtime_ns, self.run)
        if key not in _LOADED:
            s = load_spec(self.spec)
            if s.experiment is None:
                raise SimulationError(f"{self.spec} declares no EXPERIMENT")
            run = s.experiment.run(self.run)
            if not isinstance(run, Run):
                raise SimulationError(f"{self.spec}: {self.run} is a system; sweeps and tuning "
                                      "take a run of one controller and one plant")
            _LOADED[key] = (run, s.plans[run.name])
        return _LOADED[key]

    def prepare(self) -> None:
        """Build the controller and plant into the caches before the evaluations fan out."""
        prepare(*self.load(), self.master)


_LOADED: dict[tuple[str, int, str], tuple[Run, Plan]] = {}


def make_job(spec: str | Path, run: str, master: str = "fmu") -> Job:
    """A :class:`Job` with the SPEC's absolute path (workers may run elsewhere)."""
    return Job(str(Path(spec).resolve()), run, master)


def run_job(job: Job, overrides: Mapping[str, float]) -> Metrics:
    """The metrics of one point; a simulation that fails (e.g. a non-finite signal: an unstable
    design) gives ``{"error": message}`` instead of stopping the sweep."""
    run, plan = job.load()
    try:
        return dict(evaluate(run, overrides, job.master, plan))
    except SimulationError as exc:
        return {"error": str(exc)}


class Executor(Protocol):
    def map(self, job: Job, points: Sequence[Mapping[str, float]],
            progress: Progress | None = None) -> list[Metrics]: ...


class Serial:
    """Every evaluation in this process, in order."""

    def map(self, job: Job, points: Sequence[Mapping[str, float]],
            progress: Progress | None = None) -> list[Metrics]:
        out = []
        for i, p in enumerate(points):
            out.append(run_job(job, p))
            if progress is not None:
                progress(i + 1, len(points))
        return out


class Local:
    """A pool of ``workers`` local processes: forked from this one when it runs one thread
    (cheap: the SPEC and builds are loaded already), else started by a fork server (forking a
    process with threads, e.g. a Dask client's, can deadlock the child)."""

    def __init__(self, workers: int) -> None:
        method = "fork" if threading.active_count() == 1 else "forkserver"
        if method not in multiprocessing.get_all_start_methods():
            method = "spawn"
        self.pool = ProcessPoolExecutor(max_workers=workers,
                                        mp_context=multiprocessing.get_context(method))

    def map(self, job: Job, points: Sequence[Mapping[str, float]],
            progress: Progress | None = None) -> list[Metrics]:
        futures = {self.pool.submit(run_job, job, dict(p)): i for i, p in enumerate(points)}
        out: list[Metrics | None] = [None] * len(points)
        for done, fut in enumerate(as_completed(futures), 1):
            out[futures[fut]] = fut.result()
            if progress is not None:
                progress(done, len(points))
        return [m for m in out if m is not None]

    def close(self) -> None:
        self.pool.shutdown()


class Dask:
    """The workers of the Dask scheduler at ``address`` (dask.distributed)."""

    def __init__(self, address: str) -> None:
        from distributed import Client

        self.client = Client(address)

    def map(self, job: Job, points: Sequence[Mapping[str, float]],
            progress: Progress | None = None) -> list[Metrics]:
        from distributed import as_completed as dask_completed

        futures = [self.client.submit(run_job, job, dict(p), pure=False) for p in points]
        for done, _ in enumerate(dask_completed(futures), 1):
            if progress is not None:
                progress(done, len(points))
        results: list[Metrics] = self.client.gather(futures)
        return results

    def close(self) -> None:
        self.client.close()


@contextmanager
def executor(scheduler: str | None = None, workers: int | None = None) -> Iterator[Any]:
    """A Dask executor when ``scheduler`` (or ``SMFC_DASK_SCHEDULER``) names a scheduler, else
    local processes (``workers``, default the CPU count; 1 = this process)."""
    address = scheduler or os.environ.get(SCHEDULER_ENV) or None
    ex: Serial | Local | Dask
    if address:
        ex = Dask(address)
    elif (workers or os.cpu_count() or 1) <= 1:
        ex = Serial()
    else:
        ex = Local(workers or os.cpu_count() or 1)
    try:
        yield ex
    finally:
        if not isinstance(ex, Serial):
            ex.close()


__all__ = ["Dask", "Executor", "Job", "Local", "SCHEDULER_ENV", "Serial", "executor", "make_job",
           "run_job"]
