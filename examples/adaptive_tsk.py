"""Adaptive TSK systems whose consequents are controller states: direct adaptive sliding-mode
control of the Chapter 4 pendulum, the unknown gravity term estimated by a type-1 zero-order
TSK system, in a second run by an interval type-2 TSK system with the BMM output of 6.204 and
in a third by the same IT2 system with the EIASC type reducer, whose consequents the step
reads from the states and sorts (insertion from the previous step's order, kept in the
instance) -- the learning law keeps the zeta regressor of 6.204 (issue 9 part 2, issue 12
part 1; describe/fuzzy_adaptive.py).

Plant (fmus/pendulum): x1' = x2, x2' = (g/l) sin x1 + u/(m l^2), m = 1 kg, l = 1 m, g = 9.8,
reference theta_d(t) = 0.15 + 0.35 sin t. With e = theta - theta_d and s = de + lambda e,
f(theta) = (g/l) sin theta is estimated by the fuzzy system over theta (N = 7 Gaussian terms,
one rule each, ``then=None``: the consequents are the vector state w):

    type 1:  f_hat = fs(theta, consequents=w) = sum_i w_i xi_i,   w_i' = gamma s xi_i
    IT2:     f_hat = fs2(theta, consequents=w) = sum_i w_i zeta_i, w_i' = gamma s zeta_i (6.212)
    EIASC:   f_hat = (y_l + y_r) / 2 of the EIASC reducer on [w_i, w_i],  w_i' = gamma s zeta_i
    u = theta_d'' - lambda de - f_hat - k_d s,   w_i in [-W_MAX, W_MAX] (the state bounds).

(xi = fs.firings(theta), zeta = fs2.zeta(theta) are vector signals; with
V = s^2 / 2 + |w - w*|^2 / (2 gamma), V' = -k_d s^2 + s (f - w* . xi).) The claims
tests/test_adaptive_fuzzy.py checks per run: the consequents stay in their bounds and learn,
and the integral of |e| over the last period of theta_d is at most half of that over the first;
in the EIASC run the learned consequents cross each other (their sorted order changes while
learning: the step's sort is exercised).
"""

from __future__ import annotations

import math

import smfc_fmi as sf
from smfc_fmi.describe.experiment import Experiment, Plant, Run
from smfc_fmi.describe.references import sinusoid

T = 1e-3
STOP = 12.6  # two periods of theta_d (2 pi s each)
N = 7
CENTRES = [-1.2 + 2.4 * i / (N - 1) for i in range(N)]
SIGMA = 0.28
SPREAD = 0.05  # half-width of the IT2 terms' uncertain mean
LAMBDA = 5.0
K_D = 2.0
GAMMA = 40.0
Q = 0.5
W_MAX = 15.0
LABELS = [f"A{i}" for i in range(N)]


def estimator(it2: bool, reducer: str = "bmm") -> sf.FuzzySystem:
    """One rule per term of theta, consequents open (given by the state vector)."""
    terms = {lab: (sf.IT2GaussianMean(m - SPREAD, m + SPREAD, SIGMA) if it2
                   else sf.Gaussian(m, SIGMA)) for lab, m in zip(LABELS, CENTRES)}
    theta = sf.Variable("theta", (-math.pi, math.pi), terms)
    rules = [sf.Rule((lab,), None) for lab in LABELS]
    if it2:
        name = "f_it2" if reducer == "bmm" else f"f_it2_{reducer}"
        return sf.IT2FuzzySystem(name, [theta], rules, reducer=reducer, q=Q)
    return sf.FuzzySystem("f_t1", [theta], rules)


def controller(it2: bool = False, reducer: str = "bmm") -> sf.Controller:
    kind = ("it2" if reducer == "bmm" else f"it2_{reducer}") if it2 else "t1"
    c = sf.Controller(f"adaptive_tsk_{kind}", sample_time=T,
                      description=f"direct adaptive SMC, {kind} TSK consequents as a vector state")
    theta = c.input("theta", range=(-math.pi, math.pi), unit="rad")
    dtheta = c.input("dtheta", range=(-50.0, 50.0), unit="rad/s")
    th_d = c.input("theta_d", range=(-math.pi, math.pi), unit="rad")
    dth_d = c.input("dtheta_d", range=(-50.0, 50.0), unit="rad/s")
    ddth_d = c.input("ddtheta_d", range=(-500.0, 500.0), unit="rad/s2")
    gamma = c.parameter("gamma", GAMMA, range=(0.0, 1000.0), description="learning rate")
    w = c.state("w", 0.0, (-W_MAX, W_MAX), shape=(N,), description="rule consequents")
    fs = estimator(it2, reducer)
    e = c.signal("e", theta - th_d)
    de = c.signal("de", dtheta - dth_d)
    s = c.signal("s", de + LAMBDA * e, "s = de + lambda e")
    if isinstance(fs, sf.IT2FuzzySystem):
        xi = c.signal("zeta", fs.zeta(theta), "zeta_i of 6.204")
    else:
        xi = c.signal("xi", fs.firings(theta), "normalised firings xi_i")
    f_hat = c.signal("f_hat", fs(theta, consequents=w), "f_hat = sum_i w_i xi_i")
    u = c.signal("u", ddth_d - LAMBDA * de - f_hat - K_D * s)
    c.update(w, gamma * s * xi, description="w_i' = gamma s xi_i (6.212 style)")
    c.output("u", u, unit="N.m")
    c.output("s", s)
    c.output("e", e, unit="rad")
    c.output("consequents", w)
    return c


REFERENCES = sinusoid("theta_d", amplitude=0.35, offset=0.15)  # 0.15 + 0.35 sin t, derivatives
PLANT = Plant("pendulum", {"m": 1.0, "l": 1.0, "g": 9.8, "theta0": 0.0, "dtheta0": 0.2})


def _run(it2: bool, reducer: str = "bmm") -> Run:
    ctl = controller(it2, reducer)
    return Run(name=ctl.name.removeprefix("adaptive_tsk_"), controller=ctl, plant=PLANT,
               measure={"theta": "theta", "dtheta": "dtheta"}, actuate={"u": "u"},
               references=REFERENCES, stop_time=STOP, track={"theta": "theta_d"},
               surface="s", boundary=0.01, control=["u"])


EXPERIMENT = Experiment(
    name="adaptive_tsk",
    description="adaptive TSK consequents (type 1 and IT2 BMM) on the pendulum",
    runs=[_run(False), _run(True), _run(True, "eiasc")],
)
