"""A grade of exactly 0 in a far-tail minimum, fixed point against the float64 reference.

The far-tail paths (c_runtime/smfc_fuzzy_q.c smfc_t1_far_q, smfc_fzx_q.c) compare grades as
mantissa 2^-exponent (smfc_less_me_q). A rule whose first antecedent is deep in a Gaussian tail
(grade 2^-39: exponent >= 32) and whose second is exactly 0 (a shoulder outside its ramp:
mantissa 0, exponent 0) has firing min = 0: it must not fire. Every other rule fires only a few
LSB of Q2.30, so the far-tail recomputation runs. The reference fires the second rule alone:
y = its consequent; the q16.16 build must give it within 1 LSB, for type-1 (zero order) and
IT2 systems, with the flag 0. Built with ASan/UBSan: the far-tail grade loops read no MF
past an input's table.
"""

from __future__ import annotations

import pytest

import smfc_fmi as sf
from smfc_fmi.backends.fixed import formats
from smfc_fmi.build.cffi_build import build_executable, replay
from smfc_fmi.reference import ReferenceController

pytestmark = pytest.mark.c

#: sigma^2 = 0.018: at a = 0.7 the grade of G (centre 0) is 2^-39.3, that of H (centre 0.2)
#: 2^-20 (1024 LSB of Q2.30); at a = 0.8 2^-51 and 2^-28.9
SIGMA = 0.018 ** 0.5


def _inputs() -> list[sf.Variable]:
    return [sf.Variable("a", (-1, 1), {"G": sf.Gaussian(0.0, SIGMA, scale="sigma2"),
                                       "H": sf.Gaussian(0.2, SIGMA, scale="sigma2")}),
            sf.Variable("b", (-1, 1), {"S": sf.RightShoulder(0.5, 1.0)})]


def _plan() -> sf.Plan:
    c = sf.Controller("tail_zero", 0.01)
    a, b = c.input("a", range=(-1.0, 1.0)), c.input("b", range=(-1.0, 1.0))
    rules = [sf.Rule(("G", "S"), 1.0), sf.Rule(("H", None), -0.75)]
    t1 = sf.FuzzySystem("t1_min", _inputs(), rules, tnorm="min", no_fire=0.125)
    it2 = sf.IT2FuzzySystem("it2_min", _inputs(), [sf.Rule(r.when, (float(r.then), float(r.then)))
                                                   for r in rules],
                            tnorm="min", reducer="km", no_fire=0.125)
    c.output("y_t1", c.signal("s_t1", t1(a, b)))
    c.output("y_it2", c.signal("s_it2", it2(a, b)))
    return c.lower()


PLAN = _plan()


XS = [(0.7, 0.0), (0.8, -1.0), (0.75, 0.25)]
ENV = {"ASAN_OPTIONS": "detect_leaks=1:abort_on_error=1",
       "UBSAN_OPTIONS": "print_stacktrace=1:halt_on_error=1"}


def test_zero_grade_ends_the_minimum_in_far_tails(tmp_path) -> None:
    exe = build_executable(PLAN, "q16.16", tmp_path, cc="gcc", sanitize=True)
    outs, flags, err = replay(exe, XS, env=ENV)
    assert err == "" and flags == [0] * len(XS)
    fmts = formats(PLAN)["fuzzy_systems"]
    ref = ReferenceController(PLAN)
    for x, got in zip(XS, outs):
        want, wflags = ref.step(list(x))
        assert wflags == 0 and want == pytest.approx((-0.75, -0.75), abs=1e-15)  # rule 1: 0
        for name, g, w in zip(("t1_min", "it2_min"), got, want):
            lsb = 2.0 ** -fmts[name]["output"]["frac"]
            assert abs(g - w) <= lsb, (name, x, g, (g - w) / lsb)
