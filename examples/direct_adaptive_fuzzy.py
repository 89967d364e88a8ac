"""Sections 6.1.4 and 6.2.2: direct adaptive fuzzy sliding-mode control of the inverted pendulum
on a cart, type 1 and interval type 2: no model of f or g, the control signal itself is the
fuzzy system (describe/adaptive_fuzzy_smc.py, ``sf.direct_adaptive_fuzzy_smc``).

Plant (fmus/cartpole, 2.34) as in examples/indirect_adaptive_fuzzy.py: x2' = f(x) + b(x) u + d,
0.38 < b(x) < 0.73 on |x1| <= 1 (the 0 < g_l < g < g_u of 6.71). With e = x1 - r,
s = de + lambda e and v = r'' - lambda de the rules "if x1 is A_i and x2 is B_j then
u = theta1_ij + theta2_ij rho" give (7 rules on x1, Gaussians; 0.05 of f's x2-dependence left to K1)

    rho = -v + K1 sign(s) + K2 s                                                    (6.76)
    u = sum h (theta1 + theta2 rho)                                                 (6.78)
    theta1' = -gamma1 s h,  theta2' = -gamma2 s h rho                                (6.89)

(the optimal u* = -(f + rho)/b of 6.75 has theta1* = -f/b, theta2* = -1/b: theta2 starts at
-1/B_GUESS and is bounded below 0). IT2 (6.162-6.170): IT2 Gaussians with uncertain means,
p_hat = 0.5 sum h_lo theta1_lo + 0.5 sum h_hi theta1_hi and q_hat alike (6.164), four laws
theta1_lo' = -gamma1 s h_lo, theta1_hi' = -gamma1 s h_hi, theta2_lo' = -gamma2 s h_lo rho,
theta2_hi' = -gamma2 s h_hi rho (6.170, one rate per pair here). Signs: see
``sf.direct_adaptive_fuzzy_smc`` (the book's 6.89 prints +gamma for the theta~ of 6.85).

Runs (20 s, d(t) = 0.1 sin t, r = 0.5 sin t, x(0) = (0.2, 0)): ``t1`` and ``it2``.
Claims (tests/test_adaptive_fuzzy_smc.py, on the co-simulated FMUs): both track (max |e| over
the last 5 s below 5e-3 and at least 10x below that of the same FMU with gamma1 = gamma2 = 0,
FROZEN: the initial guess u = theta2(0) rho alone, set at run time), every
consequent stays inside its bounds, theta2 < 0 throughout, and they learn (IAE of the last
5 s at most a tenth of the first 5 s).

Choices the book leaves open, kept here only: the plant, r, x(0), d(t); lambda = 2, K1 = 1,
K2 = 2, gamma1 = 20, gamma2 = 2, B_GUESS = 0.5, theta1 in [-30, 30] from 0,
theta2 in [-10, -0.1]; the MFs of examples/indirect_adaptive_fuzzy.py; T = 1 ms.
"""

from __future__ import annotations

import math

import smfc_fmi as sf
from smfc_fmi.describe.experiment import Experiment, Plant, Run

T = 1e-3
STOP = 20.0
LAM, K1, K2 = 2.0, 1.0, 2.0
GAMMA1, GAMMA2 = 20.0, 2.0
B_GUESS = 0.5
THETA1_MAX = 30.0
THETA2_BOUNDS = (-10.0, -0.1)
SPREAD = 0.05
N = 7
CENTRES = [-1.2 + 2.4 * i / (N - 1) for i in range(N)]
SIGMA_MF = 0.28
RUNS = ("t1", "it2")
#: the overrides of the frozen comparison (tunable rates: no rebuild)
FROZEN = {"gamma1": 0.0, "gamma2": 0.0}


def system(it2: bool) -> sf.FuzzySystem:
    """The rule base of u: one rule per term of x1 (consequents open: the states)."""
    terms = {f"A{i}": (sf.IT2GaussianMean(m - SPREAD, m + SPREAD, SIGMA_MF) if it2
                       else sf.Gaussian(m, SIGMA_MF)) for i, m in enumerate(CENTRES)}
    x1 = sf.Variable("x1", (-math.pi, math.pi), terms)
    rules = [sf.Rule((f"A{i}",), None) for i in range(len(CENTRES))]
    if it2:
        return sf.IT2FuzzySystem("fs_it2", [x1], rules, reducer="bmm")
    return sf.FuzzySystem("fs_t1", [x1], rules)


def controller(kind: str) -> sf.Controller:
    """The direct adaptive fuzzy SMC of run ``kind`` (one of RUNS)."""
    c = sf.Controller(f"direct_{kind}", sample_time=T,
                      description=f"direct adaptive fuzzy SMC (6.1.4 / 6.2.2), {kind}")
    x1 = c.input("theta", range=(-math.pi, math.pi), unit="rad", description="pole angle")
    x2 = c.input("dtheta", range=(-20.0, 20.0), unit="rad/s", description="pole rate")
    r = c.input("r", range=(-math.pi, math.pi), unit="rad", description="reference")
    dr = c.input("dr", range=(-20.0, 20.0), unit="rad/s")
    ddr = c.input("ddr", range=(-100.0, 100.0), unit="rad/s2")
    lam = c.parameter("lam", LAM, range=(0.0, 100.0), description="surface slope lambda")
    k1 = c.parameter("K1", K1, range=(0.0, 100.0), description="switching gain (6.90)")
    k2 = c.parameter("K2", K2, range=(0.0, 100.0), description="linear gain (6.90)")
    gammas = (c.parameter("gamma1", GAMMA1, range=(0.0, 1e3), description="rate of theta1"),
              c.parameter("gamma2", GAMMA2, range=(0.0, 1e3), description="rate of theta2"))
    e = c.signal("e", x1 - r, "tracking error e = x1 - r")
    de = c.signal("de", x2 - dr)
    s = c.signal("s", sf.linear_surface([e, de], [lam]), "s = de + lambda e")
    v = c.signal("v", ddr - lam * de, "v = r'' - lambda de")
    fs = system(kind == "it2")
    if isinstance(fs, sf.IT2FuzzySystem):
        h: sf.Vec | tuple[sf.Vec, sf.Vec] = (c.signal("h_lo", fs.firings_lo(x1)),
                                             c.signal("h_hi", fs.firings_hi(x1)))
    else:
        h = c.signal("h", fs.firings(x1), "normalised firings")
    smc = sf.direct_adaptive_fuzzy_smc(
        c, s, v, h, K1=k1, K2=k2, gammas=gammas, theta1_initial=0.0,
        theta1_bounds=(-THETA1_MAX, THETA1_MAX), theta2_initial=-1.0 / B_GUESS,
        theta2_bounds=THETA2_BOUNDS)
    p, q = smc.estimates["p_hat"], smc.estimates["q_hat"]
    th1 = list(p.theta) if isinstance(p.theta, tuple) else [p.theta]
    th2 = list(q.theta) if isinstance(q.theta, tuple) else [q.theta]
    c.output("u", smc.u, unit="N")
    c.output("s", s)
    c.output("e", e, unit="rad")
    c.output("p_hat_out", p.value)
    c.output("q_hat_out", q.value)
    c.output("theta1_max", sf.maximum(*[sf.norm(t, math.inf) for t in th1])
             if len(th1) > 1 else sf.norm(th1[0], math.inf))
    c.output("theta2_min", sf.minimum(*[sf.minimum(t) for t in th2])
             if len(th2) > 1 else sf.minimum(th2[0]))
    c.output("theta2_max", sf.maximum(*[sf.maximum(t) for t in th2])
             if len(th2) > 1 else sf.maximum(th2[0]))
    return c


REFERENCES = {"r": lambda t: 0.5 * math.sin(t), "dr": lambda t: 0.5 * math.cos(t),
              "ddr": lambda t: -0.5 * math.sin(t)}
PLANT = Plant("cartpole", {"theta0": 0.2, "dtheta0": 0.0, "d_amp": 0.1})

EXPERIMENT = Experiment(
    name="direct_adaptive_fuzzy",
    description="Sections 6.1.4 and 6.2.2: direct adaptive fuzzy SMC (type 1, IT2) of the cart-pole",
    runs=[Run(name=kind, controller=controller(kind), plant=PLANT,
              measure={"theta": "theta", "dtheta": "dtheta"}, actuate={"u": "u"},
              references=REFERENCES, stop_time=STOP, track={"theta": "r"}, surface="s",
              boundary=0.05, control=["u"]) for kind in RUNS],
)
