"""Example 1.3: magnetic levitation, sliding-mode control on the feedback-linearised chain with a
fuzzy adaptive boundary layer (4.14-4.15, Table 4.2) against the sign function.

Plant (fmus/maglev, eq. 1.38): x1' = x2, x2' = g - C x3^2/(m x1^2), x3' = -(R/L) x3 +
(2C/L) x2 x3/x1^2 + u/L; m = 0.05 kg, g = 9.8, R = 1 Ohm, L = 0.01 H (Table 1.2), C = 1e-4
(assumed: not in the book). Controller: the book's linearising coordinates z1 = x1, z2 = x2,
z3 = g - C x3^2/(m x1^2) (Example 1.3), so z3' = alpha(x) + beta(x) u with
beta = -2C x3/(m L x1^2); e = x1 - r and the surface on the chain z1''' = v,

    s = (z3 - r'') + 2 lam (x2 - r') + lam^2 (x1 - r)
    u = (-alpha + r''' - 2 lam (z3 - r'') - lam^2 (x2 - r') - K sw(s)) / beta

with sw = sign(s) (run ``sign``) or sat(s / phi), phi adapted by the fuzzy law of Table 4.2
on |s| and the chattering index |du/dt| (run ``fuzzy_boundary_layer``). Choices the book
leaves open, kept here only:

* the coil is 10 % warmer than its nominal resistance (plant R = 1.1, controller R_hat = 1):
  a matched disturbance of about 200 in s', so K = 300;
* lam = 20, reference r = 0.01 + 0.001 sin 2t (1 cm below the magnet, +-1 mm), x(0) =
  (0.012, 0, 0.7) (2 mm low, the 1 cm equilibrium current), T = 0.1 ms, 2 s;
* boundary layer: phi(0) = 0.005 in [0.005, 1] (at K T / phi = 6 the discrete loop chatters:
  the law must find the width), |s| normalised by 1, the chattering index by 1000 V/s,
  dphi = 0.002 x Table 4.2 per sample.
"""

from __future__ import annotations

import math

from smfc_fmi.describe import Controller, fuzzy_boundary_layer, sat, sign
from smfc_fmi.describe.experiment import Experiment, Plant, Run

T = 1e-4
STOP = 2.0
KINDS = ("sign", "fuzzy_boundary_layer")


def controller(kind: str) -> Controller:
    """The maglev SMC with switching function ``kind`` in sign | fuzzy_boundary_layer."""
    c = Controller("maglev_sign" if kind == "sign" else "maglev_fuzzy", sample_time=T,
                   description=f"Example 1.3 maglev SMC on the linearised chain, switching: {kind}")
    x1 = c.input("x1", start=0.01, range=(1e-3, 0.05), unit="m", description="ball distance")
    x2 = c.input("x2", range=(-2.0, 2.0), unit="m/s", description="ball velocity")
    x3 = c.input("x3", range=(0.0, 5.0), unit="A", description="coil current")
    r, dr = c.input("r", start=0.01, range=(0.0, 0.05), unit="m"), c.input("dr", unit="m/s")
    ddr, dddr = c.input("ddr", unit="m/s2"), c.input("dddr", unit="m/s3")
    m = c.parameter("m_hat", 0.05, range=(1e-6, 10.0), unit="kg")
    cf = c.parameter("C_hat", 1e-4, range=(1e-9, 1.0), unit="N.m2/A2", description="assumed C")
    res = c.parameter("R_hat", 1.0, range=(0.0, 100.0), unit="Ohm")
    ind = c.parameter("L_hat", 0.01, range=(1e-6, 10.0), unit="H")
    g = c.parameter("g", 9.8, unit="m/s2")
    lam = c.parameter("lam", 20.0, range=(0.0, 1e3), description="surface slope")
    k = c.parameter("K", 300.0, range=(0.0, 1e5), description="switching gain")
    z3 = c.signal("z3", g - cf * x3 * x3 / (m * x1 * x1), "z3 = x2' (Example 1.3)")
    e = c.signal("e", x1 - r, "tracking error e = x1 - r")
    de = c.signal("de", x2 - dr)
    dde = c.signal("dde", z3 - ddr)
    s = c.signal("s", dde + 2.0 * lam * de + lam * lam * e, "s = e'' + 2 lam e' + lam^2 e")
    q = c.signal("q", 2.0 * cf * x3 / (m * x1 * x1), "2 C x3 / (m x1^2)")
    x3_free = c.signal("x3_free", -res / ind * x3 + 2.0 * cf / ind * x2 * x3 / (x1 * x1),
                       "x3' without the input (1.38)")
    alpha = c.signal("alpha", q * x3 * x2 / x1 - q * x3_free, "z3' = alpha + beta u")
    beta = c.signal("beta", -q / ind, "beta = -2 C x3 / (m L x1^2), the input gain of z3'")
    if kind == "sign":
        sw = c.signal("sw", sign(s), "sign(s) (2.17)")
    elif kind == "fuzzy_boundary_layer":
        phi = c.state("phi", 0.005, (0.005, 1.0), description="boundary-layer width (4.14)")
        sw = c.signal("sw", sat(s / phi), "sat(s / phi) (4.14)")
    else:
        raise ValueError(f"unknown switching kind {kind!r}")
    u = c.signal("u", (-alpha + dddr - 2.0 * lam * dde - lam * lam * de - k * sw) / beta,
                 "u = (v - alpha) / beta with v = r''' - 2 lam e'' - lam^2 e' - K sw")
    if kind == "fuzzy_boundary_layer":
        fuzzy_boundary_layer(c, phi, s, u, s_scale=1.0, chatter_scale=1000.0, rate=0.002,
                             u_bounds=(-100.0, 100.0))
    c.output("u", u, unit="V")
    c.output("s", s)
    if kind == "fuzzy_boundary_layer":
        c.output("width", phi, description="the boundary-layer width phi")
    return c


REFERENCES = {
    "r": lambda t: 0.01 + 0.001 * math.sin(2.0 * t),
    "dr": lambda t: 0.002 * math.cos(2.0 * t),
    "ddr": lambda t: -0.004 * math.sin(2.0 * t),
    "dddr": lambda t: -0.008 * math.cos(2.0 * t),
}
PLANT = Plant("maglev", {"R": 1.1, "x1_0": 0.012, "x2_0": 0.0, "x3_0": 0.7, "dt_max": T})

EXPERIMENT = Experiment(
    name="maglev_fuzzy_boundary",
    description="Example 1.3: maglev SMC, sign vs fuzzy adaptive boundary layer (4.14-4.15)",
    runs=[
        Run(name=kind, controller=controller(kind), plant=PLANT,
            measure={"x1": "x1", "x2": "x2", "x3": "x3"}, actuate={"u": "u"},
            references=REFERENCES, stop_time=STOP, track={"x1": "r"},
            surface="s", boundary=0.05, control=["u"])
        for kind in KINDS
    ],
)
