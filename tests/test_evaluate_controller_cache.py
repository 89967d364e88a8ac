"""The FMU masters of ``evaluate`` (smfc_fmi/sim/evaluate: "fmu" and "c") build the
controller FMU of a plan once per process and again when its file is gone: the first
evaluation of a master (nothing cached) and one after the cached file vanished give the same
metrics as a warm one (the 2 s conventional pendulum run of tests/test_tune.py)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest
from conftest import load_example

import smfc_fmi as sf
from smfc_fmi.sim import evaluate as ev

pytestmark = pytest.mark.c

EX = load_example()
RUN = replace(EX.EXPERIMENT.run("conventional"), stop_time=2.0)
OVER = {"lam": 12.5, "K0": 1.1}


@pytest.fixture(scope="module")
def warm() -> dict:
    return sf.evaluate(RUN, OVER, master="sil")


@pytest.mark.parametrize("master", ["fmu", "c"])
def test_cold_and_vanished_caches_rebuild(master: str, warm: dict, tmp_path: Path,
                                          monkeypatch: pytest.MonkeyPatch) -> None:
    plan = RUN.controller.lower()
    monkeypatch.setattr(ev, "_CTRL_FMUS", {})
    assert sf.evaluate(RUN, OVER, master=master) == warm  # nothing cached
    assert ev._CTRL_FMUS[plan.digest].is_file()
    gone = tmp_path / "gone.fmu"
    ev._CTRL_FMUS[plan.digest] = gone
    assert sf.evaluate(RUN, OVER, master=master) == warm  # the cached file vanished
    assert ev._CTRL_FMUS[plan.digest] != gone and ev._CTRL_FMUS[plan.digest].is_file()
