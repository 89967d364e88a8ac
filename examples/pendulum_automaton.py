"""Section 4.3 (its end): the automaton rules on sign(s ds) and sign(e(k) e(k-1)), a model-free
sliding-mode controller, on the Chapter 4 pendulum.

Plant (fmus/pendulum): x1' = x2, x2' = (g/l) sin x1 + u/(m l^2), m = 1 kg, l = 1 m, g = 9.8,
x(0) = (0, 0.2). Controller (``sf.automaton_smc``, smfc_fmi/describe/automaton.py): e = theta -
theta_d, s = lam e + de (lam = 10, as in 4.11) and u = d U, where the direction d is kept while
s ds < 0 and reversed when s ds > 0, and the magnitude U is multiplied by ``shrink`` (not below
U_min) whenever e(k) e(k-1) < 0: no model, no equivalent control, not even the sign of the
input gain. The book says the second rule is there "to make sure that no chattering is
visited"; the two runs compare it on and off:

* ``automaton``: shrink = 0.7, U from 50 down to U_min = 15 N.m;
* ``no_shrink``: shrink = 1 (|u| always maintained at 50 N.m).

tests/test_automaton.py asserts on the co-simulated FMUs that both track theta_d = 0.15 + 0.35
sin t (the reference of pendulum_fuzzy_gain.py) and that the e(k) e(k-1) rule cuts the
chattering (total variation of u) and the band of s. Choices the book leaves open, kept here
only: U = 50 N.m (above the largest drift |lam de + g sin theta| of the reaching phase, or the
direction flips every sample and the pendulum falls), U_min = 15 N.m (it must stay above the
sliding-phase drift: U_min = 5 loses the surface), shrink = 0.7, T = 1 ms, 10 s.
"""

from __future__ import annotations

import math

from smfc_fmi.describe import Controller, automaton_smc
from smfc_fmi.describe.experiment import Experiment, Plant, Run

T = 1e-3
STOP = 10.0
LAM = 10.0
GAIN, GAIN_MIN = 50.0, 15.0
RUNS = {"automaton": 0.7, "no_shrink": 1.0}


def controller(name: str, shrink: float) -> Controller:
    c = Controller(name, sample_time=T, description="automaton rules (Section 4.3), model-free")
    angle, rate = ((-math.pi, math.pi), "rad"), ((-50.0, 50.0), "rad/s")
    theta, dtheta, th_d, dth_d = (c.input(n, range=rng, unit=unit) for n, (rng, unit) in
                                  (("theta", angle), ("dtheta", rate), ("theta_d", angle),
                                   ("dtheta_d", rate)))
    lam = c.parameter("lam", LAM, range=(0.0, 1000.0), description="surface slope (4.11)")
    k = c.parameter("shrink", shrink, range=(0.0, 1.0), description="|u| factor at an error crossing")
    e = c.signal("e", theta - th_d, "e = theta - theta_d")
    s = c.signal("s", lam * e + dtheta - dth_d, "s = lam e + de (4.11)")
    u = automaton_smc(c, "u_a", s, e, gain=GAIN, gain_min=GAIN_MIN, shrink=k,
                      s_bounds=(-100.0, 100.0), e_bounds=(-7.0, 7.0))
    c.output("u", u, unit="N.m")
    c.output("s", s)
    return c


TRACKING = {
    "theta_d": lambda t: 0.15 + 0.35 * math.sin(t),
    "dtheta_d": lambda t: 0.35 * math.cos(t),
}
PLANT = Plant("pendulum", {"m": 1.0, "l": 1.0, "g": 9.8, "theta0": 0.0, "dtheta0": 0.2})

EXPERIMENT = Experiment(
    name="pendulum_automaton",
    description="Section 4.3: the automaton rules on sign(s ds) and sign(e(k) e(k-1))",
    runs=[Run(name=name, controller=controller(f"pendulum_{name}", shrink), plant=PLANT,
              measure={"theta": "theta", "dtheta": "dtheta"}, actuate={"u": "u"},
              references=TRACKING, stop_time=STOP, track={"theta": "theta_d"},
              surface="s", boundary=0.1, control=["u"])
          for name, shrink in RUNS.items()],
)
