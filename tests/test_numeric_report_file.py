"""``numeric.json`` (the per-value formats written next to the fixed-point C) is canonical
JSON: keys sorted at every level, one-space indent, a final newline. Its bytes depend on the
formats only, not on the order in which the description declared its values, so two builds
of the same controller diff cleanly and a changed format is a one-line diff."""

from __future__ import annotations

import json
from typing import Any

import pytest

import smfc_fmi as sf
from smfc_fmi.codegen import render_controller

pytestmark = pytest.mark.unit


def _controller() -> sf.Controller:
    """Names declared against alphabetical order (zeta before alpha, y before b)."""
    c = sf.Controller("rep", 1e-3)
    z = c.input("zeta", range=(-2.0, 2.0))
    a = c.input("alpha", range=(-0.5, 0.5))
    k = c.parameter("k", 3.0, range=(0.0, 4.0))
    s = c.state("w", 0.0, (-1.0, 1.0))
    c.update(s, s + 1e-3 * (z - a))
    c.output("y", c.signal("y", sf.clip(k * z + s, -8.0, 8.0)))
    c.output("b", c.signal("b", a * z))
    return c


def _keys_sorted(x: Any, where: str = "") -> None:
    if isinstance(x, dict):
        assert list(x) == sorted(x), where
        for k, v in x.items():
            _keys_sorted(v, f"{where}.{k}")
    elif isinstance(x, list):
        for i, v in enumerate(x):
            _keys_sorted(v, f"{where}[{i}]")


def test_numeric_json_is_canonical() -> None:
    text = render_controller(_controller().lower(), "q16.16")["numeric.json"]
    rep = json.loads(text)
    assert list(rep["inputs"]) == ["alpha", "zeta"] and list(rep["outputs"]) == ["b", "y"]
    _keys_sorted(rep)
    assert text == json.dumps(rep, indent=1, sort_keys=True) + "\n"
    assert rep["inputs"]["zeta"]["frac"] == 29 and rep["inputs"]["alpha"]["frac"] == 30
    assert render_controller(_controller().lower(), "q16.16")["numeric.json"] == text
