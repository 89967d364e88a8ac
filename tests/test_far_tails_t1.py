"""Far Gaussian tails of TYPE-1 systems in fixed point (issue 9 part 4; IT2: test_far_tails.py).

Inputs inside their declared ranges but far from every MF centre: every Q2.30 firing of a
product (or minimum) t-norm used to round to 0 (no_fire, flag 1, while float64 still fired)
or to a few LSB (y off by up to the consequents' span). The firings are now recomputed with a
shared exponent when they sum to less than 1/2 and scaled by the largest
(c_runtime/smfc_fuzzy_q.c): the weighted average (zero-order), the first-order TSK average and
the normalised firings h_i are scale-invariant. Checked at the edges of every declared range
(and the points between the centres) on a constructed worst case (3 x 3 Gaussians,
sigma = 0.12 on [-1, 1]), for every type-1 output of smfc_t1_eval_q: zero-order, first order,
normalised firings; product and minimum t-norms (measured: at most 1.5 LSB of every output).

Bound (LSB of the output format), as test_fixed_point.py's _wavg_slack with the scaled
firings: 1 + n (FIRING_LSB + depth TAIL_REL 2^30) span 2^(fy - 30) / (sum f / max f), depth the
deepest tail z^2 = -log2 f of a firing (the Gaussian's coefficient has 30 significant bits).
Not covered here (they keep their Q2.30 firings): rule bases with weights, NOT or OR
(smfc_t1r_eval_q), which return no_fire with the flag where every firing rounds to 0 (tested
below for a weighted rule base: never a silent wrong value there), and Mamdani systems, which
return it where every aggregated grade is at most 2^-16 (tested below).
"""

from __future__ import annotations

import itertools
import math

import pytest

import smfc_fmi as sf
from smfc_fmi.backends.fixed import formats, q_raw
from smfc_fmi.build.cffi_build import build_controller
from smfc_fmi.elements import indices
from smfc_fmi.reference import ReferenceController
from smfc_fmi.reference.fuzzy import T1System

pytestmark = pytest.mark.c

FIRING_LSB = 4.0
TAIL_REL = math.log(2.0) * 2.0**-28
EDGES = (-1.0, -0.95, -0.9, -0.8, -0.75, -0.3, -0.25, 0.0, 0.25, 0.3, 0.75, 0.8, 0.9, 0.95, 1.0)
CENTRES = (-0.5, 0.0, 0.5)
TABLE = [[-1.0, -0.5, 0.0], [-0.5, 0.0, 0.5], [0.0, 0.5, 1.0]]


def _var(name: str) -> sf.Variable:
    return sf.Variable(name, (-1.0, 1.0), {lab: sf.Gaussian(c, 0.12, scale="sigma2")
                                           for lab, c in zip("NZP", CENTRES)})


def _system(tnorm: str, order: int) -> sf.FuzzySystem:
    rules = [sf.Rule((a, b), TABLE[i][j] if order == 0 else sf.Linear(TABLE[i][j], 0.5, -0.25))
             for (i, a), (j, b) in itertools.product(enumerate("NZP"), enumerate("NZP"))]
    return sf.FuzzySystem(f"t1_{tnorm}_{order}", [_var("a"), _var("b")], rules, tnorm=tnorm,
                          no_fire=0.125)


def _plan() -> sf.Plan:
    c = sf.Controller("tails_t1", 0.01)
    a, b = c.input("a", range=(-1.0, 1.0)), c.input("b", range=(-1.0, 1.0))
    for tnorm in ("prod", "min"):
        for order in (0, 1):
            fs = _system(tnorm, order)
            c.output(f"y_{tnorm}_{order}", c.signal(f"y_{tnorm}_{order}", fs(a, b)))
            if order == 0:  # the normalised firings of the same system
                c.output(f"h_{tnorm}", c.signal(f"h_{tnorm}", fs.firings(a, b)))
    return c.lower()


PLAN = _plan()


@pytest.fixture(scope="module")
def built(tmp_path_factory: pytest.TempPathFactory):
    return build_controller(PLAN, "q16.16", build_root=tmp_path_factory.mktemp("tails_t1"))


def _inputs(x: tuple[float, float]) -> list[float]:
    rep = formats(PLAN)
    return [q_raw(v, rep["inputs"][k]["frac"]) / 2.0 ** rep["inputs"][k]["frac"]
            for v, k in zip(x, PLAN.names("inputs"))]


def test_edges_of_the_ranges_every_type1_output(built) -> None:
    rep = formats(PLAN)
    systems = {fs.name: T1System(fs) for fs in PLAN.fuzzy_systems}
    names = PLAN.names("outputs")
    worst: dict[str, float] = {}
    deepest = 0.0
    for x in itertools.product(EDGES, EDGES):
        u = _inputs(x)
        (y, f), (yr, fr) = built.step(u), ref_step(u)
        assert f == fr == 0, (x, f, fr)  # fires wherever float64 fires: no no_fire
        for name, p, q in zip(names, y, yr):
            kind, tnorm, *order = indices(name)[0].split("_")
            fs = systems[f"t1_{tnorm}_{order[0] if order else 0}"]
            fy = rep["outputs"][name]["frac"]
            fir = fs.firings(u)
            depth = max(-math.log2(v) for v in fir if v > 0.0)
            deepest = max(deepest, depth)
            span = 1.0 if kind == "h" else 4.0  # |y_r| <= 2 on [-1, 1]^2
            slack = 1.0 + len(fir) * (FIRING_LSB + depth * TAIL_REL * 2.0**30) * span \
                * 2.0 ** (fy - 30) * max(fir) / sum(fir)
            worst[kind + tnorm] = max(worst.get(kind + tnorm, 0.0), abs(p - q) * 2.0**fy / slack)
    assert max(worst.values()) <= 1.0, worst  # measured: see the report in the docstring
    assert deepest > 40.0  # the deepest firing is far below 2^-31: the tails were reached


_REF = ReferenceController(PLAN)


def ref_step(u: list[float]):
    return _REF.step(u)


def test_the_old_failures_are_gone(built) -> None:
    """At the corner (1, 1) every Q2.30 firing was 0 (no_fire for every system); at (-1, 0.3)
    the largest was a few LSB. Now within a few LSB of float64."""
    fs = T1System(PLAN.fuzzy_systems[0])
    assert max(fs.firings([1.0, 1.0])) < 2.0**-31 and max(fs.firings([-1.0, 0.3])) < 2.0**-25
    rep = formats(PLAN)
    for x in ([1.0, 1.0], [-1.0, 0.3], [-1.0, -1.0]):
        u = _inputs(x)
        (y, f), (yr, fr) = built.step(u), ref_step(u)
        assert f == fr == 0, x
        for name, p, q in zip(PLAN.names("outputs"), y, yr):
            assert abs(p - q) * 2.0 ** rep["outputs"][name]["frac"] <= 64.0, (x, name, p, q)


def test_weighted_rules_flag_no_fire_in_the_tails(tmp_path) -> None:
    """The rule-semantics path (weights, NOT, OR: smfc_t1r_eval_q) keeps its Q2.30 firings: at
    the corner (1, 1), where every one is below 2^-31, it returns no_fire with the flag (the
    float64 reference fires): flagged, never a silent wrong value."""
    c = sf.Controller("tails_rules", 0.01)
    a, b = c.input("a", range=(-1.0, 1.0)), c.input("b", range=(-1.0, 1.0))
    rules = [sf.Rule((x, y), TABLE[i][j], weight=0.5)
             for (i, x), (j, y) in itertools.product(enumerate("NZP"), enumerate("NZP"))]
    w = sf.FuzzySystem("w", [_var("a"), _var("b")], rules, no_fire=0.125)
    c.output("y", c.signal("y", w(a, b)))
    plan = c.lower()
    ctl = build_controller(plan, "q16.16", build_root=tmp_path)
    assert 0.0 < max(T1System(plan.fuzzy_systems[0]).firings([1.0, 1.0])) < 2.0**-31
    (y, ), f = ctl.step([1.0, 1.0])
    assert f == 1 and y == 0.125
    (yr, ), fr = ReferenceController(plan).step([1.0, 1.0])
    assert fr == 0 and yr == pytest.approx(1.0)


MAM_OUT = {"NB": sf.Triangle(-2, -1, 0), "Z": sf.Triangle(-1, 0, 1), "PB": sf.Triangle(0, 1, 2)}
MAM_TABLE = [["PB", "PB", "Z"], ["PB", "Z", "NB"], ["Z", "NB", "NB"]]


@pytest.mark.parametrize("implication", ["min", "prod"])
def test_mamdani_far_tails_are_flagged_or_bounded(implication: str) -> None:
    """Mamdani systems keep their Q2.30 grades (no shared exponent): at the edges of the
    declared ranges a q16.16 step either returns no_fire with flag 1 (every aggregated grade
    at most 2^-16, MAM_FIRE_MIN of c_runtime/smfc_mam_q.c, where float64 still fires) or is
    within 2^11 LSB of Q2.29, 3.8e-6 (measured 4 with min, 1,447 with prod); never a silent wrong value
    (before MAM_FIRE_MIN, prod gave y = 0 for 0.021 at (-1, 0.3), min 5,592 LSB: every grade
    a few LSB deep)."""
    rules = [sf.Rule((a, b), MAM_TABLE[i][j])
             for (i, a), (j, b) in itertools.product(enumerate("NZP"), enumerate("NZP"))]
    m = sf.MamdaniSystem(f"m_{implication}", [_var("a"), _var("b")], rules, MAM_OUT,
                         output_range=(-2, 2), implication=implication, tnorm=implication,
                         no_fire=0.25)
    c = sf.Controller(f"mam_tails_{implication}", 0.01)
    a, b = c.input("a", range=(-1.0, 1.0)), c.input("b", range=(-1.0, 1.0))
    c.output("y", c.signal("y", m(a, b)))
    plan = c.lower()
    q, ref = build_controller(plan, "q16.16"), ReferenceController(plan)
    fy = formats(plan)["outputs"]["y"]["frac"]
    assert fy == 29
    worst, flagged = 0.0, 0
    for x, y in itertools.product(EDGES, EDGES):
        (yq,), f = q.step([x, y])
        (yr,), fr = ref.step([x, y])
        assert fr == 0  # float64 fires everywhere on the grid
        if f & 1:
            assert yq == 0.25
            flagged += 1
            continue
        worst = max(worst, abs(yq - yr) * 2.0**fy)
    assert worst <= 2.0**11, worst
    assert flagged > 0
