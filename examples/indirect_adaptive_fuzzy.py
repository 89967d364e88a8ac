"""Section 6.1: indirect adaptive fuzzy sliding-mode control of the inverted pendulum on a cart,
f and g of the plant estimated online by two adaptive type-1 fuzzy systems, g_hat kept away
from zero by the projection of its consequents (7.39), and the variants of 6.1-6.2 on the
same loop (describe/adaptive_fuzzy_smc.py; the robust laws 6.173/6.175 are the ``sigma``/``eps``
options of every block, tested in tests/test_adaptive_fuzzy_smc.py).

Plant (fmus/cartpole, 2.34): x1' = x2, x2' = f(x) + b(x) u + d(t) with the book's values
m = 0.1 kg, mc = 1 kg, l = 1 m, g = 9.8; b(x) = a cos x1 / (l (4/3 - m a cos^2 x1)) runs
from 0.73 (x1 = 0) to 0.38 (|x1| = 1): the "nonlinear control signal coefficient" of 6.1.2.
With e = x1 - r, s = de + lambda e and v = r'' - lambda de:

    f_hat = sum_i h_i theta_f,i,  g_hat = sum_i h_i theta_g,i                  (6.28-6.29)
    every theta_g,i in [G0, G_MAX] (the projection of 7.39), so g_hat >= G0
    u = (-f_hat + v - u_r) / g_hat                                               (6.30)
    theta_f' = gamma1 h s,  theta_g' = gamma2 h s u                              (6.58-6.59)

with h the normalised firings of 7 rules on x1 (Gaussians; f's x2-dependence,
m l a x2^2 cos x1 sin x1 / den < 0.05 here, is left to the switching term).

Runs (each 20 s, d(t) = 0.1 sin t, r = 0.5 sin t, x(0) = (0.2, 0)):

* ``t1``: u_r = K sign(s) (6.30);
* ``k1k2``: u_r = K1 mu_Z(s) + K2 mu_N(s) sign(s) with K1' = gamma3 mu_Z s (K1 >= 0) and
  K2' = gamma4 mu_N |s| (6.37-6.38, 6.101-6.102), mu_Z(s) = max(0, 1 - |s|/psi);
* ``pi``: u_r = K_P sat(s/phi) + K_I integral(s) with K_P' = gamma3 s sat(s/phi),
  K_I' = gamma4 s integral(s) (6.56-6.61): no sign function;
* ``terminal``: s = de + lambda |e|^(q/p) sign(e), q/p = 5/7 (6.120-6.128);
* ``it2``: the IT2 version (6.2.1): IT2 Gaussians with uncertain means, f_hat and g_hat the
  0.5 (lower + upper) sums of 6.164 with separate lower and upper consequent laws.

Claims (tests/test_adaptive_fuzzy_smc.py, on the co-simulated FMUs): every run tracks
(max |e| over the last 5 s within a stated bound), g_hat >= G0 at every step (the projection;
the clip in u never acts), every estimate stays inside its bounds and learns; the PI run
keeps |s| within phi, the K1/K2 run within psi, after the transient (6.54, 6.70).

Choices the book leaves open (Chapter 6 names no plant and no number), kept here only: the
plant and r, x(0), d(t) above; lambda = 2, K = 1, gamma1 = 20, gamma2 = 2,
G0 = 0.1, G_MAX = 2, theta_g(0) = 0.5, theta_f(0) = 0, |theta_f| <= 30; the MFs (centres
-1.2 ... 1.2, sigma = 0.28; IT2: uncertain means +-0.05); psi = 0.05, gamma3 = gamma4 = 20
(k1k2); phi = 0.05, gamma3 = 20, gamma4 = 5 (pi); q/p = 5/7, e_min = 1e-3 (terminal); T = 1 ms.
"""

from __future__ import annotations

import math

import smfc_fmi as sf
from smfc_fmi.describe.experiment import Experiment, Plant, Run

T = 1e-3
STOP = 20.0
LAM, K = 2.0, 1.0
GAMMA_F, GAMMA_G = 20.0, 2.0
G0, G_MAX, G_INIT = 0.1, 2.0, 0.5
F_MAX = 30.0
PSI, GAMMA_K = 0.05, 20.0
PHI, GAMMA_P, GAMMA_I = 0.05, 20.0, 5.0
Q_ODD, P_ODD, E_MIN = 5, 7, 1e-3
SPREAD = 0.05  # half-width of the IT2 terms' uncertain means
N = 7
CENTRES = [-1.2 + 2.4 * i / (N - 1) for i in range(N)]
SIGMA_MF = 0.28
RUNS = ("t1", "k1k2", "pi", "terminal", "it2")


def system(it2: bool) -> sf.FuzzySystem:
    """The estimators' rule base, shared by f_hat and g_hat: one rule per term of x1
    (consequents open: they are the states)."""
    terms = {f"A{i}": (sf.IT2GaussianMean(m - SPREAD, m + SPREAD, SIGMA_MF) if it2
                       else sf.Gaussian(m, SIGMA_MF)) for i, m in enumerate(CENTRES)}
    x1 = sf.Variable("x1", (-math.pi, math.pi), terms)
    rules = [sf.Rule((f"A{i}",), None) for i in range(len(CENTRES))]
    if it2:
        return sf.IT2FuzzySystem("fs_it2", [x1], rules, reducer="bmm")
    return sf.FuzzySystem("fs_t1", [x1], rules)


def controller(kind: str) -> sf.Controller:
    """The indirect adaptive fuzzy SMC of run ``kind`` (one of RUNS)."""
    c = sf.Controller(f"indirect_{kind}", sample_time=T,
                      description=f"indirect adaptive fuzzy SMC (6.1), variant {kind}")
    x1 = c.input("theta", range=(-math.pi, math.pi), unit="rad", description="pole angle")
    x2 = c.input("dtheta", range=(-20.0, 20.0), unit="rad/s", description="pole rate")
    r = c.input("r", range=(-math.pi, math.pi), unit="rad", description="reference")
    dr = c.input("dr", range=(-20.0, 20.0), unit="rad/s")
    ddr = c.input("ddr", range=(-100.0, 100.0), unit="rad/s2")
    lam = c.parameter("lam", LAM, range=(0.0, 100.0), description="surface slope lambda")
    gammas = (c.parameter("gamma1", GAMMA_F, range=(0.0, 1e3), description="rate of theta_f"),
              c.parameter("gamma2", GAMMA_G, range=(0.0, 1e3), description="rate of theta_g"))
    e = c.signal("e", x1 - r, "tracking error e = x1 - r")
    de = c.signal("de", x2 - dr)
    fs = system(kind == "it2")
    if isinstance(fs, sf.IT2FuzzySystem):
        h: sf.Vec | tuple[sf.Vec, sf.Vec] = (c.signal("h_lo", fs.firings_lo(x1)),
                                             c.signal("h_hi", fs.firings_hi(x1)))
    else:
        h = c.signal("h", fs.firings(x1), "normalised firings h_i")
    h_f = h_g = h
    common = dict(gammas=gammas, f_initial=0.0, f_bounds=(-F_MAX, F_MAX), g_initial=G_INIT,
                  g_bounds=(G0, G_MAX))
    if kind == "terminal":
        k = c.parameter("K", K, range=(0.0, 100.0), description="switching gain")
        smc = sf.terminal_adaptive_fuzzy_smc(c, e, de, ddr, h_f, h_g, lam=lam, q=Q_ODD, p=P_ODD,
                                             e_min=E_MIN, K=k, **common)
    else:
        s = c.signal("s", sf.linear_surface([e, de], [lam]), "s = de + lambda e")
        v = c.signal("v", ddr - lam * de, "v = r'' - lambda de")
        extra: dict = {}
        if kind == "k1k2":
            extra["switching"] = sf.fuzzy_switching_gains(
                c, s, PSI, (GAMMA_K, GAMMA_K), bounds=((0.0, 20.0), (0.0, 20.0)))
        elif kind == "pi":
            extra["switching"] = sf.pi_switching(c, s, PHI, (GAMMA_P, GAMMA_I),
                                                 bounds=((0.0, 20.0), (-20.0, 20.0)),
                                                 integral_bounds=(-1.0, 1.0))
        else:
            extra["K"] = c.parameter("K", K, range=(0.0, 100.0), description="switching gain")
        smc = sf.indirect_adaptive_fuzzy_smc(c, s, v, h_f, h_g, **common, **extra)
    f_hat, g_hat = smc.estimates["f_hat"], smc.estimates["g_hat"]
    c.output("u", smc.u, unit="N")
    c.output("s", smc.s)
    c.output("e", e, unit="rad")
    c.output("f_hat_out", f_hat.value)
    c.output("g_hat_out", g_hat.value)
    thetas_f = list(f_hat.theta) if isinstance(f_hat.theta, tuple) else [f_hat.theta]
    thetas_g = list(g_hat.theta) if isinstance(g_hat.theta, tuple) else [g_hat.theta]
    c.output("theta_f_max", sf.maximum(*[sf.norm(th, math.inf) for th in thetas_f])
             if len(thetas_f) > 1 else sf.norm(thetas_f[0], math.inf))
    c.output("theta_g_min", sf.minimum(*[sf.minimum(th) for th in thetas_g])
             if len(thetas_g) > 1 else sf.minimum(thetas_g[0]))
    c.output("theta_g_max", sf.maximum(*[sf.maximum(th) for th in thetas_g])
             if len(thetas_g) > 1 else sf.maximum(thetas_g[0]))
    return c


REFERENCES = {"r": lambda t: 0.5 * math.sin(t), "dr": lambda t: 0.5 * math.cos(t),
              "ddr": lambda t: -0.5 * math.sin(t)}
PLANT = Plant("cartpole", {"theta0": 0.2, "dtheta0": 0.0, "d_amp": 0.1})


def run(kind: str) -> Run:
    return Run(name=kind, controller=controller(kind), plant=PLANT,
               measure={"theta": "theta", "dtheta": "dtheta"}, actuate={"u": "u"},
               references=REFERENCES, stop_time=STOP, track={"theta": "r"},
               surface="s", boundary=0.05, control=["u"])


EXPERIMENT = Experiment(
    name="indirect_adaptive_fuzzy",
    description="Section 6.1: indirect adaptive fuzzy SMC of the cart-pole and its variants",
    runs=[run(kind) for kind in RUNS],
)
