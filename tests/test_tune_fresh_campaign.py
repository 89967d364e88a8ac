"""Without ``resume`` a campaign starts afresh in an OUT that holds an earlier checkpoint
(smfc_fmi/tuning/moo.py): it neither replays the earlier metrics nor refuses another
configuration; with ``resume`` and no checkpoint it starts afresh too. A campaign whose every
design fails stops with a SimulationError naming the run. The simulations are replaced by an
analytic metric (no build), so each campaign costs a second."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import EXAMPLE

import smfc_fmi as sf
from smfc_fmi.errors import SimulationError
from smfc_fmi.tuning import executor as ex
from smfc_fmi.tuning import moo
from smfc_fmi.tuning.space import dimension

pytestmark = pytest.mark.unit

DIMS = [dimension("lam", 4.0, 25.0)]


@pytest.fixture
def world(monkeypatch: pytest.MonkeyPatch) -> dict[str, float]:
    """The metric iae = offset + (lam - 10)^2 / 100 of every point; with ``fail`` every design
    but the baseline fails."""
    state = {"offset": 0.0, "fail": 0.0}

    def metric(job: ex.Job, over: dict[str, float]) -> ex.Metrics:
        if over and state["fail"]:
            return {"error": "u is NaN at t = 0.5"}
        return {"iae": state["offset"] + (over.get("lam", 10.0) - 10.0) ** 2 / 100.0}

    monkeypatch.setattr(ex.Job, "prepare", lambda self: None)
    monkeypatch.setattr(ex, "run_job", metric)
    monkeypatch.setattr(moo, "run_job", metric)
    return state


def _tune(out: Path, population: int = 4, resume: bool = False) -> moo.TuneResult:
    job = sf.make_job(EXAMPLE, "conventional")
    return moo.tune(job, DIMS, ["iae"], 1, population, 0, out, resume=resume, workers=1,
                    design=False)


def _iae(res: moo.TuneResult) -> list[float]:
    return [e["iae"] for e in res.evaluations]


def test_a_campaign_without_resume_ignores_the_checkpoint(world: dict[str, float],
                                                          tmp_path: Path) -> None:
    first = _iae(_tune(tmp_path, resume=True))  # resume without a checkpoint: a fresh start
    assert len(first) == 4 and all(0.0 <= v <= 2.25 for v in first)
    assert {e["generation"] for e in _tune(tmp_path).evaluations} == {1}
    world["offset"] = 5.0
    again = _iae(_tune(tmp_path))  # the same configuration, other metrics: evaluated anew
    assert again == pytest.approx([v + 5.0 for v in first], rel=0, abs=1e-12)
    other = _tune(tmp_path, population=6)  # another configuration: no resume check
    assert len(other.evaluations) == 6 and min(_iae(other)) >= 5.0
    assert moo.Campaign.load(tmp_path / "checkpoint.json").config["population"] == 6


def test_a_campaign_whose_every_design_fails_names_the_run(world: dict[str, float],
                                                           tmp_path: Path) -> None:
    world["fail"] = 1.0
    with pytest.raises(SimulationError, match=r"^run conventional: every design of the "
                       r"campaign failed to simulate$"):
        _tune(tmp_path)
    assert not (tmp_path / "pareto.csv").exists()
