"""A .fis vector with one bracket missing is refused, naming the field and the text as written
(describe/fis.py): stripping one character from each end would silently drop a number."""

from __future__ import annotations

import pytest
from test_fis import TIPPER

from smfc_fmi import DescriptionError
from smfc_fmi.describe.fis import parse_fis

pytestmark = pytest.mark.unit


@pytest.mark.parametrize("bad", ["[0 10", "0 10]", "[0 10]]", "[[0 10]"])
def test_a_range_with_unbalanced_brackets_is_refused(bad: str) -> None:
    with pytest.raises(DescriptionError) as err:
        parse_fis(TIPPER.replace("Range=[0 10]", f"Range={bad}", 1))
    assert (err.value.field, err.value.value) == ("fis[Input1].Range", bad)


def test_brackets_and_separators_are_optional() -> None:
    for text in ("[0 10]", "0 10", "[0, 10]", "[0;10]"):
        f = parse_fis(TIPPER.replace("Range=[0 10]", f"Range={text}", 1))
        assert f.system.inputs[0].range == (0.0, 10.0), text
