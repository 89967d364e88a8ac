"""Edges of the tuning layer that need no simulation: a dimension's grid without N (its two
ends), the executor chosen for 1 and for several workers, and a campaign whose baseline design
fails (stopped before any generation, naming the run and the failure)."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import EXAMPLE

import smfc_fmi as sf
from smfc_fmi.errors import SimulationError
from smfc_fmi.tuning import executor as ex
from smfc_fmi.tuning import moo
from smfc_fmi.tuning.space import Dimension, dimension

pytestmark = pytest.mark.unit


def test_grid_without_n_is_the_two_ends() -> None:
    assert Dimension("k", 0.5, 2.0).grid() == [0.5, 2.0]
    assert dimension("k", 0.5, 2.0, 4).grid() == [0.5, 1.0, 1.5, 2.0]
    assert dimension("k", 3.0, 3.0, 1).grid() == [3.0]


def test_one_worker_runs_in_this_process(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(ex.SCHEDULER_ENV, raising=False)
    with ex.executor(workers=1) as one:
        assert isinstance(one, ex.Serial)
    with ex.executor(workers=2) as two:
        assert isinstance(two, ex.Local) and two.pool._max_workers == 2
    monkeypatch.setattr(ex.os, "cpu_count", lambda: 1)
    with ex.executor() as default:
        assert isinstance(default, ex.Serial)


def test_failing_baseline_stops_the_campaign(monkeypatch: pytest.MonkeyPatch,
                                             tmp_path: Path) -> None:
    monkeypatch.setattr(ex.Job, "prepare", lambda self: None)  # no build: never simulated
    monkeypatch.setattr(moo, "run_job", lambda job, over: {"error": "u is NaN at t = 0.25"})
    job = sf.make_job(EXAMPLE, "conventional")
    with pytest.raises(SimulationError, match=r"^run conventional: the baseline design fails: "
                       r"u is NaN at t = 0\.25$"):
        moo.tune(job, [dimension("lam", 4.0, 25.0)], ["iae"], 1, 4, 0, tmp_path)
    assert not (tmp_path / "pareto.csv").exists()
