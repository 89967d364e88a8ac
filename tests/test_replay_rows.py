"""build/cffi_build.replay reads one output row per input row, or says which count is short.

A stand-in executable (a shell script, no compiler) prints the driver's row format
``k y_1 ... y_m flags`` (templates/controller/main.c.j2) for some of the steps.
"""

from __future__ import annotations

import stat
from pathlib import Path

import pytest

from smfc_fmi.build.cffi_build import replay
from smfc_fmi.errors import SimulationError


def _driver(tmp_path: Path, rows: str, code: int = 0) -> Path:
    exe = tmp_path / "main_fake"
    exe.write_text(f"#!/bin/sh\nprintf '{rows}'\necho warned >&2\nexit {code}\n")
    exe.chmod(exe.stat().st_mode | stat.S_IXUSR)
    return exe


@pytest.mark.unit
def test_replay_parses_each_row(tmp_path: Path) -> None:
    outs, flags, err = replay(_driver(tmp_path, "0 1.5 -2 0\\n1 0.25 3 5\\n"), [[0.0], [1.0]])
    assert outs == [(1.5, -2.0), (0.25, 3.0)] and flags == [0, 5] and err == "warned\n"


@pytest.mark.unit
def test_replay_refuses_missing_rows(tmp_path: Path) -> None:
    with pytest.raises(SimulationError, match=r"^main_fake: 1 output rows for 2 steps$"):
        replay(_driver(tmp_path, "0 1.5 0\\n"), [[0.0], [1.0]])


@pytest.mark.unit
def test_replay_refuses_a_failed_run(tmp_path: Path) -> None:
    with pytest.raises(SimulationError, match=r"^main_fake exited with 3:\nwarned\n$"):
        replay(_driver(tmp_path, "0 1.5 0\\n", code=3), [[0.0]])
