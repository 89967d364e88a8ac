"""The Chapter 6 adaptive-law library (smfc_fmi/describe/adaptive_fuzzy_smc.py): each law's
arithmetic against the book's formula on the float64 reference, one plan with every block per
numeric in C, and the claims of examples/indirect_adaptive_fuzzy.py and
examples/direct_adaptive_fuzzy.py on the co-simulated FMUs.
"""

from __future__ import annotations

import math
import random
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, fixed_worst_lsb, float32_worst_relative, load_example, lockstep

import smfc_fmi as sf
from smfc_fmi.build import cffi_build
from smfc_fmi.reference import ReferenceController
from smfc_fmi.sim.loop import Trajectory
from smfc_fmi.sim.run import cosimulate, sil

T = 0.01
G0, G_MAX = 0.2, 3.0
GAMMAS = (3.0, 0.5)
K = 0.4
CENTRES = (-1.0, 0.0, 1.0)


def _t1() -> sf.FuzzySystem:
    x = sf.Variable("x", (-2.0, 2.0), {f"A{i}": sf.Gaussian(m, 0.5) for i, m in enumerate(CENTRES)})
    return sf.FuzzySystem("t1", [x], [sf.Rule((f"A{i}",), None) for i in range(3)])


def _it2() -> sf.IT2FuzzySystem:
    """Triangles with uncertain widths: at |x| > 1.3 every lower firing is 0 (the fallback)."""
    x = sf.Variable("x", (-2.0, 2.0), {f"A{i}": sf.IT2TriangleWidth(m, 0.3 + 0.1 * i, 0.9)
                                       for i, m in enumerate(CENTRES)})
    return sf.IT2FuzzySystem("t2", [x], [sf.Rule((f"A{i}",), None) for i in range(3)],
                             reducer="bmm")


def _inputs(c: sf.Controller) -> tuple:
    return (c.input("x", range=(-2.0, 2.0)), c.input("s_in", range=(-2.0, 2.0)),
            c.input("v_in", range=(-5.0, 5.0)))


def _indirect(it2: bool = False, **kw) -> tuple[sf.Controller, sf.describe.adaptive_fuzzy_smc.AdaptiveSMC]:
    c = sf.Controller("ind", T)
    x, s, v = _inputs(c)
    fs = _it2() if it2 else _t1()
    h = (c.signal("h_lo", fs.firings_lo(x)), c.signal("h_hi", fs.firings_hi(x))) \
        if isinstance(fs, sf.IT2FuzzySystem) else c.signal("h", fs.firings(x))
    smc = sf.indirect_adaptive_fuzzy_smc(c, s, v, h, h, gammas=GAMMAS, f_initial=0.3,
                                         f_bounds=(-2.0, 2.0), g_initial=1.0,
                                         g_bounds=(G0, G_MAX), **({"K": K} | kw))
    c.output("u", smc.u)
    c.output("f_hat_o", smc.estimates["f_hat"].value)
    c.output("g_hat_o", smc.estimates["g_hat"].value)
    return c, smc


def _steps(n: int, seed: int, s_range=(-2.0, 2.0)) -> list[list[float]]:
    rng = random.Random(seed)
    return [[rng.uniform(-2.0, 2.0), rng.uniform(*s_range), rng.uniform(-5.0, 5.0)]
            for _ in range(n)]


def _clip(x: float, lo: float, hi: float) -> float:
    return min(max(x, lo), hi)


def test_indirect_control_and_laws_are_the_book_formulas() -> None:
    """u = (-f_hat + v - K sign s) / g_hat (6.30), theta_f' = gamma1 h s, theta_g' = gamma2 h s u
    (6.58-6.59), forward Euler clipped to the bounds, on every step of a random sequence."""
    c, _ = _indirect()
    ref = ReferenceController(c.lower())
    fs = _t1()
    for x, s, v in _steps(200, 1):
        th_f, th_g = ref.states[:3], ref.states[3:]
        h = [fs.evaluate(x, what=f"h{i}") for i in range(3)]
        f_hat = sum(a * b for a, b in zip(th_f, h))
        g_hat = sum(a * b for a, b in zip(th_g, h))
        y = dict(zip(("u", "f_hat_o", "g_hat_o"), ref.step([x, s, v])[0]))
        u = (-f_hat + v - K * math.copysign(1.0, s)) / _clip(g_hat, G0, G_MAX)
        assert y["f_hat_o"] == pytest.approx(f_hat, abs=1e-14)
        assert y["g_hat_o"] == pytest.approx(g_hat, abs=1e-14)
        assert y["u"] == pytest.approx(u, rel=1e-12)
        want = [_clip(t + T * GAMMAS[0] * hi * s, -2.0, 2.0) for t, hi in zip(th_f, h)] + \
               [_clip(t + T * GAMMAS[1] * hi * s * u, G0, G_MAX) for t, hi in zip(th_g, h)]
        assert ref.states == pytest.approx(want, abs=1e-13)


def test_projection_keeps_g_hat_above_its_floor() -> None:
    """With s u < 0 held, theta_g' < 0 drives every theta_g to g0 (7.39) and g_hat stays >= g0."""
    c, _ = _indirect()
    ref = ReferenceController(c.lower())
    g_hats = [ref.step([x, 1.0, -5.0])[0][2] for x, _, _ in _steps(3000, 2)]
    assert ref.states[3:] == [G0] * 3  # the projection is active on every consequent
    assert min(g_hats) >= G0 - 1e-15 and g_hats[0] == pytest.approx(1.0)


def test_robust_modifications_sigma_and_epsilon() -> None:
    """theta' = gamma h s - sigma gamma theta (6.173) and - eps gamma |s| theta (6.175)."""
    sigma, eps = 0.3, 0.7
    for kw in ({"sigma": sigma}, {"eps": eps}):
        c, _ = _indirect(**kw)
        ref = ReferenceController(c.lower())
        fs = _t1()
        x, s, v = 0.4, -0.8, 1.0
        th = ref.states[:3]
        ref.step([x, s, v])
        h = [fs.evaluate(x, what=f"h{i}") for i in range(3)]
        decay = sigma if "sigma" in kw else eps * abs(s)
        want = [t + T * GAMMAS[0] * (hi * s - decay * t) for t, hi in zip(th, h)]
        assert ref.states[:3] == pytest.approx(want, abs=1e-14), kw


def test_it2_estimate_is_the_half_sum_with_the_bmm_fallback() -> None:
    """f_hat = 0.5 h_lo . theta_lo + 0.5 h_hi . theta_hi (6.164); where every lower firing is 0
    (|x| > 1.3 here) it is h_hi . theta_hi; lower and upper consequents adapt separately (6.170)."""
    c, _ = _indirect(it2=True)
    plan = c.lower()
    names = plan.names("states")
    assert names[:6] == [f"theta_f_lo[{i}]" for i in range(3)] + \
        [f"theta_f_hi[{i}]" for i in range(3)]
    fs = _it2()
    ref = ReferenceController(plan)
    seen_fallback = seen_both = False
    for x, s, v in _steps(300, 3):
        lo_th, hi_th = ref.states[:3], ref.states[3:6]
        lo = [fs.evaluate(x, what=f"h_lo{i}") for i in range(3)]
        hi = [fs.evaluate(x, what=f"h_hi{i}") for i in range(3)]
        f_lo, f_hi = sum(a * b for a, b in zip(lo_th, lo)), sum(a * b for a, b in zip(hi_th, hi))
        want = f_hi if sum(lo) == 0.0 else 0.5 * f_lo + 0.5 * f_hi
        seen_fallback |= sum(lo) == 0.0
        seen_both |= sum(lo) > 0.0
        assert ref.step([x, s, v])[0][1] == pytest.approx(want, abs=1e-14)
        assert ref.states[:3] == pytest.approx(
            [_clip(t + T * GAMMAS[0] * a * s, -2, 2) for t, a in zip(lo_th, lo)], abs=1e-14)
    assert seen_fallback and seen_both


def _gains_controller() -> sf.Controller:
    c = sf.Controller("gains", T)
    s = c.input("s_in", range=(-2.0, 2.0))
    u_r = sf.fuzzy_switching_gains(c, s, 0.5, (2.0, 3.0), bounds=((0.0, 5.0), (0.0, 5.0)),
                                   initial=(0.1, 0.2))
    u_pi = sf.pi_switching(c, s, 0.25, (4.0, 1.5), bounds=((0.0, 5.0), (-5.0, 5.0)),
                           integral_bounds=(-0.5, 0.5), initial=(0.3, -0.2))
    c.output("u_r", u_r)
    c.output("u_pi", u_pi)
    return c


def test_adaptive_k1_k2_with_the_zero_mf() -> None:
    """K1' = gamma3 mu_Z s projected on K1 >= 0 (6.101), K2' = gamma4 mu_N |s| (6.102),
    u_r = K1 mu_Z + K2 mu_N sign(s), mu_Z = max(0, 1 - |s|/psi)."""
    plan = _gains_controller().lower()
    assert plan.names("states")[:2] == ["K1", "K2"]
    ref = ReferenceController(plan)
    rng = random.Random(4)
    hit_zero = False
    for _ in range(400):
        s = rng.uniform(-1.0, 0.2)  # mostly negative: K1 is pushed onto its bound 0
        k1, k2 = ref.states[0], ref.states[1]
        mz = max(0.0, 1.0 - abs(s) / 0.5)
        y = ref.step([s])[0]
        assert y[0] == pytest.approx(k1 * mz + k2 * (1 - mz) * math.copysign(1.0, s), abs=1e-14)
        assert ref.states[0] == pytest.approx(_clip(k1 + T * 2.0 * mz * s, 0.0, 5.0), abs=1e-15)
        assert ref.states[1] == pytest.approx(_clip(k2 + T * 3.0 * (1 - mz) * abs(s), 0, 5), abs=1e-15)
        hit_zero |= ref.states[0] == 0.0
    assert hit_zero and ref.states[1] > 1.0


def test_pi_type_laws() -> None:
    """I' = s, K_P' = gamma3 s sat(s/phi), K_I' = gamma4 s I (6.60-6.61), u_r = K_P sat + K_I I."""
    plan = _gains_controller().lower()
    ref = ReferenceController(plan)
    idx = {n: i for i, n in enumerate(plan.names("states"))}
    rng = random.Random(5)
    for _ in range(300):
        s = rng.uniform(-0.3, 0.9)
        i_s, kp, ki = (ref.states[idx[n]] for n in ("I_s", "K_P", "K_I"))
        sat = _clip(s / 0.25, -1.0, 1.0)
        assert ref.step([s])[0][1] == pytest.approx(kp * sat + ki * i_s, abs=1e-14)
        assert ref.states[idx["I_s"]] == pytest.approx(_clip(i_s + T * s, -0.5, 0.5), abs=1e-15)
        assert ref.states[idx["K_P"]] == pytest.approx(_clip(kp + T * 4.0 * s * sat, 0, 5), abs=1e-15)
        assert ref.states[idx["K_I"]] == pytest.approx(_clip(ki + T * 1.5 * s * i_s, -5, 5), abs=1e-15)
    assert ref.states[idx["I_s"]] == 0.5  # the anti-windup bound


def test_direct_law_signs() -> None:
    """rho = -v + K1 sign(s) + K2 s, u = h.theta1 + rho h.theta2, theta1' = -gamma1 s h,
    theta2' = -gamma2 s h rho (6.76-6.89 with e = x - r)."""
    c = sf.Controller("direct", T)
    x, s, v = _inputs(c)
    fs = _t1()
    smc = sf.direct_adaptive_fuzzy_smc(c, s, v, c.signal("h", fs.firings(x)), K1=0.5, K2=2.0,
                                       gammas=(3.0, 0.25), theta1_initial=0.1,
                                       theta1_bounds=(-3.0, 3.0), theta2_initial=-1.0,
                                       theta2_bounds=(-4.0, -0.1))
    c.output("u", smc.u)
    ref = ReferenceController(c.lower())
    for x_, s_, v_ in _steps(200, 6):
        t1, t2 = ref.states[:3], ref.states[3:]
        h = [fs.evaluate(x_, what=f"h{i}") for i in range(3)]
        rho = -v_ + 0.5 * math.copysign(1.0, s_) + 2.0 * s_
        u = sum(a * b for a, b in zip(t1, h)) + rho * sum(a * b for a, b in zip(t2, h))
        assert ref.step([x_, s_, v_])[0][0] == pytest.approx(u, rel=1e-12, abs=1e-14)
        want = [_clip(a - T * 3.0 * s_ * b, -3, 3) for a, b in zip(t1, h)] + \
               [_clip(a - T * 0.25 * s_ * b * rho, -4, -0.1) for a, b in zip(t2, h)]
        assert ref.states == pytest.approx(want, abs=1e-13)


def test_terminal_surface_and_its_guarded_derivative() -> None:
    """s = de + lambda |e|^(q/p) sign(e) (6.120), ds_e = lambda q/p max(|e|, e_min)^(q/p-1) de."""
    c = sf.Controller("term", T)
    e, de = c.input("e", range=(-1.0, 1.0)), c.input("de", range=(-3.0, 3.0))
    s, ds = sf.terminal_surface(e, de, 2.0, 3, 5, 1e-3)
    c.output("s", s)
    c.output("ds", ds)
    ref = ReferenceController(c.lower())
    for e_, de_ in ((0.3, -0.5), (-0.02, 1.0), (0.0, 2.0), (-1e-5, 0.7)):
        y = ref.step([e_, de_])[0]
        assert y[0] == pytest.approx(de_ + 2.0 * math.copysign(abs(e_) ** 0.6, e_) * (e_ != 0),
                                     abs=1e-14)
        assert y[1] == pytest.approx(2.0 * 0.6 * max(abs(e_), 1e-3) ** -0.4 * de_, rel=1e-13)


# -- one plan with every block, per numeric ---------------------------------------------------------
F32_REL = 2e-5  # measured 5.8e-6
#: q16.16 SIL vs the float64 reference, worst |difference| in LSB of each output's format
#: (measured: u 709 -- frac 23, 8.4e-5 at |u| = 36 with g_hat on its floor --, u_pi 13,
#: u_d 6.0, s_t 1.4): the states accumulate the rounding of their Euler steps
Q_LSB = {"u": 2048.0, "u_pi": 64.0, "u_d": 64.0, "s_t": 8.0}


def _every_block() -> sf.Controller:
    """The indirect IT2 SMC with the K1/K2 term and both robust terms, the PI term, the direct
    type-1 SMC and the terminal surface, on one set of inputs (smooth switching: sat)."""
    c = sf.Controller("every_block", T)
    x, s, v = _inputs(c)
    t1, t2 = _t1(), _it2()
    h = c.signal("h", t1.firings(x))
    h2 = (c.signal("h_lo", t2.firings_lo(x)), c.signal("h_hi", t2.firings_hi(x)))
    u_r = sf.fuzzy_switching_gains(c, s, 0.5, (2.0, 3.0), bounds=((0.0, 5.0), (0.0, 5.0)))
    ind = sf.indirect_adaptive_fuzzy_smc(c, s, v, h2, h, gammas=GAMMAS, f_initial=0.3,
                                         f_bounds=(-2.0, 2.0), g_initial=1.0,
                                         g_bounds=(G0, G_MAX), switching=u_r, sigma=0.1,
                                         eps=0.2)
    u_pi = sf.pi_switching(c, s, 0.25, (4.0, 1.5), bounds=((0.0, 5.0), (-5.0, 5.0)),
                           integral_bounds=(-0.5, 0.5))
    d = sf.direct_adaptive_fuzzy_smc(c, s, v, h2, K1=0.5, K2=2.0, gammas=(3.0, 0.25, 2.0, 0.5),
                                     theta1_initial=0.1, theta1_bounds=(-3.0, 3.0),
                                     theta2_initial=-1.0, theta2_bounds=(-4.0, -0.1),
                                     names=("p", "q", "rho", "u_d"))
    st, ds = sf.terminal_surface(x, s, 2.0, 5, 7, 1e-2)
    c.output("u", ind.u)
    c.output("u_pi", u_pi)
    c.output("u_d", d.u)
    c.output("s_t", st + ds)
    return c


EVERY = _every_block().lower()


def _random_inputs(n: int) -> list[list[float]]:
    """Random inputs, s kept away from 0 for stretches so that the laws accumulate."""
    rng = random.Random(7)
    out = []
    for k in range(n):
        s = (0.3 + 0.5 * rng.random()) * (1 if (k // 40) % 2 else -1)
        out.append([rng.uniform(-2.0, 2.0), s, rng.uniform(-5.0, 5.0)])
    return out


@pytest.fixture(scope="module")
def builds() -> dict:
    """The three builds of EVERY (from the build cache when it holds them)."""
    return {n: cffi_build.build_controller(EVERY, n) for n in ("float64", "float32", "q16.16")}


@pytest.mark.c
def test_every_block_float64_bit_identical(builds) -> None:
    ins = _random_inputs(400)
    for (y, f), (yr, fr) in lockstep(builds["float64"], EVERY, ins):
        assert y == yr and f == fr


@pytest.mark.c
def test_every_block_float32_within_stated_bound(builds) -> None:
    worst = float32_worst_relative(builds["float32"], EVERY, _random_inputs(400))
    assert 0.0 < worst <= F32_REL, worst


@pytest.mark.c
def test_every_block_fixed_point_within_stated_lsb(builds) -> None:
    worst = fixed_worst_lsb(builds["q16.16"], EVERY, _random_inputs(400))
    bad = {n: (w, Q_LSB[n]) for n, w in worst.items() if w > Q_LSB[n]}
    assert not bad, bad
    assert worst["u"] > 64.0, worst  # the states accumulate rounding: the bound is not vacuous


# -- the examples on the co-simulated FMUs -------------------------------------------------------
IND = load_example(ROOT / "examples" / "indirect_adaptive_fuzzy.py")
DIR = load_example(ROOT / "examples" / "direct_adaptive_fuzzy.py")


def _cosimulate(example, out: Path) -> dict[str, Trajectory]:
    return {run.name: cosimulate(run, run.controller.lower(), out, log=lambda *_: None)
            for run in example.EXPERIMENT.runs}


@pytest.fixture(scope="module")
def indirect(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Trajectory]:
    return _cosimulate(IND, tmp_path_factory.mktemp("indirect"))


@pytest.fixture(scope="module")
def direct() -> dict[str, tuple[Trajectory, Trajectory]]:
    """Each run as it is and with its rates set to 0 (DIR.FROZEN), on the compiled master."""
    out = {}
    for run in DIR.EXPERIMENT.runs:
        live, frozen = sf.run_compiled(run, [{}, DIR.FROZEN])
        out[run.name] = (live, frozen)
    return out


def _late(tr: Trajectory, name: str, window: float = 5.0) -> np.ndarray:
    return tr[name][tr.time >= tr.time[-1] - window]


def _iae(tr: Trajectory, lo: float, hi: float) -> float:
    t = tr.time
    return float(np.abs(tr["e"][(t >= lo) & (t < hi)]).sum()) * IND.T


@pytest.mark.parametrize("name", IND.RUNS)
def test_indirect_tracks_with_g_hat_above_its_floor(indirect, name: str) -> None:
    """Every variant tracks (max |e| over the last 5 s; measured: t1 and it2 7.2e-4 and
    7.5e-4, terminal 1.1e-4, K1/K2 and PI 1.8e-3), g_hat >= G0 at every step while the
    projection holds some theta_g on the floor G0 (without it theta_g would go on falling:
    g_hat at its least 0.105 ... 0.154), every consequent inside its bounds, and it learns
    (IAE of the last 5 s / first 5 s: 0.002 ... 0.024, asserted 0.1)."""
    tr = indirect[name]
    err = float(np.max(np.abs(_late(tr, "e"))))
    assert err <= (5e-3 if name in ("k1k2", "pi") else 2e-3), err
    assert np.all(np.isfinite(tr["u"]))
    assert float(tr["g_hat_out"].min()) >= IND.G0
    assert float(tr["theta_g_min"].min()) == IND.G0  # the projection (7.39) acted
    assert float(tr["theta_g_max"].max()) <= IND.G_MAX
    assert 0.5 <= float(tr["theta_f_max"].max()) <= IND.F_MAX  # learned, bounded
    assert _iae(tr, 15.0, 20.0) <= 0.1 * _iae(tr, 0.0, 5.0)


def test_indirect_variants_claims(indirect) -> None:
    """The K1/K2 run ends with |s| <= psi (6.54), the PI run with |s| <= phi (6.70) (measured
    5.2e-3 both, for 0.05), without a sign function in the PI run; the terminal surface
    brings e closer than the linear one (max |e| over the last 5 s 1.1e-4 vs 7.2e-4)."""
    assert float(np.max(np.abs(_late(indirect["k1k2"], "s")))) <= IND.PSI
    assert float(np.max(np.abs(_late(indirect["pi"], "s")))) <= IND.PHI

    def err(n: str) -> float:
        return float(np.max(np.abs(_late(indirect[n], "e"))))

    assert err("terminal") <= 0.25 * err("t1")


@pytest.mark.parametrize("name", DIR.RUNS)
def test_direct_tracks_and_learns(direct, name: str) -> None:
    """Type 1 and IT2: max |e| over the last 5 s 1.7e-4 and 1.8e-4 (asserted 5e-3 and 10x
    below the same FMUs run with gamma1 = gamma2 = 0 set at run time, where the pole falls),
    theta2 < 0 throughout and inside its bounds, theta1 bounded, and IAE of the last 5 s /
    first 5 s = 7e-4 (asserted 0.1)."""
    tr, frozen = direct[name]
    err = float(np.max(np.abs(_late(tr, "e"))))
    assert err <= 5e-3 and 10 * err <= float(np.max(np.abs(_late(frozen, "e"))))
    lo, hi = DIR.THETA2_BOUNDS
    assert lo <= float(tr["theta2_min"].min()) and float(tr["theta2_max"].max()) <= hi < 0.0
    assert 1.0 <= float(tr["theta1_max"].max()) <= DIR.THETA1_MAX
    assert float(tr["theta2_min"].min()) < -1.0 / DIR.B_GUESS - 1.0  # theta2 learned
    assert _iae(tr, 15.0, 20.0) <= 0.1 * _iae(tr, 0.0, 5.0)
    assert np.all(frozen["theta1_max"] == 0.0) and np.all(frozen["theta2_min"] == -1 / DIR.B_GUESS)


@pytest.mark.c
def test_claims_hold_in_fixed_point() -> None:
    """The q16.16 controllers against the plant FMU (SIL): indirect t1 max |e| over the last
    5 s 7.3e-4, g_hat >= G0 and theta_g on its floor to within one LSB of its format (Q value
    0.0999999996); direct IT2 1.8e-4 with theta2 in its bounds."""
    run = IND.EXPERIMENT.run("t1")
    tr, _ = sil(run, run.controller.lower(), "q16.16", log=lambda *_: None)
    assert float(np.max(np.abs(_late(tr, "e")))) <= 2e-3
    assert float(tr["g_hat_out"].min()) >= IND.G0
    assert float(tr["theta_g_min"].min()) == pytest.approx(IND.G0, abs=2.0**-16)
    run = DIR.EXPERIMENT.run("it2")
    tr, _ = sil(run, run.controller.lower(), "q16.16", log=lambda *_: None)
    assert float(np.max(np.abs(_late(tr, "e")))) <= 5e-3
    lo, hi = DIR.THETA2_BOUNDS
    assert lo <= float(tr["theta2_min"].min()) and float(tr["theta2_max"].max()) <= hi
