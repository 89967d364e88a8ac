"""An interval type-2 sliding-mode fuzzy controller with an adaptive gain on the Chapter 4
pendulum: the 25-rule IT2 controller of the target budget (issue: 5x5 Gaussian MFs with
uncertain mean, Table 4.4 style rule base, type-reduced, scaled by an adaptive gain).

Plant and reference as in ``pendulum_fuzzy_gain.py``. The switching term is an IT2 fuzzy
system on (s / phi_s, ds / phi_ds) saturated to its universe [-1, 1] (outside it the
Gaussian firings reach float32's subnormal range), ds = (s_k - s_{k-1}) / T, with the 5x5 rule base of
Table 4.4 (rows s = NB..PB, columns ds = NB..PB; output singletons NB..PB = -1..1) and the
sorting-free type reducer of Khanesar et al. (the reducer the book uses in Section 4.3):

    u = m l^2 (theta_d'' - lambda de - (g_hat/l) sin theta + K fz(s/phi_s, ds/phi_ds)).

Polarity: Table 4.4 is mostly negative in row s = PB, so with e = theta - theta_d the fuzzy
term is added (u must fall when s > 0), which settles the table's polarity question
(spec/plants.md section 10). K adapts by dK = gamma |s| - nu gamma K (2.67). Choices not in
the book: MF centres -1, -0.5, 0, 0.5, 1 with mean uncertainty +-0.1 and sigma 0.3 (scale
exp(-d^2/sigma^2) of 6.203), phi_s = 0.1, phi_ds = 50, gamma = 20, nu = 0.1, K in [0, 5]
(a small sweep of phi_s, phi_ds and nu: this pair keeps |e| near 2e-3 with u smooth).
"""

from __future__ import annotations

import math

from smfc_fmi.describe import (
    Controller,
    IT2FuzzySystem,
    IT2GaussianMean,
    Variable,
    abs_,
    adaptive_gain,
    clip,
    sin,
)
from smfc_fmi.describe.experiment import Experiment, Plant, Run
from smfc_fmi.describe.fuzzy import grid_rules
from smfc_fmi.describe.fuzzy_blocks import SINGLETONS_4_4 as SINGLETONS  # Table 4.4's outputs
from smfc_fmi.describe.fuzzy_blocks import TABLE_4_4  # as printed: rows s, columns ds, NB..PB
from smfc_fmi.describe.references import sinusoid

T = 1e-3
LABELS = ("NB", "N", "Z", "P", "PB")
CENTRES = (-1.0, -0.5, 0.0, 0.5, 1.0)


def it2_variable(name: str, n: int = 5, du: float = 0.1, sigma: float = 0.3) -> Variable:
    """n Gaussian MFs with uncertain mean [c - du, c + du] on [-1, 1] (6.203 scale)."""
    centres = CENTRES if n == 5 else tuple(-1.0 + 2.0 * i / (n - 1) for i in range(n))
    labels = LABELS if n == 5 else ("N", "Z", "P") if n == 3 else tuple(f"A{i}" for i in range(n))
    return Variable(name, (-1.0, 1.0), {
        lab: IT2GaussianMean(c - du, c + du, sigma, scale="sigma2") for lab, c in zip(labels, centres)})


def switching_system(reducer: str = "sortfree", table=None, n: int = 5, name: str = "fz") -> IT2FuzzySystem:
    """The IT2 switching term: Table 4.4 by default (n = 5)."""
    return IT2FuzzySystem(name, [it2_variable("s_n", n), it2_variable("ds_n", n)],
                          grid_rules(table or TABLE_4_4), SINGLETONS, reducer=reducer)


def pendulum_inputs(c: Controller):
    """The inputs theta, dtheta and the reference theta_d, dtheta_d, ddtheta_d, declared in c."""
    return (c.input("theta", range=(-math.pi, math.pi), unit="rad"),
            c.input("dtheta", range=(-50.0, 50.0), unit="rad/s"),
            c.input("theta_d", range=(-math.pi, math.pi), unit="rad"),
            c.input("dtheta_d", range=(-50.0, 50.0), unit="rad/s"),
            c.input("ddtheta_d", range=(-500.0, 500.0), unit="rad/s2"))


def controller(reducer: str = "sortfree") -> Controller:
    c = Controller("it2_pendulum", sample_time=T, description="IT2 SMFC, Table 4.4, adaptive gain")
    theta, dtheta, th_d, dth_d, ddth_d = pendulum_inputs(c)
    lam = c.parameter("lam", 10.0, range=(0.0, 1000.0))
    g_hat = c.parameter("g_hat", 9.0)
    phi_s = c.parameter("phi_s", 0.1, range=(1e-3, 1e3), description="scale of s")
    phi_ds = c.parameter("phi_ds", 50.0, range=(1e-3, 1e3), description="scale of ds")
    gamma = c.parameter("gamma", 20.0, range=(0.0, 1e3))
    nu = c.parameter("nu", 0.1, range=(0.0, 1e3))
    s_prev = c.state("s_prev", 0.0, (-100.0, 100.0), description="s at the previous sample")
    e = c.signal("e", theta - th_d)
    de = c.signal("de", dtheta - dth_d)
    s = c.signal("s", lam * e + de, "sliding variable (4.11)")
    ds = c.signal("ds", (s - s_prev) / T, "ds = (s_k - s_{k-1}) / T (Fig. 4.8a)")
    fz = c.signal("fz", switching_system(reducer)(clip(s / phi_s, -1.0, 1.0),
                                                  clip(ds / phi_ds, -1.0, 1.0)),
                  "IT2 switching term on the inputs saturated to the universe [-1, 1]")
    k = adaptive_gain(c, "K_hat", abs_(s), gamma, initial=0.0, bounds=(0.0, 5.0), nu=nu)
    c.update(s_prev, (s - s_prev) / T, description="s_prev_{k+1} = s_k")
    u = c.signal("u", ddth_d - lam * de - g_hat * sin(theta) + k * fz, "control law (4.13)")
    c.output("u", u, unit="N.m")
    c.output("s", s)
    c.output("K", k)
    return c


#: theta_d(t) = 0.15 + 0.35 sin t and its two derivatives
REFERENCES = sinusoid("theta_d", amplitude=0.35, offset=0.15)

EXPERIMENT = Experiment(
    name="it2_pendulum",
    description="IT2 sliding-mode fuzzy control of the Chapter 4 pendulum",
    runs=[Run(name="it2_adaptive", controller=controller(),
              plant=Plant("pendulum", {"m": 1.0, "l": 1.0, "g": 9.8, "theta0": 0.0, "dtheta0": 0.2}),
              measure={"theta": "theta", "dtheta": "dtheta"}, actuate={"u": "u"},
              references=REFERENCES, stop_time=10.0, track={"theta": "theta_d"},
              surface="s", boundary=0.1, control=["u"])],
)
