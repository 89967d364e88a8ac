"""Chapter 4 pendulum: sliding-mode control with a fuzzy-tuned switching gain (eq. 4.8-4.13).

Plant (fmus/pendulum): x1' = x2, x2' = (g/l) sin x1 + u/(m l^2), m = 1 kg, l = 1 m, g = 9.8,
x(0) = (0, 0.2). Controller: e = theta - theta_d, s = lambda e + de (lambda = 10) and

    u = m l^2 (theta_d'' - lambda de - (g_hat/l) sin theta - K sign(s))          (4.13)

with g_hat = 9, so that s' = 0.8 sin theta - K sign(s) and K >= 0.8 |sin theta| is needed.
Three runs compare the switching gain K:

* ``fuzzy_gain``: K from four rules on |s| (4.8-4.9): SZ -> 0, SS -> 0.4, SM -> 0.8, SL -> 2;
* ``conventional``: fixed K = 0.8;
* ``adaptive_gain``: dK = gamma |s| - nu gamma K (2.67 with the sigma-modification).

Choices the book leaves open, kept here only:

* Reference theta_d(t) = 0.15 + 0.35 sin t: Fig. 4.4a shows theta moving within about
  -0.2 ... 0.5 rad, which is exactly this range; theta(0) = 0 starts 0.15 rad off the reference,
  so the reaching phase is visible.
* MF breakpoints: Fig. 4.4e shows Z, S, M, L on |s| in [0, 1.2]; we use triangles centred at
  0, 0.4, 0.8 (half-width 0.4) and L a shoulder rising from 0.8 to 1.2. Near s = 0 the gain is
  then K = |s| (for |s| < 0.4), so the loop settles where |s| = 0.8 |sin theta|: a small offset
  |e| <= 0.8 |sin theta| / lambda (< 0.04 rad on this reference) instead of exact sliding.
* The reaching boundary is 0.4 = the half-width of SZ: inside it the fuzzy gain has given up
  exact sliding by design, so "reached" means "inside the zero set".
* Sample time T = 1 ms (the book simulates in continuous time) and 10 s horizon (Fig. 4.4).
* Adaptive law: gamma = 5, nu = 0.1, K(0) = 0, K in [0, 5].
"""

from __future__ import annotations

import math

from smfc_fmi.describe import (
    Controller,
    FuzzySystem,
    RightShoulder,
    Rule,
    Triangle,
    Variable,
    abs_,
    adaptive_gain,
    sign,
    sin,
)
from smfc_fmi.describe.experiment import Experiment, Plant, Run
from smfc_fmi.describe.references import sinusoid

T = 1e-3
STOP = 10.0

#: K(|s|): four rules, weighted average (4.8-4.9)
GAIN = FuzzySystem(
    name="gain",
    inputs=[Variable("abs_s", (0.0, 1.2), {
        "SZ": Triangle(-0.4, 0.0, 0.4),
        "SS": Triangle(0.0, 0.4, 0.8),
        "SM": Triangle(0.4, 0.8, 1.2),
        "SL": RightShoulder(0.8, 1.2),
    })],
    rules=[Rule(("SZ",), "KZ"), Rule(("SS",), "KS"), Rule(("SM",), "KM"), Rule(("SL",), "KL")],
    outputs={"KZ": 0.0, "KS": 0.4, "KM": 0.8, "KL": 2.0},
)


def controller(kind: str) -> Controller:
    """The pendulum SMC with switching gain ``kind`` in fuzzy_gain | conventional | adaptive_gain."""
    c = Controller(f"pendulum_{kind}", sample_time=T,
                   description=f"Chapter 4 pendulum SMC, switching gain: {kind}")
    theta = c.input("theta", range=(-math.pi, math.pi), unit="rad", description="measured angle")
    dtheta = c.input("dtheta", range=(-50.0, 50.0), unit="rad/s", description="measured rate")
    th_d = c.input("theta_d", range=(-math.pi, math.pi), unit="rad", description="reference")
    dth_d = c.input("dtheta_d", range=(-50.0, 50.0), unit="rad/s")
    ddth_d = c.input("ddtheta_d", range=(-500.0, 500.0), unit="rad/s2")
    lam = c.parameter("lam", 10.0, range=(0.0, 1000.0), description="surface slope lambda")
    g_hat = c.parameter("g_hat", 9.0, unit="m/s2", description="nominal gravity (4.13)")
    m_hat = c.parameter("m_hat", 1.0, range=(1e-6, 1e6), unit="kg")
    l_hat = c.parameter("l_hat", 1.0, range=(1e-6, 1e6), unit="m")
    e = c.signal("e", theta - th_d, "tracking error e = theta - theta_d")
    de = c.signal("de", dtheta - dth_d)
    s = c.signal("s", lam * e + de, "sliding variable s = lambda e + de (4.11)")
    if kind == "fuzzy_gain":
        k = c.signal("K", GAIN(abs_(s)), "fuzzy switching gain (4.8-4.9)")
    elif kind == "conventional":
        k = c.parameter("K0", 0.8, range=(0.0, 100.0), description="fixed switching gain")
    elif kind == "adaptive_gain":
        gamma = c.parameter("gamma", 5.0, range=(0.0, 1e3), description="adaptation rate")
        nu = c.parameter("nu", 0.1, range=(0.0, 1e3), description="sigma-modification")
        k = adaptive_gain(c, "K_hat", abs_(s), gamma, initial=0.0, bounds=(0.0, 5.0), nu=nu)
    else:
        raise ValueError(f"unknown switching gain kind {kind!r}")
    u = c.signal("u", m_hat * l_hat * l_hat * (ddth_d - lam * de - g_hat / l_hat * sin(theta)
                                               - k * sign(s)),
                 "control law (4.13) scaled by the nominal m l^2")
    c.output("u", u, unit="N.m")
    c.output("s", s)
    c.output("K", k)
    return c


#: theta_d(t) = 0.15 + 0.35 sin t and its two derivatives
REFERENCES = sinusoid("theta_d", amplitude=0.35, offset=0.15)
PLANT = Plant("pendulum", {"m": 1.0, "l": 1.0, "g": 9.8, "theta0": 0.0, "dtheta0": 0.2})

EXPERIMENT = Experiment(
    name="pendulum_fuzzy_gain",
    description="Fig. 4.4-4.5: fuzzy-tuned vs fixed vs adaptive switching gain",
    runs=[
        Run(name=kind, controller=controller(kind), plant=PLANT,
            measure={"theta": "theta", "dtheta": "dtheta"}, actuate={"u": "u"},
            references=REFERENCES, stop_time=STOP, track={"theta": "theta_d"},
            surface="s", boundary=0.4, control=["u"])
        for kind in ("fuzzy_gain", "conventional", "adaptive_gain")
    ],
)
