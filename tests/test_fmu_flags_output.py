"""The ``flags`` output of a fixed-point controller FMU (templates/fmu/fmu_controller_model.c.j2)
for a step in which no rule fires: y = F(x) has one rule firing for x in (0, 0.5), a parameter k
scales a second output. A doStep with x = 1.5 is OK and reads back flags = 1 (SMFC_FLAG_NO_FIRE)
with y = no_fire; a firing step reads back 0 and the rule's value; k reads back as set. Between
two sample instants (a communication step ending off the sample grid) the flags and outputs of
the last sample are held, whatever the inputs set since."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from fmu_raw import raw

import smfc_fmi as sf
from smfc_fmi.build import fmu as fmub

pytestmark = pytest.mark.c


@pytest.fixture(scope="module")
def plan() -> Any:
    fs = sf.FuzzySystem("g", [sf.Variable("x", (0, 2), {"A": sf.Triangle(0, 0.25, 0.5)})],
                        rules=[sf.Rule(("A",), 1.0)], no_fire=0.75)
    c = sf.Controller("nofireq", sample_time=1e-3)
    x = c.input("x", range=(0.0, 2.0))
    k = c.parameter("k", 2.0)
    c.output("y", c.signal("y", fs(x)))
    c.output("z", c.signal("z", k * x))
    return c.lower()


@pytest.mark.parametrize("version", (2, 3))
def test_no_fire_step_reads_flag_1(version: int, plan: Any, tmp_path: Path) -> None:
    from fmpy import extract

    path = fmub.controller_fmu(plan, "q16.16", version)
    r = raw(version, path, extract(str(path), str(tmp_path / "fmu")))
    names = ["y", "z", fmub.FLAGS_OUTPUT, "k"]
    try:
        r.init({"x": 0.25})
        assert r.step(0.0, 1e-3) == 0
        assert r.get(names) == (0, [1.0, 0.5, 0.0, 2.0])
        assert r.set({"x": 1.5}) == 0
        assert r.step(1e-3, 3e-3) == 0  # three samples, none fires
        assert r.get(names) == (0, [0.75, 3.0, 1.0, 2.0])
        assert r.set({"x": 0.125, "k": 4.0}) == 0
        assert r.step(4e-3, 1e-3) == 0
        assert r.get(names) == (0, [1.0, 0.5, 0.0, 4.0])
    finally:
        r.free()


@pytest.mark.parametrize("version", (2, 3))
def test_flags_held_between_samples(version: int, plan: Any, tmp_path: Path) -> None:
    from fmpy import extract

    path = fmub.controller_fmu(plan, "q16.16", version)
    r = raw(version, path, extract(str(path), str(tmp_path / "fmu")))
    names = ["y", "z", fmub.FLAGS_OUTPUT]
    try:
        r.init({"x": 0.25})
        assert r.set({"x": 1.5}) == 0
        assert r.step(0.0, 0.5e-3) == 0  # the sample at t = 0 fires nothing; ends at 0.5 T
        assert r.get(names) == (0, [0.75, 3.0, 1.0])
        assert r.set({"x": 0.25}) == 0  # no sample instant until t = 1e-3: held
        assert r.get(names) == (0, [0.75, 3.0, 1.0])
        assert r.step(0.5e-3, 1e-3) == 0  # the sample at 1e-3 fires
        assert r.get(names) == (0, [1.0, 0.5, 0.0])
    finally:
        r.free()
