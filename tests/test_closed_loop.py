"""The README's small example, `smfc run` on the pendulum example, against the book's Fig. 4.4-4.5.

One run of the CLI (the session fixture ``example_run`` of conftest.py) produces summary.json,
CSVs, FMUs and plots; every test reads its numbers from there.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from smfc_fmi.sim.loop import Trajectory

RUNS = ("fuzzy_gain", "conventional", "adaptive_gain")
pytestmark = pytest.mark.slow


@pytest.fixture(scope="session")
def run_dir(example_run):
    assert "100 %" in example_run.stderr  # progress is shown
    return example_run.out


@pytest.fixture(scope="session")
def summary(example_run):
    return example_run.summary


def test_outputs_are_written(run_dir, summary):
    assert set(summary["runs"]) == set(RUNS)
    for name in RUNS:
        for key in ("iae", "final_abs_error", "reaching_time", "chattering", "max_abs_u"):
            assert isinstance(summary["runs"][name][key], float), (name, key)
        assert (run_dir / f"{name}.csv").is_file()
        assert (run_dir / f"{name}.png").stat().st_size > 10_000
    assert (run_dir / "comparison.png").is_file()
    fmus = sorted(p.name for p in (run_dir / "fmus").glob("*.fmu"))
    assert fmus == sorted(["pendulum.fmu", *(f"pendulum_{n}.fmu" for n in RUNS)])


def test_all_three_track(summary):
    for name in RUNS:
        assert summary["runs"][name]["final_abs_error"] < 0.05, name


def test_fuzzy_gain_chatters_far_less_than_fixed_gain(summary):
    fuzzy = summary["runs"]["fuzzy_gain"]["chattering"]
    fixed = summary["runs"]["conventional"]["chattering"]
    assert fuzzy * 50 < fixed, (fuzzy, fixed)


def test_fuzzy_gain_reaches_the_surface_faster(summary):
    """Fig. 4.5: K starts above the fixed 0.8 (K_L = 2 far from s = 0), so it reaches sooner."""
    r = summary["runs"]
    assert r["fuzzy_gain"]["reaching_time"] < r["conventional"]["reaching_time"]


def test_fuzzy_gain_leaves_the_stated_offset(run_dir, summary, pendulum):
    """With K(|s|) = |s| near 0, s settles near 0.8 sin(theta): |e| <= 0.8 sin(0.5)/lambda.

    The fixed and adaptive gains slide (|e| < 1e-3 at the end); the fuzzy gain keeps an offset
    of the size the balance K(|s|) = 0.8 |sin theta| predicts, never more.
    """
    traj = Trajectory.read_csv(run_dir / "fuzzy_gain.csv")
    e = traj["theta"] - traj["theta_d"]
    late = traj.time > 3.0
    params = {p.name: p.value for p in pendulum.controller("fuzzy_gain").lower().parameters}
    mismatch = pendulum.PLANT.parameters["g"] - params["g_hat"]  # 0.8 = g - g_hat (4.13)
    theta_max = max(abs(pendulum.REFERENCES["theta_d"](0.01 * k)) for k in range(1000))  # 0.5 rad
    s_bound = mismatch * math.sin(theta_max)
    bound = s_bound / params["lam"]
    assert np.max(np.abs(e[late])) <= bound
    assert 1e-3 < summary["runs"]["fuzzy_gain"]["final_abs_error"] <= bound
    # s follows 0.8 sin(theta) through the first-order lag s' = 0.8 sin(theta) - |s| sign(s)
    assert np.max(np.abs(traj["s"][late])) < s_bound
    for name in ("conventional", "adaptive_gain"):
        assert summary["runs"][name]["final_abs_error"] < 1e-3, name


def test_adaptive_gain_stays_bounded(run_dir):
    """The sigma-modification bounds K by itself, below the clip at 5: K rises to about 3
    while |s| is large in the reaching phase, then decays towards |s|/nu while sliding."""
    k = Trajectory.read_csv(run_dir / "adaptive_gain.csv")["K"]
    assert k[0] == 0.0 and np.all(k >= 0.0) and np.all(np.isfinite(k))
    assert 2.0 < np.max(k) < 4.0
    assert 0.1 < k[-1] < 0.5


def test_c_float64_equals_the_reference(summary):
    for name in RUNS:
        rep = summary["sil"][name]["float64"]
        assert rep["steps"] == 10001
        assert rep["max_rel_diff"] <= 1e-12, (name, rep)
        assert rep["flag_mismatches"] == 0


def test_fmu_cosimulation_equals_the_sil_run(summary):
    for name in RUNS:
        assert summary["runs"][name]["fmu_vs_sil_max_abs_diff"] == 0.0, name


def test_c_float32_stays_within_its_stated_bound(summary):
    """float32 C: every output within 1e-5 of its peak on all but a few steps (< 0.1 %), where
    rounding puts s just on the other side of 0 and sign(s) flips (tested in detail in
    test_cffi_build.py); where nothing switches hard (fuzzy gain) no step is an outlier."""
    for name in RUNS:
        rep = summary["sil"][name]["float32"]
        assert rep["outlier_steps"] <= 10, (name, rep)
        assert rep["flag_mismatches"] == 0
    assert summary["sil"]["fuzzy_gain"]["float32"]["outlier_steps"] == 0
    assert summary["runs"]["fuzzy_gain"]["sil_float32_max_rel_diff"] <= 1e-5


def test_fixed_point_closed_loop_within_stated_tolerances(summary):
    """Q16.16 SIL against the float64 FMU run: iae and chattering within 0.1 %, final error
    within 1e-5 rad, max|u| within 1e-4 N.m, reaching time within one sample (measured: 2e-5,
    2e-4, 6e-7, 1e-5 and 0)."""
    for name in RUNS:
        f = summary["runs"][name]
        q = summary["sil"][name]["q16.16"]["metrics"]
        assert q["iae"] == pytest.approx(f["iae"], rel=1e-3), name
        assert q["chattering"] == pytest.approx(f["chattering"], rel=1e-3), name
        assert abs(q["final_abs_error"] - f["final_abs_error"]) < 1e-5, name
        assert abs(q["max_abs_u"] - f["max_abs_u"]) < 1e-4, name
        assert abs(q["reaching_time"] - f["reaching_time"]) <= 1e-3 + 1e-12, name
        assert summary["sil"][name]["q16.16"]["flag_mismatches"] == 0
