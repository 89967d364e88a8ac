"""A source FMU (templates/source/model.c.j2) at the rows around the end of its table: row
round(t / h) up to the last one, N_ROWS - 1, and at t = N_ROWS h and (N_ROWS + 1) h -- row
indices one and two past the table -- the last row again (never a read past it)."""

from __future__ import annotations

from pathlib import Path

import pytest
from fmu_raw import Raw

from smfc_fmi.build.source_fmu import source_fmu, source_tables
from smfc_fmi.describe.system import System
from smfc_fmi.spec_file import load_spec

pytestmark = pytest.mark.c

TWO = Path(__file__).resolve().parents[1] / "examples" / "two_pendulums.py"


def test_rows_at_and_just_past_the_end(tmp_path: Path) -> None:
    from fmpy import extract

    two = load_spec(TWO).experiment.runs[0]
    assert isinstance(two, System)
    outs, _, rows = source_tables(two, "ref")
    h = float(two.step or 0.0)
    n = len(rows)
    assert n > 3 and rows[-1] != rows[-2]
    fmu = source_fmu(two, "ref", tmp_path / "build")
    r = Raw(fmu, extract(str(fmu), str(tmp_path / "ref")))
    try:
        t0 = (n - 3) * h
        r.init(t0=t0)
        assert r.get(outs) == (0, rows[n - 3])
        t = t0
        for k, want in ((n - 2, rows[n - 2]), (n - 1, rows[-1]), (n, rows[-1]),
                        (n + 1, rows[-1])):
            assert r.step(t, k * h - t) == 0
            t = k * h
            assert r.get(outs) == (0, want), k
    finally:
        r.free()
