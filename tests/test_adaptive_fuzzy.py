"""Adaptive TSK systems whose consequents are controller states (issue 9 part 2, first slice;
describe/fuzzy_adaptive.py): a type-1 system u1 = sum w_i xi_i and an IT2 system with the BMM
output of 6.204, u2 = sum theta_i zeta_i, both learning by vector laws (6.212 style
w' = -gamma s xi, theta' = -gamma s zeta) -- reference vs C per step per numeric, the
description-level semantics, the misuse errors, and the closed-loop example
examples/adaptive_tsk.py.
"""

from __future__ import annotations

import math
import random
import re

import numpy as np
import pytest
from conftest import ROOT, fixed_worst_lsb, float32_worst_relative, load_example, numeric_builds

import smfc_fmi as sf
from smfc_fmi import DescriptionError
from smfc_fmi.build.fmu import build_controller_fmu
from smfc_fmi.codegen import render_controller
from smfc_fmi.reference import ReferenceController

STEPS = 400
Q = 0.3
F32_REL = 1e-6  # measured 5.0e-7
#: q16.16 SIL vs the float64 reference, worst |difference| in LSB of each output's format
Q_LSB = {"u1": 16.0, "u2": 16.0, "xi4": 4.0, "zeta4": 4.0}  # measured 6.0, 5.6, 2.3, 2.9
TERMS = dict(zip("NZP", (-1.0, 0.0, 1.0)))


def _systems() -> tuple[sf.FuzzySystem, sf.IT2FuzzySystem]:
    e = sf.Variable("e", (-1.0, 1.0), {k: sf.Gaussian(m, 0.4) for k, m in TERMS.items()})
    de = sf.Variable("de", (-2.0, 2.0), {k: sf.Gaussian(2 * m, 0.8) for k, m in TERMS.items()})
    e2 = sf.Variable("e", (-1.0, 1.0), {k: sf.IT2GaussianMean(m - 0.1, m + 0.1, 0.4)
                                        for k, m in TERMS.items()})
    de2 = sf.Variable("de", (-2.0, 2.0), {k: sf.IT2GaussianMean(2 * m - 0.2, 2 * m + 0.2, 0.8)
                                          for k, m in TERMS.items()})
    open_table = sf.grid_rules([[None] * 3] * 3)  # consequents given by the state vectors
    return (sf.FuzzySystem("t1", [e, de], open_table),
            sf.IT2FuzzySystem("t2", [e2, de2], open_table, reducer="bmm", q=Q))


def _controller() -> sf.Controller:
    c = sf.Controller("adapt_fs", 0.01, description="adaptive TSK consequents")
    e = c.input("e", range=(-1.0, 1.0))
    de = c.input("de", range=(-2.0, 2.0))
    gamma = c.parameter("gamma", 4.0, range=(0.0, 10.0))
    w = c.state("w", 0.0, (-2.0, 2.0), shape=(9,), description="type-1 consequents")
    theta = c.state("theta", 0.1, (-2.0, 2.0), shape=(9,), description="IT2 consequents")
    t1, t2 = _systems()
    s = c.signal("s", de + 2.0 * e)
    xi = c.signal("xi", t1.firings(e, de), "normalised firings xi_i")
    zeta = c.signal("zeta", t2.zeta(e, de), "zeta_i of 6.204")
    u1 = c.signal("u1", t1(e, de, consequents=w), "u1 = sum w_i xi_i")
    u2 = c.signal("u2", t2(e, de, consequents=theta), "u2 = sum theta_i zeta_i (6.204)")
    c.update(w, -gamma * s * xi, description="w_i' = -gamma s xi_i")
    c.update(theta, -gamma * s * zeta, description="theta_i' = -gamma s zeta_i (6.212)")
    c.output("u1", u1)
    c.output("u2", u2)
    c.output("xi4", xi[4])
    c.output("zeta4", zeta[4])
    return c


PLAN = _controller().lower()


def _inputs(n: int, seed: int = 3) -> list[list[float]]:
    rng = random.Random(seed)
    return [[rng.uniform(-1.0, 1.0), rng.uniform(-2.0, 2.0)] for _ in range(n)]


def test_outputs_are_the_weighted_firings_of_the_systems() -> None:
    """The reference outputs equal the book's formulas evaluated on the systems' own firings
    (fs.evaluate: the reference fuzzy evaluation) and the states read at that step."""
    t1, t2 = _systems()
    ref = ReferenceController(PLAN)
    names = PLAN.names("outputs")
    for x in _inputs(30):
        w = ref.states[:9]
        th = ref.states[9:]
        y = dict(zip(names, ref.step(x)[0]))
        xi = [t1.evaluate(*x, what=f"h{i}") for i in range(9)]
        lo = [t2.evaluate(*x, what=f"h_lo{i}") for i in range(9)]
        hi = [t2.evaluate(*x, what=f"h_hi{i}") for i in range(9)]
        zeta = [Q * a + (1 - Q) * b for a, b in zip(lo, hi)]
        assert abs(sum(xi) - 1.0) < 1e-12 and abs(sum(zeta) - 1.0) < 1e-12
        assert y["xi4"] == xi[4] and y["zeta4"] == zeta[4]
        assert y["u1"] == pytest.approx(sum(a * b for a, b in zip(w, xi)), abs=1e-15)
        assert y["u2"] == pytest.approx(sum(a * b for a, b in zip(th, zeta)), abs=1e-15)
    assert max(abs(v) for v in ref.states) > 0.05  # the consequents moved


def test_bmm_output_with_constant_consequents_matches_the_state_form() -> None:
    """With every theta_i = the constant consequent c_i, sum theta zeta is the BMM reducer's y."""
    _, t2 = _systems()
    cons = [0.3 * i - 1.0 for i in range(9)]
    const = sf.IT2FuzzySystem("k", t2.inputs, sf.grid_rules([cons[0:3], cons[3:6], cons[6:9]]),
                              reducer="bmm", q=Q)
    for x in _inputs(20, seed=8):
        lo = [t2.evaluate(*x, what=f"h_lo{i}") for i in range(9)]
        hi = [t2.evaluate(*x, what=f"h_hi{i}") for i in range(9)]
        y = sum(c * (Q * a + (1 - Q) * b) for c, a, b in zip(cons, lo, hi))
        assert const.evaluate(*x) == pytest.approx(y, abs=1e-14)


def test_c_reads_the_consequents_from_the_state_struct() -> None:
    src = render_controller(PLAN, "float64")["adapt_fs.c"]
    assert "self->x.w[8]" in src and "self->x.theta[0]" in src


def test_misuse_raises_description_errors() -> None:
    t1, t2 = _systems()
    c = sf.Controller("bad", 0.01)
    e, de = c.input("e", range=(-1.0, 1.0)), c.input("de", range=(-2.0, 2.0))
    w8 = c.state("w8", 0.0, (-1.0, 1.0), shape=(8,))
    w9 = c.state("w9", 0.0, (-1.0, 1.0), shape=(9,))
    p9 = c.parameter("p9", [0.0] * 9)
    m = c.state("m", 0.0, (-1.0, 1.0))
    cases = [
        (lambda: t1(e, de, consequents=w8), "expected (9,)"),
        (lambda: t1(e, de, consequents=p9), "must be controller states"),
        (lambda: t1(e, de, consequents=[0.0] * 9), "expected a vector state"),
        (lambda: t1(e, de), "needs fs(..., consequents=w)"),
        (lambda: t2.firings(e, de), "firings_lo, firings_hi and zeta"),
        (lambda: t2(e, de, consequents=(w9, w8)), "expected (9,)"),
        (lambda: t2(e, de, consequents=(w9,)), "a pair (lo, hi)"),
        (lambda: sf.IT2FuzzySystem("k", t2.inputs, t2.rules, reducer="km")(
            e, de, consequents=sf.FirstOrder(w9, w9)), "one slope vector per input (2)"),
        (lambda: t1(e, de, consequents=sf.FirstOrder(p9, w9, w9)), "must be controller states"),
        (lambda: t2.interval_left(e, de, consequents=w9), "y_l = y_r = y"),
        (lambda: sf.FuzzySystem("k", t1.inputs, t1.rules, no_fire=1.0)(e, de, consequents=w9),
         "must be 0 with state consequents"),
        # adaptive antecedents (describe.antecedents) cover Gaussian, IT2GaussianMean, Triangle
        (lambda: sf.Bell(m, 1.0, 0.0), "Gaussian, IT2GaussianMean and Triangle only"),
        (lambda: sf.IT2GaussianSigma(m, 0.1, 0.2), "Gaussian, IT2GaussianMean and Triangle only"),
    ]
    for make, text in cases:
        with pytest.raises(DescriptionError, match=re.escape(text)):
            make()


def test_interval_consequents_use_their_midpoints() -> None:
    _, t2 = _systems()
    c = sf.Controller("pair", 0.01)
    e, de = c.input("e", range=(-1.0, 1.0)), c.input("de", range=(-2.0, 2.0))
    lo = c.state("lo", -0.5, (-1.0, 1.0), shape=(9,))
    hi = c.state("hi", 0.25, (-1.0, 1.0), shape=(9,))
    c.update(lo, 0.0)
    c.update(hi, 0.0)
    c.output("u", c.signal("u", t2(e, de, consequents=(lo, hi))))
    ref = ReferenceController(c.lower())
    for x in _inputs(5):
        assert ref.step(x)[0][0] == pytest.approx(-0.125, abs=1e-15)


# -- C, per numeric ------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def builds(tmp_path_factory: pytest.TempPathFactory) -> dict:
    return numeric_builds(PLAN, tmp_path_factory.mktemp("adapt_builds"))


@pytest.mark.c
def test_float64_bit_identical(builds) -> None:
    c = builds["float64"]
    ref = ReferenceController(PLAN)
    c.reset()
    for u in _inputs(STEPS):
        assert c.step(u) == ref.step(u)
    assert c.states == ref.states


@pytest.mark.c
def test_float32_within_stated_bound(builds) -> None:
    worst = float32_worst_relative(builds["float32"], PLAN, _inputs(STEPS))
    assert 0.0 < worst <= F32_REL, worst


@pytest.mark.c
def test_fixed_point_within_stated_lsb(builds) -> None:
    worst = fixed_worst_lsb(builds["q16.16"], PLAN, _inputs(STEPS))
    bad = {n: (w, Q_LSB[n]) for n, w in worst.items() if w > Q_LSB[n]}
    assert not bad, bad
    assert worst["u1"] > 1.0, worst  # the states accumulate rounding: the bound is not vacuous


@pytest.mark.c
@pytest.mark.parametrize("version", [2, 3])
def test_fmu_matches_reference(version: int, tmp_path) -> None:
    """The FMU (float64) steps the learning consequents bit-identically to the reference."""
    import fmpy

    path = build_controller_fmu(PLAN, tmp_path / f"adapt{version}.fmu", fmi_version=version)
    const = {"e": 0.3, "de": -0.7}
    names = [*PLAN.names("outputs"), "w[4]", "theta[4]"]
    arrays = version == 3  # FMI 3: w and theta are native arrays (element 4 read below)
    res = fmpy.simulate_fmu(str(path), stop_time=0.5, output_interval=0.01, start_values=const,
                            output=[*PLAN.names("outputs"), "w", "theta"] if arrays else names)
    ref = ReferenceController(PLAN)
    want = []
    for _ in range(len(res)):
        w4, th4 = ref.states[4], ref.states[13]
        want.append([*ref.step([const["e"], const["de"]])[0], w4, th4])
    got = np.array([[row[n] if not arrays or "[" not in n else row[n[:-3]][4] for n in names]
                    for row in res])
    assert len(res) == 51
    np.testing.assert_array_equal(got, np.array(want))
    assert abs(got[-1, -1] - 0.1) > 1e-3  # theta[4] learned

# -- the closed-loop example ---------------------------------------------------------------------
EX = load_example(ROOT / "examples" / "adaptive_tsk.py")


#: q16.16 closed loop vs the float64 reference in lockstep: |u|, |w_i| differences (measured
#: 1.73e-5 and 1.81e-5 over the t1 and bmm runs; 1.28e-5 and 1.46e-5 with EIASC)
Q_ABS = 5e-5


@pytest.mark.c
@pytest.mark.parametrize("numeric", ["float64", "q16.16"])
@pytest.mark.parametrize("run", EX.EXPERIMENT.runs, ids=lambda r: r.name)
def test_adaptive_tsk_example_learns_within_bounds(run, numeric: str) -> None:
    from smfc_fmi.sim.run import sil

    traj, rep = sil(run, run.controller.lower(), numeric, log=lambda *_: None)
    if numeric == "float64":
        assert rep["max_rel_diff"] == 0.0
    else:
        diffs = [v for k, v in rep.items() if k.startswith("max_abs_diff_consequents")]
        assert len(diffs) == EX.N and max(diffs) <= Q_ABS and rep["max_abs_diff_u"] <= Q_ABS, rep
        assert max(diffs) > 0.0
    period = 2.0 * math.pi
    t, e = traj.time, np.abs(traj["e"])
    first = float(e[t < period].sum()) * EX.T
    last = float(e[t >= t[-1] - period].sum()) * EX.T
    assert last <= 0.5 * first, (first, last)  # measured 0.260 (t1), 0.263 (it2), 0.264 (eiasc)
    ws = np.array([traj[f"consequents[{i}]"] for i in range(EX.N)])
    assert np.all(np.abs(ws) <= EX.W_MAX)
    assert float(np.abs(ws).max()) > 5.0, float(np.abs(ws).max())  # the consequents learned
    if run.name == "it2_eiasc":  # the consequents the step sorts cross while learning
        orders = [tuple(np.argsort(ws[:, k], kind="stable")) for k in range(0, ws.shape[1], 10)]
        assert sum(a != b for a, b in zip(orders, orders[1:])) >= 10  # measured 21
