"""The parameter space of sweeps and campaigns, the objectives of (9.1), the knee and the
non-dominated set, tables and the progress bar: pure Python."""

from __future__ import annotations

import io
import math
from pathlib import Path

import numpy as np
import pytest

from smfc_fmi.tuning import moo, table
from smfc_fmi.tuning.progress import Bar
from smfc_fmi.tuning.space import dimension, grid, parse_dimension, sample, unit_samples


def test_grid_points_are_exact_and_first_parameter_slowest() -> None:
    dims = [parse_dimension("lam=5:20:16"), parse_dimension("phi=0.01:0.2:8")]
    pts = sample(dims, "grid")
    assert len(pts) == 128
    assert [p["lam"] for p in pts[::8]] == [float(v) for v in range(5, 21)]
    phis = [0.01 + i * (0.2 - 0.01) / 7 for i in range(8)]
    assert [p["phi"] for p in pts[:8]] == pytest.approx(phis, abs=0, rel=2e-16)
    assert pts[0] == {"lam": 5.0, "phi": 0.01} and pts[7] == {"lam": 5.0, "phi": 0.2}
    assert pts[8] == {"lam": 6.0, "phi": 0.01} and pts[-1] == {"lam": 20.0, "phi": 0.2}
    assert grid([dimension("k", 3.0, 3.0, 1)]) == [{"k": 3.0}]


@pytest.mark.parametrize("seed", [0, 7])
def test_latin_hypercube_has_one_point_per_stratum(seed: int) -> None:
    n, dims = 25, [dimension("a", -1.0, 3.0), dimension("b", 10.0, 11.0), dimension("c", 0, 1)]
    pts = sample(dims, "lhs", n, seed)
    for d in dims:
        strata = sorted(int(math.floor((p[d.name] - d.lo) / (d.hi - d.lo) * n)) for p in pts)
        assert strata == list(range(n)), d.name
    assert pts == sample(dims, "lhs", n, seed)  # seeded
    assert pts != sample(dims, "lhs", n, seed + 1)
    u = unit_samples("lhs", n, 3, seed)
    assert u.min() >= 0.0 and u.max() < 1.0


def test_random_samples_are_seeded_and_inside() -> None:
    dims = [dimension("a", 2.0, 4.0), dimension("plant.m", 0.5, 1.5)]
    pts = sample(dims, "random", 50, 3)
    u = np.random.default_rng(3).random((50, 2))
    assert [p["a"] for p in pts] == (2.0 + u[:, 0] * 2.0).tolist()
    assert all(2.0 <= p["a"] <= 4.0 and 0.5 <= p["plant.m"] <= 1.5 for p in pts)


def test_g_of_9_1() -> None:
    assert moo.g(0.0, 2.0) == 0.0
    assert moo.g(2.0, 2.0) == 0.5
    assert moo.g(6.0, 2.0) == pytest.approx(0.9, abs=1e-15)
    assert moo.g(None, 2.0) == 1.0
    objs = moo.objectives(["iae", "g1", "g2", "reaching_time"],
                          {"iae": 1.0, "reaching_time": 0.5, "chattering": 100.0}, 10.0)
    assert (objs.delta1, objs.delta2) == (0.5, 100.0)
    assert objs.vector({"iae": 0.25, "reaching_time": 1.0, "chattering": 50.0}) == \
        pytest.approx([0.25, 0.8, 0.2, 1.0], rel=1e-15)
    assert objs.vector({"iae": 0.25, "reaching_time": None, "chattering": 50.0}) == \
        pytest.approx([0.25, 1.0, 0.2, 10.0], rel=1e-15)
    assert objs.vector({"error": "diverged"}) == [moo.PENALTY] * 4


def test_nondominated_and_knee() -> None:
    F = np.array([[1.0, 5.0], [2.0, 2.0], [3.0, 3.0], [5.0, 1.0], [2.0, 2.0], [1.0, 6.0]])
    assert moo.nondominated(F) == [0, 1, 3]  # [3, 3] dominated, the second [2, 2] equal
    assert moo.knee(F[[0, 1, 3]]) == 1
    # scaled to [0, 1] per objective: (0, 1), (0.25, 0.25), (1, 0) -> the middle one
    assert moo.knee(np.array([[0.0, 10.0], [1.0, 2.5], [4.0, 0.0]])) == 1
    assert moo.knee(np.array([[1.0, 1.0], [1.0, 1.0]])) == 0
    front = np.array([[0.0, 10.0], [1.0, 2.5], [3.0, 0.5], [4.0, 0.0]])
    assert moo.choose(front, np.array([3.5, 1.0])) == 2  # the only one better than (3.5, 1)
    assert moo.choose(front, np.array([5.0, 5.0])) == 2  # the knee of [1], [2], [3]
    assert moo.choose(front, np.array([5.0, 11.0])) == 1  # all dominate: the front's knee
    assert moo.choose(front, np.array([0.0, 0.0])) == 1  # none does: the front's knee
    assert moo.dominates(np.array([1.0, 2.0]), np.array([1.0, 3.0]))
    assert not moo.dominates(np.array([1.0, 2.0]), np.array([1.0, 2.0]))


def test_table_round_trip(tmp_path: Path) -> None:
    rows = [{"point": 0, "lam": 0.1 + 0.2, "iae": None, "error": "x, y"}, {"point": 1, "lam": 1e-300}]
    cols = table.columns(rows, ["point"])
    assert cols == ["point", "lam", "iae", "error"]
    back = table.read_csv(table.write_csv(tmp_path / "t.csv", rows, cols))
    assert back[0] == {"point": 0.0, "lam": 0.30000000000000004, "iae": None, "error": "x, y"}
    assert back[1]["lam"] == 1e-300 and back[1]["error"] is None


def test_progress_bar_lines() -> None:
    out = io.StringIO()
    bar = Bar("sweep", out)
    for i in range(1, 21):
        bar.update(i, 20)
    lines = out.getvalue().splitlines()
    assert len(lines) == 11  # the first point, then a line per tenth when not a terminal
    assert lines[-1].startswith("sweep [" + "#" * 30 + "] 20/20 ")
    assert bar.line(5, 20).startswith("sweep [" + "#" * 7 + "." * 23 + "] 5/20 ")
