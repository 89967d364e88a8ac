"""The book's headline implementation (Sections 6.5-6.6): the 2-DOF helicopter (fmus/heli2dof,
the Quanser stand-in of plants.md section 13) under the interval type-2 feedback-error-learning
controller at T = 15 ms, from the book's test start (pitch 36.5 deg, yaw 40 deg) to 0 deg, with
the load steps at 40 s and 80 s (Section 6.6.4, Figs. 6.7-6.10).

Each loop (pitch, yaw) is Fig. 6.4, declared by ``sf.fel_it2`` (smfc_fmi/describe/fel.py
states every equation and its interpretations of the garbled print): a PD part
u_f = k_P e + k_D e' (6.6.1, e = x_d - x, e' the backward difference of the 12-bit encoder
errors) in parallel with an IT2 zero-order TSK network u_n on (e, e') (6.203-6.204); the
applied voltage is u_c = u_f - u_n and the PWM duty u_c / V_full (24 V at full duty). The
network learns from the PD output as the feedback error (Theorem 6.7): the mid centres and
spreads of its IT2 Gaussians by 6.212-6.217, the consequents by 6.218,
theta_ij' = -zeta_ij / (zeta^T zeta) beta sgn(u_f), and the learning rate by 6.219,
beta' = gamma |u_f| - gamma nu beta (forward Euler, every step clipped to the box of 6.207).
As 6.218 makes u_n' = -beta sgn(u_f) whatever the firings, the network integrates the PD's
sign at the rate beta until u_f is 0 near the encoder's resolution: it learns the trim
voltages (gravity, m g l = 2.53 N m, and the cross-coupling) and the load steps, which the PD
baseline (examples/helicopter_pd.py) leaves as offsets. The controller is model free: no
feedforward.

Choices (the book gives no numbers for k_P, k_D, q, beta1, beta2, gamma, nu or the MFs):
the PD gains of the baseline; NETWORK: I x J = 3 x 2 terms on (e, e') (N, Z, P and N, P),
q = 0.5; LEARNING per loop (gamma, nu, beta(0), beta_max). The 3 x 2 network is what fits
the 1.5 % of 15 ms this loop is held to on the LPC1768: with 3 x 3 terms and the antecedent
laws the Q16.16 step takes about 22.7k cycles (1.51 %), with 3 x 2 about 18.7k (1.25 %).
Known limit: with encoder noise the consequent law 6.218 drifts (one pitch consequent
reaches -23.5 of its +-24 V bound in 36 s under one count of noise; the clip stops it there,
the loop is unaffected); the book's laws have no dead zone or leakage on theta.

Metrics (summary.json, per numeric under "sil"): final_abs_error_pitch/_yaw [rad], the
settling time and, per load step, the recovery time and peak error of each angle (|e| below
BAND, 1.5 encoder counts), chattering and effort (integral of the duty squared) per motor.
"""

from __future__ import annotations

import math

import smfc_fmi as sf
from smfc_fmi.describe.experiment import Experiment, Plant, Run

T = 0.015
STOP = 120.0
V_FULL = 24.0
#: the load steps of the plant's defaults (fmus/heli2dof/plant.json t_dist1, t_dist2)
EVENTS = (40.0, 80.0)
#: the settling band of both angles: 1.5 encoder counts (12 bits), so |e| <= 1 count inside
BAND = 1.5 * 2 * math.pi / 4096
#: PD gains (V/rad, V s/rad) of examples/helicopter_pd.py
GAINS = {"kp_p": 40.0, "kd_p": 4.3, "kp_y": 20.0, "kd_y": 5.6}
#: the learning-rate law 6.219 per loop: gamma [1/V], nu [V s/V], beta(0) and beta_max [V/s]
LEARNING = {"p": (2.0, 0.3, 0.5, 20.0), "y": (2.0, 0.5, 0.5, 20.0)}
#: the IT2 network per loop (sf.fel_it2): I x J terms on (e, e'), their universes (the centres
#: spread evenly over them), the uncertain-mean half-width as a fraction of the spacing, the
#: spreads sigma0 (6.203, exp(-(x - m)^2 / sigma^2)), and the antecedent rates beta1, beta2
NETWORK = {"terms": (3, 2), "e_range": (-0.6, 0.6), "de_range": (-1.0, 1.0), "spread": 0.1,
           "sigma": (0.6, 2.0), "q": 0.5, "beta1": 0.001, "beta2": 0.001}
THETA_MAX = 24.0  # consequent bounds [V]: the drive's full scale


def fel(c: sf.Controller, loop: str, e: object, de: object) -> object:
    """One feedback-error-learning loop (Fig. 6.4, sf.fel_it2): u_c = u_f - u_n [V]; its
    PD part, network output, learning rate and consequents are outputs too."""
    gamma, nu, beta0, beta_max = LEARNING[loop]
    h = sf.fel_it2(c, f"fel_{loop}", e, de, kp=GAINS[f"kp_{loop}"], kd=GAINS[f"kd_{loop}"],
                   gamma=gamma, nu=nu, beta0=beta0, beta_max=beta_max, theta_max=THETA_MAX,
                   **NETWORK)  # type: ignore[arg-type]
    c.output(f"u_n_{loop}", h.u_n, unit="V")
    c.output(f"u_f_{loop}", h.u_f, unit="V")
    c.output(f"beta_{loop}_out", h.beta, unit="V/s")
    c.output(f"consequents_{loop}", h.theta, unit="V")
    for x, ant in zip(("e", "de"), h.inputs):
        c.output(f"centres_{x}_{loop}", ant.centres)
        c.output(f"spreads_{x}_{loop}", ant.sigma)
    return h.u


def controller() -> sf.Controller:
    c = sf.Controller("helicopter_fel", sample_time=T,
                      description="two-loop IT2 feedback-error learning, 2-DOF helicopter (6.5-6.6)")
    theta = c.input("theta", range=(-math.pi / 2, math.pi / 2), unit="rad",
                    description="pitch, 12-bit encoder")
    psi = c.input("psi", range=(-math.pi, math.pi), unit="rad", description="yaw, 12-bit encoder")
    theta_d = c.input("theta_d", range=(-1.0, 1.0), unit="rad", description="pitch reference")
    psi_d = c.input("psi_d", range=(-math.pi, math.pi), unit="rad", description="yaw reference")
    e_p_prev = c.state("e_p_prev", 0.0, bounds=(-4.0, 4.0), description="pitch error at k-1")
    e_y_prev = c.state("e_y_prev", 0.0, bounds=(-8.0, 8.0), description="yaw error at k-1")
    first = c.state("first", 1.0, bounds=(0.0, 1.0), description="1 at the first sample")
    e_p = c.signal("e_p", theta_d - theta, "pitch error e = x_d - x (6.6.1)")
    e_y = c.signal("e_y", psi_d - psi, "yaw error")
    de_p = c.signal("de_p", sf.where(first, 0.0, (e_p - e_p_prev) * (1.0 / T)),
                    "pitch error rate, (e_k - e_k-1) / T")
    de_y = c.signal("de_y", sf.where(first, 0.0, (e_y - e_y_prev) * (1.0 / T)),
                    "yaw error rate")
    u_p = fel(c, "p", e_p, de_p)
    u_y = fel(c, "y", e_y, de_y)
    c.update(e_p_prev, e_p, method="assign")
    c.update(e_y_prev, e_y, method="assign")
    c.update(first, 0.0, method="assign")
    c.output("pwm_p", u_p * (1.0 / V_FULL), description="pitch PWM duty (u_c / V_full)")
    c.output("pwm_y", u_y * (1.0 / V_FULL), description="yaw PWM duty")
    c.output("e_p", e_p, unit="rad")
    c.output("e_y", e_y, unit="rad")
    return c


REFERENCES = {"theta_d": lambda t: 0.0, "psi_d": lambda t: 0.0}
PLANT = Plant("heli2dof")

EXPERIMENT = Experiment(
    name="helicopter_fel",
    description="Section 6.6.4 test under IT2 FEL: pitch 36.5 deg and yaw 40 deg to 0, "
                "load steps at 40 and 80 s",
    runs=[Run(name="fel", controller=controller(), plant=PLANT,
              measure={"theta": "theta", "psi": "psi"},
              actuate={"pwm_p": "pwm_p", "pwm_y": "pwm_y"}, references=REFERENCES,
              stop_time=STOP, track={"theta": "theta_d", "psi": "psi_d"},
              control=["pwm_p", "pwm_y"],
              # the PD part is the sliding variable (6.209: u_f = k_D S_p)
              surface="u_f_p", boundary=1.0,
              # settling and recovery: |e| below 1.5 encoder counts (BAND)
              events=EVENTS, band=BAND,
              labels={"theta": "pitch", "psi": "yaw", "pwm_p": "pitch", "pwm_y": "yaw"})],
)
