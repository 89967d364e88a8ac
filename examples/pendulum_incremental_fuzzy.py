"""Section 4.3: the direct incremental sliding-mode fuzzy controller (4.20-4.21, Table 4.3) on the
Chapter 4 pendulum: no model, no equivalent control.

Plant (fmus/pendulum): x1' = x2, x2' = (g/l) sin x1 + u/(m l^2), m = 1 kg, l = 1 m, g = 9.8,
x(0) = (0, 0.2). Controller: e = theta - theta_d, s = lam e + de (lam = 10, as in 4.11),
ds = (s_k - s_{k-1}) / T, and

    u(k + 1) = u(k) + du(k),   du = du_max F(clip(s / phi_s), clip(ds / phi_ds))       (4.21)

with F the 5 x 5 rule base of Table 4.3 (rule 4.20: s > 0 -> u decreases; g(x) = 1/(m l^2) > 0).
Two runs: ``tracking`` of theta_d = 0.15 + 0.35 sin t (the reference of pendulum_fuzzy_gain.py)
and ``setpoint`` theta_d = 0.3, where the incremental (integrating) law must remove the
steady-state error the book reports for the pneumatic servo, learning the gravity torque
u* = -m g l sin 0.3 without a model. Choices the book leaves open, kept here only: five
equally spaced triangles on [-1, 1], singletons -1, -0.5, 0, 0.5, 1, du_max = 0.1 N.m per
sample, phi_s = 0.5, phi_ds = 2.5 /s (in the linear region u' ~ -(du_max / T)(s / phi_s +
s' / phi_ds): the s-dynamics get a double pole near -20/s), u in [-20, 20], T = 1 ms, 10 s.
"""

from __future__ import annotations

import math

from smfc_fmi.describe import Controller, backward_difference, incremental_fuzzy_smc
from smfc_fmi.describe.experiment import Experiment, Plant, Run

T = 1e-3
STOP = 10.0
SETPOINT = 0.3


def controller() -> Controller:
    c = Controller("pendulum_incremental", sample_time=T,
                   description="direct incremental SMFC (4.21, Table 4.3), model-free")
    angle, rate = ((-math.pi, math.pi), "rad"), ((-50.0, 50.0), "rad/s")
    theta, dtheta, th_d, dth_d = (c.input(name, range=rng, unit=unit) for name, (rng, unit) in
                                  (("theta", angle), ("dtheta", rate), ("theta_d", angle),
                                   ("dtheta_d", rate)))
    lam = c.parameter("lam", 10.0, range=(0.0, 1000.0), description="surface slope (4.11)")
    du_max = c.parameter("du_max", 0.1, range=(0.0, 10.0), unit="N.m",
                         description="largest increment per sample")
    phi_s = c.parameter("phi_s", 0.5, range=(1e-3, 1e3), description="scale of s")
    phi_ds = c.parameter("phi_ds", 2.5, range=(1e-3, 1e3), description="scale of ds")
    e = c.signal("e", theta - th_d, "e = theta - theta_d")
    de = c.signal("de", dtheta - dth_d)
    s = c.signal("s", lam * e + de, "s = lam e + de (4.11)")
    ds = backward_difference(c, "ds", s, (-100.0, 100.0))
    u = incremental_fuzzy_smc(c, "u_k", s, ds, du_max=du_max, bounds=(-20.0, 20.0),
                              s_scale=phi_s, ds_scale=phi_ds)
    c.output("u", u, unit="N.m")
    c.output("s", s)
    return c


TRACKING = {
    "theta_d": lambda t: 0.15 + 0.35 * math.sin(t),
    "dtheta_d": lambda t: 0.35 * math.cos(t),
}
SETPOINT_REFS = {"theta_d": lambda t: SETPOINT, "dtheta_d": lambda t: 0.0}
PLANT = Plant("pendulum", {"m": 1.0, "l": 1.0, "g": 9.8, "theta0": 0.0, "dtheta0": 0.2})

EXPERIMENT = Experiment(
    name="pendulum_incremental_fuzzy",
    description="Section 4.3: direct incremental fuzzy SMC (Table 4.3) on the pendulum",
    runs=[
        Run(name=name, controller=controller(), plant=PLANT,
            measure={"theta": "theta", "dtheta": "dtheta"}, actuate={"u": "u"},
            references=refs, stop_time=STOP, track={"theta": "theta_d"},
            surface="s", boundary=0.05, control=["u"])
        for name, refs in (("tracking", TRACKING), ("setpoint", SETPOINT_REFS))
    ],
)
