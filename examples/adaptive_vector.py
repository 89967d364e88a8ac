"""A vector adaptive law: direct adaptive sliding-mode control of the Chapter 4 pendulum with a
normalised Gaussian basis whose weights are one vector state (Section 6.1 style, arrays of
issue 9).

Plant (fmus/pendulum): x1' = x2, x2' = (g/l) sin x1 + u/(m l^2), m = 1 kg, l = 1 m, g = 9.8,
reference theta_d(t) = 0.15 + 0.35 sin t (as examples/pendulum_fuzzy_gain.py). With
e = theta - theta_d and s = de + lambda e the unknown gravity term f(theta) = (g/l) sin theta
is estimated by f_hat = w . xi(theta), xi_i = g_i / sum_j g_j, g_i = exp(-((theta - c_i)/sigma)^2)
(N = 7 centres c_i on [-1.2, 1.2]), and

    u = theta_d'' - lambda de - f_hat - k_d s,
    w_i' = gamma s xi_i,   w_i in [-W_MAX, W_MAX] (projection by the per-element bounds).

(With V = s^2 / 2 + |w - w*|^2 / (2 gamma), V' = -k_d s^2 + s (f - w* . xi): the book's
dtheta_i = -gamma s xi_i for s of the opposite sign.) The claims tests/test_arrays.py checks:
every weight stays in its bounds, and the integral of |e| over the last period of theta_d is
at most half of that over the first (the estimate learns f).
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
SIGMA = 0.4
LAMBDA = 5.0
K_D = 2.0
GAMMA = 40.0
W_MAX = 15.0


def controller() -> sf.Controller:
    c = sf.Controller("adaptive_vector", sample_time=T,
                      description="direct adaptive SMC, weights of a Gaussian basis as a vector state")
    theta = c.input("theta", range=(-math.pi, math.pi), unit="rad")
    dtheta = c.input("dtheta", range=(-50.0, 50.0), unit="rad/s")
    th_d = c.input("theta_d", range=(-math.pi, math.pi), unit="rad")
    dth_d = c.input("dtheta_d", range=(-50.0, 50.0), unit="rad/s")
    ddth_d = c.input("ddtheta_d", range=(-500.0, 500.0), unit="rad/s2")
    centres = c.constant("c", CENTRES, unit="rad", description="basis centres")
    gamma = c.parameter("gamma", GAMMA, range=(0.0, 1000.0), description="learning rate")
    w = c.state("w", 0.0, (-W_MAX, W_MAX), shape=(N,), description="basis weights")
    e = c.signal("e", theta - th_d)
    de = c.signal("de", dtheta - dth_d)
    s = c.signal("s", de + LAMBDA * e, "s = de + lambda e")
    g = c.signal("g", sf.exp(-((theta - centres) / SIGMA) ** 2), "Gaussian grades g_i")
    xi = c.signal("xi", g / sf.sum_(g), "normalised basis xi_i = g_i / sum g")
    f_hat = c.signal("f_hat", sf.dot(w, xi), "f_hat = w . xi")
    u = c.signal("u", ddth_d - LAMBDA * de - f_hat - K_D * s)
    c.update(w, gamma * s * xi, description="w_i' = gamma s xi_i")
    c.output("u", u, unit="N.m")
    c.output("s", s)
    c.output("e", e, unit="rad")
    c.output("weights", w)
    return c


REFERENCES = sinusoid("theta_d", amplitude=0.35, offset=0.15)  # 0.15 + 0.35 sin t, derivatives
PLANT = Plant("pendulum", {"m": 1.0, "l": 1.0, "g": 9.8, "theta0": 0.0, "dtheta0": 0.2})

EXPERIMENT = Experiment(
    name="adaptive_vector",
    description="a vector adaptive law (weights of a normalised Gaussian basis) on the pendulum",
    runs=[Run(name="adaptive", controller=controller(), plant=PLANT,
              measure={"theta": "theta", "dtheta": "dtheta"}, actuate={"u": "u"},
              references=REFERENCES, stop_time=STOP, track={"theta": "theta_d"},
              surface="s", boundary=0.01, control=["u"])],
)
