"""`smfc target`'s emulation progress (cli._emulation_progress): one stderr line per stage at
each quarter reached (not the start), never the same mark twice."""

from __future__ import annotations

import pytest

from smfc_fmi import cli

pytestmark = pytest.mark.unit


def test_each_quarter_of_each_stage_is_shown_once(capsys: pytest.CaptureFixture[str]) -> None:
    show = cli._emulation_progress()
    for stage, frac in (("profile", 0.0), ("profile", 0.1), ("profile", 0.25), ("run", 0.3),
                        ("profile", 0.49), ("profile", 0.5), ("profile", 0.5), ("run", 0.2),
                        ("profile", 0.99), ("profile", 1.0), ("run", 1.0), ("run", 1.0)):
        show(stage, frac)
    out = capsys.readouterr()
    assert out.out == ""
    assert out.err.splitlines() == ["  emulation (profile): 25%", "  emulation (run): 25%",
                                    "  emulation (profile): 50%", "  emulation (profile): 75%",
                                    "  emulation (profile): 100%", "  emulation (run): 100%"]
