"""plot_plan: the plots of every fuzzy system of a plan, or of the one named."""

from __future__ import annotations

from pathlib import Path

import pytest

import smfc_fmi as sf
from smfc_fmi import DescriptionError
from smfc_fmi.sim.fuzzy_plots import plot_plan

TRI = sf.Triangle(-1.0, 0.0, 1.0)


def _plan() -> sf.Plan:
    c = sf.Controller("pp", sample_time=0.01)
    x = c.input("x", range=(-1.0, 1.0))
    mfs = {"A": TRI, "B": sf.RightShoulder(0.0, 1.0)}
    for name in ("fa", "fb"):
        fs = sf.FuzzySystem(name, [sf.Variable("x", (-1.0, 1.0), mfs)],
                            [sf.Rule(("A",), 1.0), sf.Rule(("B",), 2.0)])
        c.output(f"u_{name}", c.signal(f"y_{name}", fs(x)))
    return c.lower()


def test_every_system_or_the_one_named(tmp_path: Path) -> None:
    plan = _plan()
    every = plot_plan(plan, tmp_path / "all", n=5)
    assert [p.name for p in every] == [f"{s}_{k}.png" for s in ("fa", "fb")
                                       for k in ("mfs", "curve", "firing")]
    assert all(p.is_file() for p in every)
    one = plot_plan(plan, tmp_path / "one", system="fb", n=5)
    assert [p.name for p in one] == ["fb_mfs.png", "fb_curve.png", "fb_firing.png"]
    assert sorted(p.name for p in (tmp_path / "one").iterdir()) == sorted(p.name for p in one)
    with pytest.raises(DescriptionError) as ei:
        plot_plan(plan, tmp_path / "none", system="fc")
    assert (ei.value.field, ei.value.value) == ("fuzzy_system", "fc")
