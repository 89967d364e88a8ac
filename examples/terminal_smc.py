"""Chapter 2.7 terminal sliding-mode control of the Chapter 4 pendulum (2.95-2.96, 6.120).

Plant (fmus/pendulum): x1' = x2, x2' = (g/l) sin x1 + u/(m l^2), m = 1 kg, l = 1 m, g = 9.8,
x(0) = (0, 0.2), reference theta_d(t) = 0.15 + 0.35 sin t (as examples/pendulum_fuzzy_gain.py).
With e = theta - theta_d (sign convention: measured minus reference) the terminal surface is

    s = de + beta |e|^(q/p) sign(e),   p > q > 0 odd, here q/p = 5/7, beta = 2     (2.95, 6.120)

and the control cancels the nominal dynamics and the derivative of the nonlinear term:

    u = m l^2 (theta_d'' - (g_hat/l) sin theta - beta (q/p) max(|e|, e_min)^(q/p - 1) de
               - K sign(s))

with g_hat = 9, so that s' = 0.8 sin theta - K sign(s) while |e| >= e_min and
s s' <= -eta |s| with eta = K - 0.8 (K = 2: eta = 1.2). Two finite-time claims of Section 2.7
(tests/test_terminal_smc.py checks both on the closed loop):

* reaching: s reaches 0 within t_r <= |s(0)| / eta;
* on the surface e' = -beta |e|^(q/p) sign(e) (2.95) brings e to 0 in
  t_s = p / (beta (p - q)) |e(t_r)|^(1 - q/p) (2.96), not exponentially as a linear surface.

Choices the book leaves open, kept here only:

* |e|^(q/p - 1) is singular at e = 0 (the "lower bound for |x1|" of the book's Fig. 2.10
  discussion): the derivative term uses max(|e|, e_min) with e_min = 1e-3 rad.
* The reaching boundary is 0.01 (the sign switching at T = 1 ms keeps |s| within a few K T).
* T = 1 ms, 5 s horizon.
"""

from __future__ import annotations

import math

import smfc_fmi as sf
from smfc_fmi.describe.experiment import Experiment, Plant, Run
from smfc_fmi.describe.references import sinusoid

T = 1e-3
STOP = 5.0
P_ODD, Q_ODD = 7, 5  # q/p = 5/7, p > q > 0 odd (2.95)
BETA = 2.0
K = 2.0
G_HAT = 9.0
E_MIN = 1e-3
BOUNDARY = 0.01


def controller() -> sf.Controller:
    c = sf.Controller("terminal_smc", sample_time=T,
                      description="terminal sliding-mode control (2.95-2.96) of the pendulum")
    theta = c.input("theta", range=(-math.pi, math.pi), unit="rad", description="measured angle")
    dtheta = c.input("dtheta", range=(-50.0, 50.0), unit="rad/s", description="measured rate")
    th_d = c.input("theta_d", range=(-math.pi, math.pi), unit="rad", description="reference")
    dth_d = c.input("dtheta_d", range=(-50.0, 50.0), unit="rad/s")
    ddth_d = c.input("ddtheta_d", range=(-500.0, 500.0), unit="rad/s2")
    beta = c.parameter("beta", BETA, range=(0.0, 100.0), description="terminal slope beta")
    k = c.parameter("K", K, range=(0.0, 100.0), description="switching gain")
    g_hat = c.parameter("g_hat", G_HAT, unit="m/s2", description="nominal gravity")
    ratio = Q_ODD / P_ODD
    e = c.signal("e", theta - th_d, "tracking error e = theta - theta_d")
    de = c.signal("de", dtheta - dth_d)
    s = c.signal("s", de + beta * sf.spow(e, ratio),
                 f"terminal surface s = de + beta |e|^({Q_ODD}/{P_ODD}) sign(e) (2.95, 6.120)")
    slope = c.signal("slope", sf.pow(sf.maximum(abs(e), E_MIN), ratio - 1.0),
                     "|e|^(q/p - 1), |e| bounded below by e_min (the singular derivative)")
    u = c.signal("u", ddth_d - g_hat * sf.sin(theta) - beta * ratio * slope * de
                 - k * sf.sign(s), "u = theta_d'' - g_hat sin theta - d/dt(beta e^(q/p)) - K sign(s)")
    c.output("u", u, unit="N.m")
    c.output("s", s)
    c.output("e", e, unit="rad")
    return c


#: theta_d(t) = 0.15 + 0.35 sin t and its two derivatives (as in pendulum_fuzzy_gain.py)
REFERENCES = sinusoid("theta_d", amplitude=0.35, offset=0.15)
PLANT = Plant("pendulum", {"m": 1.0, "l": 1.0, "g": 9.8, "theta0": 0.0, "dtheta0": 0.2})

EXPERIMENT = Experiment(
    name="terminal_smc",
    description="Section 2.7: terminal sliding surface, finite-time reaching and convergence",
    runs=[Run(name="terminal", controller=controller(), plant=PLANT,
              measure={"theta": "theta", "dtheta": "dtheta"}, actuate={"u": "u"},
              references=REFERENCES, stop_time=STOP, track={"theta": "theta_d"},
              surface="s", boundary=BOUNDARY, control=["u"])],
)
