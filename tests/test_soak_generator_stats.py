"""The soak's seeded input generator (smfc_fmi/sim/soak.generate) makes what FaultModel says:
the random walk, the noise and the disturbances have the stated sizes as fractions of each
input's range, faults come at the stated rate, and the nominal interval of an unbounded range
and the fold into it are exact. Statistics over 20000 seeded steps, bounds a few standard
errors wide (each setting alone; a factor of the range width is visible: no width is 1)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import smfc_fmi as sf
from smfc_fmi.sim.soak import FaultModel, _fold, _range, generate

pytestmark = pytest.mark.unit

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
#: maglev: widths 0.049, 4, 5, 0.05 and three unbounded inputs (nominal width 2)
PLAN = sf.load_spec(EXAMPLES / "maglev_fuzzy_boundary.py").plans["sign"]
STEPS = 20_000
QUIET = {"walk": 0.0, "disturbance_rate": 0.0, "noise": 0.0, "fault_rate": 0.0}


def _widths() -> np.ndarray:
    return np.array([np.subtract(*_range(q.min, q.max)[::-1]) for q in PLAN.inputs])


def test_nominal_interval_of_every_kind_of_range() -> None:
    assert _range(-2.0, 3.0) == (-2.0, 3.0)
    assert _range(-math.inf, math.inf) == (-1.0, 1.0)
    assert _range(2.0, math.inf) == (2.0, 3.0)
    assert _range(-3.0, math.inf) == (-3.0, 1.0)
    assert _range(-math.inf, 3.0) == (-1.0, 3.0)
    assert _range(-math.inf, -5.0) == (-6.0, -5.0)
    assert list(_widths()) == pytest.approx([0.049, 4.0, 5.0, 0.05, 2.0, 2.0, 2.0])


def test_fold_reflects_into_the_range() -> None:
    y = np.array([0.5, 1.0, 2.5, 3.0, 3.5, 5.0, 0.0, -0.5, -1.5, 7.0])
    assert list(_fold(y, 1.0, 3.0)) == [1.5, 1.0, 2.5, 3.0, 2.5, 1.0, 2.0, 2.5, 2.5, 3.0]
    assert list(_fold(np.array([4.0, -9.0]), 2.0, 2.0)) == [2.0, 2.0]


def test_the_walk_steps_by_walk_times_the_range() -> None:
    f = generate(PLAN, STEPS, seed=5, model=FaultModel(**{**QUIET, "walk": 2e-3}))
    w = _widths()
    start = np.array([q.value for q in PLAN.inputs])
    assert not f.faulted.any() and not f.nonfinite.any()
    # a fold keeps |step| or shortens it: the steps' spread is the walk's (std error ~0.5 %)
    steps = np.diff(np.vstack([start, f.inputs]), axis=0)
    assert list(steps.std(axis=0) / w) == pytest.approx([2e-3] * len(w), rel=0.03)


def test_noise_is_noise_times_the_range_around_the_start() -> None:
    f = generate(PLAN, STEPS, seed=6, model=FaultModel(**{**QUIET, "noise": 5e-3}))
    w = _widths()
    start = np.array([q.value for q in PLAN.inputs])
    x = f.inputs
    # every start but x3's is >= 37 sigma inside its range: no fold
    inside = [0, 1, 3, 4, 5, 6]  # x3 starts at its lower bound 0: folded, |noise| only
    dev = (x - start)[:, inside] / w[inside]
    assert list(dev.std(axis=0)) == pytest.approx([5e-3] * len(inside), rel=0.03)
    assert list(dev.mean(axis=0)) == pytest.approx([0.0] * len(inside), abs=2e-4)
    assert (np.abs(x[:, 2] / w[2]).mean()) == pytest.approx(5e-3 * math.sqrt(2 / math.pi), rel=0.03)


def test_disturbances_come_at_their_rate_with_their_size() -> None:
    rate, size = 2e-2, 0.2
    f = generate(PLAN, STEPS, seed=7,
                 model=FaultModel(**{**QUIET, "disturbance_rate": rate, "disturbance": size}))
    w = _widths()
    start = np.array([q.value for q in PLAN.inputs])
    jumps = np.diff(np.vstack([start, f.inputs]), axis=0)
    moved = jumps != 0.0
    # 400 expected jumps per input: the count within 5 standard deviations (sqrt 400 = 20)
    assert all(abs(int(n) - rate * STEPS) < 100 for n in moved.sum(axis=0))
    # a jump folded at a bound is shorter, never longer: mean |jump| / w at most the normal's
    mean_abs = [float(np.abs(jumps[moved[:, j], j]).mean() / w[j]) for j in range(len(w))]
    half_normal = size * math.sqrt(2 / math.pi)
    assert all(0.5 * half_normal < m <= 1.1 * half_normal for m in mean_abs), mean_abs


def test_fault_episodes_at_their_rate() -> None:
    model = FaultModel(**{**QUIET, "fault_rate": 1e-3, "fault_len": 1})
    f = generate(PLAN, STEPS, seed=8, model=model)
    # 20 one-step episodes expected per input, 7 inputs: 140 +- 12 (Poisson), overlaps rare
    assert 90 < int(f.faulted.sum()) < 190
    x = f.inputs
    assert f.nonfinite.sum() == (~np.isfinite(x)).any(axis=1).sum() > 0
    none = generate(PLAN, STEPS, seed=8, model=FaultModel(**QUIET))
    assert not none.faulted.any()
    assert np.allclose(none.inputs, [q.value for q in PLAN.inputs], rtol=1e-15, atol=1e-17)


@pytest.mark.parametrize("fault_len", [1, 3])
def test_fault_episodes_are_at_most_fault_len_long(fault_len: int) -> None:
    """Every non-finite run of one input is one episode (seeded: no two touch), of 1 to
    ``fault_len`` steps, and the longest length occurs."""
    model = FaultModel(**{**QUIET, "fault_rate": 5e-4, "fault_len": fault_len})
    x = generate(PLAN, STEPS, seed=9, model=model).inputs
    lengths = []
    for j in range(x.shape[1]):
        bad = np.concatenate([[False], ~np.isfinite(x[:, j]), [False]]).astype(int)
        edges = np.flatnonzero(np.diff(bad))
        lengths += list(edges[1::2] - edges[::2])
    assert len(lengths) > 20 and max(lengths) == fault_len and min(lengths) == 1
