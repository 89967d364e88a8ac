"""The FMU's report of SMFC_FLAG_DOMAIN (README "Step semantics": the FMU logs flag 4 and
returns OK): a doStep whose controller step takes the log of x <= 0 or the sqrt of x < 0 (in
diagnostic signals that feed no output, so the outputs stay finite) is OK, commits, outputs
the reference's values and logs exactly one logEvents message naming the domain error; a
clean step logs nothing."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from fmu_raw import raw

import smfc_fmi as sf
from smfc_fmi.build import fmu as fmub
from smfc_fmi.reference import ReferenceController

MESSAGE = ("an operation's argument was outside its domain (log of x <= 0, sqrt or pow of x "
           "< 0)")


def _plan() -> Any:
    c = sf.Controller("domain", sample_time=1e-3)
    x = c.input("x", range=(-2.0, 2.0))
    c.signal("log_x", sf.log(x))
    c.signal("root", sf.sqrt(x + 1.0))
    c.output("y", c.signal("y", 2.0 * x - 0.25))
    return c.lower()


PLAN = _plan()
pytestmark = pytest.mark.c


@pytest.mark.parametrize("version", (2, 3))
def test_domain_error_step_is_ok_and_logged(version: int, tmp_path: Path) -> None:
    from fmpy import extract

    path = fmub.controller_fmu(PLAN, "float64", version)
    r = raw(version, path, extract(str(path), str(tmp_path / "fmu")))
    ref = ReferenceController(PLAN)
    try:
        r.init({"x": 0.5})
        r.messages.clear()
        assert r.step(0.0, 1e-3) == 0
        assert r.messages == []  # a clean step says nothing
        assert r.get(["y"]) == (0, [0.75])
        for k, x in enumerate((-0.5, 0.0, -1.5), start=1):  # log(-0.5), log(0), both
            assert r.set({"x": x}) == 0
            r.messages.clear()
            assert r.step(k * 1e-3, 1e-3) == 0
            want, flags = ref.step([x])
            assert flags == sf.FLAG_DOMAIN
            assert r.messages == [(0, "logEvents", f"t = {k * 1e-3:.17g}: {MESSAGE}")], x
            assert r.get(["y"]) == (0, [2.0 * x - 0.25]) and want == (2.0 * x - 0.25,), x
    finally:
        r.free()
