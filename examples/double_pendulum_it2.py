"""Section 4.3, the double inverted pendulum connected by a spring (eqs 4.22-4.24, Fig. 4.7-4.8):
a direct interval type-2 sliding-mode fuzzy controller per pendulum on (s_i, Delta s_i) with the
rule base of Table 4.4, the sorting-free centre-of-sets type reducer and the feedforward of the
spring's constant torque, tracking r1 = 0.1 + 0.5 cos(t/10), r2 = -0.1 + 0.5 sin(t/10).

Plant (fmus/double_pendulum): theta1'' = 7.12 sin theta1 + 5 + 2 u1 + 12.5 sin theta2,
theta2'' = 9.62 sin theta2 - 4 + 1.6 u2 + 10 sin theta1 (the printed parameters), from rest
at theta = 0. Controller, for i = 1, 2 (the book's convention e_i = r_i - theta_i, 4.23):

    s_i = e_i' + lam e_i,   Delta s_i = s_i(k) - s_i(k-1)      (Fig. 4.8a: per sample)
    u_i = ff_i - K_i fz(clip(s_i / phi_s), clip(Delta s_i / phi_ds))

with ff_1 = -k r (l - b)/2 = -2.5 and ff_2 = +2.5 N.m cancelling the spring's constant terms
(the book: "there exists a constant term"). Polarity: the text asks for u_1 > 0 when s_1 > 0,
and Table 4.4 is mostly negative in row s = PB, so the table's output is subtracted (with
e = theta - r it would be added: spec/plants.md section 10). One controller emits both
torques; a Run has one surface, so the metrics use s1 (s2 is an output too).

Choices the book leaves open, kept here only: the MFs and singletons of
:func:`smfc_fmi.describe.table_4_4_system` (Gaussians with uncertain mean on [-1, 1]),
phi_s = phi_ds = 0.1 (the universe [-0.1, 0.1] of Fig. 4.8a for both inputs), lam = 5,
K_1 = 40, K_2 = 50 N.m (equal authority K_i / J_i = 80 on both pendulums; the loop's
discrete s-dynamics stay well damped at T = 1 ms), 100 s as in Fig. 4.8.
"""

from __future__ import annotations

import math

from smfc_fmi.describe import Controller, backward_difference, clip, table_4_4_system
from smfc_fmi.describe.experiment import Experiment, Plant, Run

T = 1e-3
STOP = 100.0
#: the spring's constant torque k r (l - b) / 2 of (4.22) with the printed parameters
SPRING_TORQUE = 100.0 * 0.5 * (0.5 - 0.4) / 2.0


def controller() -> Controller:
    c = Controller("double_pendulum_it2", sample_time=T,
                   description="IT2 SMFC (Table 4.4, sorting-free reducer) per pendulum, "
                               "spring-torque feedforward")
    lam = c.parameter("lam", 5.0, range=(0.0, 1e3), description="surface slope (4.23)")
    phi_s = c.parameter("phi_s", 0.1, range=(1e-4, 1e3), description="universe of s")
    phi_ds = c.parameter("phi_ds", 0.1, range=(1e-4, 1e3), description="universe of Delta s")
    fz = table_4_4_system("fz")
    for i, (gain, ff) in enumerate(((40.0, -SPRING_TORQUE), (50.0, SPRING_TORQUE)), start=1):
        theta = c.input(f"theta{i}", range=(-math.pi, math.pi), unit="rad")
        dtheta = c.input(f"dtheta{i}", range=(-50.0, 50.0), unit="rad/s")
        r = c.input(f"r{i}", range=(-math.pi, math.pi), unit="rad", description="reference")
        dr = c.input(f"dr{i}", range=(-50.0, 50.0), unit="rad/s")
        k = c.parameter(f"K{i}", gain, range=(0.0, 1e3), unit="N.m", description="fuzzy gain")
        feed = c.parameter(f"ff{i}", ff, unit="N.m", description="spring-torque feedforward")
        e = c.signal(f"e{i}", r - theta, f"e{i} = r{i} - theta{i} (4.23)")
        de = c.signal(f"de{i}", dr - dtheta)
        s = c.signal(f"s{i}", de + lam * e, f"s{i} = e{i}' + lam e{i} (4.23)")
        ds = backward_difference(c, f"ds{i}", s, (-100.0, 100.0), per_second=False)
        f = c.signal(f"fz{i}", fz(clip(s / phi_s, -1.0, 1.0), clip(ds / phi_ds, -1.0, 1.0)),
                     "Table 4.4, sorting-free type reduction")
        u = c.signal(f"u{i}", feed - k * f, "feedforward minus the fuzzy term")
        c.output(f"u{i}", u, unit="N.m")
        c.output(f"s{i}", s)
    return c


REFERENCES = {
    "r1": lambda t: 0.1 + 0.5 * math.cos(t / 10.0),
    "dr1": lambda t: -0.05 * math.sin(t / 10.0),
    "r2": lambda t: -0.1 + 0.5 * math.sin(t / 10.0),
    "dr2": lambda t: 0.05 * math.cos(t / 10.0),
}
PLANT = Plant("double_pendulum", {"dt_max": T})

EXPERIMENT = Experiment(
    name="double_pendulum_it2",
    description="Fig. 4.8: IT2 SMFC of the spring-coupled double inverted pendulum",
    runs=[Run(name="it2_sortfree", controller=controller(), plant=PLANT,
              measure={f"{q}{i}": f"{q}{i}" for q in ("theta", "dtheta") for i in (1, 2)},
              actuate={"u1": "u1", "u2": "u2"}, references=REFERENCES, stop_time=STOP,
              track={"theta1": "r1", "theta2": "r2"}, surface="s1", boundary=0.05,
              control=["u1", "u2"])],
)
