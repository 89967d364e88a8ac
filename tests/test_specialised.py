"""Fuzzy systems specialised at generation (issue 12 part 1): the consequent order of the
sorting reducers is decided by the generator, and the step then equals the step that sorts,
bit for bit, in every numeric -- ties included (equal consequents, and consequents that only
become equal once rounded to float32 or Q16.16)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from conftest import ROOT, load_example

import smfc_fmi as sf
from smfc_fmi import catalog
from smfc_fmi.backends import base, fixed, floating
from smfc_fmi.build.cffi_build import build_controller
from smfc_fmi.codegen import render
from smfc_fmi.codegen.render import render_controller

EX = load_example(ROOT / "examples" / "it2_pendulum.py")
TABLE = [["A", "B", "C"], ["D", "E", "F"], ["G", "H", "A"]]
#: intervals with ties in c_lo and in c_hi, -0.0 against 0.0, and the c_lo of rules D, E in
#: the opposite order in float64 and equal (so in rule order) in float32
CONS = {"A": (-1.0, -0.5), "B": (-0.5, -0.5), "C": (-1.0, 0.0), "D": (0.1 + 1e-9, 0.3),
        "E": (0.1, 0.3 + 1e-7), "F": (0.3, 1.0), "G": (-0.0, 0.5), "H": (0.0, 0.3)}
SORTING = sorted(catalog.SORTING_REDUCERS)
NUMERICS = ("float64", "float32", "q16.16")


def _plan(name: str) -> sf.plan.Plan:
    c = sf.Controller(name, 0.01)
    a, b = c.input("a", range=(-1.0, 1.0)), c.input("b", range=(-1.0, 1.0))
    for m in SORTING:
        fs = sf.IT2FuzzySystem(f"fz_{m}", [EX.it2_variable("s_n", 3), EX.it2_variable("ds_n", 3)],
                               sf.grid_rules(TABLE), CONS, reducer=m)
        c.output(f"y_{m}", c.signal(f"y_{m}", fs(a, b)))
    return c.lower()


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    """Per numeric: the controller with the generated orders and the same one sorting."""
    root = tmp_path_factory.mktemp("spec")
    out = {}
    for numeric in NUMERICS:
        given = build_controller(_plan("spec_given"), numeric, build_root=root)
        with pytest.MonkeyPatch.context() as mp:
            for mod in (floating, fixed):
                mp.setattr(mod, "consequent_order", lambda *a, **k: None)
            sorting = build_controller(_plan("spec_sorting"), numeric, build_root=root)
        out[numeric] = (given, sorting)
    return out


def test_the_order_is_generated_only_for_sorting_reducers():
    plan = _plan("spec_text")
    text = render_controller(plan, "float64")["spec_text.c"]
    for m in SORTING:  # the float step computes the firings itself, then reduces in the order
        assert f"smfc_it2_reduce_f(&spec_text_fz_{m}_sys, spec_text_fz_{m}_order, f_lo" in text
    assert "smfc_it2_reduce_ordered_q(&spec_text_fz_km_sys, spec_text_fz_km_order, fz_in, top, &w" in \
        render_controller(plan, "q16.16")["spec_text.c"]
    for fs in plan.fuzzy_systems:
        order = base.consequent_order(fs, fs.c_lo, fs.c_hi)
        assert order is not None
        ids = [int(v[:-1]) for ln in order for v in ln.split(", ")]
        n = fs.n_rules
        assert sorted(ids[:n]) == list(range(n)) == sorted(ids[n:])
        assert [fs.c_lo[r] for r in ids[:n]] == sorted(fs.c_lo)
    it2 = EX.switching_system("sortfree")
    c = sf.Controller("spec_sf", 0.01)
    c.output("y", c.signal("y", it2(c.input("a"), c.input("b"))))
    fs = c.lower().fuzzy_systems[0]
    assert base.consequent_order(fs, fs.c_lo, fs.c_hi) is None
    # rules 3 and 4 (D, E): E first in float64, a tie in float32 (so D first)
    tables = {n: render_controller(plan, n)["spec_text.c"] for n in ("float64", "float32")}
    heads = {n: t.split("spec_text_fz_eiasc_order[2 * 9] = {")[1].split("\n")[1].strip()
             for n, t in tables.items()}
    assert heads == {"float64": "0u, 2u, 8u, 1u, 6u, 7u, 4u, 3u, 5u,",
                     "float32": "0u, 2u, 8u, 1u, 6u, 7u, 3u, 4u, 5u,"}

@pytest.mark.parametrize("numeric", NUMERICS)
def test_generated_order_equals_the_sort_bit_for_bit(pair, numeric):
    given, sorting = pair[numeric]
    grid = np.linspace(-1.2, 1.2, 37)
    rows = np.array(list(itertools.product(grid, grid)) + [[0.5, 0.5], [-1.0, 1.0]])
    y1, f1 = given.step_batch(rows)
    y2, f2 = sorting.step_batch(rows)
    assert np.array_equal(f1, f2)
    assert np.array_equal(y1.view(np.uint64), y2.view(np.uint64))
    assert np.ptp(y1, axis=0).min() > 0.5  # the outputs move over the grid


def _straight_plan(name: str = "spec_ref") -> sf.plan.Plan:
    """Type-1 and IT2 systems on the straight-line float path: min and prod t-norms, a rule
    with an "any" term, every type-1 kind, a type-1 MF inside an IT2 system, firings asked."""
    mfs = {"L": sf.LeftShoulder(-1.0, 0.0), "T": sf.Triangle(-0.5, 0.0, 0.5),
           "Z": sf.Trapezoid(-0.2, 0.0, 0.2, 0.6), "R": sf.RightShoulder(0.0, 1.0),
           "G": sf.Gaussian(0.3, 0.4), "B": sf.Bell(0.5, 2.0, -0.2), "S": sf.Sigmoid(6.0, 0.1)}
    x, y = sf.Variable("x", (-1.0, 1.0), mfs), sf.Variable("y", (-1.0, 1.0), mfs)
    labels = list(mfs)
    rules = [sf.Rule((p, q), 0.1 * i - 0.3) for i, (p, q) in
             enumerate(zip(labels, labels[2:] + labels[:2]))] + [sf.Rule(("G", None), 0.9)]
    c = sf.Controller(name, 0.01)
    a, b = c.input("a", range=(-1.0, 1.0)), c.input("b", range=(-1.0, 1.0))
    for tn in ("prod", "min"):
        fs = sf.FuzzySystem(f"t1_{tn}", [x, y], rules, tnorm=tn)
        c.output(f"t1_{tn}", c.signal(f"t1_{tn}", fs(a, b)))
        c.output(f"h_{tn}", c.signal(f"h_{tn}", fs.firing(7, a, b)))
        it2x = EX.it2_variable("s_n", 3)
        it2 = sf.IT2FuzzySystem(f"it2_{tn}", [it2x, sf.Variable("t", (-1.0, 1.0), {
            "N": sf.Triangle(-2.0, -1.0, 1.0), "P": sf.Gaussian(0.5, 0.5)})],
            [sf.Rule(("N", "N"), (-1.0, -0.5)), sf.Rule(("Z", None), (0.0, 0.2)),
             sf.Rule(("P", "P"), (0.5, 1.0)), sf.Rule(("N", "P"), -0.2)], tnorm=tn,
            reducer="eiasc" if tn == "min" else "sortfree")
        c.output(f"it2_{tn}", c.signal(f"it2_{tn}", it2(a, b)))
    return c.lower()


def test_straight_line_steps_equal_the_reference_bit_for_bit(tmp_path):
    plan = _straight_plan()
    text = render_controller(plan, "float64")["spec_ref.c"]
    assert "smfc_t1_eval_f" not in text and "smfc_it2_eval_f" not in text
    assert "smfc_tnorm_min_f(smfc_tnorm_min_f(1.0, g0_" in text
    ref = sf.reference.ReferenceController(plan)
    cc = build_controller(plan, "float64", build_root=tmp_path)
    grid = np.linspace(-1.3, 1.3, 27)
    odd = [[np.nan, 0.2], [0.3, np.nan], [np.inf, 0.1], [-np.inf, -np.inf]]  # the no_fire path
    rows = np.array(list(itertools.product(grid, grid)) + odd)
    y, flags = cc.step_batch(rows)
    for row, yc, fc in zip(rows, y, flags):
        yr, fr = ref.step(list(row))
        assert ([float(v).hex() for v in yc], int(fc)) == ([float(v).hex() for v in yr], fr), row
    assert np.ptp(y, axis=0).min() > 0.05


def test_consequent_order_only_for_consequents_the_step_need_not_check() -> None:
    """The ordered reducers check only the firings, so the orders are emitted only for
    consequents that pass the reducers' check (finite, c_lo <= c_hi, max|c| n < bound), and
    sortfree takes them only where it is told (fixed point: catalog.FIXED_EXACT_REDUCERS)."""
    fs = _plan("spec_valid").fuzzy_systems[0]
    lo, hi, n = list(fs.c_lo), list(fs.c_hi), fs.n_rules
    assert base.consequent_order(fs, lo, hi) is not None
    assert base.consequent_order(fs, lo, hi, n * 1.0) is None  # max|c| = 1
    assert base.consequent_order(fs, lo, hi, n * 1.0 + 1e-9) is not None
    assert base.consequent_order(fs, [hi[0] + 0.5, *lo[1:]], hi) is None  # c_lo > c_hi
    assert base.consequent_order(fs, [float("nan"), *lo[1:]], hi) is None
    c = sf.Controller("spec_sfq", 0.01)
    c.output("y", c.signal("y", EX.switching_system("sortfree")(c.input("a"), c.input("b"))))
    sfree = c.lower().fuzzy_systems[0]
    assert base.consequent_order(sfree, sfree.c_lo, sfree.c_hi) is None
    assert base.consequent_order(sfree, sfree.c_lo, sfree.c_hi,
                                 reducers=catalog.FIXED_EXACT_REDUCERS) is not None
    assert "smfc_it2_reduce_ordered_q(&spec_sfq_fz_sys, spec_sfq_fz_order, fz_in, top, &w" in \
        render_controller(c.lower(), "q16.16")["spec_sfq.c"]
    # float32 runs sortfree on the orders too (the ordered EIASC), float64 does not
    assert "smfc_it2_reduce_f(&spec_sfq_fz_sys, spec_sfq_fz_order, f_lo" in \
        render_controller(c.lower(), "float32")["spec_sfq.c"]
    assert "smfc_it2_reduce_f(&spec_sfq_fz_sys, NULL, f_lo" in \
        render_controller(c.lower(), "float64")["spec_sfq.c"]


def test_fixed_straight_line_equals_the_engine_bit_for_bit(tmp_path):
    """Q16.16 IT2 grades and firings generated straight-line (smfc_fire_prod_q / _min_q, the
    per-kind fixed MFs, a type-1 MF in an IT2 system, an "any" term), then smfc_it2_reduce_q:
    the raw outputs and flags of the engine smfc_it2(o)_eval_q, far tails included (inputs
    far outside the universe take the shared-exponent firings)."""
    given = build_controller(_straight_plan("spec_fx"), "q16.16", build_root=tmp_path)
    text = render_controller(_straight_plan("spec_fx"), "q16.16")["spec_fx.c"]
    assert "smfc_it2_eval_q" not in text and "smfc_it2o_eval_q" not in text
    assert "smfc_fire_min_q(g0_" in text and "smfc_fire_prod_q(g0_" in text
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(render, "straight", lambda *a: None)
        engine = build_controller(_straight_plan("spec_fx_engine"), "q16.16", build_root=tmp_path)
    grid = np.concatenate([np.linspace(-1.3, 1.3, 27), [-6.0, -3.5, 2.7, 5.0]])
    rows = np.array(list(itertools.product(grid, grid)))
    y1, f1 = given.step_batch(rows)
    y2, f2 = engine.step_batch(rows)
    assert np.array_equal(f1, f2)
    assert np.array_equal(y1, y2)
    assert np.ptp(y1, axis=0).min() > 0.05


def test_float32_sortfree_is_the_ordered_eiasc(tmp_path):
    """float32 sortfree with constant consequents runs the ordered EIASC: bit for bit the
    float32 EIASC step, and within float32 rounding of the float64 (reference) sortfree."""
    def plan(reducer: str, name: str) -> sf.plan.Plan:
        c = sf.Controller(name, 0.01)
        fs = EX.switching_system(reducer)
        c.output("y", c.signal("y", fs(c.input("a", range=(-1.0, 1.0)),
                                       c.input("b", range=(-1.0, 1.0)))))
        return c.lower()

    sfree = build_controller(plan("sortfree", "spec_sf32"), "float32", build_root=tmp_path)
    eiasc = build_controller(plan("eiasc", "spec_ei32"), "float32", build_root=tmp_path)
    ref = build_controller(plan("sortfree", "spec_sf64"), "float64", build_root=tmp_path)
    grid = np.linspace(-1.1, 1.1, 45)
    rows = np.array(list(itertools.product(grid, grid)))
    y1, f1 = sfree.step_batch(rows)
    y2, f2 = eiasc.step_batch(rows)
    y3, _ = ref.step_batch(rows)
    assert np.array_equal(f1, f2) and np.array_equal(y1, y2)
    assert np.abs(y1 - y3).max() < 4e-7  # |y| <= 1: a few float32 ulp
    assert np.ptp(y1) > 1.0
