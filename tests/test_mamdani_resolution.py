"""The Mamdani output resolution is an integer in [2, MAX_RESOLUTION]: a float (even a whole
one), a string or a bool is refused at description time, naming the field and the value."""

from __future__ import annotations

from typing import Any

import pytest

import smfc_fmi as sf
from smfc_fmi import DescriptionError, catalog

TRI = sf.Triangle(-1.0, 0.0, 1.0)


def _mam(cls: type, resolution: Any) -> Any:
    return cls("m", [sf.Variable("x", (-1.0, 1.0), {"A": TRI})], [sf.Rule(("A",), "P")],
               outputs={"P": TRI}, output_range=(-1.0, 1.0), resolution=resolution)


CLASSES = [sf.MamdaniSystem, sf.IT2MamdaniSystem]


@pytest.mark.parametrize("cls", CLASSES)
@pytest.mark.parametrize("bad", [50.5, 101.0, 2.0, "7", None, True, False, 1, 0,
                                 catalog.MAX_RESOLUTION + 1])
def test_resolution_not_an_integer_in_range_is_refused(cls: type, bad: Any) -> None:
    with pytest.raises(DescriptionError) as ei:
        _mam(cls, bad)
    assert ei.value.field == "fuzzy_system[m].resolution"
    assert ei.value.value is bad
    assert ei.value.reason == f"must be an integer in [2, {catalog.MAX_RESOLUTION}]"


@pytest.mark.parametrize("cls", CLASSES)
@pytest.mark.parametrize("good", [2, 101, catalog.MAX_RESOLUTION])
def test_integer_resolutions_in_range_are_kept(cls: type, good: int) -> None:
    assert _mam(cls, good).lower().resolution == good
