"""Example 2.2: sliding-mode control of a flexible-joint robot with a third-order surface.

Plant (fmus/flexible_joint, 2.56): x1' = x2, x2' = -(MgL/I) sin x1 - (k/I)(x1 - x3), x3' = x4,
x4' = (k/J)(x1 - x3) + u/J with the book's M = L = I = J = k = 1, g = 9.8. In the normal form
z1 = x1, z2 = x2, z3 = x2', z4 = x2'' (2.57-2.59):

    z4' = -(MgL/I cos z1 + k/I + k/J) z3 + (MgL/I)(z2^2 - k/J) sin z1 + (k/(I J)) u

With e = z1 - r (measured minus reference) the surface is s = e''' + 11 e'' + 38 e' + 40 e
(2.60; roots -2, -4, -5: ``linear_surface(..., poles=...)``) and the control (2.62, printed
garbled; this is the consistent form, shared/spec/plants.md section 6)

    u = (I J / k) [(MgL/I cos z1 + k/I + k/J) z3 - (MgL/I)(z2^2 - k/J) sin z1 + r''''
                   - 11 (z4 - r''') - 38 (z3 - r'') - 40 (z2 - r') - KK sign(s)]

gives s' = -KK sign(s) exactly: s reaches 0 at t_r = |s(0)| / KK, and doubling KK halves it
(Figs. 2.5-2.6; tests/test_book_ch2.py measures both on the co-simulated FMUs).

Choices the book leaves open, kept here only:

* KK = 2.5 (inferred from Fig. 2.5c: s from about -100 to 0 in 40 s) and 5 (Fig. 2.6);
* reference r(t) = 2 sin(1.35 t) from rest at x = 0: then s(0) = 2 (1.35^3 - 38 * 1.35) = -97.7,
  the "about -100" of Fig. 2.5c, and |r| <= 2 as in Fig. 2.5b;
* T = 2 ms (the book simulates in continuous time), 45 s horizon (the book's 100 s shows
  nothing more after the 40 s reaching phase); reaching boundary 0.05 (the sign switching at T
  keeps |s| within KK T = 0.01).
"""

from __future__ import annotations

import math

import smfc_fmi as sf
from smfc_fmi.describe.experiment import Experiment, Plant, Run

T = 2e-3
STOP = 45.0
POLES = (-2.0, -4.0, -5.0)
KK = 2.5
AMP, OMEGA = 2.0, 1.35
BOUNDARY = 0.05


def controller(name: str, kk: float) -> sf.Controller:
    c = sf.Controller(name, sample_time=T,
                      description=f"Example 2.2 flexible-joint SMC, KK = {kk}")
    q1 = c.input("q1", range=(-20.0, 20.0), unit="rad", description="link angle x1")
    dq1 = c.input("dq1", range=(-100.0, 100.0), unit="rad/s", description="link rate x2")
    q2 = c.input("q2", range=(-50.0, 50.0), unit="rad", description="rotor angle x3")
    dq2 = c.input("dq2", range=(-200.0, 200.0), unit="rad/s", description="rotor rate x4")
    refs = [c.input(n, range=(-10.0, 10.0)) for n in ("r", "r1", "r2", "r3", "r4")]
    mgl = c.parameter("MgL", 9.8, range=(0.0, 1e3), description="M g L")
    inertia = c.parameter("I", 1.0, range=(1e-3, 1e3), unit="kg.m2", description="link inertia")
    rotor = c.parameter("J", 1.0, range=(1e-3, 1e3), unit="kg.m2", description="rotor inertia")
    k = c.parameter("k", 1.0, range=(1e-3, 1e3), unit="N.m/rad", description="joint stiffness")
    kk = c.parameter("KK", kk, range=(0.0, 100.0), description="switching gain KK")
    a = c.signal("a", mgl / inertia, "M g L / I")
    z3 = c.signal("z3", -a * sf.sin(q1) - k / inertia * (q1 - q2), "z3 = x2' (2.57)")
    z4 = c.signal("z4", -a * dq1 * sf.cos(q1) - k / inertia * (dq1 - dq2), "z4 = x2'' (2.57)")
    z = [q1, dq1, z3, z4]
    errs = [c.signal(f"e{i}", z[i] - refs[i], f"e^({i}) = z{i + 1} - r^({i})") for i in range(4)]
    lam = sf.surface_coefficients(POLES)  # [40, 38, 11]
    s = c.signal("s", sf.linear_surface(errs, poles=POLES),
                 "s = e''' + 11 e'' + 38 e' + 40 e (2.60)")
    drift = c.signal("drift", (a * sf.cos(q1) + k / inertia + k / rotor) * z3
                     - a * (dq1 * dq1 - k / rotor) * sf.sin(q1),
                     "-(z4' at u = 0) (2.59)")
    v = c.signal("v", drift + refs[4] - lam[2] * errs[3] - lam[1] * errs[2] - lam[0] * errs[1]
                 - kk * sf.sign(s), "the s' = -KK sign(s) target, through k/(I J) (2.62)")
    u = c.signal("u", inertia * rotor / k * v, "u = (I J / k) v (2.62)")
    c.output("u", u, unit="N.m")
    c.output("s", s)
    c.output("e", errs[0], unit="rad")
    return c


REFERENCES = {
    "r": lambda t: AMP * math.sin(OMEGA * t),
    "r1": lambda t: AMP * OMEGA * math.cos(OMEGA * t),
    "r2": lambda t: -AMP * OMEGA ** 2 * math.sin(OMEGA * t),
    "r3": lambda t: -AMP * OMEGA ** 3 * math.cos(OMEGA * t),
    "r4": lambda t: AMP * OMEGA ** 4 * math.sin(OMEGA * t),
}
PLANT = Plant("flexible_joint", {})
RUNS = {"KK": KK, "KK_doubled": 2 * KK}

EXPERIMENT = Experiment(
    name="flexible_joint",
    description="Example 2.2: reaching time |s(0)|/KK, halved when KK doubles (Figs. 2.5-2.6)",
    runs=[Run(name=name, controller=controller(f"flexible_joint_{name}", kk), plant=PLANT,
              measure={"q1": "q1", "dq1": "dq1", "q2": "q2", "dq2": "dq2"}, actuate={"u": "u"},
              references=REFERENCES, stop_time=STOP, track={"q1": "r"}, surface="s",
              boundary=BOUNDARY, control=["u"])
          for name, kk in RUNS.items()],
)
