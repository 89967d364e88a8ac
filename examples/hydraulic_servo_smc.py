"""Example 1.4: sliding-mode velocity control of the electro-hydraulic servo on its linearised chain.

Plant (fmus/hydraulic_servo, 1.47, Table 1.3): x1 = motor speed, x2 = load pressure, x3 =
valve displacement, x' = f(x) + g u with g = [0, 0, Kr/(Kq Tr)]. The book shows that with
T1 = x1, T2 = L_f T1 = f1 and T3 = L_f T2 the servo is exactly the chain z1''' = v
(1.52-1.65: full-state linearisable, [ad_f g, g] = 0); it stops there. This example closes
the loop the way Chapter 2 does on such a chain (Ex. 2.2): with e = x1 - r,

    z2 = f1(x) = (-Bm x1 + qm x2 - qm Cf Ps)/Jt,   z3 = L_f f1 = (-Bm f1 + qm f2(x))/Jt
    s = e'' + 2 lam e' + lam^2 e,   e' = z2 - r',  e'' = z3 - r''
    u = (r''' - 2 lam e'' - lam^2 e' - L_f^3 x1 - K sign(s)) / (L_g L_f^2 x1)

with L_f^3 x1 = (-Bm z3 + qm (df2/dx f))/Jt and L_g L_f^2 x1 = (qm/Jt) Cd W (2 beta_e/V0)
sqrt((Ps - x2)/rho) Kr/(Kq Tr) > 0 (the coefficients from Table 1.3, not the printed 1.48, as
plants.md says). Then s' = -K sign(s): s reaches 0 at |s(0)| / K, and on s = 0 the error
decays with the double pole -lam.

Runs (tests/test_lorenz_hydraulic.py asserts the claims on the co-simulated FMUs): ``K``
and ``K_doubled``: the reaching time is |s(0)| / K within 5 % and halves when K doubles; then
|e| < 0.05 rad/s.

Choices the book leaves open, kept here only: the reference r = 100 + 20 sin(pi t) rad/s
from the 100 rad/s steady state (so s(0) = -2 lam 20 pi), lam = 20 /s, K = 5000 and 10000
rad/s^3, T = 50 us, 2 s, reaching boundary 25 rad/s^3 (1 % of |s(0)|); the sqrt is guarded
at Ps - x2 >= 1 Pa. The sample time is short because the feedback cancels the servo's fast
poles (about -520 /s and -100 /s): with u held over a sample the chain is exact only to O(T),
and the reaching time is late by 0.4 % (K) and 3.4 % (2 K) at 50 us, by 1.8 % and 7.6 % at
0.1 ms (measured). Numerics: float64 and float32 (within 2.2e-3 of float64 relative); the
q16.16 SIL that ``smfc run`` adds is meaningless here (pressures in Pa and valve openings in
metres do not fit Q16.16: the backend warns and saturates).
"""

from __future__ import annotations

import math

import smfc_fmi as sf
from smfc_fmi.describe.experiment import Experiment, Plant, Run

T = 5e-5
STOP = 2.0
LAM = 20.0
K = 5000.0
AMP, OMEGA, SPEED = 20.0, math.pi, 100.0
BOUNDARY = 25.0
#: Table 1.3 (the controller's model; the plant FMU has the same defaults)
TABLE = {"Jt": 0.03, "qm": 7.96e-7, "Bm": 1.1e-3, "Cf": 0.104, "V0": 1.2e-4,
         "beta_e": 1.391e9, "Cd": 0.61, "Cim": 1.69e-11, "Ps": 1e7, "rho": 850.0,
         "Tr": 0.01, "Kr": 1.4e-4, "Kq": 1.66, "W": 8 * math.pi * 1e-3}


def controller(name: str, k: float) -> sf.Controller:
    c = sf.Controller(name, sample_time=T,
                      description=f"Example 1.4 electro-hydraulic servo SMC, K = {k}")
    x1 = c.input("x1", range=(-500.0, 500.0), unit="rad/s", description="motor speed")
    x2 = c.input("x2", range=(-1e7, 1e7), unit="Pa", description="load pressure")
    x3 = c.input("x3", range=(-1e-3, 1e-3), unit="m", description="valve displacement")
    r, r1, r2, r3 = (c.input(n, range=(-1e4, 1e4)) for n in ("r", "r1", "r2", "r3"))
    p = {n: c.parameter(n, v, description=f"{n} of the model (Table 1.3)") for n, v in TABLE.items()}
    lam = c.parameter("lam", LAM, range=(0.0, 1e3), description="surface pole (1/s)")
    kk = c.parameter("K", k, range=(0.0, 1e6), description="switching gain (rad/s^3)")
    jt, qm, bm = p["Jt"], p["qm"], p["Bm"]
    c2 = c.signal("c2", 2.0 * p["beta_e"] / p["V0"], "2 beta_e / V0")
    sq = c.signal("sq", sf.sqrt(sf.maximum(p["Ps"] - x2, 1.0) / p["rho"]),
                  "sqrt((Ps - x2)/rho), guarded")
    f1 = c.signal("f1", (-bm * x1 + qm * x2 - qm * p["Cf"] * p["Ps"]) / jt, "f1 = x1' (1.47)")
    f2 = c.signal("f2", c2 * (-qm * x1 - p["Cim"] * x2 + p["Cd"] * p["W"] * x3 * sq), "f2 (1.47)")
    f3 = c.signal("f3", -x3 / p["Tr"], "f3 (1.47)")
    z3 = c.signal("z3", (-bm * f1 + qm * f2) / jt, "z3 = L_f^2 x1 = x1''")
    d2 = c.signal("d2", c2 * (-p["Cim"] - p["Cd"] * p["W"] * x3 / (2.0 * p["rho"] * sq)), "df2/dx2")
    d3 = c.signal("d3", c2 * p["Cd"] * p["W"] * sq, "df2/dx3")
    lf3 = c.signal("lf3", (-bm * z3 + qm * (-c2 * qm * f1 + d2 * f2 + d3 * f3)) / jt,
                   "L_f^3 x1 (x1''' at u = 0)")
    gain = c.signal("gain", qm * d3 * p["Kr"] / (p["Kq"] * p["Tr"]) / jt, "L_g L_f^2 x1 > 0")
    e = c.signal("e", x1 - r, "e = x1 - r")
    e1 = c.signal("e1", f1 - r1, "e' = z2 - r'")
    e2 = c.signal("e2", z3 - r2, "e'' = z3 - r''")
    s = c.signal("s", e2 + 2.0 * lam * e1 + lam * lam * e, "s = e'' + 2 lam e' + lam^2 e")
    u = c.signal("u", (r3 - 2.0 * lam * e2 - lam * lam * e1 - lf3 - kk * sf.sign(s)) / gain,
                 "s' = -K sign(s) on the chain z1''' = v (1.65)")
    c.output("u", u, unit="V")
    c.output("s", s)
    c.output("e", e, unit="rad/s")
    return c


REFERENCES = {
    "r": lambda t: SPEED + AMP * math.sin(OMEGA * t),
    "r1": lambda t: AMP * OMEGA * math.cos(OMEGA * t),
    "r2": lambda t: -AMP * OMEGA ** 2 * math.sin(OMEGA * t),
    "r3": lambda t: -AMP * OMEGA ** 3 * math.cos(OMEGA * t),
}
PLANT = Plant("hydraulic_servo", {})
RUNS = {"K": K, "K_doubled": 2 * K}

EXPERIMENT = Experiment(
    name="hydraulic_servo_smc",
    description="Example 1.4: SMC of the electro-hydraulic servo on its linearised chain",
    runs=[Run(name=name, controller=controller(f"hydraulic_{name}", k), plant=PLANT,
              measure={"x1": "x1", "x2": "x2", "x3": "x3"}, actuate={"u": "u"},
              references=REFERENCES, stop_time=STOP, track={"x1": "r"}, surface="s",
              boundary=BOUNDARY, control=["u"])
          for name, k in RUNS.items()],
)
