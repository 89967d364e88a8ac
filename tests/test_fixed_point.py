"""Fixed-point backend (numeric "q16.16") and the float32 math of the generated code.

Tiers: every runtime block against float64 math on the exactly represented input, bounds in
LSB of the block's result format (Q2.30 for grades, sin, cos, tanh); the pendulum controllers
against the float64 reference, step by step, bounds in LSB of each output's format; the
closed loop (SIL against the plant FMU) through the metrics of summary.json; overflow,
saturation and far Gaussian tails under the sanitizers.
"""

from __future__ import annotations

import json
import math
import random
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from conftest import boundary_flag, compile_q16_with_gcc_and_clang, load_example

import smfc_fmi as sf
from smfc_fmi.backends.fixed import formats, fuzzy_system, q_raw
from smfc_fmi.build import cffi_build
from smfc_fmi.build.cc import compile_objects
from smfc_fmi.build.cffi_build import build_controller, build_executable, build_fix_runtime, replay
from smfc_fmi.codegen import render_controller, write_controller
from smfc_fmi.plan import FLAG_NO_FIRE, FLAG_NONFINITE
from smfc_fmi.reference import ReferenceController
from smfc_fmi.reference.fuzzy import T1System, mf_eval

EX = load_example()
KINDS = ("fuzzy_gain", "conventional", "adaptive_gain")
PLANS = {k: EX.controller(k).lower() for k in KINDS}
QMAX = 2**31 - 1
ONE30 = 2.0**30
RNG = random.Random(1234)

# ---- stated bounds (LSB of the result format) ---------------------------------------------
SIN_COS_LSB = 2.0      # Q2.30, any input format, any magnitude
EXP2N_LSB = 1.0        # Q2.30
EXP_LSB, EXP_REL = 1.0, 4e-9
TANH_LSB = 2.0
SQRT_LSB = DIV_LSB = 0.5
MF_LSB = 2.0           # Q2.30 grades vs float64 at the quantized input, + slope term below
#: log2 (smfc_log2u_q) in LSB of Q32.32, for every integer 1 <= v < 2^32
LOG2_LSB = 1.1
#: pow(x, p) = 2^(p log2 x): 1 LSB of the result format + relative 2e-9 (exp2n: 1 LSB of Q2.30
#: in (1/2, 1]) + p 2e-10 (the log2 error, ln2 1.1 2^-32, times p)
POW_LSB, POW_REL, POW_REL_P = 1.0, 2e-9, 2e-10
#: the Bell grade 1 / (1 + |(x-c)/a|^(2b)) in Q2.30: 1.5 + 2b/16 LSB (the log2 error times 2b
#: through the logistic's slope ln2/4, exp2n, one rounding) plus the slope term of MF_LSB (the
#: centre c rounded to the input's grid)
BELL_LSB, BELL_PER_2B = 1.5, 1.0 / 16.0
#: measured worst errors over 400 000 uniform points: exp 1.15, sin 2.14, cos 2.18 (near a zero
#: of cos, where the result's ulp is tiny), tanh 2.45 ulp
F32_ULP = {"smfc_exp_f32": 1.5, "smfc_sin_f32": 2.5, "smfc_cos_f32": 2.5, "smfc_tanh_f32": 3.0}
#: controller outputs vs the float64 reference on the same (quantized) inputs, closed loop,
#: in LSB of each output's own format; steps where |s| is within SIGN_LSB LSB of 0 may
#: flip sign(s) (as float32 does) and are counted separately (at most SIGN_STEPS)
STEP_LSB = {"u": 8.0, "s": 1.1}  # s: two roundings (lam e, then + de)
#: K: the fuzzy gain has slope <= 3 in |s| (3 x 1 LSB of s), K0 is a rounded parameter, K_hat
#: integrates 10^4 rounded increments
K_ABS = {"fuzzy_gain": 3.0e-5, "conventional": 1.0e-7, "adaptive_gain": 2.0e-5}
SIGN_LSB, SIGN_STEPS = 2.0, 100  # while sliding, s sits within 1 LSB of 0 (<= 1 % of steps)


@pytest.fixture(scope="session")
def build_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("smfc_q_cache")


@pytest.fixture(scope="session")
def rt(build_root: Path):
    return build_fix_runtime(build_root=build_root)


def _q(x: float, f: int) -> int:
    return q_raw(x, f)


# -- formats from the plan ---------------------------------------------------------------------
def test_formats_come_from_the_plan(tmp_path: Path) -> None:
    rep = formats(PLANS["adaptive_gain"])
    assert rep["inputs"]["theta"]["q"] == "Q4.28"       # [-pi, pi]
    assert rep["inputs"]["ddtheta_d"]["q"] == "Q11.21"  # [-500, 500]
    assert rep["parameters"]["lam"]["q"] == "Q12.20"    # [0, 1000]
    assert rep["parameters"]["g_hat"]["q"] == "Q16.16"  # declared "inf": the default
    assert rep["states"]["K_hat"]["q"] == "Q5.27"       # [0, 5]
    assert rep["outputs"]["u"]["q"] == "Q16.16"
    assert any("m_hat" in w for w in rep["warnings"])   # 1e6 does not fit: saturates, said so
    files = render_controller(PLANS["adaptive_gain"], "q16.16")
    name = PLANS["adaptive_gain"].name
    assert json.loads(files["numeric.json"]) == rep
    h = files[f"{name}.h"]
    assert f"#define {name}_FRAC_IN_theta 28" in h and f"#define {name}_FRAC_OUT_u 16" in h
    for proto in (f"unsigned {name}_step({name}_t *self, const {name}_inputs_t *in, "
                  f"{name}_outputs_t *out);",
                  f"unsigned {name}_step_v({name}_t *self, const smfc_q *in, smfc_q *out);"):
        assert proto in h
    code = [re.sub(r"/\*.*?\*/", "", files[f]) for f in (f"{name}.c", f"{name}.h")]
    assert not any(re.search(r"\b(double|float)\b", t) for t in code)  # target files: integers only
    for text in files.values():
        assert "{{" not in text and "{%" not in text
    assert render_controller(PLANS["adaptive_gain"], "q16.16") == files
    a = write_controller(PLANS["fuzzy_gain"], "q16.16", tmp_path / "a")
    b = write_controller(PLANS["fuzzy_gain"], "q16.16", tmp_path / "b")
    assert [p.read_bytes() for p in a] == [p.read_bytes() for p in b]
    assert {"smfc_fix.c", "smfc_fuzzy_q.c", "numeric.json"} <= {p.name for p in a}
    fz = fuzzy_system(PLANS["fuzzy_gain"].fuzzy_systems[0])
    assert fz["frac"] == 29 and fz["inputs"][0]["frac"] == 29  # consequents <= 2, |s| MFs <= 1.2


@pytest.mark.parametrize("cc", ["gcc", "clang"])
def test_strict_compile_fixed(cc: str, tmp_path: Path) -> None:
    if shutil.which(cc) is None:
        pytest.fail(f"{cc} not found")
    for kind in KINDS:
        d = tmp_path / kind
        write_controller(PLANS[kind], "q16.16", d)
        compile_objects(sorted(d.glob("*.c")), d / "obj", include=[d], cc=cc)


# -- saturating arithmetic -----------------------------------------------------------------------
def test_saturation_and_rounding_rules(rt) -> None:
    L = rt.lib
    assert L.smfc_add_q(QMAX, 0, QMAX, 0, 0) == QMAX
    assert L.smfc_sub_q(-QMAX, 0, QMAX, 0, 0) == -QMAX
    assert L.smfc_mul_q(QMAX, QMAX, 0) == QMAX and L.smfc_mul_q(QMAX, -QMAX, 0) == -QMAX
    assert L.smfc_mul_q(QMAX, QMAX, 62) == 1  # (2^31-1)^2 / 2^62 = 0.99999... -> 1
    assert L.smfc_neg_q(-(2**31)) == QMAX and L.smfc_abs_q(-(2**31)) == QMAX  # no overflow
    assert L.smfc_neg_q(-QMAX) == QMAX
    # round to nearest, ties up: 1.5 -> 2, -1.5 -> -1, 2.5 -> 3, -2.5 -> -2
    assert [L.smfc_rescale_q(v, 1) for v in (3, -3, 5, -5, 1, -1)] == [2, -1, 3, -2, 1, 0]
    assert L.smfc_cvt_q(1 << 30, 14) == 1 << 16 and L.smfc_cvt_q(1 << 16, -14) == 1 << 30
    assert L.smfc_cvt_q(1 << 20, -20) == QMAX and L.smfc_cvt_q(-(1 << 20), -20) == -QMAX
    assert L.smfc_sign_q(5, 1 << 30) == 1 << 30 and L.smfc_sign_q(0, 1 << 30) == 0
    assert L.smfc_sat_q(3 << 16, 1 << 16, -14) == 1 << 30
    assert L.smfc_clip_q(QMAX, 0, 0, 0, 5 << 27, 0, 0) == 5 << 27
    # guarded division: x/0 saturates by the sign of x, 0/0 = 0
    assert (L.smfc_div_q(7, 0, 16), L.smfc_div_q(-7, 0, 16), L.smfc_div_q(0, 0, 16)) == \
        (QMAX, -QMAX, 0)
    assert L.smfc_div_q(QMAX, 1, 60) == QMAX and L.smfc_div_q(-QMAX, 3, 60) == -QMAX
    assert L.smfc_sqrt_q(-5, 16, 16) == 0 and L.smfc_sqrt_q(0, 16, 16) == 0


def test_division_within_half_lsb(rt) -> None:
    worst = 0.0
    for _ in range(20000):
        fa, fb, fr = RNG.randint(0, 30), RNG.randint(0, 30), RNG.randint(0, 30)
        k = fr + fb - fa
        if not -30 <= k <= 60:
            continue
        a = RNG.randint(-QMAX, QMAX)
        b = RNG.randint(-QMAX, QMAX) >> RNG.randint(0, 30)
        if b == 0:
            continue
        exact = a / 2.0**fa / (b / 2.0**fb) * 2.0**fr
        got = rt.lib.smfc_div_q(a, b, k)
        if abs(exact) < QMAX - 1:
            worst = max(worst, abs(got - exact))
        else:
            assert got == (QMAX if exact > 0 else -QMAX)
    assert worst <= DIV_LSB + 1e-6, worst


# -- transcendental blocks ------------------------------------------------------------------------
@pytest.mark.parametrize("fa", [30, 28, 16])
def test_sin_cos_lsb(rt, fa: int) -> None:
    lim = QMAX / 2.0**fa
    xs = [i * lim / 5000.0 for i in range(-5000, 5001)] + [RNG.uniform(-lim, lim)
                                                             for _ in range(5000)]
    worst = 0.0
    for x in xs:
        r = _q(x, fa)
        v = r / 2.0**fa
        worst = max(worst, abs(rt.lib.smfc_sin_q(r, fa) - math.sin(v) * ONE30),
                    abs(rt.lib.smfc_cos_q(r, fa) - math.cos(v) * ONE30))
    assert worst <= SIN_COS_LSB, worst


def test_exp_family_lsb(rt) -> None:
    L = rt.lib
    w = max(abs(L.smfc_exp2n_q(t) - 2.0 ** (-t / 2**32) * ONE30)
            for t in [RNG.randint(0, 33 << 32) for _ in range(20000)] + [0, 1, 2**32 - 1])
    assert w <= EXP2N_LSB, w
    assert L.smfc_exp2n_q(2**64 - 1) == 0 and L.smfc_exp2n_q(0) == 1 << 30
    for fa, fr, lo, hi in ((16, 16, -30.0, 10.39), (16, 30, -25.0, 0.69), (24, 20, -10.0, 6.9),
                           (28, 28, -7.9, 1.38)):
        for _ in range(5000):
            r = _q(RNG.uniform(lo, hi), fa)
            want = math.exp(r / 2.0**fa) * 2.0**fr
            assert abs(L.smfc_exp_q(r, fa, fr) - want) <= EXP_LSB + EXP_REL * want, (fa, fr, r)
    assert L.smfc_exp_q(_q(11.0, 16), 16, 16) == QMAX  # e^11 > 32768: saturates
    assert L.smfc_exp_q(-QMAX, 16, 30) == 0
    w = max(abs(L.smfc_tanh_q(r, 24) - math.tanh(r / 2**24) * ONE30)
            for r in [_q(RNG.uniform(-20, 20), 24) for _ in range(20000)])
    assert w <= TANH_LSB, w
    for fa, fr in ((16, 16), (16, 23), (30, 30), (20, 8)):
        for _ in range(3000):
            r = RNG.randint(1, QMAX)
            assert abs(L.smfc_sqrt_q(r, fa, fr) - math.sqrt(r / 2.0**fa) * 2.0**fr) <= \
                SQRT_LSB + 1e-6


# -- membership functions ---------------------------------------------------------------------------
MFS = [sf.Trapezoid(-1.0, 0.0, 0.5, 2.0), sf.Triangle(-0.3, 0.1, 0.2), sf.LeftShoulder(-1.0, 0.5),
       sf.RightShoulder(0.2, 1.7), sf.Gaussian(0.3, 0.7), sf.Gaussian(-1.0, 2.0, scale="sigma2"),
       sf.Gaussian(0.0, 0.05), sf.Sigmoid(3.0, 0.1), sf.Sigmoid(-0.5, -2.0)]


def _qmf(rt, mf, fs_range=(-5.0, 5.0)):
    fs = sf.FuzzySystem("one", [sf.Variable("x", fs_range, {"A": mf})], [sf.Rule(("A",), 1.0)])
    q = fuzzy_system(fs.lower())
    inp = q["inputs"][0]
    m = inp["mfs"][0]
    kind = getattr(rt.lib, m["kind"])  # the enumerator's value from c_runtime/smfc_enums.h
    return rt.ffi.new("smfc_mf_q *", {"kind": kind, "p": m["p"], "sh": m["sh"]}), \
        inp["frac"]


def _mf_bound(low: dict, fx: int) -> float:
    """MF_LSB plus |max slope| 2^(29 - fx): the breakpoints lie on the input's grid."""
    c = low.coeffs
    slope = {"trap": lambda: max(abs(c[2]), abs(c[3])), "lshoulder": lambda: abs(c[1]),
             "rshoulder": lambda: abs(c[1]), "gauss": lambda: math.sqrt(2 * c[1] / math.e),
             "sigmoid": lambda: abs(c[0]) / 4}[low.kind]()
    return MF_LSB + slope * 2.0 ** (29 - fx)


@pytest.mark.parametrize("mf", MFS, ids=lambda m: f"{type(m).__name__}")
def test_mf_grades_lsb_and_tails(rt, mf) -> None:
    low = mf.lower()
    cmf, fx = _qmf(rt, mf)
    lim = QMAX / 2.0**fx
    worst = 0.0
    for x in [-5.0 + 0.001 * i for i in range(10001)] + [RNG.uniform(-lim, lim)
                                                         for _ in range(2000)]:
        r = _q(x, fx)
        want = mf_eval(low.kind, low.coeffs, r / 2.0**fx) * ONE30
        got = rt.lib.smfc_mf_eval_q(cmf, r)
        assert 0 <= got <= 1 << 30
        worst = max(worst, abs(got - want))
    assert worst <= _mf_bound(low, fx), (worst, _mf_bound(low, fx))
    # at and beyond the format: saturated inputs, far Gaussian tails give exactly 0 (float64
    # still has exp(-w) > 0 there: the grade underflows in fixed point first, as documented)
    for r in (QMAX, -QMAX, -(2**31)):
        got = rt.lib.smfc_mf_eval_q(cmf, r)
        want = mf_eval(low.kind, low.coeffs, r / 2.0**fx) * ONE30
        assert abs(got - want) <= _mf_bound(low, fx)
    if low.kind == "gauss":
        m, k = low.coeffs
        d = math.sqrt(21.6 / k)  # exp(-21.6) * 2^30 = 0.44 LSB: rounds to 0
        assert rt.lib.smfc_mf_eval_q(cmf, _q(m + d, fx)) == 0
        assert mf_eval("gauss", low.coeffs, m + d) > 0.0


# -- log2, pow and the generalized bell ------------------------------------------------------------
_POW_CDEF = cffi_build.fix_cdef(tuple(f"smfc_{n}_q" for n in (
    "exp2n", "logistic2", "recip31", "log2u", "log2", "mul_log2", "pow")))
BELL_EXPONENTS = (1.0, 2.0, 4.0, 7.3, 20.0)  # 2b


@pytest.fixture(scope="module")
def pw(build_root: Path):
    """smfc_fix + smfc_fuzzy_q with the log2/pow entry points declared."""
    names = ("smfc_runtime.h", "smfc_enums.h", "smfc_fix.h", "smfc_fix.c", "smfc_fuzzy_q.h",
             "smfc_fuzzy_q.c")
    return cffi_build.build_runtime_module("pow_q", "q16.16", names, _POW_CDEF,
                                           ["smfc_fuzzy_q.h"], build_root=build_root)


def test_log2_and_pow_lsb(pw) -> None:
    L = pw.lib
    vs = [1, 2, 3, 5, 7, 15, 16, 17, 255, 256, 257, QMAX, 2**31, 2**32 - 1]
    vs += [RNG.randint(1, 2**32 - 1) for _ in range(20000)]
    vs += [RNG.randint(1, 2 ** RNG.randint(1, 32)) for _ in range(20000)]
    w = max(abs(L.smfc_log2u_q(v) - math.log2(v) * 2.0**32) for v in vs)
    assert w <= LOG2_LSB, w  # (float64 log2 is good to 2^-52 relative: < 0.01 LSB here)
    assert L.smfc_log2u_q(1) == 0 and L.smfc_log2u_q(1 << 20) == 20 << 32
    assert L.smfc_log2_q(1 << 16, 16) == 0 and L.smfc_log2_q(3 << 20, 21) == \
        L.smfc_log2u_q(3) - (1 << 32)
    # log2(0) and of negatives: a saturating -inf; pow(0, p > 0) = 0, p = 0 gives 1
    for a in (0, -1, -QMAX, -(2**31)):
        assert L.smfc_log2_q(a, 16) == -(1 << 62)
        assert L.smfc_pow_q(a, 16, 3 << 16, 16, 16) == 0
    assert L.smfc_pow_q(0, 16, 0, 16, 30) == 1 << 30
    assert L.smfc_pow_q(0, 16, -(1 << 16), 16, 16) == QMAX
    # p log2 x never overflows: any l, any p, clamped to lim
    lim = 64 << 32
    for l_ in (2**63 - 1, -(2**63), -(1 << 62), 1 << 40, -(1 << 40)):
        for p, fp in ((2**32 - 1, 0), (2**31 - 1, 62), (1, 0), (5 << 28, 28)):
            got = L.smfc_mul_log2_q(l_, p, fp, lim)
            want = max(-lim, min(lim, l_ * p / 2.0**fp))
            assert abs(got - want) <= 1.0 + 1e-12 * abs(want), (l_, p, fp)
    worst = 0.0
    for _ in range(20000):
        fa, fr = RNG.choice((16, 20, 28, 30)), RNG.choice((16, 24, 30))
        p = RNG.choice(BELL_EXPONENTS + (0.3, 0.5, 3.5, RNG.uniform(0.05, 25.0)))
        fp = 24
        x = RNG.uniform(0.0, min(QMAX / 2.0**fa, 3.0 if p > 6 else 1e4))
        a = _q(x, fa)
        pr = _q(p, fp)
        want = (a / 2.0**fa) ** (pr / 2.0**fp) * 2.0**fr
        got = L.smfc_pow_q(a, fa, pr, fp, fr)
        if want >= QMAX:
            assert got == QMAX
            continue
        err = abs(got - want)
        worst = max(worst, err / (POW_LSB + (POW_REL + POW_REL_P * p) * want))
    assert worst <= 1.0, worst


def test_logistic_is_division_free_and_unchanged(pw) -> None:
    """smfc_logistic2_q (sigmoid, tanh, Bell) divides by a reciprocal and an exact remainder
    correction: bit for bit the correctly rounded n / (2^30 + e) of the 64-bit division."""
    L = pw.lib
    ts = [RNG.randint(-(34 << 32), 34 << 32) for _ in range(30000)]
    ts += [RNG.randint(-(1 << 33), 1 << 33) for _ in range(10000)] + [0, 1, -1, 2**63 - 1, -(2**63)]
    for t in ts:
        c = max(-(32 << 32), min(t, 32 << 32))
        e = L.smfc_exp2n_q(abs(c))
        n, d = (e << 30 if c >= 0 else 1 << 60), (1 << 30) + e
        q, r = divmod(n, d)
        assert L.smfc_logistic2_q(t) == q + (2 * r >= d), t
    for a in [2**31, 2**32 - 1] + [RNG.randint(2**31, 2**32 - 1) for _ in range(20000)]:
        assert abs(L.smfc_recip31_q(a) - 2.0**63 / a) <= 2.0**-30 * 2.0**63 / a + 1, a


def _bell_slope(ia: float, p: float) -> float:
    """max |d grade / dx| of the bell: ia max_r p r^(p-1) / (1 + r^p)^2 (p >= 1)."""
    rs = [i / 2000.0 for i in range(1, 8001)]
    return ia * max(p * r ** (p - 1) / (1 + r**p) ** 2 for r in rs)


@pytest.mark.parametrize("p2b", BELL_EXPONENTS)
@pytest.mark.parametrize("a,c", [(1.0, 0.0), (0.5, 0.3), (0.1234, -1.7), (3.0, 1.0)])
def test_bell_grades_lsb(pw, p2b: float, a: float, c: float) -> None:
    mf = sf.Bell(a, p2b / 2.0, c)
    low = mf.lower()
    fs = sf.FuzzySystem("one", [sf.Variable("x", (-5.0, 5.0), {"A": mf})], [sf.Rule(("A",), 1.0)])
    m = fuzzy_system(fs.lower())["inputs"][0]
    fx = m["frac"]
    cmf = pw.ffi.new("smfc_mf_q *", {"kind": 4, "p": m["mfs"][0]["p"], "sh": m["mfs"][0]["sh"]})
    lim = QMAX / 2.0**fx
    # centre, shoulders (r = 1: grade 1/2), near the centre, the tails, at and beyond the range
    ts = [0.0, 1e-9, 1e-6, 1e-3, 0.1, 0.5, 0.9, 0.99, 1.0, 1.01, 1.1, 2.0, 5.0, 10.0, 100.0, 1e4]
    xs = [c + s * a * t for t in ts for s in (1, -1)]
    xs += [-5.0 + i * 5e-4 for i in range(20001)] + [RNG.uniform(-lim, lim) for _ in range(3000)]
    bound = BELL_LSB + BELL_PER_2B * p2b + _bell_slope(1.0 / a, p2b) * 2.0 ** (29 - fx)
    worst = 0.0
    raws = [_q(x, fx) for x in xs] + [QMAX, -QMAX, -(2**31)]
    for r in raws:
        want = mf_eval("bell", low.coeffs, r / 2.0**fx) * ONE30
        got = pw.lib.smfc_mf_eval_q(cmf, r)
        assert 0 <= got <= 1 << 30
        worst = max(worst, abs(got - want))
    assert worst <= bound, (worst, bound)
    assert pw.lib.smfc_mf_eval_q(cmf, m["mfs"][0]["p"][0]) == 1 << 30  # the (rounded) centre
    if c == 0.0:  # centre on the grid: the arithmetic alone
        assert worst <= BELL_LSB + BELL_PER_2B * p2b, worst
        assert pw.lib.smfc_mf_eval_q(cmf, 0) == 1 << 30


def _bell_plan():
    fs = sf.FuzzySystem("b", [sf.Variable("x", (-1.0, 1.0), {"N": sf.Bell(0.4, 1.0, -0.5),
                                                       "Z": sf.Bell(0.25, 3.65, 0.0),
                                                       "P": sf.Bell(0.4, 10.0, 0.5)}),
                           sf.Variable("v", (-2.0, 2.0), {"L": sf.Bell(1.0, 0.5, -1.0),
                                                       "H": sf.Bell(1.0, 2.0, 1.0)})],
                     [sf.Rule(("N", "L"), -1.0), sf.Rule(("N", "H"), -0.5), sf.Rule(("Z", None), 0.0),
                      sf.Rule(("P", "L"), 0.5), sf.Rule(("P", "H"), 1.0)], no_fire=0.0)
    c = sf.Controller("qbell", 1e-3)
    x = c.input("x", 0.0, range=(-1.0, 1.0))
    v = c.input("v", 0.0, range=(-2.0, 2.0))
    c.output("y", c.signal("y", fs(x, v)))
    return c.lower()


def _wavg_slack(fs: T1System, u, fy: int, grade_lsb: float) -> float:
    """1 LSB (the division's rounding) plus the firing errors (each <= n_inputs grade_lsb + 1
    LSB of Q2.30) through y = sum(f c) / sum(f)."""
    f = fs.firings(u)
    span = max(fs.cons) - min(fs.cons)
    n_in = len(fs.mfs)
    return 1.0 + len(f) * (n_in * grade_lsb + 1.0) * span * 2.0 ** (fy - 30) / max(sum(f), 1e-300)


def test_bell_controller_in_fixed_point(build_root: Path, tmp_path: Path) -> None:
    """A type-1 Bell system renders in q16.16, compiles strictly and agrees with float64."""
    plan = _bell_plan()
    files = render_controller(plan, "q16.16")
    assert files["qbell.c"].count("SMFC_MF_BELL") == 5
    rep = formats(plan)
    fy = rep["fuzzy_systems"]["b"]["output"]["frac"]
    c, ref = build_controller(plan, "q16.16", build_root=build_root), ReferenceController(plan)
    fs = T1System(plan.fuzzy_systems[0])
    worst = 0.0
    pts = [(RNG.uniform(-1.0, 1.0), RNG.uniform(-2.0, 2.0)) for _ in range(3000)]
    pts += [(a, b) for a in (-1.0, -0.5, 0.0, 0.5, 1.0, 0.9) for b in (-2.0, -1.0, 0.0, 1.0, 2.0)]
    grade = BELL_LSB + BELL_PER_2B * 20.0  # the centres lie on the grid
    for p in pts:
        u = [_q(v, rep["inputs"][n]["frac"]) / 2.0 ** rep["inputs"][n]["frac"]
             for v, n in zip(p, ("x", "v"))]
        (y, ), f = c.step(u)
        (yr, ), fr = ref.step(u)
        assert f == fr == 0
        worst = max(worst, abs(y - yr) * 2.0**fy / _wavg_slack(fs, u, fy, grade))
    assert worst <= 1.0, worst
    for far in ([1e9, -1e9], [math.inf, 3.0], [-50.0, 50.0]):  # beyond the ranges: saturate
        lim = [QMAX / 2.0 ** rep["inputs"][n]["frac"] for n in ("x", "v")]
        (y, f), (y_lim, f_lim) = c.step(far), c.step([max(-m, min(v, m)) for v, m in zip(far, lim)])
        assert y == y_lim and f == f_lim | boundary_flag(far)
    compile_q16_with_gcc_and_clang(plan, tmp_path)


def _gauss_plan():
    fs = sf.FuzzySystem("g", [sf.Variable("x", (-1.0, 1.0), {"N": sf.Gaussian(-0.5, 0.1),
                                                       "P": sf.Gaussian(0.5, 0.1)})],
                     [sf.Rule(("N",), -1.0), sf.Rule(("P",), 1.0)], no_fire=0.25)
    c = sf.Controller("gtail", 1e-3)
    x = c.input("x", 0.0, range=(-1.0, 1.0))
    c.output("y", c.signal("y", fs(x)))
    return c.lower()


def test_no_fire_far_out_in_fixed_point(build_root: Path) -> None:
    """Beyond ~0.66 from both centres (sigma 0.1) every fixed-point firing rounds to 0: the
    system returns no_fire with the flag, where float64 still divides tiny firings."""
    plan = _gauss_plan()
    c, ref = build_controller(plan, "q16.16", build_root=build_root), ReferenceController(plan)
    (y, ), f = c.step([0.0])
    (yr, ), fr = ref.step([0.0])
    assert f == 0 and fr == 0 and abs(y - yr) < 1e-6
    for x in (1.2, 1.5, -1.2, 40.0, 1e9, -math.inf):
        (y, ), f = c.step([x])
        assert f == FLAG_NO_FIRE | boundary_flag([x]) and y == 0.25, x
    (yr, ), fr = ref.step([1.2])
    assert fr == 0 and yr == pytest.approx(1.0)  # float64: exp(-24.5) still fires


# -- controllers against the reference -------------------------------------------------------------
def _loop(plan, steps: int):
    ref = ReferenceController(plan)
    x, h = (0.0, 0.2), plan.sample_time
    ins, outs = [], []
    r = EX.REFERENCES

    def f(x, u):
        return x[1], 9.8 * math.sin(x[0]) + u

    for k in range(steps):
        t = k * h
        u_in = [x[0], x[1], r["theta_d"](t), r["dtheta_d"](t), r["ddtheta_d"](t)]
        y, _ = ref.step(u_in)
        ins.append(u_in)
        outs.append(y)
        k1 = f(x, y[0])
        k2 = f((x[0] + h / 2 * k1[0], x[1] + h / 2 * k1[1]), y[0])
        k3 = f((x[0] + h / 2 * k2[0], x[1] + h / 2 * k2[1]), y[0])
        k4 = f((x[0] + h * k3[0], x[1] + h * k3[1]), y[0])
        x = (x[0] + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]),
             x[1] + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]))
    return ins, outs


def _sgn(v: float) -> int:
    return (v > 0) - (v < 0)


@pytest.mark.parametrize("kind", KINDS)
def test_controller_outputs_within_stated_lsb(kind: str, build_root: Path) -> None:
    plan = PLANS[kind]
    rep = formats(plan)
    names = plan.names("outputs")
    fr = [rep["outputs"][n]["frac"] for n in names]
    ins, ref_outs = _loop(plan, 10000)
    c = build_controller(plan, "q16.16", build_root=build_root)
    c.reset()
    # the reference on the quantized inputs: what the C sees (input quantization is not the
    # blocks' error)
    qin = [[_q(v, rep["inputs"][n]["frac"]) / 2.0**rep["inputs"][n]["frac"]
            for v, n in zip(u, plan.names("inputs"))] for u in ins]
    ref = ReferenceController(plan)
    worst = dict.fromkeys(names, 0.0)
    flips = []
    s_lsb = 2.0 ** -rep["outputs"]["s"]["frac"]
    for u in qin:
        y, _ = c.step(u)
        yr, _ = ref.step(u)
        if abs(yr[1]) <= SIGN_LSB * s_lsb and _sgn(y[1]) != _sgn(yr[1]):
            flips.append(yr[1])
            continue
        for n, a, b, f in zip(names, y, yr, fr):
            worst[n] = max(worst[n], abs(a - b) * (2.0**f if n != "K" else 1.0))
    assert worst["s"] <= STEP_LSB["s"], worst
    assert worst["u"] <= STEP_LSB["u"], worst
    assert worst["K"] <= K_ABS[kind], worst
    assert len(flips) <= SIGN_STEPS, (len(flips), flips[:5])


def test_closed_loop_metrics_within_tolerance() -> None:
    """SIL in fixed point against the plant FMU: summary metrics close to the float64 run."""
    from smfc_fmi.sim.metrics import summarize
    from smfc_fmi.sim.run import sil

    tol_rel = {"iae": 0.01, "max_abs_u": 0.01}
    for kind in KINDS:
        run = EX.EXPERIMENT.run(kind)
        plan = PLANS[kind]
        traj_q, rq = sil(run, plan, "q16.16", log=lambda m: None)
        traj_f, _ = sil(run, plan, "float64", log=lambda m: None)
        mq, mf = summarize(run, traj_q), summarize(run, traj_f)
        for key, tol in tol_rel.items():
            assert abs(mq[key] - mf[key]) <= tol * abs(mf[key]), (kind, key, mq[key], mf[key])
        assert abs(mq["final_abs_error"] - mf["final_abs_error"]) <= 1e-4, (kind, mq, mf)
        assert abs(mq["reaching_time"] - mf["reaching_time"]) <= 0.005, (kind, mq, mf)
        assert rq["flag_mismatches"] == 0


# -- overflow and saturation under the sanitizers -------------------------------------------------
def _overflow_plan():
    c = sf.Controller("ovf", 1e-3)
    x = c.input("x", 0.5, range=(-1.0, 1.0))
    z = c.input("z", 1.0, range=(-2.0, 2.0))
    c.output("big", c.signal("big", x * 1e6))            # beyond Q16.16: saturates
    c.output("q", c.signal("q", x / z))                   # guarded division
    c.output("e", c.signal("e", sf.exp(x * 20.0) + sf.sqrt(z) + sf.tanh(x) + sf.cos(z)))
    return c.lower()


def test_sanitized_replay_at_and_beyond_the_ranges(tmp_path: Path) -> None:
    if shutil.which("gcc") is None:
        pytest.fail("gcc is needed for the sanitizer build")
    env = {"ASAN_OPTIONS": "detect_leaks=1:abort_on_error=1",
           "UBSAN_OPTIONS": "print_stacktrace=1:halt_on_error=1"}
    extreme = [0.0, 1.0, -1.0, 3.2, -3.2, 1e6, -1e6, 1e300, -1e300, math.inf, -math.inf, math.nan]
    for kind in KINDS:
        plan = PLANS[kind]
        rep = formats(plan)
        exe = build_executable(plan, "q16.16", tmp_path / kind, cc="gcc", sanitize=True)
        rows = [[RNG.choice(extreme) for _ in range(5)] for _ in range(400)]
        outs, flags, err = replay(exe, rows, env=env)
        assert err == ""
        assert all(math.isfinite(v) for y in outs for v in y)
        # beyond the format an input saturates: the same outputs as the input at the limit
        lim = [QMAX / 2.0 ** rep["inputs"][n]["frac"] for n in plan.names("inputs")]
        clipped = [[0.0 if math.isnan(v) else max(-m, min(v, m)) for v, m in zip(r, lim)]
                   for r in rows]
        outs2, flags2, _ = replay(exe, clipped, env=env)
        assert outs2 == outs and [f | boundary_flag(r) for f, r in zip(flags2, rows)] == flags
    plan = _bell_plan()
    exe = build_executable(plan, "q16.16", tmp_path / "bell", cc="gcc", sanitize=True)
    rows = [[RNG.choice(extreme) if RNG.random() < 0.5 else RNG.uniform(-2.5, 2.5)
             for _ in range(2)] for _ in range(400)] + [[-0.5, -1.0], [0.0, 1.0], [0.5, 0.0]]
    outs, flags, err = replay(exe, rows, env=env)
    assert err == "" and all(math.isfinite(v) for y in outs for v in y)
    plan = _overflow_plan()
    exe = build_executable(plan, "q16.16", tmp_path / "ovf", cc="gcc", sanitize=True)
    outs, flags, err = replay(exe, [[0.5, 1.0], [0.5, 0.0], [-0.5, 0.0], [0.0, 0.0],
                                    [1e9, -1e9]], env=env)
    assert err == ""
    assert outs[0][0] == pytest.approx(QMAX / 2**16) and flags[0] & FLAG_NONFINITE
    assert outs[0][1] == pytest.approx(0.5)
    assert outs[1][1] == pytest.approx(QMAX / 2.0 ** formats(plan)["outputs"]["q"]["frac"])
    assert outs[2][1] == pytest.approx(-QMAX / 2.0 ** formats(plan)["outputs"]["q"]["frac"])
    assert outs[3][1] == 0.0
    assert all(f & FLAG_NONFINITE for f in flags[:3])


# -- float32 math (bit-exact on every target: no libm) ---------------------------------------------
def _ulp(x: float) -> float:
    return float(np.spacing(np.float32(abs(x)))) if x != 0 else 1.4e-45


@pytest.mark.parametrize("fn,ref,lo,hi", [("smfc_exp_f32", math.exp, -87.0, 88.0),
                                          ("smfc_sin_f32", math.sin, -200.0, 200.0),
                                          ("smfc_cos_f32", math.cos, -200.0, 200.0),
                                          ("smfc_tanh_f32", math.tanh, -10.0, 10.0)])
def test_float32_math_ulp(rt, fn: str, ref, lo: float, hi: float) -> None:
    f = getattr(rt.lib, fn)
    rng = random.Random(fn)  # its own stream: the same points whatever ran before (xdist)
    xs = [float(np.float32(rng.uniform(lo, hi))) for _ in range(20000)]
    xs += [float(np.float32(rng.uniform(-1.0, 1.0))) for _ in range(10000)]
    worst = max(abs(f(x) - ref(x)) / _ulp(ref(x)) for x in xs if lo <= x <= hi)
    assert worst <= F32_ULP[fn], worst
    assert math.isnan(f(math.nan))


def test_float32_sqrt_is_correctly_rounded_and_specials(rt) -> None:
    L = rt.lib
    xs = np.frombuffer(np.random.default_rng(5).integers(0, 0x7F800000, 20000, dtype=np.uint32)
                       .tobytes(), dtype=np.float32)
    for x in xs:
        assert L.smfc_sqrt_f32(float(x)) == float(np.sqrt(x)), x
    assert math.isnan(L.smfc_sqrt_f32(-1.0)) and L.smfc_sqrt_f32(math.inf) == math.inf
    assert L.smfc_exp_f32(89.0) == math.inf and L.smfc_exp_f32(-104.0) == 0.0
    assert L.smfc_exp_f32(-100.0) > 0.0  # subnormal result
    assert math.isnan(L.smfc_sin_f32(math.inf)) and L.smfc_tanh_f32(30.0) == 1.0
    assert L.smfc_pow_f32(0.0, 2.0) == 0.0 and L.smfc_pow_f32(2.0, 10.0) == 1024.0
    for _ in range(5000):
        x, y = float(np.float32(RNG.uniform(0.0, 5.0))), float(np.float32(RNG.uniform(0.1, 8.0)))
        e = x**y
        if e > 1e-30:
            assert abs(L.smfc_pow_f32(x, y) - e) <= 2.0**-17 * e
