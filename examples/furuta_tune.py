"""Section 9.4 stand-in: multi-objective tuning of a sliding-mode fuzzy controller that balances
the rotary inverted (Furuta) pendulum (fmus/furuta, plants.md section 15: QUBE-Servo 2 values).

The book's Section 9.4 is lost from the text, so every design choice here is ours:

* Plant: fmus/furuta with its defaults (V_m clipped to +-10 V, damping D_r = 0.0015,
  D_p = 0.0005); the pendulum starts 0.1 rad from upright, at rest; 5 s horizon, T = 2 ms.
* Nominal model: the plant linearised at upright (x = (theta, alpha, theta', alpha'),
  x' = A x + B V), computed here from the same parameter values.
* Sliding surface s = C x with C from Ackermann's formula for sliding surfaces: the sliding
  dynamics (s = 0) have the poles -l1, -l2, -l3. With R_k = e4' W^-1 A^k (W the
  controllability matrix) and the elementary symmetric polynomials s1, s2, s3 of (l1, l2, l3),
  C = R3 + s1 R2 + s2 R1 + s3 R0, scaled so that C's alpha' coefficient is 1. The controller
  computes C from the tunable l1, l2, l3 at run time, so any positive poles give a stable
  sliding motion (of the linear model).
* Control (equivalent control of the nominal model plus reaching law):
  V = -(C A x + k_s s + K F(|s|) sat(s / phi)) / (C B), clipped to +-10 V, where F is a
  fuzzy gain schedule on |s| (rules Z -> 0.3, S -> 0.7, L -> 1: the switching gain grows with
  the distance from the surface, as in Chapter 4's fuzzy-tuned gain).
* Hand-tuned design (the baseline, ``EXPERIMENT``): l = (3, 4, 5), k_s = 5, K = 5,
  phi = 0.5. Metrics: iae of alpha and theta (references 0), reaching time of |s| < 0.05,
  chattering of V (total variation per second).
* Tuning (``tune``): decision variables l1, l2, l3 in [1, 12], k_s in [0, 20], K in [0, 20],
  phi in [0.05, 2]; objectives iae_alpha, chattering and reaching_time, NSGA-II; the chosen
  design is the knee of the Pareto front among the designs that dominate the hand-tuned one
  (``smfc tune``'s rule; the knee of the whole front when none does).

``python examples/furuta_tune.py OUT`` runs a small seeded campaign and prints the hand-tuned
and the tuned metrics; the same from the command line::

    smfc tune examples/furuta_tune.py --run sliding_fuzzy --param l1=1:12 --param l2=1:12 \\
        --param l3=1:12 --param k_s=0:20 --param K=0:20 --param phi=0.05:2 \\
        --objectives iae_alpha,chattering,reaching_time --generations 6 --population 16 \\
        --seed 1 --out out/furuta_tune
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

import smfc_fmi as sf
from smfc_fmi.describe.experiment import Experiment, Plant, Run
from smfc_fmi.tuning.moo import TuneResult
from smfc_fmi.tuning.space import dimension

T = 2e-3
STOP = 5.0
V_MAX = 10.0
BOUNDARY = 0.05
#: plant parameters (fmus/furuta defaults)
R_M, K_T, K_M = 8.4, 0.042, 0.042
M_R, L_R = 0.095, 0.085
M_P, L_P = 0.024, 0.129
J_R, J_PC, G, D_R, D_P = M_R * L_R ** 2 / 12, M_P * L_P ** 2 / 12, 9.81, 0.0015, 0.0005
#: the hand-tuned design
HAND = {"l1": 3.0, "l2": 4.0, "l3": 5.0, "k_s": 5.0, "K": 5.0, "phi": 0.5}
#: the tuning campaign: decision variables and objectives
PARAMS = {"l1": (1.0, 12.0), "l2": (1.0, 12.0), "l3": (1.0, 12.0), "k_s": (0.0, 20.0),
          "K": (0.0, 20.0), "phi": (0.05, 2.0)}
OBJECTIVES = ["iae_alpha", "chattering", "reaching_time"]


def linear_model() -> tuple[np.ndarray, np.ndarray]:
    """A, B of the plant linearised at upright, x = (theta, alpha, theta', alpha')."""
    jp = J_PC + 0.25 * M_P * L_P ** 2
    h = 0.5 * M_P * L_P * L_R
    mass = np.array([[J_R + M_P * L_R ** 2, h], [h, jp]])
    stiff = np.array([[0.0, 0.0], [0.0, 0.5 * M_P * G * L_P]])
    damp = np.diag([D_R + K_T * K_M / R_M, D_P])
    inv = np.linalg.inv(mass)
    a = np.zeros((4, 4))
    a[0, 2] = a[1, 3] = 1.0
    a[2:, :2] = inv @ stiff
    a[2:, 2:] = -inv @ damp
    b = np.zeros(4)
    b[2:] = inv @ np.array([K_T / R_M, 0.0])
    return a, b


A, B = linear_model()
#: R_k = e4' W^-1 A^k, k = 0..3 (Ackermann's formula for the sliding surface)
_W = np.column_stack([np.linalg.matrix_power(A, k) @ B for k in range(4)])
R = [np.linalg.solve(_W.T, np.eye(4)[3]) @ np.linalg.matrix_power(A, k) for k in range(4)]

GAIN = sf.FuzzySystem(
    name="schedule",
    inputs=[sf.Variable("abs_s", (0.0, 1.0), {
        "Z": sf.Triangle(-0.5, 0.0, 0.5), "S": sf.Triangle(0.0, 0.5, 1.0),
        "L": sf.RightShoulder(0.5, 1.0)})],
    rules=[sf.Rule(("Z",), 0.3), sf.Rule(("S",), 0.7), sf.Rule(("L",), 1.0)])


def controller() -> sf.Controller:
    c = sf.Controller("furuta_smfc", sample_time=T,
                      description="sliding-mode fuzzy balance control of the Furuta pendulum")
    x = [c.input("theta", range=(-20.0, 20.0), unit="rad"),
         c.input("alpha", range=(-math.pi, math.pi), unit="rad"),
         c.input("dtheta", range=(-200.0, 200.0), unit="rad/s"),
         c.input("dalpha", range=(-200.0, 200.0), unit="rad/s")]
    th_d = c.input("theta_d", range=(-20.0, 20.0), unit="rad", description="arm reference")
    al_d = c.input("alpha_d", range=(-1.0, 1.0), unit="rad", description="0: upright")
    lam = [c.parameter(n, HAND[n], range=PARAMS[n], description=f"sliding pole -{n}")
           for n in ("l1", "l2", "l3")]
    k_s = c.parameter("k_s", HAND["k_s"], range=(0.0, 100.0), description="linear reaching gain")
    k_sw = c.parameter("K", HAND["K"], range=(0.0, 100.0), description="switching gain")
    phi = c.parameter("phi", HAND["phi"], range=(1e-3, 10.0), description="boundary layer")
    e = [c.signal("e_theta", x[0] - th_d), c.signal("e_alpha", x[1] - al_d), x[2], x[3]]
    s1 = c.signal("sigma1", lam[0] + lam[1] + lam[2])
    s2 = c.signal("sigma2", lam[0] * lam[1] + lam[0] * lam[2] + lam[1] * lam[2])
    s3 = c.signal("sigma3", lam[0] * lam[1] * lam[2])
    raw = [c.signal(f"c_raw{j}", float(R[3][j]) + s1 * float(R[2][j]) + s2 * float(R[1][j])
                    + s3 * float(R[0][j]), "Ackermann's sliding surface, unscaled")
           for j in range(4)]
    cs = [c.signal(f"c{j}", raw[j] / raw[3]) for j in range(3)]
    s = c.signal("s", cs[0] * e[0] + cs[1] * e[1] + cs[2] * e[2] + e[3], "s = C x")
    a = {(i, j): float(A[i][j]) for i in (2, 3) for j in (1, 2, 3)}
    ca_x = c.signal("ca_x", (cs[2] * a[2, 1] + a[3, 1]) * e[1]
                    + (cs[0] + cs[2] * a[2, 2] + a[3, 2]) * e[2]
                    + (cs[1] + cs[2] * a[2, 3] + a[3, 3]) * e[3],
                    "C A x of the nominal model (A's first two rows integrate)")
    cb = c.signal("cb", cs[2] * float(B[2]) + float(B[3]), "C B (nominal model)")
    k = c.signal("K_s", k_sw * GAIN(sf.abs_(s)), "fuzzy-scheduled switching gain")
    v = c.signal("v", -(ca_x + k_s * s + k * sf.sat(s / phi)) / cb)
    c.output("V", sf.clip(v, -V_MAX, V_MAX), unit="V")
    c.output("s", s)
    return c


PLANT = Plant("furuta", {"alpha0": 0.1})
RUN = Run(name="sliding_fuzzy", controller=controller(), plant=PLANT,
          measure={"theta": "theta", "alpha": "alpha", "dtheta": "dtheta", "dalpha": "dalpha"},
          actuate={"V_m": "V"}, references={"theta_d": lambda t: 0.0, "alpha_d": lambda t: 0.0},
          stop_time=STOP, track={"alpha": "alpha_d", "theta": "theta_d"}, surface="s",
          boundary=BOUNDARY, control=["V"],
          description="hand-tuned sliding-mode fuzzy balance control")
EXPERIMENT = Experiment("furuta_tune", [RUN], "Section 9.4 stand-in: the hand-tuned design")


def tune(out: str | Path, generations: int = 6, population: int = 16, seed: int = 1,
         workers: int | None = None, scheduler: str | None = None,
         design: bool = True) -> TuneResult:
    """The seeded campaign of this example (see the module docstring)."""
    job = sf.make_job(__file__, RUN.name)
    dims = [dimension(n, lo, hi) for n, (lo, hi) in PARAMS.items()]
    return sf.tune(job, dims, OBJECTIVES, generations, population, seed, out, workers=workers,
                   scheduler=scheduler, design=design)


if __name__ == "__main__":
    res = tune(sys.argv[1] if len(sys.argv) > 1 else "out/furuta_tune")
    chosen = res.front[res.chosen]
    for name in OBJECTIVES:
        print(f"{name:16s} hand-tuned {res.baseline[name]!s:24s} tuned {chosen[name]}")
    print("tuned parameters:", res.chosen_parameters)
