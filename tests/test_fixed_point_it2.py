"""The extended fuzzy engine in fixed point (numeric "q16.16"): interval type-2 MFs, firing
intervals, the fixed-point type reducers (c_runtime/smfc_tr_q.c), the extra outputs y_l, y_r,
h_i, h_lo_i, h_hi_i and first-order TSK rows.

Tiers, as tests/test_fixed_point.py: every block against float64 on the exactly represented
input (bounds in LSB of the block's result format), the controllers against the float64
reference on quantized inputs, far tails and inputs beyond the declared ranges, a sanitized
replay, and the IT2 example's closed loop against the float64 run.
"""

from __future__ import annotations

import json
import math
import random
import re
import shutil
from pathlib import Path

import pytest
from conftest import ROOT, boundary_flag, compile_q16_with_gcc_and_clang, first_order_tie, load_example

import smfc_fmi as sf
from smfc_fmi import DescriptionError
from smfc_fmi.backends.fixed import formats, it2_system, q_raw
from smfc_fmi.build import cffi_build
from smfc_fmi.build.cc import compile_objects
from smfc_fmi.build.cffi_build import build_controller, build_executable, replay
from smfc_fmi.codegen import render_controller, write_controller
from smfc_fmi.fuzzy import METHODS, type_reduce, wm_bounds
from smfc_fmi.paths import runtime_dir
from smfc_fmi.plan import FLAG_NO_FIRE, FLAG_NONFINITE
from smfc_fmi.reference import ReferenceController
from smfc_fmi.reference.fuzzy import IT2System, it2_mf_eval

EX = load_example(ROOT / "examples" / "it2_pendulum.py")
ONE30 = 2.0**30
QMAX = 2**31 - 1
RNG = random.Random(4321)
TABLE_3 = [["PB", "PS", "NS"], ["PS", "Z", "NS"], ["PS", "NS", "NB"]]

# ---- stated bounds (LSB of the result format) ---------------------------------------------
MF_LSB = 2.0  # Q2.30 grades, + |slope| 2^(29 - fx) (breakpoints on the input grid)
#: reducers on the same integer firings and consequents vs float64 on their exact values:
#: exact methods round once (1/2 LSB); bmm mixes two rounded parts; wm's bounds use two
#: rounded ratios
TR_LSB = {"km": 0.5, "ekm": 0.5, "iasc": 0.5, "eiasc": 0.5, "sortfree": 0.5, "nt": 0.5,
          "bmm": 1.0, "first_order": 0.5, "wm": 2.0}
#: whole IT2 systems (MFs, t-norms, reducer) vs the float64 reference on quantized inputs, in
#: LSB of the output format: 1.5 (the reducer's rounding, y = (y_l + y_r)/2) plus the firing
#: errors (<= FIRING_LSB of Q2.30 per rule) carried through y = sum(w c) / sum(w):
#: |dy| <= n FIRING_LSB 2^-30 (max c - min c) / sum(f_lo). Where the firings are large (the
#: 5x5 example's universe) that is < 1 LSB; between sparse MFs (3x3, sum(f_lo) ~ 1e-3) it
#: grows as 1/sum(f_lo). wm is excluded: its bounds jump when a firing below 2^-31 rounds to
#: 0 (x_1 / x_N are the extreme *fired* consequents), a discontinuity of the method, not an
#: error of the blocks (its block bound is above)
SYS_LSB = 1.5
FIRING_LSB = 5.0
#: normalised firings h (Q2.30): 1/2 LSB + H_LSB / sum(f) LSB (the firings' roundings,
#: renormalised by their sum); a type-1 h_i (exact triangle grades) within H_LSB
H_LSB = 4.0
#: first-order TSK output (Q-format of the system) on quantized inputs
TSK_LSB = 2.0

_CDEF = (cffi_build.fix_cdef(()) + """
typedef smfc_mf_q smfc_it2_mf_q;
typedef struct { smfc_q x; smfc_q f_lo; smfc_q f_hi; uint32_t lam; } smfc_tr_slot_q;
""" + cffi_build.prototypes("smfc_fzx_q.h", ["smfc_it2_mf_eval_q", "smfc_normalise_q"])
         + cffi_build.prototypes("smfc_tr_q.h", ["smfc_tr_reduce_q", "smfc_tr_reduce_ordered_q",
                                                        "smfc_tr_reduce_fired_q",
                                                        "smfc_tr_wm_bounds_q"]))
_FILES = ("smfc_runtime.h", "smfc_enums.h", "smfc_fix.h", "smfc_fix.c", "smfc_fuzzy_q.h",
          "smfc_fuzzy_q.c", "smfc_tr_q.h", "smfc_tr_shared.h", "smfc_tr_q.c", "smfc_fzx_q.h", "smfc_fzx_q.c")


@pytest.fixture(scope="module")
def root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("smfc_q_it2")


@pytest.fixture(scope="module")
def rt(root: Path):
    """smfc_fix + smfc_fuzzy_q + smfc_tr_q + smfc_fzx_q as one cffi module."""
    return cffi_build.build_runtime_module("fzx_q", "q16.16", _FILES, _CDEF, ["smfc_fzx_q.h"],
                                           build_root=root)


# -- interval type-2 membership functions ------------------------------------------------------
IT2_MFS = [sf.IT2GaussianMean(-0.1, 0.1, 0.3, scale="sigma2"), sf.IT2GaussianMean(0.4, 0.9, 0.5),
           sf.IT2GaussianSigma(0.2, 0.3, 0.6), sf.IT2TriangleWidth(0.1, 0.5, 1.0),
           sf.IT2TriangleCentre(-0.2, 0.3, 0.8)]


def _qit2(rt, mf):
    fs = sf.IT2FuzzySystem("one", [sf.Variable("x", (-5.0, 5.0), {"A": mf})], [sf.Rule(("A",), 1.0)])
    q = it2_system(fs.lower())
    inp = q["inputs"][0]
    m = inp["mfs"][0]
    return rt.ffi.new("smfc_mf_q *", {"kind": getattr(rt.lib, m["kind"]), "p": m["p"],
                                      "sh": m["sh"]}), \
        inp["frac"]


def _slope(low: dict) -> float:
    c = low.coeffs
    k = {"it2_gmean": lambda: c[3], "it2_gsigma": lambda: max(c[1], c[2])}.get(low.kind)
    if k is not None:
        return math.sqrt(2 * k() / math.e)
    return {"it2_twidth": lambda: max(c[1], c[2]), "it2_tcentre": lambda: c[3]}[low.kind]()


@pytest.mark.parametrize("mf", IT2_MFS, ids=lambda m: type(m).__name__)
def test_it2_grades_lsb_and_tails(rt, mf) -> None:
    low = mf.lower()
    cmf, fx = _qit2(rt, mf)
    bound = MF_LSB + _slope(low) * 2.0 ** (29 - fx)
    lo, hi = rt.ffi.new("smfc_q *"), rt.ffi.new("smfc_q *")
    lim = QMAX / 2.0**fx
    worst = 0.0
    xs = [-5.0 + 0.001 * i for i in range(10001)] + [RNG.uniform(-lim, lim) for _ in range(2000)]
    for r in [q_raw(x, fx) for x in xs] + [QMAX, -QMAX, -(2**31)]:
        rt.lib.smfc_it2_mf_eval_q(cmf, r, lo, hi)
        wl, wh = it2_mf_eval(low.kind, low.coeffs, r / 2.0**fx)
        assert 0 <= lo[0] <= hi[0] <= 1 << 30, r
        worst = max(worst, abs(lo[0] - wl * ONE30), abs(hi[0] - wh * ONE30))
    assert worst <= bound, (worst, bound)
    if low.kind == "it2_gmean":  # far tail: 0 in fixed point, > 0 in float64 (documented)
        m1, m2, _, k = low.coeffs
        x = m2 + math.sqrt(21.6 / k)
        rt.lib.smfc_it2_mf_eval_q(cmf, q_raw(x, fx), lo, hi)
        assert lo[0] == 0 and hi[0] == 0 and it2_mf_eval(low.kind, low.coeffs, x)[1] > 0


#: the elliptic MF (1 - r^a)^(1/a), r = |x - c| / d with c and d on the input's grid (the
#: reference is evaluated with those rounded coefficients): w = 1 - r^a is within ELLIP_W_LSB
#: LSB of Q2.30 (exp2n, the two log2 of r times a); the grade within ELLIP_LSB plus that error
#: of w carried through w -> w^(1/a) exactly (at most 1/a ELLIP_W_LSB for a <= 1; for a > 1
#: unbounded in LSB at the edge r -> 1, where the slope is infinite: there the grade is the
#: exact one of a w within ELLIP_W_LSB, i.e. of an r within ~2^-30 / a of the true r)
ELLIP_LSB, ELLIP_W_LSB = 2.0, 1.5
ELLIP_EXPONENTS = (0.3, 0.5, 1.0, 2.0, 3.5)


def _ellip_bound(r: float, a: float) -> float:
    if not r < 1.0:
        return ELLIP_LSB
    w = 1.0 - r**a
    d = ELLIP_W_LSB / ONE30
    g = w ** (1.0 / a)
    return ELLIP_LSB + ONE30 * max(abs(min(1.0, w + d) ** (1.0 / a) - g),
                                   abs(max(0.0, w - d) ** (1.0 / a) - g))


@pytest.mark.parametrize("a", ELLIP_EXPONENTS)
@pytest.mark.parametrize("c,d", [(0.0, 1.0), (0.25, 0.5), (-1.0, 2.0), (0.3, 0.7)])
def test_it2_elliptic_grades_lsb(rt, a: float, c: float, d: float) -> None:
    mf = sf.IT2Elliptic(c, d, max(a, 1.0), min(a, 1.0))  # a1 >= 1 (upper), a2 <= 1 (lower)
    cmf, fx = _qit2(rt, mf)
    cq, dq = cmf.p[0] / 2.0**fx, cmf.p[1] / 2.0**fx  # on the grid
    a1, a2 = mf.a1, mf.a2
    coeffs = [cq, 1.0 / dq, a1, 1.0 / a1, a2, 1.0 / a2]
    lim = QMAX / 2.0**fx
    ts = [0.0, 1e-9, 1e-6, 1e-3, 0.1, 0.5, 0.9, 0.99, 0.999, 0.9999, 1 - 1e-6, 1.0, 1.01, 2.0,
          100.0]
    xs = [cq + s * dq * t for t in ts for s in (1, -1)]
    xs += [-5.0 + i * 5e-4 for i in range(20001)] + [RNG.uniform(-lim, lim) for _ in range(2000)]
    lo, hi = rt.ffi.new("smfc_q *"), rt.ffi.new("smfc_q *")
    worst = [0.0, 0.0]
    for raw in [q_raw(x, fx) for x in xs] + [QMAX, -QMAX, -(2**31)]:
        v = raw / 2.0**fx
        want = it2_mf_eval("it2_ellip", coeffs, v)
        rt.lib.smfc_it2_mf_eval_q(cmf, raw, lo, hi)
        assert 0 <= lo[0] <= hi[0] <= 1 << 30
        r = abs(v - cq) / dq
        for i, (got, ai) in enumerate(((lo[0], a2), (hi[0], a1))):
            worst[i] = max(worst[i], abs(got - want[i] * ONE30) / _ellip_bound(r, ai))
    assert max(worst) <= 1.0, worst
    rt.lib.smfc_it2_mf_eval_q(cmf, cmf.p[0], lo, hi)  # the centre: (1 - 0)^(1/a) = 1
    assert lo[0] == hi[0] == 1 << 30
    for edge in (cmf.p[0] + cmf.p[1], cmf.p[0] - cmf.p[1], cmf.p[0] + 2 * cmf.p[1]):
        rt.lib.smfc_it2_mf_eval_q(cmf, edge, lo, hi)  # r >= 1: 0, as the reference
        assert lo[0] == hi[0] == 0


def test_bell_and_elliptic_render_in_fixed_point() -> None:
    """Bell (type-1 and inside an IT2 system) and it2_ellip are no longer refused."""
    for mf, what in ((sf.IT2Elliptic(0.0, 1.0, 2.0, 0.5), "SMFC_MF_IT2_ELLIP"),
                     (sf.Bell(0.5, 2.0, 0.0), "SMFC_MF_BELL")):
        fs = sf.IT2FuzzySystem("e", [sf.Variable("x", (-1.0, 1.0), {"A": mf})], [sf.Rule(("A",), 1.0)])
        c = sf.Controller("pw", 0.01)
        c.output("y", c.signal("y", fs(c.input("x"))))
        assert what in render_controller(c.lower(), "q16.16")["pw.c"]
    with pytest.raises(DescriptionError, match="half-width"):  # narrower than the input LSB
        fs = sf.IT2FuzzySystem("e", [sf.Variable("x", (-1.0, 1.0), {"A": sf.IT2Elliptic(0.0, 1e-12, 2.0,
                                                                               0.5)})],
                            [sf.Rule(("A",), 1.0)])
        c = sf.Controller("pw", 0.01)
        c.output("y", c.signal("y", fs(c.input("x"))))
        render_controller(c.lower(), "q16.16")


def _ellip_plan():
    """Two inputs, elliptic MFs with a in ELLIP_EXPONENTS (centres and half-widths on the grid)."""
    mfs_x = {"N": sf.IT2Elliptic(-0.5, 0.75, 3.5, 0.3), "Z": sf.IT2Elliptic(0.0, 0.5, 2.0, 0.5),
             "P": sf.IT2Elliptic(0.5, 0.75, 1.0, 1.0)}
    mfs_v = {"L": sf.IT2Elliptic(-1.0, 1.5, 2.0, 0.5), "H": sf.IT2Elliptic(1.0, 1.5, 3.5, 0.3)}
    fs = sf.IT2FuzzySystem("el", [sf.Variable("x", (-1.0, 1.0), mfs_x), sf.Variable("v", (-2.0, 2.0), mfs_v)],
                        [sf.Rule(("N", "L"), (-1.0, -0.8)), sf.Rule(("N", "H"), -0.5),
                         sf.Rule(("Z", None), (-0.1, 0.1)), sf.Rule(("P", "L"), 0.5),
                         sf.Rule(("P", "H"), (0.8, 1.0))], reducer="km", no_fire=0.0)
    c = sf.Controller("qellip", 1e-3)
    x = c.input("x", 0.0, range=(-1.0, 1.0))
    v = c.input("v", 0.0, range=(-2.0, 2.0))
    c.output("y", c.signal("y", fs(x, v)))
    return c.lower()


def test_elliptic_controller_in_fixed_point(root: Path, tmp_path: Path) -> None:
    plan = _ellip_plan()
    assert render_controller(plan, "q16.16")["qellip.c"].count("SMFC_MF_IT2_ELLIP") == 5
    rep = formats(plan)
    fy = rep["fuzzy_systems"]["el"]["output"]["frac"]
    c, ref = build_controller(plan, "q16.16", build_root=root), ReferenceController(plan)
    fs = IT2System(plan.fuzzy_systems[0])
    rng = random.Random(7)
    pts = [(rng.uniform(-1.0, 1.0), rng.uniform(-2.0, 2.0)) for _ in range(3000)]
    pts += [(a, b) for a in (-1.0, -0.5, 0.0, 0.5, 1.0) for b in (-2.0, -1.0, 0.0, 1.0, 2.0)]
    worst = 0.0
    for x in pts:
        u = _quantized(plan, rep, x)
        (y, ), f = c.step(u)
        (yr, ), fr = ref.step(u)
        if fr:  # no upper firing > 0 in float64: nor in fixed point
            assert f & FLAG_NO_FIRE and y == 0.0
            continue
        worst = max(worst, abs(y - yr) * 2.0**fy / _ellip_slack(fs, u, fy))
    assert worst <= 1.0, worst
    lim = [QMAX / 2.0 ** rep["inputs"][n]["frac"] for n in ("x", "v")]
    for far in ([1e9, -1e9], [math.inf, 3.0], [-50.0, 50.0]):
        (y, f), (y_lim, f_lim) = c.step(far), c.step([max(-m, min(v, m)) for v, m in zip(far, lim)])
        assert y == y_lim and f == f_lim | boundary_flag(far)
    compile_q16_with_gcc_and_clang(plan, tmp_path)


def test_bell_and_elliptic_cross_compile_for_cortex_m3(tmp_path: Path) -> None:
    """Both pow-based controllers build with the strict flags for the LPC1768 (-Os, Thumb-2)
    and their runtime pulls in no 64-bit division helper beyond the existing ones' (the
    grades, log2, pow and logistic divide by reciprocals)."""
    from conftest import require_tool

    from smfc_fmi.build import arm
    from smfc_fmi.build.cffi_build import controller_sources

    require_tool("arm-none-eabi-gcc")
    import test_fixed_point as t1

    for plan in (t1._bell_plan(), _ellip_plan()):
        d = tmp_path / plan.name
        write_controller(plan, "q16.16", d)
        objs = arm.compile_arm(controller_sources(plan, "q16.16", d, host=False), d / "obj",
                               [d])
        assert objs
    src = (runtime_dir() / "smfc_fix.c").read_text()
    body = src[src.index("uint32_t smfc_recip31_q"):src.index("/* sin(p * pi/2")]  # .. pow
    hot = re.sub(r"/\*.*?\*/", "", body, flags=re.S).replace("/ 2u", "")  # (a shift)
    assert "smfc_pow_q" in hot and " / " not in hot and "%" not in hot
    seen = set()
    for f in ("smfc_fuzzy_q.c", "smfc_fzx_q.c"):  # the Bell and elliptic grades
        text = (runtime_dir() / f).read_text()
        for fn in ("smfc_q smfc_bell_q(", "static smfc_q ellip("):
            if fn in text:
                seen.add(fn)
                part = text[text.index(fn):]
                part = re.sub(r"/\*.*?\*/", "", part[:part.index("\n}\n")], flags=re.S)
                assert " / " not in part and "%" not in part, fn
    assert len(seen) == 2, seen


def _ellip_slack(fs: IT2System, u, fy: int) -> float:
    """SYS_LSB plus each rule's firing error (the sum of its grade bounds, + 1 LSB) through the
    reducer, as _firing_slack with the per-point elliptic bounds."""
    worst = 1.0
    for ante in fs.rules:
        e = 1.0
        for j, idx in enumerate(ante):
            if idx >= 0:
                kind, p = fs.mfs[j][idx]
                r = abs(u[j] - p[0]) * p[1]
                e += max(_ellip_bound(r, p[2]), _ellip_bound(r, p[4]))
        worst = max(worst, e)
    lo = sum(fs.firings(u)[0])
    span = max(fs.c_hi) - min(fs.c_lo)
    return SYS_LSB + len(fs.c_lo) * worst * span * 2.0 ** (fy - 30) / max(lo, 1e-300)


# -- type reducers ------------------------------------------------------------------------------
def _case(n: int, frac: int, rng: random.Random, tiny: bool = False):
    cmax = min(2.0, (QMAX / n - 1) / 2.0**frac)
    cl = [q_raw(rng.uniform(-cmax, cmax) * 0.9, frac) for _ in range(n)]
    ch = [min(c + q_raw(rng.uniform(0, 0.3) * cmax, frac), q_raw(cmax, frac)) for c in cl]
    fh = [rng.choice([0, rng.randint(0, 1 << 30), rng.randint(0, 40) if tiny else 1 << 30])
          for _ in range(n)]
    fl = [rng.randint(0, f) if rng.random() < 0.8 else f for f in fh]
    if not any(fh):
        fh[0] = fl[0] = 1 << 29
    return cl, ch, fl, fh


def _reduce(rt, m: str, cl, ch, fl, fh, q: int = 1 << 29, nf: int = 7):
    n = len(cl)
    work = rt.ffi.new("smfc_tr_slot_q[]", max(n, 1))
    yl, yr = rt.ffi.new("smfc_q *"), rt.ffi.new("smfc_q *")
    method = getattr(rt.lib, f"SMFC_TR_{m.upper()}")  # the enumerator's value from smfc_enums.h
    rc = rt.lib.smfc_tr_reduce_q(method, cl, ch, fl, fh, n, q, nf, -nf, work, yl, yr)
    return rc, yl[0], yr[0]


def test_reducers_lsb_vs_float64_and_exact_methods_agree(rt) -> None:
    """On the same integer inputs, each fixed-point reducer is within its bound of float64's
    on their exact values, and the five exact methods give the same raw y_l, y_r."""
    worst = dict.fromkeys(METHODS, 0.0)
    rng = random.Random(7)
    for trial in range(600):
        n = rng.choice([1, 2, 3, 5, 9, 25, 40])
        frac = rng.choice([26, 24, 20, 16])
        cl, ch, fl, fh = _case(n, frac, rng, tiny=trial % 3 == 0)
        dl, dh = [c / 2.0**frac for c in cl], [c / 2.0**frac for c in ch]
        fld, fhd = [f / ONE30 for f in fl], [f / ONE30 for f in fh]
        exact = set()
        for m in METHODS:
            rc, yl, yr = _reduce(rt, m, cl, ch, fl, fh)
            assert rc == 0, (m, n)
            want = type_reduce(m, dl, dh, fld, fhd, **({"q": 0.5} if m == "bmm" else {}))
            err = max(abs(yl - want[0] * 2.0**frac), abs(yr - want[1] * 2.0**frac))
            worst[m] = max(worst[m], err)
            if m in ("km", "ekm", "iasc", "eiasc", "sortfree"):
                exact.add((yl, yr))
        assert len(exact) == 1, (trial, exact)
    for m in METHODS:
        assert worst[m] <= TR_LSB[m] + 1e-3, (m, worst[m])


def test_ordered_reduction_is_the_sorted_one_bit_for_bit(rt) -> None:
    """With the orders given (consequent_order's, as the generator emits them), every exact
    method -- sortfree too, which then runs the ordered EIASC -- returns the raw y_l, y_r of
    its sorted run, and the firings are still checked (no_fire and invalid)."""
    rng = random.Random(5)
    work = rt.ffi.new("smfc_tr_slot_q[]", 40)
    yl, yr = rt.ffi.new("smfc_q *"), rt.ffi.new("smfc_q *")
    for trial in range(300):
        n = rng.choice([1, 2, 5, 25, 40])
        cl, ch, fl, fh = _case(n, 20, rng, tiny=trial % 3 == 0)
        order = sorted(range(n), key=lambda r: (cl[r], r)) + sorted(range(n), key=lambda r: (-ch[r], r))
        o = rt.ffi.new("unsigned short[]", order)
        for m in ("km", "ekm", "iasc", "eiasc", "sortfree"):
            method = getattr(rt.lib, f"SMFC_TR_{m.upper()}")
            rc = rt.lib.smfc_tr_reduce_ordered_q(method, cl, ch, fl, fh, n, o, 0, 7, -7, work, yl, yr)
            want = _reduce(rt, m, cl, ch, fl, fh)
            assert (rc, yl[0], yr[0]) == want, (trial, m)
            if want[0] == 0:  # valid firings, one fired: the unchecked path is the same
                rc = rt.lib.smfc_tr_reduce_fired_q(method, cl, ch, fl, fh, n, o, 0, 7, -7, work,
                                                   yl, yr)
                assert (rc, yl[0], yr[0]) == want, (trial, m)
    o = rt.ffi.new("unsigned short[]", [0, 1, 1, 0])
    for fl, fh, want in (([0, 0], [0, 0], 1), ([2, 1], [1, 1], -1), ([-1, 1], [1, 1], -1),
                         ([1, 1], [(1 << 30) + 1, 1], -1)):
        rc = rt.lib.smfc_tr_reduce_ordered_q(rt.lib.SMFC_TR_SORTFREE, [1, 2], [1, 2], fl, fh, 2, o,
                                             0, 7, -7, work, yl, yr)
        assert (rc, yl[0], yr[0]) == (want, 7, -7), (fl, fh)
    # the unchecked path refuses what it cannot take: a method without orders, no order, and
    # (through the checked path) no rules or no workspace
    fl, fh = [1, 1], [1, 2]
    for m, oo, n, w in ((rt.lib.SMFC_TR_NT, o, 2, work), (rt.lib.SMFC_TR_EIASC, rt.ffi.NULL, 2, work),
                        (rt.lib.SMFC_TR_EIASC, o, 0, work), (rt.lib.SMFC_TR_EIASC, o, 2, rt.ffi.NULL)):
        yl[0], yr[0] = 1, 1
        rc = rt.lib.smfc_tr_reduce_fired_q(m, [1, 2], [1, 2], fl, fh, n, oo, 0, 7, -7, w, yl, yr)
        assert (rc, yl[0], yr[0]) == (-1, 7, -7), (m, n)
    assert rt.lib.smfc_tr_reduce_fired_q(rt.lib.SMFC_TR_SORTFREE, [1, 2], [1, 2], fl, fh, 2, o, 0,
                                         7, -7, work, yl, yr) == 0


def test_wm_bounds_lsb(rt) -> None:
    rng = random.Random(11)
    b = rt.ffi.new("smfc_q[4]")
    worst = 0.0
    for _ in range(300):
        n, frac = rng.choice([2, 5, 25]), 26
        cl, ch, fl, fh = _case(n, frac, rng)
        assert rt.lib.smfc_tr_wm_bounds_q(cl, ch, fl, fh, n, 0, 0, b) == 0
        want = wm_bounds([c / 2.0**frac for c in cl], [c / 2.0**frac for c in ch],
                         [f / ONE30 for f in fl], [f / ONE30 for f in fh])
        worst = max(worst, *(abs(g - w * 2.0**frac) for g, w in zip(b, want)))
    assert worst <= 2 * TR_LSB["wm"], worst


def test_reducer_no_fire_and_invalid_inputs(rt) -> None:
    for m in METHODS:
        assert _reduce(rt, m, [1, 2], [1, 2], [0, 0], [0, 0]) == (1, 7, -7)  # no_fire
        for args in (([2, 1], [1, 1], [1, 1], [1, 1]),     # c_lo > c_hi
                     ([1, 1], [1, 1], [2, 1], [1, 1]),     # f_lo > f_hi
                     ([1, 1], [1, 1], [-1, 1], [1, 1]),    # negative firing
                     ([1, 1], [1, 1], [1, 1], [(1 << 30) + 1, 1]),  # firing > 1
                     ([1 << 30, 0], [1 << 30, 0], [1, 1], [1, 1])):  # max|c| n >= 2^31
            assert _reduce(rt, m, *args) == (-1, 7, -7), (m, args)
        assert _reduce(rt, m, [], [], [], [])[0] == -1
    assert _reduce(rt, "bmm", [1], [1], [1], [1], q=(1 << 30) + 1)[0] == -1


def test_normalised_firings(rt) -> None:
    h = rt.ffi.new("smfc_q[25]")
    for _ in range(200):
        f = [RNG.choice([0, RNG.randint(0, 1 << 30)]) for _ in range(25)]
        rt.lib.smfc_normalise_q(f, 25, h)
        tot = sum(f)
        for i in range(25):
            want = f[i] / tot * ONE30 if tot else 0.0
            assert abs(h[i] - want) <= 0.5
    rt.lib.smfc_normalise_q([0] * 25, 25, h)
    assert list(h) == [0] * 25


# -- systems in controllers -----------------------------------------------------------------------
def _bank(n: int, span: float = 1.0) -> sf.Controller:
    """One stateless controller with one IT2 system per reducer, y, y_l and y_r of each."""
    c = sf.Controller(f"qit2_bank{n}", 0.01)
    a, b = c.input("a", range=(-span, span)), c.input("b", range=(-span, span))
    for m in METHODS:
        fs = EX.switching_system(m, EX.TABLE_4_4 if n == 5 else TABLE_3, n, name=f"fz_{m}")
        c.output(f"y_{m}", c.signal(f"y_{m}", fs(a, b)))
        c.output(f"yl_{m}", c.signal(f"yl_{m}", fs.interval_left(a, b)))
        c.output(f"yr_{m}", c.signal(f"yr_{m}", fs.interval_right(a, b)))
    return c


def _quantized(plan, rep, x):
    return [q_raw(v, rep["inputs"][n]["frac"]) / 2.0 ** rep["inputs"][n]["frac"]
            for v, n in zip(x, plan.names("inputs"))]


@pytest.mark.parametrize("n", [3, 5])
def test_it2_systems_in_controllers_lsb(root: Path, n: int) -> None:
    plan = _bank(n).lower()
    rep = formats(plan)
    fy = rep["fuzzy_systems"]["fz_km"]["output"]["frac"]
    assert fy == {3: 27, 5: 26}[n]  # n max|c| 2^f < 2^31
    c, ref = build_controller(plan, "q16.16", build_root=root), ReferenceController(plan)
    names = plan.names("outputs")
    km = IT2System(plan.fuzzy_systems[0])
    worst: dict[str, float] = {}
    rng = random.Random(n)
    pts = [(rng.uniform(-1, 1), rng.uniform(-1, 1)) for _ in range(1500)]
    pts += [(a, b) for a in (-1.0, -0.5, 0.0, 0.5, 1.0) for b in (-1.0, 0.0, 1.0)]
    for x in pts:
        u = _quantized(plan, rep, x)
        y, f = c.step(u)
        yr, fr = ref.step(u)
        assert f == fr == 0, x
        slack = _firing_slack(km, u, fy)
        tie = first_order_tie(km, u)
        for name, p, q in zip(names, y, yr):
            kind, m = name.split("_", 1)
            if m != "wm" and not (m == "first_order" and tie):  # in units of the bound
                worst[kind] = max(worst.get(kind, 0.0), abs(p - q) * 2.0**fy / slack)
    assert max(worst.values()) <= 1.0, worst


def _firing_slack(fs: IT2System, u, fy: int) -> float:
    """The stated bound (LSB of the output format) of an IT2 system at u (see SYS_LSB)."""
    lo = sum(fs.firings(u)[0])
    span = max(fs.c_hi) - min(fs.c_lo)
    return SYS_LSB + len(fs.c_lo) * FIRING_LSB * span * 2.0 ** (fy - 30) / max(lo, 1e-300)


def test_far_tails_and_beyond_the_ranges(root: Path) -> None:
    """Beyond the declared range an input saturates at its format's limit (the same outputs as
    at the limit); far out every fixed-point upper firing rounds to 0 (no_fire, flag 1) where
    float64 still fires (exp(-64) at 3.5: the Q2.30 grades stop at 2^-31)."""
    plan = _bank(5, span=4.0).lower()
    rep = formats(plan)
    assert rep["inputs"]["a"]["q"] == "Q4.28"
    c, ref = build_controller(plan, "q16.16", build_root=root), ReferenceController(plan)
    lim = QMAX / 2.0 ** rep["inputs"]["a"]["frac"]
    at_lim = c.step([lim, -lim])
    for far in ([1e9, -1e9], [math.inf, -math.inf], [50.0, -50.0]):
        y, f = c.step(far)
        assert y == at_lim[0] and f == at_lim[1] | boundary_flag(far)
    assert at_lim[1] & FLAG_NO_FIRE and all(v == 0.0 for v in at_lim[0])
    (y, f), (yr, fr) = c.step([3.5, 3.5]), ref.step([3.5, 3.5])
    assert f & FLAG_NO_FIRE and all(v == 0.0 for v in y)
    assert fr == 0 and yr[0] < 0  # float64 still fires: rule (PB, PB) -> NB
    (y_nan, f_nan), (y_0, f_0) = c.step([math.nan, 0.0]), c.step([0.0, 0.0])
    assert y_nan == y_0 and f_nan == f_0 | FLAG_NONFINITE  # NaN enters as 0, flagged (boundary)


def _extras_plan():
    fs = EX.switching_system("km", TABLE_3, 3, name="fel")
    c = sf.Controller("qfel", 0.015)
    e, de = c.input("e", range=(-1.0, 1.0)), c.input("de", range=(-1.0, 1.0))
    for i in range(9):
        c.output(f"hl{i}", c.signal(f"hl{i}", fs.firing_lo(i, e, de)))
        c.output(f"hh{i}", c.signal(f"hh{i}", fs.firing_hi(i, e, de)))
    c.output("y_l", c.signal("yl", fs.interval_left(e, de)))
    c.output("y_r", c.signal("yr", fs.interval_right(e, de)))
    x = sf.Variable("x", (-1, 1), {"N": sf.Triangle(-2, -1, 1), "P": sf.Triangle(-1, 1, 2)})
    tsk = sf.FuzzySystem("tsk", [x, sf.Variable("z", (-2, 2), {"A": sf.Triangle(-3, 0, 3)})],
                      [sf.Rule(("N", "A"), sf.Linear(1.0, -2.0, 0.5)), sf.Rule(("P", "A"), "flat")],
                      {"flat": 0.5})
    c.output("tsk", c.signal("tsk", tsk(e, de * 2.0)))
    c.output("h0", c.signal("h0", tsk.firing(0, e, de * 2.0)))
    return c.lower()


def test_extra_outputs_and_first_order_tsk(root: Path) -> None:
    plan = _extras_plan()
    assert plan.fuzzy_systems[1].order == 1
    rep = formats(plan)
    c, ref = build_controller(plan, "q16.16", build_root=root), ReferenceController(plan)
    names = plan.names("outputs")
    fel = IT2System(plan.fuzzy_systems[0])
    worst: dict[str, float] = {}
    rng = random.Random(3)
    for _ in range(1500):
        u = _quantized(plan, rep, (rng.uniform(-1, 1), rng.uniform(-1, 1)))
        y, f = c.step(u)
        yr, fr = ref.step(u)
        assert f == fr == 0
        # h_i = f_i / sum(f): each firing's rounding (<= 1 LSB) is divided by sum(f)
        tot = [sum(v) for v in fel.firings(u)]
        for name, p, q in zip(names, y, yr):
            e = abs(p - q) * 2.0 ** rep["outputs"][name]["frac"]
            if name.startswith(("hl", "hh")):
                e /= 0.5 + H_LSB / tot[0 if name.startswith("hl") else 1]
            elif name in ("y_l", "y_r"):
                e /= _firing_slack(fel, u, rep["outputs"][name]["frac"])
            worst[name] = max(worst.get(name, 0.0), e)
    assert max(v for k, v in worst.items() if k.startswith(("hl", "hh"))) <= 1.0, worst
    assert worst["h0"] <= H_LSB, worst
    assert worst["y_l"] <= 1.0 and worst["y_r"] <= 1.0, worst
    assert worst["tsk"] <= TSK_LSB, worst


@pytest.mark.parametrize("cc", ["gcc", "clang"])
def test_strict_compile_it2(cc: str, tmp_path: Path) -> None:
    if shutil.which(cc) is None:
        pytest.fail(f"{cc} not found")
    for plan in (EX.controller().lower(), _extras_plan(), _ellip_plan()):
        d = tmp_path / plan.name
        write_controller(plan, "q16.16", d)
        compile_objects(sorted(d.glob("*.c")), d / "obj", include=[d], cc=cc)


def test_sanitized_replay_it2(tmp_path: Path) -> None:
    if shutil.which("gcc") is None:
        pytest.fail("gcc is needed for the sanitizer build")
    env = {"ASAN_OPTIONS": "detect_leaks=1:abort_on_error=1",
           "UBSAN_OPTIONS": "print_stacktrace=1:halt_on_error=1"}
    extreme = [0.0, 0.3, -0.7, 1.0, -1.0, 3.5, 1e6, -1e300, math.inf, -math.inf, math.nan]
    for plan in (EX.controller().lower(), _bank(3).lower(), _extras_plan(), _ellip_plan()):
        exe = build_executable(plan, "q16.16", tmp_path / plan.name, cc="gcc", sanitize=True)
        n_in = len(plan.inputs)
        rows = [[RNG.choice(extreme) if RNG.random() < 0.5 else RNG.uniform(-1.2, 1.2)
                 for _ in range(n_in)] for _ in range(300)]
        outs, flags, err = replay(exe, rows, env=env)
        assert err == "" and all(math.isfinite(v) for y in outs for v in y)


def test_it2_example_closed_loop_close_to_float64() -> None:
    """SIL in fixed point against the plant FMU: the IT2 example's metrics near float64's."""
    from smfc_fmi.sim.metrics import summarize
    from smfc_fmi.sim.run import sil

    run = EX.EXPERIMENT.runs[0]
    plan = run.controller.lower()
    traj_q, rq = sil(run, plan, "q16.16", log=lambda m: None)
    traj_f, _ = sil(run, plan, "float64", log=lambda m: None)
    mq, mf = summarize(run, traj_q), summarize(run, traj_f)
    for key, tol in (("iae", 1e-3), ("max_abs_u", 1e-3), ("chattering", 0.01)):
        assert abs(mq[key] - mf[key]) <= tol * abs(mf[key]), (key, mq[key], mf[key])
    assert abs(mq["final_abs_error"] - mf["final_abs_error"]) <= 1e-5, (mq, mf)
    assert rq["flag_mismatches"] == 0


def test_it2_example_tables_in_fixed_point() -> None:
    plan = EX.controller().lower()
    files = render_controller(plan, "q16.16")
    text = files["it2_pendulum.c"]
    assert text.count("SMFC_MF_IT2_GMEAN") == 10 and "SMFC_TR_SORTFREE" in text
    rep = json.loads(files["numeric.json"])
    assert rep["fuzzy_systems"]["fz"] == {
        "inputs": {"s_n": {"frac": 29, "q": "Q3.29"}, "ds_n": {"frac": 29, "q": "Q3.29"}},
        "output": {"frac": 26, "q": "Q6.26"}, "type": "it2", "reducer": "sortfree"}
    fs = IT2System(plan.fuzzy_systems[0])
    assert fs.reducer == "sortfree"
