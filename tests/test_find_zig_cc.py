"""cross.find_zig_cc: the ziglang package first, else zig on PATH, else a BuildError."""

from __future__ import annotations

import importlib.util
import shutil
import sys

import pytest

from smfc_fmi.build import cross
from smfc_fmi.errors import BuildError


@pytest.mark.c  # compiles nothing, but unit tests see find_zig_cc patched to fail
def test_zig_command_by_what_is_installed(monkeypatch: pytest.MonkeyPatch) -> None:
    real = importlib.util.find_spec
    monkeypatch.setattr(shutil, "which", lambda name: f"/opt/bin/{name}")
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name: object() if name == "ziglang" else real(name))
    assert cross.find_zig_cc() == [sys.executable, "-m", "ziglang", "cc"]
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name: None if name == "ziglang" else real(name))
    assert cross.find_zig_cc() == ["/opt/bin/zig", "cc"]
    monkeypatch.setattr(shutil, "which", lambda name: None)
    with pytest.raises(BuildError, match=r"needs zig: pip install ziglang$"):
        cross.find_zig_cc()
