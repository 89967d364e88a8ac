"""A CSV source column (describe/system.py Table): held from each row's time to the next
(before the first time: the first value), its time column strictly increasing: a repeated
time (two values at one instant) is refused naming the column and the times."""

from __future__ import annotations

from pathlib import Path

import pytest

import smfc_fmi as sf
from smfc_fmi import DescriptionError

pytestmark = pytest.mark.unit


def test_values_are_held_from_each_time(tmp_path: Path) -> None:
    (tmp_path / "r.csv").write_text("time,w,v\n0.5,1.0,-1\n1.0,2.5,-2\n2.0,4.0,-3\n")
    src = sf.Source.csv(tmp_path / "r.csv")
    w, v = src.outputs["w"], src.outputs["v"]
    for t, want in ((0.0, 1.0), (0.5, 1.0), (0.99, 1.0), (1.0, 2.5), (1.5, 2.5), (2.0, 4.0),
                    (9.0, 4.0)):
        assert w(t) == want, t
    assert [v(t) for t in (0.0, 1.0, 3.0)] == [-1.0, -2.0, -3.0]


@pytest.mark.parametrize("times", [("0", "1", "1", "2"), ("0", "0"), ("1", "0.5")])
def test_a_time_column_that_does_not_increase_is_refused(tmp_path: Path,
                                                         times: tuple[str, ...]) -> None:
    rows = "".join(f"{t},{i}\n" for i, t in enumerate(times))
    (tmp_path / "s.csv").write_text("time,w\n" + rows)
    with pytest.raises(DescriptionError, match="strictly increasing") as err:
        sf.Source.csv(tmp_path / "s.csv")
    assert err.value.field == "source.csv[s.csv][w].time"
    assert err.value.value == [float(t) for t in times]
