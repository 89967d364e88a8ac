"""The guaranteed-cost least-squares law (sf.least_squares_law, 6.184-6.200) and its example
examples/least_squares_fuzzy.py on the co-simulated FMUs (controller FMU + pendulum FMU in the
closed-loop master, as ``smfc run`` does), one float64 and one q16.16 run per module.

Stated bounds: the q16.16 closed loop stays within THETA_ABS of the float64 one on theta and
U_ABS on u (measured 3.2e-4 rad and 3.3e-3 N.m).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import ROOT, load_example

import smfc_fmi as sf
from smfc_fmi import DescriptionError
from smfc_fmi.reference import ReferenceController
from smfc_fmi.sim.loop import Trajectory
from smfc_fmi.sim.run import cosimulate

EX = load_example(ROOT / "examples" / "least_squares_fuzzy.py")
THETA_ABS = 1e-3
U_ABS = 1e-2


def _small(trace_min: float = 0.5) -> sf.Controller:
    c = sf.Controller("ls", 0.01)
    h = c.input("h", shape=(3,), range=(0.0, 1.0))
    s = c.input("s", range=(-1.0, 1.0))
    ls = sf.least_squares_law(c, "th", h, s, lam=20.0, p0=10.0, trace_min=trace_min,
                              theta_bounds=(-5.0, 5.0))
    c.output("f_hat", ls.f_hat)
    return c


def test_one_step_against_the_stated_discretisation() -> None:
    plan = _small().lower()
    ref = ReferenceController(plan)
    T, lam, p0 = 0.01, 20.0, 10.0
    a = 1.0 - math.exp(-lam * T)
    rng = np.random.default_rng(4)
    P, w, th = p0 * np.eye(3), np.zeros(3), np.zeros(3)
    for _ in range(60):
        h, s = rng.uniform(0.0, 1.0, 3), float(rng.uniform(-1.0, 1.0))
        ref.step([*h, s])
        v = P @ w
        th = np.clip(th + T * v * s, -5.0, 5.0)
        P = P - T * np.outer(v, v) / (1.0 + T * w @ v)
        w = w + a * (h - w)
        st = dict(zip(plan.names("states"), ref.states))
        assert [st[f"th[{i}]"] for i in range(3)] == pytest.approx(list(th), abs=1e-13)
        assert [st[f"th_w[{i}]"] for i in range(3)] == pytest.approx(list(w), abs=1e-15)
        got = np.array([[st[f"th_P[{i},{j}]"] for j in range(3)] for i in range(3)])
        np.testing.assert_allclose(got, P, atol=1e-12)
        assert np.array_equal(got, got.T)  # symmetric bit for bit
        assert np.all(np.linalg.eigvalsh(got) > 0.0)


def test_covariance_resetting_bounds_p_on_a_long_run() -> None:
    """Excitation along (1, 1, 1) shrinks P along it (the other two eigenvalues stay 10):
    trace(P) falls from 30 towards 20; below trace_min = 21 the next P is p0 I again."""
    plan = _small(trace_min=21.0).lower()
    ref = ReferenceController(plan)
    i_p = [plan.names("states").index(f"th_P[{i},{i}]") for i in range(3)]
    traces, resets = [], 0
    for _ in range(20000):
        ref.step([1.0, 1.0, 1.0, 0.5])
        tr = sum(ref.states[i] for i in i_p)
        resets += bool(traces) and tr == 30.0 and traces[-1] < 21.0
        traces.append(tr)
    assert resets >= 100 and 20.0 < min(traces) < 21.0 and max(traces) == 30.0


def test_misuse() -> None:
    c = sf.Controller("ls", 0.01)
    h = c.input("h", shape=(2,), range=(0.0, 1.0))
    for kw, field in (({"lam": -1.0}, "least_squares[th].lam"),
                      ({"trace_min": 50.0}, "least_squares[th].trace_min")):
        args = {"lam": 10.0, "p0": 10.0, "trace_min": 1.0, **kw}
        with pytest.raises(DescriptionError) as err:
            sf.least_squares_law(c, "th", h, h[0], **args)
        assert err.value.field == field
    with pytest.raises(DescriptionError) as err:
        sf.least_squares_law(c, "th", h[0], h[0], lam=1.0, p0=1.0, trace_min=0.5)
    assert err.value.field == "least_squares[th].firings"


# -- the example on the co-simulated FMUs --------------------------------------------------------
@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Trajectory]:
    run = EX.EXPERIMENT.runs[0]
    plan = run.controller.lower()
    out = tmp_path_factory.mktemp("ls_fmus")
    return {n: cosimulate(run, plan, out, log=lambda *_: None, numeric=n)
            for n in ("float64", "q16.16")}


def _iae_ratio(tr: Trajectory) -> float:
    t, e = tr.time, np.abs(tr["e"])
    period = 2.0 * math.pi
    return float(e[t >= t[-1] - period].sum() / e[t < period].sum())


@pytest.mark.c
@pytest.mark.parametrize("numeric", ["float64", "q16.16"])
def test_example_learns_with_p_symmetric_and_bounded(runs, numeric: str) -> None:
    tr = runs[numeric]
    assert _iae_ratio(tr) <= 0.5  # the claim; measured 0.26
    m = EX.M
    P = np.array([[tr[f"P_out[{i},{j}]"] for j in range(m)] for i in range(m)])
    assert np.array_equal(P, P.transpose(1, 0, 2))  # bit for bit, every step
    diag = np.array([P[i, i] for i in range(m)])
    assert np.all(diag > 0.0) and np.all(diag <= EX.P0)
    trace = diag.sum(axis=0)
    assert trace.max() <= m * EX.P0 and trace.min() < 0.6 * m * EX.P0  # P did shrink
    th = np.array([tr[f"Theta_out[{i}]"] for i in range(m)])
    assert np.all(np.abs(th) <= EX.THETA_MAX) and np.abs(th[:, -1]).max() > 3.0


@pytest.mark.c
def test_q16_closed_loop_within_stated_bound(runs) -> None:
    f, q = runs["float64"], runs["q16.16"]
    d_theta = float(np.max(np.abs(q["theta"] - f["theta"])))
    d_u = float(np.max(np.abs(q["u"] - f["u"])))
    assert 0.0 < d_theta <= THETA_ABS and d_u <= U_ABS, (d_theta, d_u)
