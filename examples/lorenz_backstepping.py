"""Example 2.5: backstepping sliding-mode control of the Lorenz system, x1 tracking a reference.

Plant (fmus/lorenz, 2.134): x1' = a1 (x2 - x1), x2' = x1 (a2 - x3) - x2, x3' = x1 x2 - a3 x3 + u.
The design of 2.135-2.152 in three steps (printed garbled; this is the consistent form, with
sig = tanh (2.133) and e = x1 - r):

    phi1 = x1 + (r' - K1 tanh(eta1 e)) / a1                 (2.138): e' = -K1 tanh(eta1 e) + a1 z2
    z2 = x2 - phi1,  phi2 = -a1 e - K2 tanh(eta2 z2) - a2 x1 + x2 + phi1'          (2.145)
    z3 = -x1 x3 - phi2                                   z2' = -a1 e - K2 tanh(eta2 z2) + z3
    u = -x1 x2 + a3 x3 + (-x1' x3 - phi2' + z2 + K sign(z3)) / x1     (2.152): z3' = -z2 - K sign(z3)

phi1' and phi2' are the exact time derivatives along the model (they need x1', x2', r'' and
r''', not u), so V = (e^2 + z2^2 + z3^2)/2 has V' = -K1 e tanh(eta1 e) - K2 z2 tanh(eta2 z2)
- K |z3|: z3 reaches 0 in finite time (at most |z3(0)| / K) and e, z2 follow.

u divides by x1 (the input gain of x1''' is -a1 x1): the book's second simulation, with a
reference that crosses zero, shows large control values and asks for a lower bound on |x1|
(Fig. 2.10). ``x1_min`` is that bound: the division uses x1 pushed out of (-x1_min, x1_min).

Runs (tests/test_lorenz_hydraulic.py asserts the claims on the co-simulated FMUs):

* ``positive``: r = 2.25 + 1.25 sin(0.5 t), in [1, 3.5] as in Fig. 2.9: the error converges
  (z3 reaches its boundary layer within |z3(0)| / K, then |e| decays below 1e-3);
* ``crossing``: r = 2 sin(0.5 t) crosses zero (Fig. 2.10), x1_min = 1e-6 (no real bound):
  the peak |u| is orders of magnitude above ``positive``'s;
* ``crossing_bounded``: the same with x1_min = 0.2: the peak |u| drops by > 10x and x1
  still tracks away from the crossings.

Choices the book leaves open, kept here only: the classic a1 = 10, a2 = 28, a3 = 8/3 (plant
and controller alike), K1 = 2, K2 = 5, K = 20, eta1 = eta2 = 2, x(0) = (1, 1, 1), T = 1 ms,
20 s (the book shows 100 s of a slower reference), reaching boundary 0.05 for z3.
"""

from __future__ import annotations

import math

import smfc_fmi as sf
from smfc_fmi.describe.experiment import Experiment, Plant, Run

T = 1e-3
STOP = 20.0
A = (10.0, 28.0, 8.0 / 3.0)
K1, K2, K = 2.0, 5.0, 20.0
ETA1, ETA2 = 2.0, 2.0
BOUNDARY = 0.05
#: run -> (reference offset, amplitude, x1_min)
RUNS = {"positive": (2.25, 1.25, 1e-6), "crossing": (0.0, 2.0, 1e-6),
        "crossing_bounded": (0.0, 2.0, 0.2)}
OMEGA = 0.5


def controller(name: str, x1_min: float) -> sf.Controller:
    c = sf.Controller(name, sample_time=T, description="Example 2.5 backstepping SMC of the Lorenz system")
    x1, x2, x3 = (c.input(n, range=(-100.0, 100.0)) for n in ("x1", "x2", "x3"))
    r, r1, r2, r3 = (c.input(n, range=(-10.0, 10.0)) for n in ("r", "r1", "r2", "r3"))
    a1 = c.parameter("a1", A[0], range=(1e-3, 1e3), description="model a1")
    a2 = c.parameter("a2", A[1], range=(-1e3, 1e3), description="model a2")
    a3 = c.parameter("a3", A[2], range=(-1e3, 1e3), description="model a3")
    k1 = c.parameter("K1", K1, range=(0.0, 1e3), description="step-1 gain (2.138)")
    k2 = c.parameter("K2", K2, range=(0.0, 1e3), description="step-2 gain (2.145)")
    k = c.parameter("K", K, range=(0.0, 1e4), description="switching gain (2.152)")
    eta1 = c.parameter("eta1", ETA1, range=(1e-3, 1e3), description="slope of sig(eta1 e)")
    eta2 = c.parameter("eta2", ETA2, range=(1e-3, 1e3), description="slope of sig(eta2 z2)")
    xmin = c.parameter("x1_min", x1_min, range=(1e-9, 10.0), description="lower bound on |x1| in 1/x1")
    e = c.signal("e", x1 - r, "e = x1 - r")
    dx1 = c.signal("dx1", a1 * (x2 - x1), "x1' (2.134)")
    dx2 = c.signal("dx2", x1 * (a2 - x3) - x2, "x2' (2.134)")
    de = c.signal("de", dx1 - r1, "e'")
    dde = c.signal("dde", a1 * (dx2 - dx1) - r2, "e''")
    th1 = c.signal("th1", sf.tanh(eta1 * e), "sig(eta1 e) (2.133)")
    sech1 = c.signal("sech1", 1.0 - th1 * th1, "1 - sig^2(eta1 e)")
    phi1 = c.signal("phi1", x1 + (r1 - k1 * th1) / a1, "virtual control of step 1 (2.138)")
    dphi1 = c.signal("dphi1", dx1 + (r2 - k1 * eta1 * sech1 * de) / a1, "phi1'")
    z2 = c.signal("z2", x2 - phi1, "z2 = x2 - phi1")
    dz2 = c.signal("dz2", dx2 - dphi1, "z2'")
    th2 = c.signal("th2", sf.tanh(eta2 * z2), "sig(eta2 z2)")
    phi2 = c.signal("phi2", -a1 * e - k2 * th2 - a2 * x1 + x2 + dphi1, "virtual control of step 2 (2.145)")
    z3 = c.signal("z3", -x1 * x3 - phi2, "z3 = -x1 x3 - phi2")
    ddphi1 = c.signal("ddphi1", a1 * (dx2 - dx1)
                      + (r3 - k1 * eta1 * (sech1 * dde - 2.0 * eta1 * th1 * sech1 * de * de)) / a1,
                      "phi1''")
    dphi2 = c.signal("dphi2", -a1 * de - k2 * eta2 * (1.0 - th2 * th2) * dz2 - a2 * dx1 + dx2 + ddphi1,
                     "phi2'")
    x1_safe = c.signal("x1_safe", sf.where(x1 >= 0.0, sf.maximum(x1, xmin), sf.minimum(x1, -xmin)),
                       "x1 kept out of (-x1_min, x1_min)")
    u = c.signal("u", -x1 * x2 + a3 * x3 + (-dx1 * x3 - dphi2 + z2 + k * sf.sign(z3)) / x1_safe,
                 "z3' = -z2 - K sign(z3) (2.152)")
    c.output("u", u)
    c.output("z3", z3)
    c.output("z2", z2)
    c.output("e", e)
    return c


def references(offset: float, amp: float) -> dict:
    w = OMEGA
    return {"r": lambda t: offset + amp * math.sin(w * t),
            "r1": lambda t: amp * w * math.cos(w * t),
            "r2": lambda t: -amp * w ** 2 * math.sin(w * t),
            "r3": lambda t: -amp * w ** 3 * math.cos(w * t)}


PLANT = Plant("lorenz", {"a1": A[0], "a2": A[1], "a3": A[2], "x1_0": 1.0, "x2_0": 1.0, "x3_0": 1.0})

EXPERIMENT = Experiment(
    name="lorenz_backstepping",
    description="Example 2.5: backstepping SMC of the Lorenz system (Figs. 2.9-2.10)",
    runs=[Run(name=name, controller=controller(f"lorenz_{name}", xmin), plant=PLANT,
              measure={"x1": "x1", "x2": "x2", "x3": "x3"}, actuate={"u": "u"},
              references=references(off, amp), stop_time=STOP, track={"x1": "r"},
              surface="z3", boundary=BOUNDARY, control=["u"])
          for name, (off, amp, xmin) in RUNS.items()],
)
