"""Interval type-2 systems, first-order TSK and normalised firings inside controllers:
reference and C agree, far outside the universe too (issue 3, parts 1, 2 and 6)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from conftest import ROOT, load_example

import smfc_fmi as sf
from smfc_fmi import DescriptionError
from smfc_fmi.build.cffi_build import build_controller
from smfc_fmi.fuzzy import METHODS
from smfc_fmi.plan import FLAG_NO_FIRE
from smfc_fmi.reference import ReferenceController
from smfc_fmi.reference.fuzzy import it2_mf_eval

EX = load_example(ROOT / "examples" / "it2_pendulum.py")
#: a 3x3 table in the style of Table 4.4 (rows s, columns ds; anti-symmetric)
TABLE_3 = [["PB", "PS", "NS"], ["PS", "Z", "NS"], ["PS", "NS", "NB"]]
GRID = (-50.0, -3.5, -1.2, -1.0, -0.55, -0.5, -0.3, 0.0, 0.07, 0.5, 1.0, 1.3, 3.5, 50.0)


def _bank(n: int) -> sf.Controller:
    """One stateless controller with one IT2 system per type reducer, all on (a, b)."""
    c = sf.Controller(f"it2_bank{n}", 0.01)
    a, b = c.input("a"), c.input("b")
    table = EX.TABLE_4_4 if n == 5 else TABLE_3
    for m in METHODS:
        y = c.signal(f"y_{m}", EX.switching_system(m, table, n, name=f"fz_{m}")(a, b))
        c.output(f"y_{m}", y)
    return c


@pytest.fixture(scope="module", params=[3, 5], ids=["3x3", "5x5"])
def bank(request, tmp_path_factory):
    plan = _bank(request.param).lower()
    root = tmp_path_factory.mktemp("cache")
    return plan, {n: build_controller(plan, n, build_root=root) for n in ("float64", "float32")}


def test_reference_and_c_agree_on_the_whole_grid(bank):
    """float64 C equals the reference to 1e-12 everywhere. float32 agrees to 1e-5 inside the
    universe [-1, 1]^2; outside it, firings reach float32's subnormal range (the Gaussians of
    6.203 with sigma = 0.3 fall to 1e-41 at 2.9 from their mean), the weights lose precision
    and the output may differ by up to a consequent spacing, while staying a weighted average
    of the consequents in [-1, 1]. Controllers saturate their inputs to the universe (as
    examples/it2_pendulum.py does)."""
    plan, c = bank
    ref = ReferenceController(plan)
    worst_inside = 0.0
    for a in GRID:
        for b in GRID:
            y_ref, f_ref = ref.step([a, b])
            y64, f64 = c["float64"].step([a, b])
            assert f64 == f_ref, (a, b)
            for m, yr, yc in zip(METHODS, y_ref, y64):
                assert yc == pytest.approx(yr, rel=1e-12, abs=1e-15), (m, a, b)
            y32, f32 = c["float32"].step([a, b])
            if f32 != f_ref:  # float32 firings underflow before float64's: it says so
                assert f32 & FLAG_NO_FIRE and all(v == 0.0 for v in y32), (a, b)
            elif abs(a) <= 1.0 and abs(b) <= 1.0:
                worst_inside = max(worst_inside, *(abs(p - q) for p, q in zip(y32, y_ref)))
            else:
                assert all(-1.0 <= v <= 1.0 for v in y32), (a, b)
    assert worst_inside < 1e-5  # outputs lie in [-1, 1]: an absolute bound is a relative one


def test_far_outside_the_universe(bank):
    """At 50 every grade underflows in both numerics: no_fire (0) and the flag; at 3.5 the
    products of two ~1e-28 upper grades underflow in float32 only."""
    plan, c = bank
    ref = ReferenceController(plan)
    for point in ([50.0, 50.0], [-50.0, 0.0]):
        for impl in (ref, c["float64"], c["float32"]):
            y, f = impl.step(point)
            assert f & FLAG_NO_FIRE and all(v == 0.0 for v in y)
    y_ref, f_ref = ref.step([3.5, 3.5])
    assert f_ref == 0 and all(v < 0 for v in y_ref)  # float64 still fires: rule (PB, PB) -> NB
    assert c["float32"].step([3.5, 3.5])[1] & FLAG_NO_FIRE


def test_table_4_4_polarity(bank):
    """Row s = PB is negative: the switching term pushes s back towards 0 when it is added."""
    plan, c = bank
    y, _ = c["float64"].step([1.0, 0.0])
    assert all(v < -0.1 for v in y)
    y2, _ = c["float64"].step([-1.0, 0.0])
    assert all(v > 0.1 for v in y2)


def test_normalised_firings_and_interval_ends():
    """u_n = q sum(theta h_lo) + (1 - q) sum(theta h_hi) (6.204) from exposed firings."""
    fs = EX.switching_system("km", TABLE_3, 3, name="fel")
    c = sf.Controller("fel", 0.015)
    e, de = c.input("e"), c.input("de")
    hl = [c.signal(f"hl{i}", fs.firing_lo(i, e, de)) for i in range(9)]
    hh = [c.signal(f"hh{i}", fs.firing_hi(i, e, de)) for i in range(9)]
    theta = [0.1 * (i - 4) for i in range(9)]
    un = sum((0.3 * t * h for t, h in zip(theta, hl)), start=0.0)
    un = un + sum((0.7 * t * h for t, h in zip(theta, hh)), start=0.0)
    c.output("u_n", c.signal("un", un))
    c.output("y_l", c.signal("yl", fs.interval_left(e, de)))
    c.output("y_r", c.signal("yr", fs.interval_right(e, de)))
    c.output("sum_hl", c.signal("shl", sum(hl[1:], start=hl[0])))
    plan = c.lower()
    assert sum(1 for s in plan.steps if s.kind == "fuzzy") == 1  # one evaluation
    ref = ReferenceController(plan)
    cc = build_controller(plan, "float64")
    for x in ([0.2, -0.1], [0.0, 0.0], [0.9, 0.4], [-2.0, 1.5]):
        (u_n, y_l, y_r, shl), _ = ref.step(x)
        assert y_l <= y_r and shl == pytest.approx(1.0, rel=1e-15)
        assert cc.step(x)[0] == pytest.approx((u_n, y_l, y_r, shl), rel=1e-12, abs=1e-15)


def test_first_order_tsk_and_type1_firings():
    x = sf.Variable("x", (-1, 1), {"N": sf.Triangle(-2, -1, 1), "P": sf.Triangle(-1, 1, 2)})
    fs = sf.FuzzySystem("tsk", [x], [sf.Rule(("N",), sf.Linear(1.0, -2.0)), sf.Rule(("P",), "flat")],
                     {"flat": 0.5})
    c = sf.Controller("tsk1", 0.01)
    a = c.input("a")
    c.output("y", c.signal("y", fs(a)))
    c.output("h0", c.signal("h0", fs.firing(0, a)))
    plan = c.lower()
    assert plan.fuzzy_systems[0].order == 1
    ref = ReferenceController(plan)
    cc = build_controller(plan, "float64")
    for v in (-1.0, -0.5, 0.0, 0.25, 1.0):
        f_n, f_p = (1 - v) / 2, (1 + v) / 2
        y_exact = (f_n * (1.0 - 2.0 * v) + f_p * 0.5) / (f_n + f_p)
        (y, h0), _ = ref.step([v])
        assert y == pytest.approx(y_exact, rel=1e-14) and h0 == pytest.approx(f_n, rel=1e-14)
        assert cc.step([v])[0] == pytest.approx((y, h0), rel=1e-12)


@pytest.mark.parametrize("mf, x, lo, hi", [
    (sf.IT2GaussianMean(-0.1, 0.1, 0.5), 0.0, math.exp(-0.01 / 0.5), 1.0),
    (sf.IT2GaussianMean(-0.1, 0.1, 0.5), 1.1, math.exp(-1.44 / 0.5), math.exp(-1.0 / 0.5)),
    (sf.IT2GaussianSigma(0.0, 0.5, 1.0), 1.0, math.exp(-2.0), math.exp(-0.5)),
    (sf.IT2TriangleWidth(0.0, 0.5, 1.0), 0.25, 0.5, 0.75),
    (sf.IT2TriangleCentre(-0.1, 0.1, 1.0), 0.6, 0.3, 0.5),
    (sf.IT2Elliptic(0.0, 1.0, 2.0, 0.5), 0.5, (1 - math.sqrt(0.5)) ** 2, math.sqrt(0.75)),
    (sf.Gaussian(0.0, 1.0), 1.0, math.exp(-0.5), math.exp(-0.5)),
])
def test_interval_membership_functions(mf, x, lo, hi):
    spec = mf.lower()
    got = it2_mf_eval(spec.kind, spec.coeffs, x)
    assert got == pytest.approx((lo, hi), rel=1e-14)
    assert got[0] <= got[1]


@pytest.mark.parametrize("make, field", [
    (lambda: sf.IT2GaussianMean(0.2, 0.1, 0.5), "it2_gaussian_mean.m2"),
    (lambda: sf.IT2GaussianMean(0.0, 0.1, 0.0), "it2_gaussian_mean.sigma"),
    (lambda: sf.IT2GaussianSigma(0.0, 1.0, 0.5), "it2_gaussian_sigma.sigma2"),
    (lambda: sf.IT2TriangleWidth(0.0, -1.0, 0.5), "it2_triangle_width.d1"),
    (lambda: sf.IT2Elliptic(0.0, 1.0, 0.5, 0.5), "it2_elliptic.a1"),
    (lambda: sf.IT2Elliptic(0.0, 1.0, 2.0, 1.5), "it2_elliptic.a2"),
    (lambda: EX.switching_system("kmx"), "fuzzy_system[fz].reducer"),
    (lambda: sf.IT2FuzzySystem("f", [EX.it2_variable("a", 3)], [sf.Rule(("N",), (1.0, 0.0))]),
     "fuzzy_system[f].rules[0].then"),
    (lambda: sf.IT2FuzzySystem("f", [EX.it2_variable("a", 3)], [sf.Rule(("N",), 0.0)], q=2.0),
     "fuzzy_system[f].q"),
    (lambda: sf.FuzzySystem("f", [EX.it2_variable("a", 3)], [sf.Rule(("N",), 0.0)]),
     "fuzzy_system[f].inputs[a].terms[N]"),
    (lambda: sf.FuzzySystem("f", [sf.Variable("a", (0, 1), {"A": sf.Triangle(0, 1, 2)})],
                         sf.grid_rules([["A"]])), "fuzzy_system[f].rules"),
])
def test_it2_description_errors(make, field):
    with pytest.raises(DescriptionError) as info:
        make()
    assert field in str(info.value)


def test_it2_example_plan_is_one_source(tmp_path: Path):
    """The example's 25 rules and 10 MFs reach the C tables from the plan, once."""
    from smfc_fmi.codegen.render import write_controller

    plan = EX.controller().lower()
    files = {p.name: p for p in write_controller(plan, "float64", tmp_path)}
    assert {"smfc_fzx.c", "smfc_tr.c"} <= set(files)
    text = files["it2_pendulum.c"].read_text()
    assert text.count("SMFC_MF_IT2_GMEAN") == 10 and "SMFC_TR_SORTFREE" in text
    assert "IF s_n is PB AND ds_n is PB THEN y in [-1.0, -1.0]" in text


#: one of each IT2 MF kind (the examples use only the uncertain-mean Gaussian)
EVERY_IT2_MF = [sf.IT2GaussianMean(-0.1, 0.1, 0.3), sf.IT2GaussianSigma(0.2, 0.3, 0.6),
                sf.IT2TriangleWidth(0.1, 0.5, 1.0), sf.IT2TriangleCentre(-0.2, 0.3, 0.8),
                sf.IT2Elliptic(0.0, 1.0, 2.0, 0.5)]


@pytest.mark.c
def test_every_it2_mf_kind_in_c_equals_the_reference():
    """Each IT2 MF kind as rule 0 of a system whose rule 1 has a wide Gaussian: the normalised
    lower and upper firings of rule 0 (f_A / (f_A + f_B)) and the interval ends from the float64
    C equal the reference to 1e-12 across the MF's support, where lower and upper differ."""
    c = sf.Controller("it2_kinds", 0.01)
    x = c.input("x", range=(-2.0, 2.0))
    for k, mf in enumerate(EVERY_IT2_MF):
        var = sf.Variable("x", (-2.0, 2.0), {"A": mf, "B": sf.Gaussian(0.0, 3.0)})
        fs = sf.IT2FuzzySystem(f"k{k}", [var], [sf.Rule(("A",), 0.0), sf.Rule(("B",), 1.0)])
        for name, call in (("lo", fs.firing_lo(0, x)), ("hi", fs.firing_hi(0, x)),
                           ("yl", fs.interval_left(x)), ("yr", fs.interval_right(x))):
            c.output(f"{name}{k}", c.signal(f"{name}{k}", call))
    plan = c.lower()
    ref, cc = ReferenceController(plan), build_controller(plan, "float64")
    spread = [0.0] * len(EVERY_IT2_MF)
    for i in range(81):
        v = -1.0 + 0.025 * i
        y_ref, _ = ref.step([v])
        assert cc.step([v])[0] == pytest.approx(y_ref, rel=1e-12, abs=1e-15), v
        for k in range(len(EVERY_IT2_MF)):
            spread[k] = max(spread[k], y_ref[4 * k + 1] - y_ref[4 * k])
    assert min(spread) > 0.05  # every kind's lower and upper grades differ somewhere
