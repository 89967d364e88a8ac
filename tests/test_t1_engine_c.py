"""The float type-1 engine of c_runtime/smfc_fuzzy.c (smfc_t1_eval_f) called directly, against
the float64 reference (smfc_fmi/reference/fuzzy.py T1System). Generated steps reach it for
first-order TSK systems and for systems with run-time consequents; zero-order systems are
specialised at generation (codegen/specialise.py) and never call it, so the closed-loop
tests do not exercise it.

float64: output, no-fire flag and firings bit-identical to the reference on every point, rule
0 and the last rule each decisive somewhere, every rule silent somewhere (den == 0 exactly:
the no-fire flag and the table's no_fire value), first-order rows read for n_inputs inputs
only (a sentinel follows the inputs and the rows). float32: within 2e-6 of max|y| (measured
2.4e-7) with the same flags. The buffer limits SMFC_MAX_INPUTS / SMFC_MAX_MFS_PER_INPUT: a
system at the limit evaluates, one beyond gives the no-fire flag and no_fire."""

from __future__ import annotations

import math
import shutil
import struct
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pytest

import smfc_fmi as sf
from smfc_fmi import catalog
from smfc_fmi.backends import FLOAT_NUMERICS
from smfc_fmi.build.cffi_build import build_executable, build_runtime, replay
from smfc_fmi.codegen.render import SMFC_MAX_INPUTS, SMFC_MAX_MFS_PER_INPUT
from smfc_fmi.plan import FuzzySystem, Plan
from smfc_fmi.reference import ReferenceController
from smfc_fmi.reference.fuzzy import T1System

pytestmark = pytest.mark.c

SENTINEL = 1.0e3  # after the inputs and after the rows: a read past either changes y
# (and after the input table an entry beyond the MF limit: reading it gives the no-fire flag)
F32_REL = 2e-6
NO_FIRE = -7.25


@pytest.fixture(scope="module")
def rts(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    root = tmp_path_factory.mktemp("t1_engine")
    return {n: build_runtime(n, build_root=root) for n in FLOAT_NUMERICS}


class Table:
    """A plan FuzzySystem (or raw rows) as the C tables of smfc_fuzzy.h, kept alive here."""

    def __init__(self, rt: Any, mfs: Sequence[Sequence[tuple[str, Sequence[float]]]],
                 antecedents: Sequence[Sequence[int]], consequents: Sequence[Any], order: int,
                 tnorm: str, no_fire: float) -> None:
        ffi, lib = rt.ffi, rt.lib
        self.rt, self.n_in, self.n_rules = rt, len(mfs), len(antecedents)
        self.keep = []
        inputs = ffi.new("smfc_t1_input_f[]", len(mfs) + 1)
        inputs[len(mfs)] = {"mfs": ffi.NULL, "n_mfs": SMFC_MAX_MFS_PER_INPUT + 1}  # never read
        for j, row in enumerate(mfs):
            arr = ffi.new("smfc_mf_f[]", [
                {"kind": getattr(lib, catalog.MF_KINDS[k].enum), "p": list(p) + [0.0] * (4 - len(p))}
                for k, p in row])
            self.keep.append(arr)
            inputs[j] = {"mfs": arr, "n_mfs": len(row)}
        ante = ffi.new("signed char[]", [a for r in antecedents for a in r] or [0])
        flat = [v for c in consequents for v in c] if order else list(consequents)
        cons = ffi.new("smfc_real[]", flat + [SENTINEL])
        self.keep += [inputs, ante, cons]
        self.sys = ffi.new("smfc_t1_system_f *", {
            "n_inputs": self.n_in, "inputs": inputs, "n_rules": self.n_rules, "antecedents": ante,
            "consequents": ffi.NULL if order else cons,
            "tnorm": getattr(lib, catalog.TNORMS[tnorm].enum), "no_fire": no_fire})
        self.tsk = ffi.new("smfc_tsk_f *", {"rows": cons}) if order else ffi.NULL

    @classmethod
    def of(cls, rt: Any, fs: FuzzySystem) -> Table:
        return cls(rt, [[(m.kind, m.coeffs) for m in i.mfs] for i in fs.inputs], fs.antecedents,
                   fs.consequents, fs.order, fs.tnorm, fs.no_fire)

    def __call__(self, xs: Sequence[float]) -> tuple[float, int, list[float]]:
        ffi = self.rt.ffi
        x = ffi.new("smfc_real[]", list(xs) + [SENTINEL])
        f = ffi.new("smfc_real[]", self.n_rules + 1)
        f[self.n_rules] = SENTINEL
        y = ffi.new("smfc_real *")
        flags = self.rt.lib.smfc_t1_eval_f(self.sys, self.tsk, x, f, y)
        assert f[self.n_rules] == SENTINEL  # no firing written past n_rules
        return y[0], flags, [f[r] for r in range(self.n_rules)]


def _systems() -> Plan:
    """A controller of three systems: singletons with the product and with the minimum (rules with
    "any" antecedents) and first-order TSK rows; every support is compact but the Gaussian's."""
    e = sf.Variable("e", (-2.0, 2.0), {"N": sf.LeftShoulder(-1.0, -0.2), "Z": sf.Triangle(-0.8, 0.0, 0.8),
                                       "P": sf.Trapezoid(0.1, 0.6, 1.0, 1.5)})
    d = sf.Variable("d", (-2.0, 2.0), {"L": sf.Triangle(-1.5, -1.0, 0.0), "H": sf.RightShoulder(0.3, 1.2),
                                       "G": sf.Gaussian(0.5, 0.4)})
    rules = [sf.Rule(("N", None), 3.0), sf.Rule(("Z", "L"), -1.5), sf.Rule(("Z", "H"), 0.75),
             sf.Rule(("P", "G"), 2.5), sf.Rule((None, "H"), -4.0)]
    lin = [sf.Rule(("N", "L"), sf.Linear(0.5, 2.0, -1.0)), sf.Rule(("Z", None), sf.Linear(-1.0, 0.25, 3.0)),
           sf.Rule(("P", "H"), sf.Linear(2.0, -1.5, 0.5)), sf.Rule((None, "H"), sf.Linear(0.0, 1.0, 1.0))]
    c = sf.Controller("engine", 1e-3)
    a, b = c.input("a"), c.input("b")
    for name, tnorm, rs in (("prod", "prod", rules), ("mini", "min", rules), ("tsk", "prod", lin)):
        fs = sf.FuzzySystem(name, [e, d], rs, tnorm=tnorm, no_fire=NO_FIRE)
        c.output(name, c.signal(name, fs(a, b)))
    return c.lower()


PLAN = _systems()
SYSTEMS = {fs.name: fs for fs in PLAN.fuzzy_systems}
GRID = [-2.2 + 0.0625 * i for i in range(71)]  # hits support edges exactly (den == 0 there)
POINTS = [(x, y) for x in GRID for y in GRID] + [(math.nan, 0.0), (0.0, math.nan),
                                               (math.inf, 0.0), (-math.inf, -math.inf)]


@pytest.mark.parametrize("name", sorted(SYSTEMS))
def test_float64_engine_equals_reference_bit_for_bit(rts, name: str) -> None:
    fs = SYSTEMS[name]
    c, ref = Table.of(rts["float64"], fs), T1System(fs)
    decisive = set()
    silent = 0
    for xs in POINTS:
        y, flags, f = c(xs)
        want, nf = ref(xs)
        assert flags == (1 if nf else 0) * rts["float64"].lib.SMFC_FLAG_NO_FIRE, (xs, flags)
        assert y == want or (math.isnan(y) and math.isnan(want)), (xs, y, want)
        wf = ref.firings(xs)
        assert all(a == b or (math.isnan(a) and math.isnan(b)) for a, b in zip(f, wf)), (xs, f, wf)
        if nf:
            silent += 1
            assert y == NO_FIRE
        elif sum(v > 0 for v in wf) == 1:
            decisive.add(max(range(len(wf)), key=lambda r: wf[r]))
    # the points test what they claim: no-fire points, and points where one rule alone fires
    # (then y is that rule's output: dropping the rule or another's row changes it)
    assert silent >= 20 and {0, fs.n_rules - 1} <= decisive, (silent, decisive)


def test_no_fire_at_exactly_zero_firing(rts) -> None:
    for numeric, rt in rts.items():
        for name, fs in SYSTEMS.items():
            y, flags, f = Table.of(rt, fs)((1.75, -2.0))
            assert f == [0.0] * fs.n_rules and flags == rt.lib.SMFC_FLAG_NO_FIRE, (numeric, name)
            assert y == NO_FIRE, (numeric, name, y)
            if fs.tnorm == "min":  # a NaN grade leaves min's f (smfc_tnorm_min_f): rules fire
                continue
            y, flags, _ = Table.of(rt, fs)((math.nan, math.nan))  # NaN firings: den is NaN
            assert (y, flags) == (NO_FIRE, rt.lib.SMFC_FLAG_NO_FIRE), (numeric, name)


@pytest.mark.parametrize("name", sorted(SYSTEMS))
def test_float32_engine_within_bound(rts, name: str) -> None:
    fs = SYSTEMS[name]
    c, ref = Table.of(rts["float32"], fs), T1System(fs)
    pts = [(x + 0.013, y - 0.007) for x, y in POINTS[:-4]]  # off the support edges
    outs = [(c(xs), ref(xs)) for xs in pts]
    scale = max(abs(w) for _, (w, _) in outs)
    for xs, ((y, flags, _), (want, nf)) in zip(pts, outs):
        assert bool(flags) == nf, xs
        assert abs(y - want) <= F32_REL * scale, (xs, y, want)


def test_first_order_rows_use_every_coefficient(rts) -> None:
    """One rule, y = c0 + a1 x1 + a2 x2 exactly: each coefficient and input is read, once."""
    rt = rts["float64"]
    one = Table(rt, [[("rshoulder", (-10.0, 0.01))], [("rshoulder", (-10.0, 0.01))]], [[0, 0]],
                [[0.5, 2.0, -0.25]], 1, "prod", NO_FIRE)
    for xs in ((1.0, 2.0), (-3.0, 4.0), (0.0, 0.0)):
        y, flags, f = one(xs)
        assert flags == 0 and f[0] > 0.0
        assert y == 0.5 + 2.0 * xs[0] - 0.25 * xs[1], (xs, y)


def _wide(n_in: int, n_mfs: int) -> tuple[list, list, list]:
    """n_in inputs with n_mfs triangles each on [k, k + 2], and two rules over the last MFs."""
    mfs = [[("trap", (float(k), k + 2.0, 1.0, 1.0)) for k in range(n_mfs)] for _ in range(n_in)]
    return mfs, [[n_mfs - 1] * n_in, [n_mfs - 2] * n_in], [1.5, -2.0]


def test_buffer_limits(rts) -> None:
    for numeric, rt in rts.items():
        mfs, ante, cons = _wide(SMFC_MAX_INPUTS, SMFC_MAX_MFS_PER_INPUT)
        at = Table(rt, mfs, ante, cons, 0, "prod", NO_FIRE)
        x = [SMFC_MAX_MFS_PER_INPUT - 0.5] * SMFC_MAX_INPUTS  # grades 0.5 and 0.5: y = the mean
        y, flags, f = at(x)
        assert flags == 0 and f == [0.5**SMFC_MAX_INPUTS] * 2 and y == -0.25, (numeric, y, f)
        for n_in, n_mfs in ((SMFC_MAX_INPUTS + 1, 2), (2, SMFC_MAX_MFS_PER_INPUT + 1)):
            mfs, ante, cons = _wide(n_in, n_mfs)
            over = Table(rt, mfs, ante, cons, 0, "prod", NO_FIRE)
            y, flags, _ = over([n_mfs - 0.5] * n_in)
            assert (y, flags) == (NO_FIRE, rt.lib.SMFC_FLAG_NO_FIRE), (numeric, n_in, n_mfs)


def test_unknown_mf_kind_grades_zero(rts) -> None:
    for rt in rts.values():
        mf = rt.ffi.new("smfc_mf_f *", {"kind": 99, "p": [0.0, 1.0, 1.0, 1.0]})
        assert rt.lib.smfc_mf_eval_f(mf, 0.5) == 0.0


def test_float64_grades_have_the_reference_bits(rts) -> None:
    """Every kind through smfc_mf_eval_f, signed zeros included: at x = -0 an MF starting at
    a = 0 grades (x - a) k = -0, which the clip keeps (the reference's bits)."""
    rt = rts["float64"]
    mfs = [sf.Trapezoid(0.0, 0.5, 1.0, 2.0), sf.RightShoulder(0.0, 1.0), sf.LeftShoulder(-1.0, 0.0),
           sf.Triangle(0.0, 1.0, 2.0), sf.Gaussian(0.0, 0.5), sf.Bell(1.0, 1.5, 0.0),
           sf.Sigmoid(2.0, 0.0)]
    xs = [0.0, -0.0, 1e-300, -1e-300, 0.5, -0.5, 1.0, 2.0, -2.0, 3.0]
    for mf in mfs:
        low = mf.lower()
        cmf = rt.ffi.new("smfc_mf_f *", {"kind": getattr(rt.lib, catalog.MF_KINDS[low.kind].enum),
                                       "p": list(low.coeffs) + [0.0] * (4 - len(low.coeffs))})
        for x in xs:
            got, want = rt.lib.smfc_mf_eval_f(cmf, x), catalog.mf_grade(low.kind, low.coeffs, x)
            assert struct.pack("<d", got) == struct.pack("<d", want), (mf, x, got, want)
    assert math.copysign(1.0, catalog.mf_grade("rshoulder", (0.0, 1.0), -0.0)) == -1.0


def test_engine_step_is_clean_under_the_sanitizers(tmp_path: Path) -> None:
    """The generated step of the three systems (the first-order one through smfc_t1_eval_f,
    its MF tables static const arrays): no read past a table under ASan/UBSan, and the
    reference's outputs and flags bit for bit."""
    if shutil.which("gcc") is None:
        pytest.fail("gcc is needed for the sanitizer build")
    exe = build_executable(PLAN, "float64", tmp_path, cc="gcc", sanitize=True)
    rows = [list(p) for p in POINTS[::23]]
    outs, flags, err = replay(exe, rows, env={"ASAN_OPTIONS": "detect_leaks=1:abort_on_error=1",
                                              "UBSAN_OPTIONS": "print_stacktrace=1:halt_on_error=1"})
    assert err == ""
    ref = ReferenceController(PLAN)
    for row, y, fl in zip(rows, outs, flags):
        want, want_fl = ref.step(row)
        assert fl == want_fl and struct.pack("<3d", *y) == struct.pack("<3d", *want), (row, y, want)
