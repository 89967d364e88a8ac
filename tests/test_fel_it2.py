"""Adaptive antecedents (describe/antecedents.py: MF parameters as controller states, lowered
into expressions) and the IT2 feedback-error-learning block sf.fel_it2 (describe/fel.py,
6.203-6.219) with its example examples/fel_it2.py: the description-level semantics against
the native fuzzy engine, the misuse errors, reference vs C per step in every numeric, and the
closed loop (learning within bounds, the fuzzy part taking over, FMU == SIL, q16.16 SIL, the
Q16.16 build bit-exact on the emulated Cortex-M3 and its cost for one and two loops).
"""

from __future__ import annotations

import math
import random
import re

import numpy as np
import pytest
from conftest import ROOT, float32_worst_relative, load_example, lockstep, require_tool, require_unicorn

import smfc_fmi as sf
from smfc_fmi import DescriptionError, catalog
from smfc_fmi.backends.fixed import formats, q_raw
from smfc_fmi.build import cffi_build
from smfc_fmi.describe import antecedents as ante
from smfc_fmi.reference import ReferenceController

EX = load_example(ROOT / "examples" / "fel_it2.py")
STEPS = 400
Q = 0.3
CONS = [[0.3 * i - 0.7 + 0.1 * j for j in range(3)] for i in range(3)]
M1, M2, SG = [-1.1, -0.1, 0.9], [-0.9, 0.1, 1.1], 0.5
MT, ST = [-2.0, 0.0, 2.0], 0.8
TRI = (-1.0, 0.0, 1.0)


def _it2(m1, m2, sg, mt) -> sf.IT2FuzzySystem:
    x = sf.Variable("x", (-1.0, 1.0), {f"A{i}": sf.IT2GaussianMean(m1[i], m2[i], sg[i],
                                                                    scale="sigma2")
                                       for i in range(3)})
    y = sf.Variable("y", (-2.0, 2.0), {f"B{j}": sf.Gaussian(mt[j], ST) for j in range(3)})
    return sf.IT2FuzzySystem("f2", [x, y], sf.grid_rules(CONS), reducer="bmm", q=Q)


def _t1(a, b, c, mt) -> sf.FuzzySystem:
    x = sf.Variable("x", (-1.0, 1.0), {"T": sf.Triangle(a, b, c), "G": sf.Gaussian(mt, 0.6)})
    return sf.FuzzySystem("f1", [x], [sf.Rule(("T",), 0.5), sf.Rule(("G",), sf.Linear(0.2, -1.5))])


def _controller(adapt: bool) -> sf.Controller:
    """Both systems with their MF parameters as states (laws that move them when ``adapt``)."""
    c = sf.Controller("ante", 0.01, description="adaptive antecedents")
    x, y = c.input("x", range=(-1.0, 1.0)), c.input("y", range=(-2.0, 2.0))
    m1 = c.state("m1", M1, (-1.5, 1.5))
    m2 = c.state("m2", M2, (-1.5, 1.5))
    sg = c.state("sg", SG, (0.2, 1.0), shape=(3,))
    mt = c.state("mt", MT, (-3.0, 3.0))
    feet = c.state("feet", list(TRI), ([-1.5, -0.4, 0.6], [-0.6, 0.4, 1.5]))
    f2, f1 = _it2(m1, m2, sg, mt), _t1(feet[0], feet[1], feet[2], mt[1])
    zeta = c.signal("zeta", f2.zeta(x, y))
    lo, hi = f2.grades_lo(x, y), f2.grades_hi(x, y)
    c.output("u2", c.signal("u2", f2(x, y)))
    c.output("u1", c.signal("u1", f1(x)))
    c.output("zeta4", zeta[4])
    c.output("glo1", lo[0][1])
    c.output("ghi1", hi[0][1])
    c.output("h0", f1.firing(0, x))
    law = {m1: 0.8 * (x - m1), m2: 0.8 * (x + 0.2 - m2), sg: 0.5 * (abs(y) * 0.4 - sg + 0.2),
           mt: 0.3 * (y - mt), feet: 0.2 * (x - feet)} if adapt else {}
    for st in (m1, m2, sg, mt, feet):
        if adapt:
            c.update(st, law[st])
        else:
            c.update(st, st, method="assign")
    return c


PLAN = _controller(adapt=True).lower()


def _points(n: int, seed: int = 5) -> list[list[float]]:
    rng = random.Random(seed)
    edges = [[a, b] for a in (-1.0, 1.0) for b in (-2.0, 2.0)]
    return edges + [[rng.uniform(-1.0, 1.0), rng.uniform(-2.0, 2.0)] for _ in range(n)]


def test_lowering_equals_the_native_systems() -> None:
    """With the states at constant values the lowered systems give what the native fuzzy
    engine gives for the same numbers (fs.evaluate): the BMM output of 6.204, zeta, the
    catalogue's it2_gmean grades, a triangle, a first-order rule, to 1e-12."""
    ref = ReferenceController(_controller(adapt=False).lower())
    f2, f1 = _it2(M1, M2, [SG] * 3, MT), _t1(*TRI, MT[1])
    mf = f2.inputs[0].terms["A1"].lower()
    coeffs = catalog.MF_SHAPES[mf.shape].coeffs(dict(mf.args))
    names = ref.plan.names("outputs")
    for x, y in _points(40):
        got = dict(zip(names, ref.step([x, y])[0]))
        assert got["u2"] == pytest.approx(f2.evaluate(x, y), abs=1e-12)
        assert got["u1"] == pytest.approx(f1.evaluate(x), abs=1e-12)
        lo_hi = catalog.it2_grade("it2_gmean", coeffs, x)
        assert (got["glo1"], got["ghi1"]) == pytest.approx(lo_hi, abs=1e-15)
        z4 = Q * f2.evaluate(x, y, what="h_lo4") + (1 - Q) * f2.evaluate(x, y, what="h_hi4")
        assert got["zeta4"] == pytest.approx(z4, abs=1e-12)
        assert got["h0"] == pytest.approx(f1.evaluate(x, what="h0"), abs=1e-12)


def test_grid_zeta_is_zeta_of_the_firings() -> None:
    """The FEL block's zeta from grade sums equals zeta of the explicit rule firings."""
    c = sf.Controller("gz", 0.01)
    x, y = c.input("x", range=(-1.0, 1.0)), c.input("y", range=(-2.0, 2.0))
    f2 = _it2(M1, M2, [SG] * 3, MT)
    lo, hi = f2.grades_lo(x, y), f2.grades_hi(x, y)
    c.output("a", c.signal("a", ante.grid_zeta(lo, hi, Q)))
    c.output("b", c.signal("b", f2.zeta(x, y)))
    ref = ReferenceController(c.lower())
    for p in _points(30):
        out = ref.step(p)[0]
        assert sum(out[:9]) == pytest.approx(1.0, abs=1e-12)
        np.testing.assert_allclose(out[:9], out[9:], rtol=0, atol=1e-14)


def test_misuse_raises_description_errors() -> None:
    c = sf.Controller("bad", 0.01)
    x = c.input("x", range=(-1.0, 1.0))
    free = c.input("free")
    p = c.parameter("p", 0.5)
    s0 = c.state("s0", 0.5, (0.0, 1.0))
    m = c.state("m", 0.0, (-1.0, 1.0))
    v = c.state("v", 0.0, (-1.0, 1.0), shape=(2,))
    sig = c.signal("sig", 2.0 * x)

    def use(mf) -> None:
        fs = sf.FuzzySystem("k", [sf.Variable("x", (-1.0, 1.0), {"A": mf})], [sf.Rule(("A",), 1.0)])
        c.signal(f"u{len(c.signals)}", fs(x))

    adaptive = sf.FuzzySystem("k", [sf.Variable("x", (-1.0, 1.0), {"A": sf.Gaussian(m, 0.5)})],
                              [sf.Rule(("A",), 1.0)])
    a_it2 = sf.IT2FuzzySystem("k2", [sf.Variable("x", (-1.0, 1.0), {
        "A": sf.IT2GaussianMean(m - 0.1, m + 0.1, 0.5)})], [sf.Rule(("A",), 1.0)], reducer="km")
    cases = [
        (lambda: use(sf.Gaussian(free, 0.5)), r"^input\[free\]\.range$", "finite range"),
        (lambda: use(sf.Gaussian(p, 0.5)), r"^parameter\[p\]\.range$", "finite range"),
        (lambda: use(sf.Gaussian(0.0, s0)), r"^state\[s0\]\.bounds$", "lower end must be > 0"),
        (lambda: sf.Gaussian(sig, 0.5), r"^gaussian\.mean$", "read only states"),
        (lambda: sf.Gaussian(0.0, m + 1.0), r"^gaussian\.sigma$", "a spread given as an expr"),
        (lambda: sf.Gaussian(v, 0.5), r"^gaussian\.mean$", "not a vector"),
        (lambda: sf.Bell(m, 1.0, 0.0), r"^bell\.a$", "Triangle only"),
        (lambda: adaptive.evaluate(0.1), r"^fuzzy_system\[k\]$", "no plan entry"),
        (lambda: adaptive.lower(), r"^fuzzy_system\[k\]$", "no plan entry"),
        (lambda: a_it2(x), r"^fuzzy_system\[k2\]\.reducer$", "adaptive antecedents need"),
        (lambda: a_it2.interval_left(x), r"^fuzzy_system\[k2\]\.interval_left$", "BMM output"),
        (lambda: a_it2.grades(x), r"^fuzzy_system\[k2\]\.grades$", "grades_lo and grades_hi"),
        (lambda: a_it2.strengths(x), r"^fuzzy_system\[k2\]\.strengths$", "strengths_lo"),
        (lambda: sf.FuzzySystem("w", adaptive.inputs, [sf.Rule(("A",), 1.0, weight=0.5)]).firings(x),
         r"^fuzzy_system\[w\]\.rules\[0\]$", "weight 1 only"),
        (lambda: sf.FuzzySystem("n", adaptive.inputs, [sf.Rule((sf.Not("A"),), 1.0)]).firings(x),
         r"^fuzzy_system\[n\]\.rules\[0\]\.when$", "no NOT terms"),
        (lambda: ante.grade(sf.Bell(1.0, 1.0, 0.0), x, "f"), r"^f$", "grades as expressions"),
    ]
    for make, field, text in cases:
        with pytest.raises(DescriptionError, match=re.escape(text)) as info:
            make()
        assert re.match(field, info.value.field), (info.value.field, field)


def _fel_args(**kw):
    args = dict(kp=1.0, kd=0.5, e_range=(-1.0, 1.0), de_range=(-2.0, 2.0))
    args.update(kw)
    return args


def test_fel_block_misuse() -> None:
    cases = [
        ({"terms": (1, 3)}, r"\.e_terms$", "[2, 9]"),
        ({"terms": (3,)}, r"\.terms$", "(I, J)"),
        ({"q": 1.5}, r"\.q$", "[0, 1]"),
        ({"spread": 0.5}, r"\.spread$", "[0, 0.5)"),
        ({"sigma_bounds": (1.5, 2.0)}, r"\.sigma_bounds$", "0 < lo <= 1 <= hi"),
        ({"beta0": 5.0, "beta_max": 1.0}, r"\.beta0$", "beta_max"),
        ({"gamma": -1.0}, r"\.gamma$", ">= 0"),
        ({"delta": 0.0}, r"\.delta$", "> 0"),
        ({"sigma": (0.5,)}, r"\.sigma$", "one initial spread per input"),
        ({"sigma": (-0.5, None)}, r"\.e_sigma$", "> 0"),
    ]
    for kw, field, text in cases:
        c = sf.Controller("bad", 0.01)
        e = c.input("e", range=(-1.0, 1.0))
        with pytest.raises(DescriptionError, match=re.escape(text)) as info:
            sf.fel_it2(c, "f", e, 0.0, **_fel_args(**kw))
        assert re.search(field, info.value.field), (info.value.field, field)


def test_fel_block_structure() -> None:
    """I x J rules in grid order, states with the bounds of 6.207, the handle's signals."""
    c = sf.Controller("s", 0.01)
    e = c.input("e", range=(-1.0, 1.0))
    fel = sf.fel_it2(c, "f", e, 0.0, **_fel_args(terms=(3, 4), spread=0.2, beta1=0.1))
    c.output("u", fel.u)
    states = {q.name: q for q in c.lower().states}
    assert len(fel.theta) == 12 and len(fel.zeta) == 12
    assert [states[f"f_ce[{i}]"].value for i in range(3)] == [-1.0, 0.0, 1.0]
    assert (states["f_ce[0]"].min, states["f_ce[0]"].max) == (-1.0, 1.0)
    assert (states["f_sde[0]"].value, states["f_sde[0]"].min, states["f_sde[0]"].max) == pytest.approx(
        (4.0 / 3.0, 2.0 / 3.0, 8.0 / 3.0))
    assert fel.inputs[1].width == pytest.approx(0.2 * 4.0 / 3.0)
    assert (states["f_beta"].min, states["f_beta"].max) == (0.0, 100.0)
    ref = ReferenceController(c.lower())
    out, flags = ref.step([0.3])
    assert flags == 0 and out == (pytest.approx(0.3),)  # u_f = kP e, theta = 0: u = u_f


# -- reference vs C, per numeric ------------------------------------------------------------------
def _inputs(n: int, seed: int = 11) -> list[list[float]]:
    rng = random.Random(seed)
    return [[rng.uniform(-1.0, 1.0), rng.uniform(-2.0, 2.0)] for _ in range(n)]


def _fel_unit() -> sf.Plan:
    return EX.controller().lower()


@pytest.fixture(scope="module")
def builds() -> dict:
    return {(n, k): cffi_build.build_controller(p, n)  # the shared cache: the closed loop reuses fel
            for n in ("float64", "float32", "q16.16")
            for k, p in (("ante", PLAN), ("fel", FEL_PLAN))}


FEL_PLAN = _fel_unit()
#: float32 vs float64 reference over 400 random steps (worst relative, measured)
F32_REL = {"ante": 2e-6, "fel": 2e-5}
#: q16.16 vs the float64 reference over 400 steps, worst |difference| of any output in LSB of
#: Q16.16 (2^-16): the normalisation scales 1/sum f are Q16.16 values (their interval is
#: unbounded), so zeta, u and the consequents learning from them carry ~1e-4 (measured 5.2
#: for ante, zeta4; 13.2 for fel, u_n; its consequents 11.5 after 400 learning steps)
Q_LSB = {"ante": 12.0, "fel": 32.0}


def _fel_inputs(n: int, seed: int = 4) -> list[list[float]]:
    """theta, dtheta, theta_d, dtheta_d near a tracking pendulum (errors of +-0.4, +-1.5)."""
    rng = random.Random(seed)
    out = []
    for k in range(n):
        r = 0.15 + 0.35 * math.sin(0.01 * k)
        out.append([r + rng.uniform(-0.4, 0.4), rng.uniform(-1.5, 1.5), r, 0.35 * math.cos(0.01 * k)])
    return out


INPUTS = {"ante": _inputs(STEPS), "fel": _fel_inputs(STEPS)}
PLANS = {"ante": PLAN, "fel": FEL_PLAN}


@pytest.mark.c
@pytest.mark.parametrize("kind", ["ante", "fel"])
def test_float64_bit_identical(builds, kind: str) -> None:
    c, ref = builds[("float64", kind)], ReferenceController(PLANS[kind])
    c.reset()
    for u in INPUTS[kind]:
        assert c.step(u) == ref.step(u)
    assert c.states == ref.states
    assert ref.states != [q.value for q in PLANS[kind].states]  # the antecedents moved


@pytest.mark.c
@pytest.mark.parametrize("kind", ["ante", "fel"])
def test_float32_within_stated_bound(builds, kind: str) -> None:
    worst = float32_worst_relative(builds[("float32", kind)], PLANS[kind], INPUTS[kind])
    assert 0.0 < worst <= F32_REL[kind], worst


@pytest.mark.c
@pytest.mark.parametrize("kind", ["ante", "fel"])
def test_fixed_point_within_stated_lsb(builds, kind: str) -> None:
    plan = PLANS[kind]
    rep = formats(plan)
    fin = [rep["inputs"][n]["frac"] for n in plan.names("inputs")]
    ins = [[q_raw(v, f) / 2.0**f for v, f in zip(u, fin)] for u in INPUTS[kind]]
    worst = 0.0
    for (y, f), (yr, fr) in lockstep(builds[("q16.16", kind)], plan, ins):
        assert f == fr
        worst = max(worst, *(abs(a - b) * 2.0**16 for a, b in zip(y, yr)))
    assert 2.0 < worst <= Q_LSB[kind], worst


# -- the closed-loop example ------------------------------------------------------------------------
@pytest.fixture(scope="module")
def summary(tmp_path_factory: pytest.TempPathFactory) -> dict:
    from smfc_fmi.sim.run import run_experiment

    out = tmp_path_factory.mktemp("fel_run")
    s = run_experiment(EX.EXPERIMENT, out, numerics=("float64", "q16.16"), log=lambda m: None,
                       plots=False)
    s["dir"] = out
    return s


def _column(summary: dict, name: str, numeric: str = "float64") -> tuple[np.ndarray, np.ndarray]:
    import csv

    with open(summary["dir"] / f"fel_sil_{numeric}.csv") as fh:
        rows = list(csv.DictReader(fh))
    return np.array([float(r["time"]) for r in rows]), np.array([float(r[name]) for r in rows])


def _first_last(t: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return v[t < EX.PERIOD], v[t >= t[-1] - EX.PERIOD]


@pytest.mark.c
def test_fel_learns_and_the_fuzzy_part_takes_over(summary) -> None:
    """IAE over the last period of theta_d <= half of the first (measured 0.1224 -> 0.0047,
    ratio 0.038), and the PD part hands over: the RMS of u_f over the last period <= half of
    the first (measured 1.141 -> 0.036 N.m, 0.031), while the fuzzy part u_n supplies the
    torque (its RMS 3.08 and 2.98 N.m)."""
    t, e = _column(summary, "e")
    first, last = _first_last(t, np.abs(e))
    iae = (float(first.sum()) * EX.T, float(last.sum()) * EX.T)
    assert iae[1] <= 0.5 * iae[0], iae
    uf = [float(np.sqrt(np.mean(x ** 2))) for x in _first_last(*_column(summary, "u_f"))]
    un = [float(np.sqrt(np.mean(x ** 2))) for x in _first_last(*_column(summary, "u_n"))]
    assert uf[1] <= 0.5 * uf[0], uf
    assert min(un) > 10.0 * uf[1], (un, uf)


@pytest.mark.c
def test_parameters_stay_in_their_bounds(summary) -> None:
    """Centres, spreads, consequents and beta inside their bounds (6.207) at every step, and
    the stop rule acted: a spread reached its bound (sigma_e[1] at 1.0 from 0.5)."""
    plan = EX.RUN.controller.lower()
    states = {q.name: q for q in plan.states}
    pairs = [(f"centre_{tag}[{i}]", f"fel_c{tag}[{i}]") for tag in ("e", "de") for i in range(3)]
    pairs += [(f"sigma_{tag}[{i}]", f"fel_s{tag}[{i}]") for tag in ("e", "de") for i in range(3)]
    pairs += [(f"consequents[{i}]", f"fel_theta[{i}]") for i in range(9)] + [("beta", "fel_beta")]
    at_bound = []
    for numeric in ("float64", "q16.16"):
        for out, st in pairs:
            _, v = _column(summary, out, numeric)
            q = states[st]
            assert q.min <= v.min() and v.max() <= q.max, (numeric, out, v.min(), v.max())
            if numeric == "float64" and (v.max() == q.max or v.min() == q.min):
                at_bound.append(out)
    assert "sigma_e[1]" in at_bound, at_bound
    _, th = _column(summary, "consequents[3]")
    assert abs(th[-1]) > 1.0  # the consequents learned


@pytest.mark.c
def test_fmu_equals_sil_and_q16_within_bound(summary) -> None:
    """The FMU co-simulation equals the float64 SIL bit for bit. The q16.16 SIL closed loop
    stays within 0.02 N.m of its float64 reference in lockstep (measured 7.1e-3: once in
    sliding mode, u_f ~ 0 and a sgn(u_f) that differs by rounding moves the laws by one step
    of T beta the other way; |u| ~ 3 N.m) and its IAE within 5 % of the FMU run's."""
    r = summary["runs"]["fel"]
    assert r["fmu_vs_sil_max_abs_diff"] == 0.0 and r["sil_float64_max_rel_diff"] == 0.0
    q = summary["sil"]["fel"]["q16.16"]
    assert q["flag_mismatches"] == 0
    assert 0.0 < q["max_abs_diff_u"] <= 0.02, q["max_abs_diff_u"]
    assert q["metrics"]["iae"] == pytest.approx(r["iae"], rel=0.05), (q["metrics"]["iae"], r["iae"])


# -- the emulated Cortex-M3 -----------------------------------------------------------------------
#: the helicopter's two FEL loops in Q16.16 (3 x 3 rules each, antecedents adapting) must take
#: at most 1.5 % of 15 ms at 100 MHz together (measured 20,858 cycles)
TWO_LOOPS_MAX = int(0.015 * 0.015 * 100e6)


def _two_loops() -> sf.Controller:
    c = sf.Controller("fel_two", 0.015, description="two FEL loops (the helicopter's pitch, yaw)")
    for k in ("pitch", "yaw"):
        x, dx = c.input(k, range=(-math.pi, math.pi)), c.input(f"d{k}", range=(-20.0, 20.0))
        r, dr = c.input(f"{k}_d", range=(-math.pi, math.pi)), c.input(f"d{k}_d", range=(-20.0, 20.0))
        fel = sf.fel_it2(c, k, r - x, dr - dx, kp=EX.KP, kd=EX.KD, e_range=(-0.5, 0.5),
                         de_range=(-2.0, 2.0), **EX.GAINS)
        c.output(f"u_{k}", fel.u)
    return c


@pytest.mark.slow
@pytest.mark.c
def test_q16_build_bit_exact_on_the_cortex_m3_and_cheap(tmp_path) -> None:
    """The example's Q16.16 build is bit-exact over the first 3 s of its closed loop on the
    emulated LPC1768 (11,426 cycles per step with its 26 outputs); two loops fit the
    helicopter's budget."""
    from smfc_fmi.sim.target import target_report

    require_tool("arm-none-eabi-gcc")
    require_unicorn()
    one = target_report(EX.RUN.controller.lower(), "q16.16", tmp_path / "one", run=EX.RUN,
                        steps=1000, profile_steps=100)
    assert one["bit_exact"] and one["mismatched_steps"] == 0 and one["steps"] == 1000
    assert one["libm_calls"] == []
    assert one["cycles_per_step"] <= 12_000, one["cycles_per_step"]  # 26 outputs: 11,426
    two = target_report(_two_loops().lower(), "q16.16", tmp_path / "two", steps=100,
                        profile_steps=100)
    assert two["bit_exact"] and two["cycles_per_step"] <= TWO_LOOPS_MAX, two["cycles_per_step"]


# -- the type-1 antecedent tuning law 6.117 -------------------------------------------------------
def _tuning(gamma: float = 2.0) -> sf.Controller:
    """f_hat = sum theta_i h_i(x | m, sigma) over a type-1 system whose Gaussian centres and
    spreads are states, tuned by 6.117 (d alpha = gamma s dy/dalpha), theta by 6.117's first law."""
    c = sf.Controller("tune117", 0.01)
    x, s = c.input("x", range=(-1.0, 1.0)), c.input("s", range=(-1.0, 1.0))
    m = c.state("m", [-0.8, 0.0, 0.8], (-1.0, 1.0))
    sg = c.state("sg", 0.4, (0.1, 1.0), shape=(3,))
    th = c.state("th", [0.5, -0.2, 0.3], (-2.0, 2.0))
    fs = sf.FuzzySystem("h", [sf.Variable("x", (-1.0, 1.0), {
        f"A{i}": sf.Gaussian(m[i], sg[i]) for i in range(3)})], [sf.Rule((f"A{i}",), None)
                                                                 for i in range(3)])
    h = c.signal("h", fs.firings(x))
    y = c.signal("y", fs(x, consequents=th))
    c.update(th, 1.5 * s * h, description="dtheta = gamma1 h s (6.117)")
    sf.antecedent_tuning(c, y, m, s, gamma)
    sf.antecedent_tuning(c, y, sg, s, gamma)
    c.output("y", y)
    c.output("m1", m[1])
    c.output("sg0", sg[0])
    return c


def test_antecedent_gradient_matches_finite_differences() -> None:
    """dy/dm_i and dy/dsigma_i of the lowered system equal central differences of y (1e-6)."""
    c = sf.Controller("g", 0.01)
    x = c.input("x", range=(-1.0, 1.0))
    m = c.state("m", [-0.8, 0.1, 0.8], (-1.0, 1.0))
    sg = c.state("sg", [0.4, 0.3, 0.5], (0.1, 1.0))
    fs = sf.FuzzySystem("h", [sf.Variable("x", (-1.0, 1.0), {
        f"A{i}": sf.Gaussian(m[i], sg[i]) for i in range(3)})],
        [sf.Rule((f"A{i}",), v) for i, v in enumerate((0.5, -0.2, 0.3))])
    y = fs(x)
    grads = [sf.derivative(y, p) for p in (*m, *sg)]
    for k, g in enumerate(grads):
        c.output(f"g{k}", g)
    c.output("y", y)
    for st in (m, sg):
        c.update(st, st, method="assign")
    plan = c.lower()
    base = [q.value for q in plan.states]
    for xv in (-0.9, -0.3, 0.05, 0.6):
        ref = ReferenceController(plan)
        got = ref.step([xv])[0]
        for k in range(6):
            vals = []
            for h in (1e-6, -1e-6):
                r = ReferenceController(plan)
                r.states = [v + (h if j == k else 0.0) for j, v in enumerate(base)]
                vals.append(r.step([xv])[0][-1])
            assert got[k] == pytest.approx((vals[0] - vals[1]) / 2e-6, abs=1e-6), (xv, k)
    with pytest.raises(DescriptionError, match="no derivative rule"):
        sf.derivative(sf.sin(m[0]), m[0])


@pytest.mark.c
def test_antecedent_tuning_law_in_c() -> None:
    """6.117 with the derivative as expressions: float64 C bit-identical to the reference, the
    antecedents move, and q16.16 within 8 LSB of Q16.16 (measured below)."""
    plan = _tuning().lower()
    rng = random.Random(2)
    ins = [[rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)] for _ in range(STEPS)]
    c64, ref = cffi_build.build_controller(plan, "float64"), ReferenceController(plan)
    c64.reset()
    for u in ins:
        assert c64.step(u) == ref.step(u)
    moved = [abs(a - q.value) for a, q in zip(ref.states, plan.states)]
    assert max(moved[:6]) > 0.01, moved
    rep = formats(plan)
    fin = [rep["inputs"][n]["frac"] for n in plan.names("inputs")]
    qins = [[q_raw(v, f) / 2.0**f for v, f in zip(u, fin)] for u in ins]
    worst = max(abs(a - b) * 2.0**16 for (y, _), (yr, _) in
                lockstep(cffi_build.build_controller(plan, "q16.16"), plan, qins)
                for a, b in zip(y, yr))
    assert worst <= 8.0, worst
