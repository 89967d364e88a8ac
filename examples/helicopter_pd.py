"""Two-loop PD control of the 2-DOF helicopter (fmus/heli2dof, the Quanser stand-in of
plants.md section 13) at the book's T = 15 ms, from its test start (pitch 36.5 deg, yaw 40 deg)
to 0 deg, with the load steps at 40 s and 80 s (Section 6.6.4).

A plain, non-adaptive baseline for the book's feedback-error-learning controller (6.204-6.219:
u = u_pd - u_fuzzy). Each loop is the book's PD part, u_f = k_P e + k_D e' with e = x_d - x,
here in volts, with e' the backward difference of the encoder readings (the controller sees only
the 12-bit angles, as on the rig), plus a gravity feedforward from the model: the trim voltages
[K_pp K_py; K_yp K_yy] V = [m g l cos theta; 0] at the measured pitch (plants.md section 13).
The volts become PWM duties, pwm = V / V_full (24 V at full duty).

Gains (the book gives none; chosen here): pitch k_P = 40 V/rad, k_D = 4.3 V s/rad (closed
loop s^2 + (B_p + K_pp k_D)/J s + K_pp k_P / J: omega = 9.7 rad/s, damping 1), yaw
k_P = 20 V/rad, k_D = 5.6 V s/rad (omega = 4.0 rad/s, damping 1), with J and B from the
linearisation at pitch 0. Without an integral action each load step leaves a steady offset:
with the loads' extra torque dm g r_dist (cos theta ~ 1) the balance
K_pp dV_p + K_py dV_y = dm g r, K_yp dV_p + K_yy dV_y = 0, dV_p = -k_P,p theta,
dV_y = -k_P,y psi gives theta = -1.37 deg and psi = +0.83 deg for 0.1 kg, twice that for
0.2 kg (tests/test_helicopter_pd.py checks the settling and these offsets).
"""

from __future__ import annotations

import math

import smfc_fmi as sf
from smfc_fmi.describe.experiment import Experiment, Plant, Run

T = 0.015
STOP = 120.0
V_FULL = 24.0
#: the plant's defaults (fmus/heli2dof/plant.json) the feedforward uses
M_GL = 1.3872 * 9.81 * 0.186
K_PP, K_PY, K_YP, K_YY = 0.2041, 0.0068, 0.0219, 0.0720
GAINS = {"kp_p": 40.0, "kd_p": 4.3, "kp_y": 20.0, "kd_y": 5.6}


def controller() -> sf.Controller:
    c = sf.Controller("helicopter_pd", sample_time=T,
                      description="two-loop PD with gravity feedforward, 2-DOF helicopter")
    theta = c.input("theta", range=(-math.pi / 2, math.pi / 2), unit="rad",
                    description="pitch, 12-bit encoder")
    psi = c.input("psi", range=(-math.pi, math.pi), unit="rad", description="yaw, 12-bit encoder")
    theta_d = c.input("theta_d", range=(-1.0, 1.0), unit="rad", description="pitch reference")
    psi_d = c.input("psi_d", range=(-math.pi, math.pi), unit="rad", description="yaw reference")
    kp_p = c.parameter("kp_p", GAINS["kp_p"], range=(0.0, 200.0), description="pitch k_P [V/rad]")
    kd_p = c.parameter("kd_p", GAINS["kd_p"], range=(0.0, 50.0), description="pitch k_D [V s/rad]")
    kp_y = c.parameter("kp_y", GAINS["kp_y"], range=(0.0, 200.0), description="yaw k_P [V/rad]")
    kd_y = c.parameter("kd_y", GAINS["kd_y"], range=(0.0, 50.0), description="yaw k_D [V s/rad]")
    e_p_prev = c.state("e_p_prev", 0.0, bounds=(-4.0, 4.0), description="pitch error at k-1")
    e_y_prev = c.state("e_y_prev", 0.0, bounds=(-8.0, 8.0), description="yaw error at k-1")
    first = c.state("first", 1.0, bounds=(0.0, 1.0), description="1 at the first sample")
    e_p = c.signal("e_p", theta_d - theta, "pitch error e = x_d - x (6.205)")
    e_y = c.signal("e_y", psi_d - psi, "yaw error")
    # backward differences of the errors; at the first sample there is no previous reading
    de_p = c.signal("de_p", sf.where(first, 0.0, (e_p - e_p_prev) * (1.0 / T)),
                    "pitch error rate, (e_k - e_k-1) / T")
    de_y = c.signal("de_y", sf.where(first, 0.0, (e_y - e_y_prev) * (1.0 / T)),
                    "yaw error rate")
    det = K_PP * K_YY - K_PY * K_YP
    gravity = c.signal("gravity", M_GL * sf.cos(theta), "m g l cos theta at the measured pitch")
    v_p = c.signal("v_p", (K_YY / det) * gravity + kp_p * e_p + kd_p * de_p,
                   "pitch volts: trim (plants.md s13) + PD u_f = k_P e + k_D e'")
    v_y = c.signal("v_y", (-K_YP / det) * gravity + kp_y * e_y + kd_y * de_y,
                   "yaw volts: trim + PD")
    c.update(e_p_prev, e_p, method="assign")
    c.update(e_y_prev, e_y, method="assign")
    c.update(first, 0.0, method="assign")
    c.output("pwm_p", v_p * (1.0 / V_FULL), description="pitch PWM duty (V / V_full)")
    c.output("pwm_y", v_y * (1.0 / V_FULL), description="yaw PWM duty")
    c.output("e_p", e_p, unit="rad")
    c.output("e_y", e_y, unit="rad")
    return c


REFERENCES = {"theta_d": lambda t: 0.0, "psi_d": lambda t: 0.0}
PLANT = Plant("heli2dof")

EXPERIMENT = Experiment(
    name="helicopter_pd",
    description="Section 6.6.4 test: pitch 36.5 deg and yaw 40 deg to 0, load steps at 40 and 80 s",
    runs=[Run(name="pd", controller=controller(), plant=PLANT,
              measure={"theta": "theta", "psi": "psi"},
              actuate={"pwm_p": "pwm_p", "pwm_y": "pwm_y"}, references=REFERENCES,
              stop_time=STOP, track={"theta": "theta_d", "psi": "psi_d"},
              control=["pwm_p", "pwm_y"],
              # no sliding surface: "reaching" = the pitch error staying within 3 deg
              surface="e_p", boundary=math.radians(3.0))],
)
