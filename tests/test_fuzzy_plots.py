"""Plots of fuzzy systems: axes titles and labels, one line per MF, footprints of uncertainty,
control surface values equal to the reference evaluation, the firing view's numbers, files
written by ``smfc plot``."""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner
from conftest import EXAMPLE, ROOT, load_example
from test_fis import TIPPER, TYPE2

import smfc_fmi as sf
from smfc_fmi.cli import main
from smfc_fmi.describe.fis import parse_fis
from smfc_fmi.sim import fuzzy_plots as fp


@pytest.fixture(scope="module")
def tipper():
    return parse_fis(TIPPER).system


@pytest.fixture(scope="module")
def it2():
    return load_example(ROOT / "examples" / "it2_pendulum.py").switching_system("km")


def _labelled(ax):
    return [ln.get_label() for ln in ax.get_lines() if not ln.get_label().startswith("_")]


def test_mf_figure_one_line_per_mf(tipper):
    fig = fp.mfs_figure(tipper.lower())
    axes = fig.axes
    assert [ax.get_title() for ax in axes] == ["tipper: input service", "tipper: input food",
                                               "tipper: output tip"]
    assert [ax.get_xlabel() for ax in axes] == ["service", "food", "tip"]
    assert all(ax.get_ylabel() == "membership" for ax in axes)
    assert [_labelled(ax) for ax in axes] == [["poor", "good", "excellent"],
                                              ["rancid", "delicious"],
                                              ["cheap", "average", "generous"]]
    x, y = axes[1].get_lines()[0].get_data()  # rancid = trapmf [0 0 1 3] on [0, 10]
    assert (x[0], x[-1], len(x)) == (0.0, 10.0, fp.MF_POINTS)
    assert np.interp([0.5, 2.0, 5.0], x, y) == pytest.approx([1.0, 0.5, 0.0])
    assert not axes[0].collections  # type-1: no footprint


def test_footprints_of_uncertainty(it2):
    spec = it2.lower()
    ax = fp.mfs_figure(spec).axes[0]
    assert ax.get_title() == "fz: input s_n (footprints of uncertainty)"
    assert _labelled(ax) == ["NB", "N", "Z", "P", "PB"]
    assert len(ax.get_lines()) == 10 and len(ax.collections) == 5  # upper, lower, fill per MF
    upper, lower = ax.get_lines()[4], ax.get_lines()[5]  # Z: IT2GaussianMean(-0.1, 0.1, ...)
    xs = upper.get_xdata()
    k = int(np.argmin(abs(xs - 0.3)))
    mf = spec.inputs[0].mfs[2]
    lo, hi = sf.catalog.it2_grade(mf.kind, mf.coeffs, float(xs[k]))
    assert (lower.get_ydata()[k], upper.get_ydata()[k]) == (lo, hi) and lo < hi
    path = ax.collections[2].get_paths()[0].vertices
    assert path[:, 1].max() == pytest.approx(1.0) and path[:, 1].min() == pytest.approx(0.0, abs=1e-3)


def test_surface_values_equal_the_reference(tipper):
    s = fp.surface(tipper.lower(), n=11)
    assert s.z.shape == (11, 11) and (s.x[0], s.x[-1], s.y[-1]) == (0.0, 10.0, 10.0)
    for i, j in [(0, 0), (1, 2), (5, 4), (8, 7), (10, 10)]:
        assert s.z[i, j] == tipper.evaluate(s.x[j], s.y[i])
    assert s.z[1, 2] == pytest.approx(7.0169, abs=5e-5)  # evalfis(tipper, [2 1]), MATLAB docs
    fig = fp.surface_figure(tipper.lower(), n=11)
    ax3, ax = fig.axes[:2]
    assert (ax3.get_xlabel(), ax3.get_ylabel(), ax3.get_zlabel()) == ("service", "food", "tip")
    assert ax.get_title() == "tipper: tip(service, food)"
    assert np.asarray(ax.collections[0].get_array()).reshape(11, 11) == pytest.approx(s.z)


def test_firing_view_numbers(tipper, it2):
    fv = fp.firing(tipper.lower(), [2.0, 1.0])
    service = np.exp(-np.array([2.0, -3.0, -8.0]) ** 2 / (2 * 1.5 ** 2))
    assert [g[1] for g in fv.grades[0]] == pytest.approx(service, rel=1e-15)
    assert [g[1] for g in fv.grades[1]] == [1.0, 0.0]
    # OR rules with max, AND with min, "any" skipped
    assert fv.firing_hi == pytest.approx((1.0, service[1], max(service[2], 0.0)))
    assert fv.firing_lo == fv.firing_hi and fv.y == tipper.evaluate(2.0, 1.0)
    spec = it2.lower()
    fv = fp.firing(spec, [0.1, -0.2])
    lo, hi = fp.IT2System(spec).firings([0.1, -0.2])
    assert (fv.firing_lo, fv.firing_hi) == (tuple(lo), tuple(hi))
    assert all(a <= b for a, b in zip(lo, hi)) and max(hi) > 0.5
    fig = fp.firing_figure(spec, [0.1, -0.2])
    assert [ax.get_title() for ax in fig.axes[:2]] == ["fz: s_n = 0.1", "fz: ds_n = -0.2"]
    bars = fig.axes[2].patches
    assert len(bars) == 2 * 25 and [b.get_height() for b in bars[:25]] == list(lo)
    assert fig.axes[2].get_ylabel() == "firing strength"
    # no point given: the middle of every input range ([0, 10] for both)
    assert fp.default_point(tipper.lower()) == [5.0, 5.0]
    titles = [ax.get_title() for ax in fp.firing_figure(tipper.lower()).axes[:2]]
    assert titles == ["tipper: service = 5", "tipper: food = 5"]


def test_plot_cli_writes_every_plot(tmp_path):
    (tmp_path / "t2.fis").write_text(TYPE2)
    r = CliRunner().invoke(main, ["fis", "import", str(tmp_path / "t2.fis"), "--out",
                                  str(tmp_path / "t2.py")])
    assert r.exit_code == 0, r.output
    r = CliRunner().invoke(main, ["plot", str(tmp_path / "t2.py"), "--out", str(tmp_path / "p"),
                                  "--at", "0.3"])
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in (tmp_path / "p").iterdir()) == [
        "t2_curve.png", "t2_firing.png", "t2_mfs.png"]
    assert all(p.stat().st_size > 5000 for p in (tmp_path / "p").iterdir())
    r = CliRunner().invoke(main, ["plot", str(EXAMPLE), "--system", "nope", "--out", "x"])
    assert r.exit_code == 2 and "--system = 'nope'" in r.output
    r = CliRunner().invoke(main, ["plot", str(tmp_path / "t2.py"), "--at", "1,2", "--out", "x"])
    assert r.exit_code == 2 and "needs 1 values" in r.output


def test_smfc_run_writes_the_fuzzy_plots(example_run, pendulum_plans):
    """``smfc run`` writes the plots of every fuzzy system of each run's controller."""
    with_systems = {run: plan for run, plan in pendulum_plans.items() if plan.fuzzy_systems}
    assert "fuzzy_gain" in with_systems
    for run, plan in with_systems.items():
        for fs in plan.fuzzy_systems:
            kind = "surface" if len(fs.inputs) == 2 else "curve"
            for what in ("mfs", kind, "firing"):
                assert (example_run.out / "fuzzy" / run / f"{fs.name}_{what}.png").stat().st_size > 5000
    assert sorted(p.name for p in (example_run.out / "fuzzy").iterdir()) == sorted(with_systems)
