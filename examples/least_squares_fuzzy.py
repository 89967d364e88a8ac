"""The guaranteed-cost (least-squares) adaptive fuzzy controller of Section 6.4 (6.177-6.200) on
the Chapter 4 pendulum: the consequents of a type-1 fuzzy estimate of f are tuned by the
least-squares law with the matrix state P (sf.least_squares_law, matrices of issue 9).

Plant (fmus/pendulum): x1' = x2, x2' = (g/l) sin x1 + u/(m l^2), m = 1 kg, l = 1 m, g = 9.8:
x'' = f(x) + u with f = g sin x (6.177, the control coefficient 1). Reference
theta_d(t) = 0.15 + 0.35 sin t. With e = theta - theta_d, s = de + lambda e (6.3) the control is
6.179 with a linear damping term added:

    u = theta_d'' - lambda de - f_hat - k_d s,      f_hat = sum h_i Theta_i (6.180),

h the normalised firings of M = 5 Gaussian rules on theta (centres on [-1.2, 1.2]); Theta, P
and the filtered firings w follow 6.184-6.200 as discretised in
smfc_fmi/describe/least_squares.py (lambda = 50 /s, P(0) = 100 I, covariance resetting below
trace 0.05). The book's 6.179 has no k_d term; k_d = 0.5 (chosen here) keeps s bounded while
Theta is still far from its optimum (the derivation's s ~ w^T (Theta* - Theta) of 6.186 is
unchanged up to the filter's first-order lag).

The claims tests/test_least_squares.py checks on the co-simulated FMUs: the integral of |e| over
the last period of theta_d is at most half of that over the first (the estimate learns f),
P stays symmetric bit for bit, positive (diagonal in (0, 100]) and its trace never above
trace(P(0)); the q16.16 FMU tracks the float64 FMU within the stated bound.
"""

from __future__ import annotations

import math

import smfc_fmi as sf
from smfc_fmi.describe.experiment import Experiment, Plant, Run
from smfc_fmi.describe.references import sinusoid

T = 1e-3
STOP = 12.6  # two periods of theta_d (2 pi s each)
M = 5
CENTRES = [-1.2 + 2.4 * i / (M - 1) for i in range(M)]
SIGMA = 0.6
LAMBDA = 5.0
K_D = 0.5
FILTER_POLE = 50.0
P0 = 100.0
TRACE_MIN = 0.05
THETA_MAX = 30.0

BASIS = sf.FuzzySystem("basis", [sf.Variable("theta", (-math.pi, math.pi), {
    f"C{i}": sf.Gaussian(c, SIGMA) for i, c in enumerate(CENTRES)})],
    rules=[sf.Rule((f"C{i}",), None) for i in range(M)])


def controller() -> sf.Controller:
    c = sf.Controller("least_squares_fuzzy", sample_time=T,
                      description="guaranteed-cost least-squares adaptive fuzzy SMC (6.4)")
    theta = c.input("theta", range=(-math.pi, math.pi), unit="rad")
    dtheta = c.input("dtheta", range=(-50.0, 50.0), unit="rad/s")
    th_d = c.input("theta_d", range=(-math.pi, math.pi), unit="rad")
    dth_d = c.input("dtheta_d", range=(-50.0, 50.0), unit="rad/s")
    ddth_d = c.input("ddtheta_d", range=(-500.0, 500.0), unit="rad/s2")
    e = c.signal("e", theta - th_d)
    de = c.signal("de", dtheta - dth_d)
    s = c.signal("s", de + LAMBDA * e, "s = de + lambda e (6.3)")
    h = c.signal("h", BASIS.firings(theta), "normalised firings h_i")
    ls = sf.least_squares_law(c, "Theta", h, s, lam=FILTER_POLE, p0=P0, trace_min=TRACE_MIN,
                              theta_bounds=(-THETA_MAX, THETA_MAX))
    f_hat = c.signal("f_hat", ls.f_hat, "f_hat = sum h_i Theta_i (6.180)")
    u = c.signal("u", ddth_d - LAMBDA * de - f_hat - K_D * s, "(6.179) - k_d s")
    c.output("u", u, unit="N.m")
    c.output("s", s)
    c.output("e", e, unit="rad")
    c.output("f_hat", f_hat)
    c.output("Theta_out", ls.theta)
    c.output("P_out", ls.P)
    return c


REFERENCES = sinusoid("theta_d", amplitude=0.35, offset=0.15)  # 0.15 + 0.35 sin t, derivatives
PLANT = Plant("pendulum", {"m": 1.0, "l": 1.0, "g": 9.8, "theta0": 0.0, "dtheta0": 0.2})

EXPERIMENT = Experiment(
    name="least_squares_fuzzy",
    description="the guaranteed-cost least-squares law (matrix state P) on the pendulum",
    runs=[Run(name="least_squares", controller=controller(), plant=PLANT,
              measure={"theta": "theta", "dtheta": "dtheta"}, actuate={"u": "u"},
              references=REFERENCES, stop_time=STOP, track={"theta": "theta_d"},
              surface="s", boundary=0.01, control=["u"])],
)
