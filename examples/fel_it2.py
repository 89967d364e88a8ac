"""The interval type-2 feedback-error-learning controller of Section 6.5-6.6 (Fig. 6.4,
6.203-6.219) on the bundled pendulum: a PD part in parallel with an adaptive IT2 TSK system
(3 x 3 rules on (e, de), IT2 Gaussians with uncertain mean, centres, spreads and
consequents learning by the sliding-mode laws with the adaptive learning rate 6.219;
smfc_fmi/describe/fel.py states every equation and interpretation).

Plant (fmus/pendulum): x1' = x2, x2' = (g/l) sin x1 + u/(m l^2), m = 1 kg, l = 1 m, g = 9.8,
upright at 0; reference theta_d(t) = 0.15 + 0.35 sin t (period 2 pi s), e = theta_d - theta
(the book's sign), u = u_f - u_n. The PD part alone keeps the pendulum near the reference
with a large error (it fights gravity and the reference's acceleration); the fuzzy part
learns to supply that torque, so u_f shrinks (the book's claim for FEL: the conventional
controller hands over to the intelligent one) and the tracking error with it.
tests/test_fel_it2.py checks: the parameters stay in their bounds, the IAE of the last period
of theta_d is at most half of the first, the RMS of u_f over the last period is at most half
of that over the first, FMU == SIL, q16.16 SIL within its stated bound, and the Q16.16 build
is bit-exact on the emulated Cortex-M3.
"""

from __future__ import annotations

import math

import smfc_fmi as sf
from smfc_fmi.describe.experiment import Experiment, Plant, Run
from smfc_fmi.describe.references import sinusoid

T = 2e-3
PERIOD = 2.0 * math.pi
STOP = 18.85  # three periods of theta_d (a whole number of steps)
KP, KD = 20.0, 5.0
GAINS = dict(beta1=0.1, beta2=0.1, gamma=10.0, nu=0.01, beta0=0.0, beta_max=20.0,
             theta_max=15.0, delta=0.05, q=0.5, spread=0.1)


def controller() -> sf.Controller:
    c = sf.Controller("fel_it2", sample_time=T,
                      description="IT2 feedback-error-learning controller (6.5-6.6)")
    angle, rate = (-math.pi, math.pi), (-20.0, 20.0)
    theta, dtheta, th_d, dth_d = (c.input(name, range=rng, unit=unit) for name, rng, unit in (
        ("theta", angle, "rad"), ("dtheta", rate, "rad/s"),
        ("theta_d", angle, "rad"), ("dtheta_d", rate, "rad/s")))
    fel = sf.fel_it2(c, "fel", th_d - theta, dth_d - dtheta, kp=KP, kd=KD, e_range=(-0.5, 0.5),
                     de_range=(-2.0, 2.0), **GAINS)  # type: ignore[arg-type]
    c.output("u", fel.u, unit="N.m")
    c.output("u_f", fel.u_f, unit="N.m")
    c.output("u_n", fel.u_n, unit="N.m")
    c.output("e", fel.e, unit="rad")
    c.output("beta", fel.beta)
    for tag, ante in zip(("e", "de"), fel.inputs):  # the adapted antecedents (6.212-6.217)
        c.output(f"centre_{tag}", ante.centres)
        c.output(f"sigma_{tag}", ante.sigma)
    c.output("consequents", fel.theta)
    return c


REFERENCES = sinusoid("theta_d", amplitude=0.35, offset=0.15, order=1)
PLANT = Plant("pendulum", {"m": 1.0, "l": 1.0, "g": 9.8, "theta0": 0.0, "dtheta0": 0.0})

#: u_f is the sliding variable of 6.208-6.209 (S_c = kD S_p): reported as the run's surface
RUN = Run(name="fel", controller=controller(), plant=PLANT, references=REFERENCES,
          measure={"theta": "theta", "dtheta": "dtheta"}, actuate={"u": "u"}, control=["u"],
          track={"theta": "theta_d"}, stop_time=STOP, surface="u_f", boundary=0.05)
EXPERIMENT = Experiment(name="fel_it2", runs=[RUN], description="IT2 FEL controller (PD + "
                        "adaptive IT2 TSK, 6.203-6.219) on the pendulum")
