"""A sliding-mode controller with a Mamdani switching term on the Chapter 4 pendulum, the kind
of rule base a MATLAB Fuzzy Logic Toolbox design brings (min implication, max aggregation,
centroid over 21 samples of the output universe, one OR rule and one NOT rule).

The plant of ``pendulum_fuzzy_gain.py``, a faster reference. The switching term is a type-1 Mamdani
system on (s / phi_s, ds / phi_ds) saturated to [-1, 1], ds = (s_k - s_{k-1}) / T:

    u = theta_d'' - lambda de - g_hat sin theta - K fz(s/phi_s, ds/phi_ds)   (4.13)

with fz in [-1, 1] playing the part of sign(s) (2.17) and a boundary layer. Rules: the 3x3
table "s NB -> -1 ... s PB -> +1" with ds correcting towards Z, written as MATLAB rules:

    IF s IS P OR ds IS P THEN fz IS PB (weight 0.8)
    IF s IS N OR ds IS N THEN fz IS NB (weight 0.8)
    IF s IS Z AND ds IS Z THEN fz IS Z
    IF s IS P AND ds IS NOT P THEN fz IS PB
    IF s IS N AND ds IS NOT N THEN fz IS NB

Choices not in the book: phi_s = 0.2, phi_ds = 20, K = 4; 21 samples and 1 s of simulation (keep
``smfc run`` fast).
"""

from __future__ import annotations

import math

from smfc_fmi.describe import (
    Controller,
    LeftShoulder,
    MamdaniSystem,
    Not,
    RightShoulder,
    Rule,
    Triangle,
    Variable,
    clip,
    sin,
)
from smfc_fmi.describe.experiment import Experiment, Plant, Run
from smfc_fmi.describe.references import sinusoid

T = 1e-3


def variable(name: str) -> Variable:
    return Variable(name, (-1.0, 1.0), {"N": LeftShoulder(-1.0, 0.0), "Z": Triangle(-1.0, 0.0, 1.0),
                                        "P": RightShoulder(0.0, 1.0)})


def switching_system() -> MamdaniSystem:
    """The Mamdani switching term fz(s_n, ds_n) in [-1, 1]."""
    rules = [Rule(("P", "P"), "PB", weight=0.8, op="or"), Rule(("N", "N"), "NB", weight=0.8, op="or"),
             Rule(("Z", "Z"), "Z"), Rule(("P", Not("P")), "PB"), Rule(("N", Not("N")), "NB")]
    outputs = {"NB": Triangle(-2.0, -1.0, 0.0), "Z": Triangle(-0.5, 0.0, 0.5),
               "PB": Triangle(0.0, 1.0, 2.0)}
    return MamdaniSystem("fz", [variable("s_n"), variable("ds_n")], rules, outputs,
                         output_range=(-1.0, 1.0), output_name="fz", resolution=21)


def controller() -> Controller:
    c = Controller("mamdani_pendulum", sample_time=T,
                   description="SMC with a Mamdani switching term")
    theta = c.input("theta", range=(-math.pi, math.pi), unit="rad")
    dtheta = c.input("dtheta", range=(-50.0, 50.0), unit="rad/s")
    th_d = c.input("theta_d", range=(-math.pi, math.pi), unit="rad")
    dth_d = c.input("dtheta_d", range=(-50.0, 50.0), unit="rad/s")
    ddth_d = c.input("ddtheta_d", range=(-500.0, 500.0), unit="rad/s2")
    lam = c.parameter("lam", 10.0, range=(0.0, 1000.0))
    g_hat = c.parameter("g_hat", 9.0)
    k = c.parameter("K", 4.0, range=(0.0, 100.0), description="switching gain")
    phi_s = c.parameter("phi_s", 0.2, range=(1e-3, 1e3), description="scale of s")
    phi_ds = c.parameter("phi_ds", 20.0, range=(1e-3, 1e3), description="scale of ds")
    s_prev = c.state("s_prev", 0.0, (-100.0, 100.0), description="s at the previous sample")
    e = c.signal("e", theta - th_d)
    de = c.signal("de", dtheta - dth_d)
    s = c.signal("s", lam * e + de, "sliding variable (4.11)")
    ds = c.signal("ds", (s - s_prev) / T, "ds = (s_k - s_{k-1}) / T")
    fz = c.signal("fz", switching_system()(clip(s / phi_s, -1.0, 1.0), clip(ds / phi_ds, -1.0, 1.0)),
                  "Mamdani switching term on the inputs saturated to [-1, 1]")
    c.update(s_prev, (s - s_prev) / T, description="s_prev_{k+1} = s_k")
    u = c.signal("u", ddth_d - lam * de - g_hat * sin(theta) - k * fz, "control law (4.13)")
    c.output("u", u, unit="N.m")
    c.output("s", s)
    return c


#: a faster reference than the other examples' (0.3 rad at 2 rad/s), from theta0 = 0.1 at rest
REFERENCES = sinusoid("theta_d", amplitude=0.3, omega=2.0)
PLANT = Plant("pendulum", {"m": 1.0, "l": 1.0, "g": 9.8, "theta0": 0.1, "dtheta0": 0.0})
RUN = Run(name="mamdani", controller=controller(), plant=PLANT, references=REFERENCES,
          measure={"theta": "theta", "dtheta": "dtheta"}, actuate={"u": "u"}, control=["u"],
          track={"theta": "theta_d"}, surface="s", boundary=0.1, stop_time=1.0)
EXPERIMENT = Experiment(name="mamdani_pendulum", runs=[RUN],
                        description="Sliding-mode control of the pendulum, Mamdani switching term")
