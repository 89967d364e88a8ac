"""Example 2.4: sliding-mode control of the forced Duffing oscillator with online identification
of its coefficients (2.74-2.77).

Plant (fmus/duffing, 2.74): x'' + a0 x + a1 x^3 + a2 x' + f0 cos(omega t) = u. The book gives
no coefficient; the plant's defaults are the classic double-well values a0 = -1, a1 = 1,
a2 = 0.25, f0 = 0.3, omega = 1 (assumed). With e = x - r (measured minus reference; the book's
2.75-2.76 mix e = r - x with signs of e = x - r, shared/spec/plants.md section 7) and
s = e' + lambda e the control is

    u = r'' - lambda e' + a0_hat x + a1_hat x^3 + a2_hat x' - K sign(s)               (2.75)

and the estimates follow a_j_hat' = -gamma_j s phi_j, phi = (x, x^3, x') (2.76-2.77: the book's
+gamma_j s phi_j with e = r - x), so that V = s^2/2 + sum (a_j_hat - a_j)^2 / (2 gamma_j) has
V' = -K |s| - s f0 cos(omega t) <= -(K - f0) |s|: K > f0 (the book's K > eta + f0) is
enough whatever the parameter errors. ``sf.parameter_estimates`` declares the three states,
forward Euler, each clipped to its box [-5, 5] (the projection that keeps them bounded).

Runs: ``identified`` (gamma_j = 2) and ``fixed_estimates`` (gamma_j = 0: the estimates keep
their initial values, so K = 0.5 must also cover (a - a_hat) phi, which it cannot). Claims
(tests/test_book_ch2.py, on the co-simulated FMUs): with identification x tracks r to within
1e-3 after the transient and the estimates stay bounded (they settle without converging to the
true values, as the book's Fig. 2.8 shows); without it the error stays an order larger.

Choices the book leaves open, kept here only: the plant's coefficients (above), lambda = 2,
K = 0.5, gamma_j = 2, r(t) = sin t (Fig. 2.8b: a +-1 sinusoid-like reference), x(0) = (1, 0),
the book's estimator start a_hat(0) = (0.1, 0, 0), T = 2 ms and a 60 s horizon (the book's
1000 s only shows the estimates settling).
"""

from __future__ import annotations

import math

import smfc_fmi as sf
from smfc_fmi.describe.experiment import Experiment, Plant, Run

T = 2e-3
STOP = 60.0
LAM, K, GAMMA = 2.0, 0.5, 2.0
A_HAT0 = (0.1, 0.0, 0.0)
BOUND = 5.0


def controller(name: str, gamma: float) -> sf.Controller:
    c = sf.Controller(name, sample_time=T,
                      description=f"Example 2.4 Duffing SMC with identified coefficients, gamma = {gamma}")
    x = c.input("x", range=(-10.0, 10.0), unit="m", description="position")
    dx = c.input("dx", range=(-50.0, 50.0), unit="m/s", description="velocity")
    r = c.input("r", range=(-10.0, 10.0), unit="m", description="reference")
    dr = c.input("dr", range=(-50.0, 50.0), unit="m/s")
    ddr = c.input("ddr", range=(-100.0, 100.0), unit="m/s2")
    lam = c.parameter("lam", LAM, range=(0.0, 100.0), description="surface slope lambda")
    k = c.parameter("K", K, range=(0.0, 100.0), description="switching gain, > f0")
    gammas = [c.parameter(f"gamma{j}", gamma, range=(0.0, 100.0),
                          description=f"adaptation rate of a{j}_hat") for j in range(3)]
    e = c.signal("e", x - r, "tracking error e = x - r")
    de = c.signal("de", dx - dr)
    s = c.signal("s", sf.linear_surface([e, de], [lam]), "s = e' + lambda e")
    x3 = c.signal("x3", x * x * x, "regressor x^3")
    a_hat = sf.parameter_estimates(
        c, ["a0_hat", "a1_hat", "a2_hat"], -s, [x, x3, dx], gammas, A_HAT0,
        [(-BOUND, BOUND)] * 3)
    u = c.signal("u", ddr - lam * de + a_hat[0] * x + a_hat[1] * x3 + a_hat[2] * dx
                 - k * sf.sign(s), "u = u_n + u_r (2.75)")
    c.output("u", u, unit="m/s2")
    c.output("s", s)
    c.output("e", e, unit="m")
    for j in range(3):
        c.output(f"a{j}", a_hat[j])
    return c


REFERENCES = {"r": math.sin, "dr": math.cos, "ddr": lambda t: -math.sin(t)}
PLANT = Plant("duffing", {"x0": 1.0, "dx0": 0.0})
RUNS = {"identified": GAMMA, "fixed_estimates": 0.0}

EXPERIMENT = Experiment(
    name="duffing_identification",
    description="Example 2.4: Duffing oscillator, SMC with online parameter identification",
    runs=[Run(name=name, controller=controller(f"duffing_{name}", gamma), plant=PLANT,
              measure={"x": "x", "dx": "dx"}, actuate={"u": "u"}, references=REFERENCES,
              stop_time=STOP, track={"x": "r"}, surface="s", boundary=0.01, control=["u"])
          for name, gamma in RUNS.items()],
)
