"""Examples 2.1 and 2.3: sliding-mode control of the inverted pendulum on a cart (2.34-2.36).

Plant (fmus/cartpole, eq. 2.34): x1' = x2, x2' = f(x) + b(x) u + d(t) with
f = [g sin x1 - m l a x2^2 cos x1 sin x1] / den, b = a cos x1 / den,
den = l (4/3 - m a cos^2 x1), a = 1/(m + mc); m = 0.1 kg, mc = 1 kg, g = 9.8, l = 1 m (the
book's nominal values, used as the true ones: it does not give those). Controller, with the
book's e = x1 - r and s = e' + lambda e, lambda = 1 (2.35-2.36):

    u = [-g sin x1 + m l a x2^2 cos x1 sin x1 + den (r'' - lambda e')] / (a cos x1) - K sw(s)

so that s' = d(t) - b(x) K sw(s) exactly. The book's printed u_n (2.35) has only the first two
terms (it cancels the drift, not the reference): the den (r'' - lambda e') term is added here so
that the claims below follow from s' alone. cos x1 in the denominator is bounded below by
c_min = 0.1 (never active in these runs: |x1| < 1 rad).

Runs (Example 2.1, 10 s): ``sign``, sw = sign(s), K = 3; ``sat``, sw = sat(s / phi),
phi = 0.1 (2.37). Inside the boundary layer |s| <= phi the error obeys e' = -lambda e + s, so
once s stays in the layer |e| ends below phi / lambda = 0.1 rad (tests/test_book_ch2.py).
Runs (Example 2.3, 100 s): ``adaptive``, sw = sign(s) with K' = gamma |s|, K(0) = 0 (2.67);
``adaptive_sigma`` with the sigma-modification K' = gamma |s| - nu gamma K and
``adaptive_eps`` with the epsilon-modification K' = gamma |s| - eps gamma K |s| (2.5.3; in
the text, not simulated by the book). The disturbance is 0.1 sin t, then 0.9 sin t from
t = 80 s (plant parameters d_amp, d_amp2, d_switch). Sliding needs K b(x) >= |d|: K must
rise by about 9x at 80 s, and it does. The book's K settles near 0.6-0.7 (Fig. 2.7d) because
its u_n leaves r'' - lambda e' for K to dominate; here K only has to cover d.

Choices the book leaves open, kept here only:

* reference r(t) = 0.5 sin t and x(0) = (0.8, 0): Fig. 2.7 shows x1 within about -0.6 ... 0.8;
* Ex. 2.1's disturbance, |d| < 0.2 in the book without a waveform: d = 0.15 sin t;
* gamma = 10, nu = 0.05 (sigma), eps = 0.5 (epsilon: K <= 1/eps = 2), K in [0, 20];
* T = 1 ms (the book simulates in continuous time); reaching boundary 0.02 (sign) and
  phi = 0.1 (sat).
"""

from __future__ import annotations

import math

import smfc_fmi as sf
from smfc_fmi.describe.experiment import Experiment, Plant, Run

T_21, T_23 = 1e-3, 2e-3
STOP_21, STOP_23 = 10.0, 100.0
LAM, K, PHI = 1.0, 3.0, 0.1
GAMMA, NU, EPS = 5.0, 0.01, 0.5
C_MIN = 0.1
D_21 = 0.15
SWITCH_AT, D_BEFORE, D_AFTER = 80.0, 0.1, 0.9
BOUNDARY = {"sign": 0.02, "sat": PHI}
#: run -> (switching, adaptive law: None | "plain" | "sigma" | "eps")
KINDS = {"sign": ("sign", None), "sat": ("sat", None), "adaptive": ("sign", "plain"),
         "adaptive_sigma": ("sign", "sigma"), "adaptive_eps": ("sign", "eps")}


def controller(kind: str) -> sf.Controller:
    """The cart-pole SMC of run ``kind`` (a key of KINDS)."""
    sw_kind, law = KINDS[kind]
    c = sf.Controller(f"cartpole_{kind}", sample_time=T_21 if law is None else T_23,
                      description=f"Examples 2.1/2.3 cart-pole SMC: {kind}")
    x1 = c.input("theta", range=(-math.pi, math.pi), unit="rad", description="pole angle")
    x2 = c.input("dtheta", range=(-20.0, 20.0), unit="rad/s", description="pole rate")
    r = c.input("r", range=(-math.pi, math.pi), unit="rad", description="reference")
    dr = c.input("dr", range=(-20.0, 20.0), unit="rad/s")
    ddr = c.input("ddr", range=(-100.0, 100.0), unit="rad/s2")
    m = c.parameter("m", 0.1, range=(1e-6, 100.0), unit="kg", description="pole mass")
    mc = c.parameter("mc", 1.0, range=(1e-6, 100.0), unit="kg", description="cart mass")
    half = c.parameter("l", 1.0, range=(1e-3, 100.0), unit="m", description="nominal half-length")
    g = c.parameter("g", 9.8, range=(0.0, 100.0), unit="m/s2", description="nominal gravity")
    lam = c.parameter("lam", LAM, range=(0.0, 100.0), description="surface slope lambda")
    a = c.signal("a", 1.0 / (m + mc), "a = 1/(m + mc)")
    cos1 = c.signal("cos1", sf.cos(x1))
    sin1 = c.signal("sin1", sf.sin(x1))
    den = c.signal("den", half * (4.0 / 3.0 - m * a * cos1 * cos1), "l (4/3 - m a cos^2 x1) (2.34)")
    e = c.signal("e", x1 - r, "tracking error e = x1 - r")
    de = c.signal("de", x2 - dr)
    s = c.signal("s", sf.linear_surface([e, de], [lam]), "s = e' + lambda e")
    u_eq = c.signal("u_eq", (-g * sin1 + m * half * a * x2 * x2 * cos1 * sin1 + den * (ddr - lam * de))
                    / (a * sf.maximum(cos1, C_MIN)),
                    "equivalent control (2.35) with the reference term den (r'' - lambda e')")
    if law is None:
        k = c.parameter("K", K, range=(0.0, 100.0), description="switching gain (2.36)")
    else:
        gamma = c.parameter("gamma", GAMMA, range=(0.0, 1e3), description="adaptation rate")
        nu = c.parameter("nu", NU, range=(0.0, 10.0)) if law == "sigma" else 0.0
        eps = c.parameter("eps", EPS, range=(0.0, 10.0)) if law == "eps" else 0.0
        k = sf.adaptive_gain(c, "K", sf.abs_(s), gamma, initial=0.0, bounds=(0.0, 20.0),
                             nu=nu, eps=eps)
    phi = c.parameter("phi", PHI, range=(1e-6, 10.0), description="boundary layer") \
        if sw_kind == "sat" else None
    u = c.signal("u", u_eq - k * sf.switching(s, sw_kind, phi), "u = u_n + u_r (2.35-2.37)")
    c.output("u", u, unit="N")
    c.output("s", s)
    c.output("e", e, unit="rad")
    c.output("K_out", k)
    return c


REFERENCES = {"r": lambda t: 0.5 * math.sin(t), "dr": lambda t: 0.5 * math.cos(t),
              "ddr": lambda t: -0.5 * math.sin(t)}
PLANT_21 = Plant("cartpole", {"theta0": 0.8, "dtheta0": 0.0, "d_amp": D_21})
PLANT_23 = Plant("cartpole", {"theta0": 0.2, "dtheta0": 0.3, "d_amp": D_BEFORE, "d_amp2": D_AFTER,
                              "d_switch": SWITCH_AT})


def run(kind: str) -> Run:
    ex21 = KINDS[kind][1] is None
    return Run(name=kind, controller=controller(kind), plant=PLANT_21 if ex21 else PLANT_23,
               measure={"theta": "theta", "dtheta": "dtheta"}, actuate={"u": "u"},
               references=REFERENCES, stop_time=STOP_21 if ex21 else STOP_23,
               track={"theta": "r"}, surface="s", boundary=BOUNDARY.get(kind, 0.02),
               control=["u"])


EXPERIMENT = Experiment(
    name="cartpole_smc",
    description="Examples 2.1 and 2.3: sign vs saturation, and the adaptive switching gain",
    runs=[run(kind) for kind in KINDS],
)
