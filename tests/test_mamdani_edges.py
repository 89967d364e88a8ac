"""Mamdani outputs decided by the first and the last output sample, in C (float64 and q16.16,
both built with ASan/UBSan) against an exact oracle (fractions.Fraction) written from the
definitions: x_k = lo + k (hi - lo) / (N - 1); mu_k = aggregation over the firing rules of
implication(f, grade at x_k); centroid sum x_k mu_k / sum mu_k; bisector the first x_k whose
running sum reaches half the total; mom / som / lom the mean / first / last x_k where mu is
largest; no_fire (flag 1) when mu is 0 everywhere.

Every grade and firing below is a multiple of 2^-4, so the Q2.30 grades are exact and the
q16.16 result is the exact value rounded once: within 1/2 LSB of the system's output format.
float64 within 1 ulp (one rounding in num / den, exact sums)."""

from __future__ import annotations

import math
from fractions import Fraction

import pytest
from conftest import Q_RUNTIME_FILES, Q_RUNTIME_STRUCTS

import smfc_fmi as sf
from smfc_fmi.backends.fixed import formats
from smfc_fmi.build import cffi_build
from smfc_fmi.build.cffi_build import build_executable, replay

pytestmark = pytest.mark.c

LO, HI, N = 0, 10, 11
#: input x in [0, 1]: H = x, L = 1 - x
INPUT = {"H": sf.RightShoulder(0, 1), "L": sf.LeftShoulder(0, 1)}
#: output MFs: a ramp up to the top and one only the top sample is in (grade 1 at x_10 = 10,
#: 0 at x_9 = 9), and their mirror images at the bottom
OUTPUTS = {"ramp": sf.RightShoulder(6, 10), "top": sf.RightShoulder(9, 10),
           "down": sf.LeftShoulder(0, 4), "bottom": sf.LeftShoulder(0, 1)}
#: (rule of H, rule of L) per edge
EDGES = {"hi": ("ramp", "top"), "lo": ("down", "bottom")}
DEFUZZ = ("centroid", "bisector", "mom", "som", "lom")
COMBOS = [("min", "max"), ("prod", "max"), ("min", "sum"), ("prod", "sum"), ("prod", "probor")]
#: inputs: x = 0 fires only the edge-sample rule, x = 1 only the ramp, between them both
XS = [0.0, 1.0, 0.5, 0.75, 0.25, 0.9375, 0.0625]


def _grade(name: str, x: Fraction) -> Fraction:
    a, b = {"ramp": (6, 10), "top": (9, 10), "down": (0, 4), "bottom": (0, 1)}[name]
    up = name in ("ramp", "top")
    t = (x - a) / (b - a) if up else (b - x) / (b - a)
    return min(Fraction(1), max(Fraction(0), t))


def oracle(edge: str, defuzz: str, imp: str, agg: str, x: Fraction) -> Fraction | None:
    """The exact output; None when nothing fires (no_fire)."""
    pts = [LO + Fraction(k * (HI - LO), N - 1) for k in range(N)]
    firings = {EDGES[edge][0]: x, EDGES[edge][1]: 1 - x}
    mu = [Fraction(0)] * N
    for out, f in firings.items():
        if f == 0:
            continue
        for k, p in enumerate(pts):
            g = _grade(out, p)
            v = min(f, g) if imp == "min" else f * g
            mu[k] = max(mu[k], v) if agg == "max" else mu[k] + v if agg == "sum" else \
                mu[k] + v - mu[k] * v
    total = sum(mu)
    if total == 0:
        return None
    if defuzz == "centroid":
        return sum(p * m for p, m in zip(pts, mu)) / total
    if defuzz == "bisector":
        acc = Fraction(0)
        for p, m in zip(pts, mu):
            acc += m
            if 2 * acc >= total:
                return p
    top = max(mu)
    at = [p for p, m in zip(pts, mu) if m == top]
    return {"mom": sum(at) / len(at), "som": at[0], "lom": at[-1]}[defuzz]


def _name(edge: str, d: str, imp: str, agg: str) -> str:
    return f"{edge}_{d}_{imp}_{agg}"


def controller() -> sf.Controller:
    c = sf.Controller("mam_edges", sample_time=1e-3)
    x = c.input("x", start=0.5, range=(0, 1))
    var = sf.Variable("x", (0, 1), INPUT)
    for edge, (ramp, one) in EDGES.items():
        for d in DEFUZZ:
            for imp, agg in COMBOS:
                name = _name(edge, d, imp, agg)
                fs = sf.MamdaniSystem(name, [var], [sf.Rule(("H",), ramp), sf.Rule(("L",), one)],
                                      {k: OUTPUTS[k] for k in (ramp, one)}, output_range=(LO, HI),
                                      resolution=N, defuzz=d, implication=imp, aggregation=agg)
                c.output(name, c.signal(f"y_{name}", fs(x)))
    # fires for x > 1/2 only: below it mu is 0 everywhere (no_fire, the middle 5, flag 1)
    late = sf.MamdaniSystem("late", [sf.Variable("x", (0, 1), {"H": sf.RightShoulder(0.5, 1)})],
                            [sf.Rule(("H",), "top")], {"top": OUTPUTS["top"]},
                            output_range=(LO, HI), resolution=N, defuzz="mom")
    c.output("late", c.signal("y_late", late(x)))
    # the same as an IT2 Mamdani system (type reduction over the samples)
    late2 = sf.IT2MamdaniSystem("late2", list(late.inputs), list(late.rules), dict(late.outputs),
                                output_range=(LO, HI), resolution=N, reducer="km")
    c.output("late2", c.signal("y_late2", late2(x)))
    return c


PLAN = controller().lower()
ENV = {"ASAN_OPTIONS": "detect_leaks=1:abort_on_error=1",
       "UBSAN_OPTIONS": "print_stacktrace=1:halt_on_error=1"}


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[list, list]]:
    """Each numeric's sanitized executable replayed on XS (one build each per module)."""
    out = {}
    for numeric in ("float64", "q16.16"):
        exe = build_executable(PLAN, numeric, tmp_path_factory.mktemp(numeric.replace(".", "")),
                               cc="gcc", sanitize=True)
        outs, flags, err = replay(exe, [[x] for x in XS], env=ENV)
        assert err == ""
        out[numeric] = (outs, flags)
    return out


def test_the_oracle_cases_reach_both_edges() -> None:
    """The cases the C must get right: x = 0 fires only the rule whose output is the edge
    sample alone (every method gives the edge), and the last / first sample is the lom / som."""
    for edge, want in (("hi", HI), ("lo", LO)):
        for d in DEFUZZ:
            for imp, agg in COMBOS:
                assert oracle(edge, d, imp, agg, Fraction(0)) == want
    assert oracle("hi", "lom", "min", "max", Fraction(1)) == HI
    assert oracle("lo", "som", "min", "max", Fraction(1)) == LO
    assert oracle("hi", "centroid", "min", "max", Fraction(1, 2)) == Fraction(61, 7)


@pytest.mark.parametrize("numeric", ["float64", "q16.16"])
def test_outputs_at_the_range_edges_against_the_exact_oracle(runs, numeric: str) -> None:
    outs, flags = runs[numeric]
    names = PLAN.names("outputs")
    fmts = formats(PLAN)["fuzzy_systems"]
    worst = 0.0
    for i, x in enumerate(XS):
        late, late2 = names.index("late"), names.index("late2")
        want_late = (0, HI, HI) if x > 0.5 else (sf.FLAG_NO_FIRE, 5.0, 5.0)
        assert (flags[i], outs[i][late], outs[i][late2]) == want_late, x
        for j, name in enumerate(names):
            if j in (late, late2):
                continue
            edge, d, imp, agg = name.split("_")
            want = oracle(edge, d, imp, agg, Fraction(x))
            assert want is not None
            got = outs[i][j]
            if numeric == "float64":
                assert abs(Fraction(got) - want) <= Fraction(math.ulp(float(want))), (name, x, got)
            else:
                lsb = Fraction(1, 2 ** fmts[name]["output"]["frac"])
                err = abs(Fraction(got) - want) / lsb
                worst = max(worst, float(err))
                assert err <= Fraction(1, 2), (name, x, got, float(want), float(err))
    if numeric == "q16.16":
        assert worst > 0.0  # some centroid (61/7) is not on the grid: the bound is not vacuous


# -- the C input checks of the Q Mamdani and rule-semantics entry points -----------------------
MAM_CDEF = """
typedef enum { SMFC_SNORM_MAX, SMFC_SNORM_PROBOR, ... } smfc_snorm;
typedef enum { SMFC_IMP_MIN, SMFC_IMP_PROD, ... } smfc_implication;
typedef enum { SMFC_AGG_MAX, SMFC_AGG_SUM, SMFC_AGG_PROBOR, ... } smfc_aggregation;
typedef enum { SMFC_DEFUZZ_CENTROID, SMFC_DEFUZZ_BISECTOR, SMFC_DEFUZZ_MOM, SMFC_DEFUZZ_SOM,
               SMFC_DEFUZZ_LOM, ... } smfc_defuzz;
typedef struct { const unsigned char *is_or; const smfc_q *weights; smfc_snorm snorm; } smfc_rules_q;
typedef struct { unsigned n_inputs; const smfc_it2_input_q *inputs; unsigned n_rules;
    const signed char *antecedents; const unsigned char *consequents; smfc_tnorm tnorm;
    smfc_rules_q rules; smfc_implication implication; smfc_aggregation aggregation;
    unsigned n_samples; const smfc_q *out_lo; const smfc_q *out_hi; smfc_q lo; smfc_q dx;
    unsigned dx_sh; const smfc_q *points; smfc_defuzz defuzz; smfc_tr_method reducer; smfc_q q;
    smfc_q no_fire; unsigned agg_shift; ...; } smfc_mam_system_q;
typedef struct { smfc_q *g_lo; smfc_q *g_hi; smfc_q *f_lo; smfc_q *f_hi; smfc_q *mu_lo;
    smfc_q *mu_hi; smfc_tr_slot_q *work; } smfc_mam_work_q;
"""


@pytest.fixture(scope="module")
def mam_q():
    cdef = (cffi_build.fix_cdef(()) + Q_RUNTIME_STRUCTS + MAM_CDEF
            + cffi_build.prototypes("smfc_mam_q.h", ["smfc_mam_eval_q", "smfc_t1r_eval_q"]))
    names = (*Q_RUNTIME_FILES, "smfc_mam_q.h", "smfc_mam_shared.h", "smfc_mam_q.c")
    return cffi_build.build_runtime_module("mam_q", "q16.16", names, cdef, ["smfc_mam_q.h"],
                                           build_root=cffi_build.cache_root())


def test_q_mamdani_and_rule_systems_at_the_input_limit(mam_q) -> None:
    """SMFC_MAX_INPUTS = 4 inputs are evaluated; 5 give no_fire and flag 1 (the grade offsets
    are a 4-entry buffer: never written past). Every input: one MF, grade = x (raw Q2.30)."""
    ffi, lib = mam_q.ffi, mam_q.lib
    mf = ffi.new("smfc_mf_q[1]", [{"kind": lib.SMFC_MF_RSHOULDER, "p": [0, 1, 0, 0], "sh": [0, 0]}])
    inputs = ffi.new("smfc_t1_input_q[5]", [{"mfs": mf, "n_mfs": 1}] * 5)
    ante = ffi.new("signed char[5]", [0] * 5)
    cons = ffi.new("unsigned char[1]", [0])
    out = ffi.new("smfc_q[2]", [1 << 30, 1 << 29])  # grades 1, 1/2 at x_0 = 0, x_1 = 8
    bufs = [ffi.new("smfc_q[8]") for _ in range(6)]
    work = ffi.new("smfc_mam_work_q *", {"g_lo": bufs[0], "g_hi": bufs[1], "f_lo": bufs[2],
                                         "f_hi": bufs[3], "mu_lo": bufs[4], "mu_hi": bufs[5]})
    t1_cons = ffi.new("smfc_q[1]", [4000])
    rules = ffi.new("smfc_rules_q *", {"snorm": lib.SMFC_SNORM_MAX})
    y = ffi.new("smfc_q *")
    for n_in, ok in ((4, True), (5, False)):
        fs = ffi.new("smfc_mam_system_q *", {
            "n_inputs": n_in, "inputs": inputs, "n_rules": 1, "antecedents": ante,
            "consequents": cons, "tnorm": lib.SMFC_TNORM_MIN, "rules": rules[0],
            "implication": lib.SMFC_IMP_MIN, "aggregation": lib.SMFC_AGG_MAX, "n_samples": 2,
            "out_lo": out, "out_hi": out, "lo": 0, "dx": 8 << 4, "dx_sh": 4,
            "defuzz": lib.SMFC_DEFUZZ_CENTROID, "no_fire": 99})
        flag = lib.smfc_mam_eval_q(fs, [1 << 30] * 5, work, y)
        # centroid of mu = (1, 1/2) at (0, 8): 8 (1/2) / (3/2) = 8/3 -> 3 (raw, rounded)
        assert (flag, y[0]) == ((0, 3) if ok else (1, 99)), n_in
        t1 = ffi.new("smfc_t1_system_q *", {
            "n_inputs": n_in, "inputs": inputs, "n_rules": 1, "antecedents": ante,
            "consequents": t1_cons, "tnorm": lib.SMFC_TNORM_MIN, "no_fire": 77})
        flag = lib.smfc_t1r_eval_q(t1, rules, ffi.NULL, [1 << 29] * 5, bufs[0], bufs[2], y)
        assert (flag, y[0]) == ((0, 4000) if ok else (1, 77)), n_in
