"""A finite input whose output overflows flags FLAG_NONFINITE on that very step (the check
reads the outputs the step has just written, README "Step semantics"), and the next finite
step is clean again: float64 and float32 C against the float64 reference."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

import smfc_fmi as sf
from smfc_fmi.build.cffi_build import build_controller
from smfc_fmi.reference import ReferenceController

pytestmark = pytest.mark.c

#: x^2 overflows the numeric's largest finite value while x itself is finite in it
BIG = {"float64": 1e200, "float32": 1e20}


def _plan() -> sf.plan.Plan:
    c = sf.Controller("ovf", 0.01)
    x = c.input("x", range=(-1e300, 1e300))
    c.output("y", c.signal("y", x * x))
    c.output("x_out", x)
    return c.lower()


@pytest.mark.parametrize("numeric", ["float64", "float32"])
def test_an_overflowing_output_flags_its_own_step(numeric: str, tmp_path: Path) -> None:
    plan = _plan()
    c = build_controller(plan, numeric, build_root=tmp_path)
    big = BIG[numeric]
    assert c.step([2.0]) == ((4.0, 2.0), 0)
    (y, x_out), flags = c.step([big])
    assert y == math.inf and x_out == pytest.approx(big, rel=1e-7)
    assert flags == sf.FLAG_NONFINITE
    assert c.step([-3.0]) == ((9.0, -3.0), 0)   # the flag is the step's own
    if numeric == "float64":
        ref = ReferenceController(plan)
        assert [ref.step([v])[1] for v in (2.0, big, -3.0)] == [0, sf.FLAG_NONFINITE, 0]
