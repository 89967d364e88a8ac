"""Every input check of the C type reducers, in both arithmetics, triggered one at a time.

smfc_tr_reduce_f / smfc_tr_wm_bounds_f / smfc_tr_check_f (c_runtime/smfc_tr.c, float64 and
float32) and smfc_tr_reduce_q / smfc_tr_wm_bounds_q (c_runtime/smfc_tr_q.c) are called
directly, not through the Python wrappers (which validate first, so the C checks would never
run): each case breaks exactly one rule of the header's contract (smfc_tr.h, smfc_tr_q.h),
with every other value valid, and the return code and the written outputs (the no_fire
values) are asserted; the same inputs with the offending value moved just inside the limit
are accepted, so a check that is removed, loosened or tightened by one fails a case.
"""

from __future__ import annotations

import math

import pytest
from test_rounding_ties import IT2, T1

from smfc_fmi.fuzzy import METHODS
from smfc_fmi.sim.sil_tr import C_METHODS, load_module

pytestmark = pytest.mark.c

OK, NO_FIRE, INVALID = 0, 1, -1
ITERATIVE = ("km", "ekm", "iasc", "eiasc", "sortfree")
NF_L, NF_R = 7.0, -8.0
#: a valid base case: three rules, one of them with a degenerate interval
BASE = ([0.0, 0.25, 1.0], [0.5, 0.25, 1.5], [0.0, 0.5, 0.25], [0.5, 0.5, 1.0])


@pytest.fixture(scope="module", params=["float64", "float32"])
def ftr(request):
    return load_module(request.param)


def _call_f(mod, m: str, arrays, n: int | None = None, q: float = 0.5, work: bool = True,
            null: int | None = None, null_out: str = ""):
    ffi, lib = mod.ffi, mod.lib
    bufs = [ffi.new("smfc_real[]", list(a) or [0.0]) for a in arrays]
    if null is not None:
        bufs[null] = ffi.NULL
    n = len(arrays[0]) if n is None else n
    w = ffi.new("smfc_tr_slot_f[]", 2 * max(n, 1)) if work else ffi.NULL
    yl = ffi.NULL if null_out == "l" else ffi.new("smfc_real *", -99.0)
    yr = ffi.NULL if null_out == "r" else ffi.new("smfc_real *", -99.0)
    rc = lib.smfc_tr_reduce_f(getattr(lib, C_METHODS[m]), *bufs, n, q, NF_L, NF_R, w, yl, yr)
    check = lib.smfc_tr_check_f(*bufs, n)
    out = (yl[0] if yl != ffi.NULL else None, yr[0] if yr != ffi.NULL else None)
    return rc, out, check


def _with(i: int, j: int, v: float):
    arrays = [list(a) for a in BASE]
    arrays[i][j] = v
    return arrays


#: (array, rule, value) breaking one rule of the contract -> just inside the limit
FLOAT_BREAKS = [
    ((0, 2, 1.5 + 2.0**-20), (0, 2, 1.5)),    # c_lo > c_hi -> c_lo == c_hi
    ((1, 0, -2.0**-20), (1, 0, 0.0)),        # c_hi < c_lo
    ((2, 0, -2.0**-20), (2, 0, 0.0)),        # a negative lower firing -> 0
    ((2, 2, 1.0 + 2.0**-20), (2, 2, 1.0)),    # f_lo > f_hi -> f_lo == f_hi
    ((3, 1, 0.5 - 2.0**-20), (3, 1, 0.5)),    # f_hi < f_lo
]


@pytest.mark.parametrize("m", METHODS)
def test_float_reducer_rejects_each_broken_rule(ftr, m: str) -> None:
    assert _call_f(ftr, m, BASE)[::2] == (OK, OK)
    for bad, good in FLOAT_BREAKS:
        assert _call_f(ftr, m, _with(*bad)) == (INVALID, (NF_L, NF_R), INVALID), (m, bad)
        assert _call_f(ftr, m, _with(*good))[::2] == (OK, OK), (m, good)
    for i in range(4):  # a non-finite value in each array, first or last rule
        for j in (0, 2):
            for v in (math.nan, math.inf, -math.inf):
                assert _call_f(ftr, m, _with(i, j, v)) == (INVALID, (NF_L, NF_R), INVALID), \
                    (m, i, j, v)
    for i in range(4):  # a NULL array
        assert _call_f(ftr, m, BASE, null=i)[:2] == (INVALID, (NF_L, NF_R)), (m, i)
    assert _call_f(ftr, m, BASE, n=0) == (INVALID, (NF_L, NF_R), INVALID)
    assert _call_f(ftr, m, BASE, null_out="l")[0] == INVALID
    rc, out, _ = _call_f(ftr, m, BASE, null_out="r")
    assert (rc, out[0]) == (INVALID, -99.0)  # nothing written when an output is missing


def test_float_check_signed_zeros_and_subnormals(ftr) -> None:
    """The check compares integer order keys of the bits (smfc_order_key_f): -0.0 equals 0.0,
    a subnormal is a value like any other, in float64 and float32."""
    tiny = 2.0**-140  # subnormal in float32, normal in float64
    for arrays, rc in (
            (([-0.0, 0.25, 1.0], [0.0, 0.25, 1.5], [-0.0, 0.5, 0.25], [0.0, 0.5, 1.0]), OK),
            (([0.0, 0.25, 1.0], [-0.0, 0.25, 1.5], [0.0, 0.5, 0.25], [-0.0, 0.5, 1.0]), OK),
            ((BASE[0], BASE[1], [0.0] * 3, [-0.0, 0.0, -0.0]), NO_FIRE),
            ((BASE[0], BASE[1], [0.0] * 3, [0.0, tiny, 0.0]), OK),
            ((BASE[0], BASE[1], [-tiny, 0.5, 0.25], BASE[3]), INVALID),
            ((BASE[0], BASE[1], [0.0, 0.5, 0.25], [-tiny, 0.5, 1.0]), INVALID),
            (([tiny, 0.25, 1.0], [0.0, 0.25, 1.5], BASE[2], BASE[3]), INVALID),
            (([-1.0, 0.25, 1.0], [-tiny, 0.25, 1.5], BASE[2], BASE[3]), OK),
            (([-tiny, 0.25, 1.0], [-1.0, 0.25, 1.5], BASE[2], BASE[3]), INVALID)):
        assert _call_f(ftr, "km", arrays)[2] == rc, arrays


@pytest.mark.parametrize("m", METHODS)
def test_float_reducer_no_fire(ftr, m: str) -> None:
    zero = ([0.0, 0.25, 1.0], [0.5, 0.25, 1.5], [0.0] * 3, [0.0] * 3)
    assert _call_f(ftr, m, zero) == (NO_FIRE, (NF_L, NF_R), NO_FIRE)
    one = ([0.0, 0.25, 1.0], [0.5, 0.25, 1.5], [0.0] * 3, [0.0, 0.0, 2.0**-30])
    rc, (yl, yr), check = _call_f(ftr, m, one)
    assert (rc, check) == (OK, OK) and 1.0 <= yl <= yr <= 1.5  # the one fired rule alone


def test_float_reducer_work_method_and_q(ftr) -> None:
    for m in METHODS:  # the iterative methods need the workspace, the closed forms do not
        assert _call_f(ftr, m, BASE, work=False)[0] == (INVALID if m in ITERATIVE else OK), m
    assert _call_f(ftr, "km", ([0.0], [1.0], [0.0], [0.0]), work=False)[0] == NO_FIRE
    lib, ffi = ftr.lib, ftr.ffi
    bufs = [ffi.new("smfc_real[]", a) for a in BASE]
    yl, yr = ffi.new("smfc_real *"), ffi.new("smfc_real *")
    for e in (lib.SMFC_TR_WM + 1, 100, 2**31):
        assert lib.smfc_tr_reduce_f(e, *bufs, 3, 0.5, NF_L, NF_R, ffi.NULL, yl, yr) == INVALID
        assert (yl[0], yr[0]) == (NF_L, NF_R)
    for q, rc in ((0.0, OK), (1.0, OK), (-2.0**-20, INVALID), (1.0 + 2.0**-20, INVALID),
                  (math.nan, INVALID), (math.inf, INVALID)):
        assert _call_f(ftr, "bmm", BASE, q=q)[0] == rc, q
        assert _call_f(ftr, "nt", BASE, q=q)[0] == OK  # q is BMM's alone


def test_float_wm_bounds_checks(ftr) -> None:
    ffi, lib = ftr.ffi, ftr.lib
    b = ffi.new("smfc_real[4]")
    bufs = [ffi.new("smfc_real[]", a) for a in BASE]
    assert lib.smfc_tr_wm_bounds_f(*bufs, 3, NF_L, NF_R, b) == OK
    assert lib.smfc_tr_wm_bounds_f(*bufs, 3, NF_L, NF_R, ffi.NULL) == INVALID
    for bad, _ in FLOAT_BREAKS:
        bb = [ffi.new("smfc_real[]", a) for a in _with(*bad)]
        assert lib.smfc_tr_wm_bounds_f(*bb, 3, NF_L, NF_R, b) == INVALID
        assert list(b) == [NF_L, NF_L, NF_R, NF_R]
    zero = [ffi.new("smfc_real[]", a) for a in (BASE[0], BASE[1], [0.0] * 3, [0.0] * 3)]
    assert lib.smfc_tr_wm_bounds_f(*zero, 3, 1.0, 2.0, b) == NO_FIRE
    assert list(b) == [1.0, 1.0, 2.0, 2.0]


# -- fixed point -----------------------------------------------------------------------------
ONE = 1 << 30
QNF_L, QNF_R = 70, -80
QBASE = ([0, 1 << 20, 3 << 20], [1 << 19, 1 << 20, 4 << 20], [0, ONE >> 1, ONE >> 2],
         [ONE >> 1, ONE >> 1, ONE])


def _call_q(qrt, m: str, arrays, n: int | None = None, q: int = 1 << 29, work: bool = True,
            null: int | None = None, null_out: str = ""):
    ffi, lib = qrt.ffi, qrt.lib
    bufs = [ffi.new("smfc_q[]", list(a) or [0]) for a in arrays]
    if null is not None:
        bufs[null] = ffi.NULL
    n = len(arrays[0]) if n is None else n
    w = ffi.new("smfc_tr_slot_q[]", max(n, 1)) if work else ffi.NULL
    yl = ffi.NULL if null_out == "l" else ffi.new("smfc_q *", -99)
    yr = ffi.NULL if null_out == "r" else ffi.new("smfc_q *", -99)
    rc = lib.smfc_tr_reduce_q(getattr(lib, C_METHODS[m]), *bufs, n, q, QNF_L, QNF_R, w, yl, yr)
    return rc, (yl[0] if yl != ffi.NULL else None, yr[0] if yr != ffi.NULL else None)


def _qwith(i: int, j: int, v: int, base=QBASE):
    arrays = [list(a) for a in base]
    arrays[i][j] = v
    return arrays


QBREAKS = [
    ((0, 2, (4 << 20) + 1), (0, 2, 4 << 20)),  # c_lo > c_hi
    ((1, 1, (1 << 20) - 1), (1, 1, 1 << 20)),  # c_hi < c_lo
    ((2, 0, -1), (2, 0, 0)),                    # a negative firing
    ((2, 2, ONE + 1), (2, 2, ONE)),             # f_lo > f_hi (f_hi = 2^30: the largest)
    ((3, 1, (ONE >> 1) - 1), (3, 1, ONE >> 1)),  # f_hi < f_lo
    ((3, 2, ONE + 1), (3, 2, ONE)),             # a firing above 1.0
]


@pytest.mark.parametrize("m", METHODS)
def test_fixed_reducer_rejects_each_broken_rule(qrt, m: str) -> None:
    assert _call_q(qrt, m, QBASE)[0] == OK
    for bad, good in QBREAKS:
        assert _call_q(qrt, m, _qwith(*bad)) == (INVALID, (QNF_L, QNF_R)), (m, bad)
        assert _call_q(qrt, m, _qwith(*good))[0] == OK, (m, good)
    for i in range(4):
        assert _call_q(qrt, m, QBASE, null=i) == (INVALID, (QNF_L, QNF_R)), (m, i)
    assert _call_q(qrt, m, QBASE, n=0) == (INVALID, (QNF_L, QNF_R))
    assert _call_q(qrt, m, QBASE, null_out="l")[0] == INVALID
    assert _call_q(qrt, m, QBASE, null_out="r") == (INVALID, (-99, None))
    zero = (QBASE[0], QBASE[1], [0, 0, 0], [0, 0, 0])
    assert _call_q(qrt, m, zero) == (NO_FIRE, (QNF_L, QNF_R))
    rc, (yl, yr) = _call_q(qrt, m, (QBASE[0], QBASE[1], [0, 0, 0], [0, 0, 1]))
    mid = m in ("nt", "bmm")  # the consequent midpoint
    assert (rc, yl, yr) == ((OK, 7 << 19, 7 << 19) if mid else (OK, 3 << 20, 4 << 20)), m


@pytest.mark.parametrize("m", METHODS)
def test_fixed_reducer_sum_bound_at_its_boundary(qrt, m: str) -> None:
    """max|c| n < 2^31 (every sum exact): at 2^31 - 2 accepted, at 2^31 rejected, whichever
    end (c_lo's minimum or c_hi's maximum) carries the magnitude; n <= 4096."""
    f = ([ONE, ONE], [ONE, ONE])
    for cl, ch, rc in (([0, 0], [ONE - 1, ONE - 1], OK), ([0, 0], [0, ONE], INVALID),
                       ([1 - ONE, 0], [0, 0], OK), ([-ONE, 0], [0, 0], INVALID),
                       ([-ONE, 0], [ONE - 1, 0], INVALID), ([-(ONE - 1), 0], [ONE - 1, 0], OK)):
        got = _call_q(qrt, m, (cl, ch, *f))
        assert got[0] == rc, (m, cl, ch)
        if rc == INVALID:
            assert got[1] == (QNF_L, QNF_R)
    big = 2**31 - 1
    assert _call_q(qrt, m, ([big], [big], [ONE], [ONE])) == (OK, (big, big))  # n = 1
    assert _call_q(qrt, m, ([-big], [big], [ONE], [ONE]))[0] == OK
    for n, rc in ((4096, OK), (4097, INVALID)):
        arrays = ([0] * n, [1] * n, [0] * n, [ONE] * n)
        assert _call_q(qrt, m, arrays)[0] == rc, (m, n)


def test_fixed_reducer_work_method_and_q(qrt) -> None:
    for m in METHODS:
        assert _call_q(qrt, m, QBASE, work=False)[0] == (INVALID if m in ITERATIVE else OK), m
    ffi, lib = qrt.ffi, qrt.lib
    bufs = [ffi.new("smfc_q[]", a) for a in QBASE]
    yl, yr = ffi.new("smfc_q *"), ffi.new("smfc_q *")
    for e in (lib.SMFC_TR_WM + 1, 100, 2**31):
        assert lib.smfc_tr_reduce_q(e, *bufs, 3, 1 << 29, QNF_L, QNF_R, ffi.NULL, yl, yr) == INVALID
        assert (yl[0], yr[0]) == (QNF_L, QNF_R)
    for q, rc in ((0, OK), (ONE, OK), (-1, INVALID), (ONE + 1, INVALID)):
        assert _call_q(qrt, "bmm", QBASE, q=q)[0] == rc, q
        assert _call_q(qrt, "nt", QBASE, q=q)[0] == OK


def test_fixed_wm_bounds_checks(qrt) -> None:
    ffi, lib = qrt.ffi, qrt.lib
    b = ffi.new("smfc_q[4]")
    bufs = [ffi.new("smfc_q[]", a) for a in QBASE]
    assert lib.smfc_tr_wm_bounds_q(*bufs, 3, QNF_L, QNF_R, b) == OK
    assert lib.smfc_tr_wm_bounds_q(*bufs, 3, QNF_L, QNF_R, ffi.NULL) == INVALID
    for bad, _ in QBREAKS:
        bb = [ffi.new("smfc_q[]", a) for a in _qwith(*bad)]
        assert lib.smfc_tr_wm_bounds_q(*bb, 3, QNF_L, QNF_R, b) == INVALID
        assert list(b) == [QNF_L, QNF_L, QNF_R, QNF_R]
    zero = [ffi.new("smfc_q[]", a) for a in (QBASE[0], QBASE[1], [0] * 3, [0] * 3)]
    assert lib.smfc_tr_wm_bounds_q(*zero, 3, 1, 2, b) == NO_FIRE
    assert list(b) == [1, 1, 2, 2]


# -- the fixed-point reducers at ties (the float ones cannot tie: their division is IEEE) ----
def test_fixed_reducers_at_ties_every_method(qrt) -> None:
    """A one-LSB interval rule and a crisp rule, equal firings: y_l and y_r are x.5 LSB; the
    exact methods (and nt, first_order) round them away from zero, for both signs."""
    for sign in (1, -1):
        cl, ch = [sign * 1, 0], [sign * 1, 0]
        for m in METHODS:
            assert _call_q(qrt, m, (cl, ch, [ONE, ONE], [ONE, ONE])) == (OK, (sign, sign)), m
        # y_l = (3 + 0) / 2 = 1.5 -> 2 and y_r = (5 + 0) / 2 = 2.5 -> 3 (negated: -2, -3)
        lo, hi = sorted([sign * 3, sign * 5])
        for m in ITERATIVE + ("first_order",):
            want = (2, 3) if sign > 0 else (-3, -2)
            assert _call_q(qrt, m, ([lo, 0], [hi, 0], [ONE, ONE], [ONE, ONE])) == (OK, want), m
        assert _call_q(qrt, "nt", ([lo, 0], [hi, 0], [ONE, ONE], [ONE, ONE])) == \
            (OK, (sign * 2, sign * 2))  # (3 + 5) / 4 = 2 exactly
        assert _call_q(qrt, "nt", ([lo, 0], [lo + 2, 0], [ONE, ONE], [ONE, ONE]))[1][0] == \
            (2 if sign > 0 else -2)  # (lo + lo + 2) / 4 = +-1.5 or -2.5+1


# -- the fixed-point systems' own limits (SMFC_MAX_INPUTS = 4, SMFC_MAX_MFS_PER_INPUT = 16) -----
def test_fixed_systems_at_their_table_limits(qrt) -> None:
    """4 inputs and 16 MFs per input are evaluated; 5 inputs or 17 MFs give no_fire and the
    flag (never a read past the grade buffers); every firing 0 gives no_fire."""
    one = [(0, 1, 0)]  # grade = x (raw), clipped to [0, 2^30]
    for n_in, ok in ((4, True), (5, False)):
        sys_ = T1(qrt, [one] * n_in, [[0] * n_in, [-1] * n_in], [1000, 0])
        want = (0, 500) if ok else (1, 12345)  # firings 2^30 and 2^30: the mean
        assert sys_.wavg([ONE] * n_in) == want, n_in
        assert sys_.tsk_eval([ONE] * n_in)[:2] == want, n_in
        it = IT2(qrt, [one] * n_in, [[0] * n_in, [-1] * n_in], [1000, 0], [1000, 0])
        assert it.eval([ONE] * n_in)[:2] == ((0, 500) if ok else (1, 99)), n_in
    for n_mf, ok in ((16, True), (17, False)):
        mfs = [[(0, 1, 0)] * (n_mf - 1) + [(0, 1, 1)]]  # the last MF: grade x / 2
        sys_ = T1(qrt, mfs, [[n_mf - 1], [-1]], [3000, 0])
        want = (0, 1000) if ok else (1, 12345)  # firings 2^29 and 2^30
        assert sys_.wavg([ONE]) == want, n_mf
        assert sys_.tsk_eval([ONE])[:2] == want, n_mf
    dead = T1(qrt, [one], [[0], [0]], [1000, 0])
    assert dead.wavg([0]) == (1, 12345) and dead.tsk_eval([-5])[:2] == (1, 12345)
    assert IT2(qrt, [one], [[0]], [1000], [1000]).eval([0]) == (1, 99, 99, 99)
