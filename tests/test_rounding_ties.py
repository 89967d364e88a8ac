"""Exact-half ties in every rounding operation of the fixed-point runtime, against an exact
oracle (fractions.Fraction).

The documented rules (c_runtime/smfc_fix.h, smfc_tr_q.h, smfc_fzx_q.h):
  * shifts to fewer fraction bits (smfc_round_shr_q and everything built on it: rescale, add,
    sub, mul, cvt, sat, min, max, clip, the MF ramps, the first-order TSK rows, the BMM mix,
    the Wu-Mendel midpoint, the IT2 output (y_l + y_r) / 2, the product t-norm) round to
    nearest, ties up: floor(v + 1/2), so -1.5 -> -1;
  * divisions (smfc_div_q, smfc_ratio_q, the weighted averages of smfc_t1_wavg_q and
    smfc_t1_tsk_q, smfc_normalise_q, every type reducer's final num / den) round to nearest,
    ties away from zero, so -1.5 -> -2;
  * results saturate symmetrically at +-(2^31 - 1).
Every input below puts the exact result exactly half an LSB between two raw values (and the
neighbours one unit away, which must not move), for positive and negative values.
"""

from __future__ import annotations

import math
import random
from fractions import Fraction

import pytest

from smfc_fmi.backends.fixed import q_raw
from smfc_fmi.fuzzy import METHODS

QMAX = 2**31 - 1
ONE = 1 << 30
#: the internal far-tail bit of the type-1 Q2.30 loops (SMFC_T1_FAR_Q, smfc_fuzzy_q.h)
FAR_BIT = 0x100
HALF = Fraction(1, 2)
EXACT_METHODS = ("km", "ekm", "iasc", "eiasc", "sortfree")

pytestmark = pytest.mark.c


def half_up(x: Fraction) -> int:
    return math.floor(x + HALF)


def half_away(x: Fraction) -> int:
    return half_up(x) if x >= 0 else -half_up(-x)


def sat(v: int) -> int:
    return max(-QMAX, min(QMAX, v))


# -- shifts: ties up --------------------------------------------------------------------------
def test_round_shr_ties_up_every_shift(qrt) -> None:
    L = qrt.lib
    assert [L.smfc_round_shr_q(v, 1) for v in (1, -1, 3, -3, 5, -5)] == [1, 0, 2, -1, 3, -2]
    assert [L.smfc_floor_shr_q(v, 1) for v in (3, -3, -1, -4)] == [1, -2, -1, -2]
    rng = random.Random(16)
    for s in range(1, 63):
        odds = [1, 3, 2 * rng.randrange(1, 2 ** max(1, 61 - s)) + 1]
        for odd in odds:
            for sign in (1, -1):
                v = sign * odd * (1 << (s - 1))
                if abs(v) >= 2**62:
                    continue
                for w in (v - 1, v, v + 1):
                    want = half_up(Fraction(w, 1 << s))
                    assert L.smfc_round_shr_q(w, s) == want, (w, s)
                    assert L.smfc_rescale_q(w, s) == sat(want), (w, s)
    assert L.smfc_round_shr_q(7, 0) == 7 and L.smfc_rescale_q(-7, 0) == -7


def test_arithmetic_ties_up(qrt) -> None:
    """add, sub, mul, cvt, sat, min, max, clip: the exact result lands on x.5 LSB."""
    L = qrt.lib
    # (a << la) + (b << lb) = 3 or -3 units of 2^-1 of the result
    assert L.smfc_add_q(1, 1, 1, 0, 1) == 2 and L.smfc_add_q(-1, 1, -1, 0, 1) == -1
    assert L.smfc_add_q(1, 0, 0, 0, 1) == 1 and L.smfc_add_q(-1, 0, 0, 0, 1) == 0
    assert L.smfc_sub_q(5, 0, 2, 0, 1) == 2 and L.smfc_sub_q(2, 0, 5, 0, 1) == -1
    assert L.smfc_sub_q(0, 0, 1, 0, 1) == 0 and L.smfc_sub_q(1, 0, 0, 0, 1) == 1
    # products: 3 * 2^15 / 2^16 = 1.5 with a 16-bit shift, -1.5 -> -1
    assert L.smfc_mul_q(3, 1 << 15, 16) == 2 and L.smfc_mul_q(-3, 1 << 15, 16) == -1
    assert L.smfc_mul_q(3, -(1 << 15), 16) == -1 and L.smfc_mul_q(-3, -(1 << 15), 16) == 2
    assert L.smfc_mul_q(5, 1 << 29, 31) == 1 and L.smfc_mul_q(-5, 1 << 29, 31) == -1  # 1.25
    assert L.smfc_mul_q(7, 1 << 29, 31) == 2 and L.smfc_mul_q(-7, 1 << 29, 31) == -2  # 1.75
    # a Q16.16 value to Q2.30 and back: 0.5 LSB of Q16.16 is 2^13 units of Q2.30
    for raw in (3 << 13, -(3 << 13), 1 << 13, -(1 << 13), (1 << 30) - (1 << 13)):
        assert L.smfc_cvt_q(raw, 14) == half_up(Fraction(raw, 1 << 14)), raw
    # sat: the value is inside [-1, 1], only the rescale rounds
    one16 = 1 << 16
    assert L.smfc_sat_q(1, one16, 1) == 1 and L.smfc_sat_q(-1, one16, 1) == 0
    assert L.smfc_sat_q(-3, one16, 1) == -1 and L.smfc_sat_q(3, one16, 1) == 2
    # min, max, clip rescale the chosen operand
    assert L.smfc_min_q(3, 0, 9, 0, 1) == 2 and L.smfc_min_q(-3, 0, 9, 0, 1) == -1
    assert L.smfc_max_q(-9, 0, 3, 0, 1) == 2 and L.smfc_max_q(-9, 0, -3, 0, 1) == -1
    assert L.smfc_clip_q(3, 0, -9, 0, 9, 0, 1) == 2 and L.smfc_clip_q(-3, 0, -9, 0, 9, 0, 1) == -1
    assert L.smfc_clip_q(-50, 0, -3, 0, 9, 0, 1) == -1 and L.smfc_clip_q(50, 0, -9, 0, 5, 0, 1) == 3


def test_q_raw_ties_up() -> None:
    """The host conversion (q_raw = smfc_q_from_double): round half up, saturated."""
    lsb = 2.0**-16
    assert [q_raw(k * lsb / 2, 16) for k in (1, -1, 3, -3, 5, -5)] == [1, 0, 2, -1, 3, -2]
    assert q_raw(QMAX * lsb, 16) == QMAX and q_raw(-QMAX * lsb - 1.0, 16) == -QMAX


# -- divisions: ties away from zero ----------------------------------------------------------
def div_oracle(a: int, b: int, k: int) -> int:
    """a (fa) / b (fb) in fr fraction bits, k = fr + fb - fa (smfc_div_q's contract)."""
    a = max(a, -QMAX)
    if b == 0:
        return 0 if a == 0 else (QMAX if a > 0 else -QMAX)
    x = Fraction(a * 2**k, b) if k >= 0 else Fraction(a, b * 2**-k)
    return sat(half_away(x))


def _div_ties() -> list[tuple[int, int, int]]:
    cases = []
    for k in (-30, -7, -1):  # the k < 0 branch: a / (b 2^-k)
        for b in (1, 3, 1001, (1 << (31 + k)) - 1):
            for m in (0, 1, 2, 1000):
                cases.append(((2 * m + 1) * b * (1 << (-k - 1)), b, k))
    for k in (0, 1, 16, 29, 30):  # the 0 <= k <= 32 branch: a 2^k / b, b = 2^(k+1) d
        for d in (1, 3) if k == 30 else (1, 3, 5):
            for a in (1, 3, 7, 1001):
                if d * (1 << (k + 1)) <= QMAX:
                    cases.append((a * d, d * (1 << (k + 1)), k))
    return [(a, b, k) for a, b, k in cases if a < QMAX]


def test_div_ties_away_from_zero(qrt) -> None:
    L = qrt.lib
    assert L.smfc_div_q(3, 2, 0) == 2 and L.smfc_div_q(-3, 2, 0) == -2
    assert L.smfc_div_q(3, -2, 0) == -2 and L.smfc_div_q(-3, -2, 0) == 2
    assert L.smfc_div_q(1, 2, 0) == 1 and L.smfc_div_q(-1, 2, 0) == -1
    assert L.smfc_div_q(3, 1, -1) == 2 and L.smfc_div_q(-3, 1, -1) == -2
    assert L.smfc_div_q(3, 1 << 17, 16) == 2 and L.smfc_div_q(-3, 1 << 17, 16) == -2
    n = 0
    for a, b, k in _div_ties():
        for sa in (1, -1):
            for sb in (1, -1):
                x, y = sa * a, sb * b
                assert 2 * abs(Fraction(x * 2**k, y) if k >= 0 else Fraction(x, y * 2**-k)) \
                    % 2 == 1, (x, y, k)  # a tie indeed
                for dx in (-1, 0, 1):
                    assert L.smfc_div_q(x + dx, y, k) == div_oracle(x + dx, y, k), (x + dx, y, k)
                n += 1
    assert n > 150


def test_div_exact_everywhere_and_saturation_boundary(qrt) -> None:
    """Random operands of all three branches (k > 32 cannot tie: b would need 2^(k+1) | b)
    equal the exact oracle, and so do the results around INT32_MAX (beyond it: saturated)."""
    L = qrt.lib
    rng = random.Random(1616)
    for _ in range(4000):
        k = rng.randint(-30, 60)
        a = rng.randint(-QMAX, QMAX) >> rng.randint(0, 31)
        b = rng.randint(-QMAX, QMAX) >> rng.randint(0, 31)
        assert L.smfc_div_q(a, b, k) == div_oracle(a, b, k), (a, b, k)
    for k in (0, 16, 33, 40, 60):
        # the largest results: a 2^k / b around INT32_MAX
        for b in (1, 3, (1 << 30) + 1, QMAX):
            for target in (QMAX - 1, QMAX, QMAX + 1, 2 * QMAX):
                a = (target * b) >> k if k > 0 else target * b
                for da in (-1, 0, 1):
                    x = a + da
                    if 0 < x <= QMAX:
                        assert L.smfc_div_q(x, b, k) == div_oracle(x, b, k), (x, b, k)
                        assert L.smfc_div_q(-x, b, k) == div_oracle(-x, b, k), (-x, b, k)
    assert L.smfc_div_q(QMAX, 1, -1) == 1 << 30 and L.smfc_div_q(-QMAX, 1, -1) == -(1 << 30)
    assert L.smfc_div_q(QMAX, 1, 1) == QMAX and L.smfc_div_q(QMAX, -1, 1) == -QMAX
    assert L.smfc_div_q(-(2**31), 1, 0) == -QMAX     # a raw INT32_MIN is read as -INT32_MAX


def test_ratio_ties_away_from_zero(qrt) -> None:
    L = qrt.lib
    for num, den in ((1, 2), (3, 2), (5, 2), (3, 6), (2**40 + 2**39, 2**40), (7, 14)):
        for s in (1, -1):
            want = half_away(Fraction(s * num, den))
            assert L.smfc_ratio_q(s * num, den) == want, (s * num, den)
            assert L.smfc_ratio_q(s * num + 1, den) == half_away(Fraction(s * num + 1, den))
            assert L.smfc_ratio_q(s * num - 1, den) == half_away(Fraction(s * num - 1, den))
    assert L.smfc_ratio_q(2 * QMAX - 1, 2) == QMAX and L.smfc_ratio_q(-(2 * QMAX - 1), 2) == -QMAX
    assert L.smfc_ratio_q(2 * QMAX + 1, 2) == QMAX and L.smfc_ratio_q(-(4 * QMAX), 2) == -QMAX


def test_sqrt_input_shift_ties_up(qrt) -> None:
    """sqrt of a finer input first rounds it (ties up) to 2 fr - fa bits, then rounds the root
    (which cannot tie: sqrt(n) = k + 1/2 has no integer n)."""
    L = qrt.lib
    for fa, fr in ((16, 4), (30, 8), (20, 2)):
        e = 2 * fr - fa
        for a in (1 << (-e - 1), 3 << (-e - 1), 5 << (-e - 1), 17 << (-e - 1)):
            for w in (a - 1, a, a + 1):
                n = half_up(Fraction(w, 1 << -e))
                k = math.isqrt(n)
                want = k + 1 if 4 * n >= (2 * k + 1) ** 2 else k
                assert L.smfc_sqrt_q(w, fa, fr) == want, (w, fa, fr)
    assert L.smfc_sqrt_q(1 << 7, 16, 4) == 1 and L.smfc_sqrt_q((1 << 7) - 1, 16, 4) == 0


# -- type-1 systems: firings (ties up) and the weighted average (ties away) ------------------
class T1:
    """A type-1 system of cffi tables kept alive: every input has right shoulders
    grade = clip01(((x - a) k) >> sh) given as (a, k, sh), rules by MF index (-1 = any)."""

    def __init__(self, qrt, mfs: list[list[tuple[int, int, int]]], ante: list[list[int]],
                 cons: list[int], tnorm: str = "PROD", rows: list[list[int]] | None = None,
                 tsk_sh: list[int] | None = None, lim: int = QMAX) -> None:
        ffi, lib = qrt.ffi, qrt.lib
        self.qrt = qrt
        self.mf = [ffi.new("smfc_mf_q[]", [{"kind": lib.SMFC_MF_RSHOULDER, "p": [a, k, 0, 0],
                                            "sh": [sh, 0]} for a, k, sh in inp] or 1)
                   for inp in mfs]
        self.inputs = ffi.new("smfc_t1_input_q[]", [{"mfs": m, "n_mfs": len(inp)}
                                                    for m, inp in zip(self.mf, mfs)])
        self.ante = ffi.new("signed char[]", [i for r in ante for i in r])
        self.cons = ffi.new("smfc_q[]", cons)
        self.n = len(cons)
        self.fs = ffi.new("smfc_t1_system_q *", {
            "n_inputs": len(mfs), "inputs": self.inputs, "n_rules": self.n,
            "antecedents": self.ante, "consequents": self.cons,
            "tnorm": getattr(lib, f"SMFC_TNORM_{tnorm}"), "no_fire": 12345})
        self.tsk = ffi.NULL
        if rows is not None:
            self.rows = ffi.new("smfc_q[]", [v for r in rows for v in r])
            self.sh = ffi.new("uint8_t[]", tsk_sh)
            self.tsk = ffi.new("smfc_tsk_q *", {"rows": self.rows, "sh": self.sh, "lim": lim})

    def wavg(self, x: list[int]) -> tuple[int, int]:
        """The Q2.30 loop itself (its far-tail bit SMFC_T1_FAR_Q = 0x100 masked off: the
        shared-exponent recomputation is smfc_t1_eval_q's, tests/test_far_tails_t1.py)."""
        y = self.qrt.ffi.new("smfc_q *")
        flag = self.qrt.lib.smfc_t1_wavg_q(self.fs, x, y)
        return flag & ~FAR_BIT, y[0]

    def tsk_eval(self, x: list[int]) -> tuple[int, int, list[int]]:
        ffi = self.qrt.ffi
        y, f = ffi.new("smfc_q *"), ffi.new("smfc_q[]", self.n)
        flag = self.qrt.lib.smfc_t1_tsk_q(self.fs, self.tsk, x, f, y)
        return flag & ~FAR_BIT, y[0], list(f)


def test_weighted_average_ties_away(qrt) -> None:
    """Rules that always fire (antecedents -1: firing 2^30): y = sum(c) / n exactly."""
    for cons in ([1, 0], [-1, 0], [3, 0], [-3, 0], [1, 0, 0, 0], [3, 0, 0, 0], [-3, 0, 0, 0],
                 [QMAX, QMAX - 1], [-QMAX, 1 - QMAX], [5, 2], [-5, -2], [2, 1], [-2, -1]):
        fs = T1(qrt, [[]], [[-1]] * len(cons), cons)
        want = half_away(Fraction(sum(cons), len(cons)))
        assert fs.wavg([0]) == (0, want), cons
        assert fs.tsk_eval([0])[:2] == (0, want), cons
    assert T1(qrt, [[]], [[-1], [-1]], [1, 0]).wavg([0]) == (0, 1)
    assert T1(qrt, [[]], [[-1], [-1]], [-1, 0]).wavg([0]) == (0, -1)


def test_mf_ramp_and_product_tnorm_ties_up(qrt) -> None:
    """The ramp (x - a) k >> sh and the product t-norm (f g + 2^29) >> 30 round ties up, in
    the plain weighted average, the firings of the TSK path and the IT2 firings."""
    # grade = x (a = 0, k = 1, sh = 0) on input 0; on input 1 (x - 0) * 1 >> 1
    mfs = [[(0, 1, 0)], [(0, 1, 1)]]
    x = [3, 1 << 30]  # grades 3 and 2^29; product 3 * 2^29 / 2^30 = 1.5 -> 2
    t = T1(qrt, mfs, [[0, 0], [0, -1]], [1000, 0])
    _, y, f = t.tsk_eval(x)
    assert f == [2, 3]  # the product tie up, then g = 3 alone
    assert y == half_away(Fraction(2 * 1000, 5)) == 400
    assert t.wavg(x) == (0, 400)  # the other copy of the loop (1 would give 250)
    # the ramp itself: (5 - 0) * 1 >> 1 = 2.5 -> 3 and 2.5 LSB below 1 (no clip)
    t2 = T1(qrt, [[(0, 1, 1)]], [[0], [-1]], [1 << 20, 0])
    _, _, f2 = t2.tsk_eval([5])
    assert f2 == [3, ONE]
    _, _, f3 = t2.tsk_eval([2 * ONE - 3])  # (2^31 - 3) / 2 = 2^30 - 1.5 -> 2^30 - 1
    assert f3 == [ONE - 1, ONE]
    # min t-norm: no rounding, the smaller grade
    tm = T1(qrt, mfs, [[0, 0]], [7], tnorm="MIN")
    assert tm.tsk_eval([3, 1 << 30])[2] == [3]


def test_first_order_rows_round_ties_up(qrt) -> None:
    """y_i = round((c0 2^8 + round(a x >> sh)) >> 8): both roundings ties up, then clamped."""
    for a, xv, sh, c0 in ((255, 1, 1, 0), (-255, 1, 1, 0), (1, 255, 1, 0), (257, 1, 1, 0),
                          (-257, 1, 1, 0), (128, 1, 0, 0), (-128, 1, 0, 0), (-384, 1, 0, 0),
                          (3, 1, 1, 5), (-3, 1, 1, -5)):
        t = T1(qrt, [[]], [[-1]], [0], rows=[[c0, a]], tsk_sh=[sh])
        inner = half_up(Fraction(a * xv, 1 << sh))
        want = half_up(Fraction(c0 * 256 + inner, 256))
        assert t.tsk_eval([xv])[1] == want, (a, xv, sh, c0)
    t = T1(qrt, [[]], [[-1]], [0], rows=[[100, 0]], tsk_sh=[0], lim=40)
    assert t.tsk_eval([0])[1] == 40
    t = T1(qrt, [[]], [[-1]], [0], rows=[[-100, 0]], tsk_sh=[0], lim=40)
    assert t.tsk_eval([0])[1] == -40


def test_normalised_firings_ties_away(qrt) -> None:
    h = qrt.ffi.new("smfc_q[3]")
    qrt.lib.smfc_normalise_q([1, ONE, ONE - 1], 3, h)  # sum 2^31: 2^30 f / 2^31 = f / 2
    assert list(h) == [1, 1 << 29, 1 << 29]  # 0.5 -> 1, 2^29 - 0.5 -> 2^29
    qrt.lib.smfc_normalise_q([3, ONE, ONE - 3], 3, h)
    assert list(h) == [2, 1 << 29, (1 << 29) - 1]


# -- type reducers: the final num / den ties away; BMM, WM and the IT2 output ties up --------
def _reduce(qrt, m: str, cl, ch, fl, fh, q: int = 1 << 29) -> tuple[int, int, int]:
    ffi, lib = qrt.ffi, qrt.lib
    work = ffi.new("smfc_tr_slot_q[]", max(len(cl), 1))
    yl, yr = ffi.new("smfc_q *"), ffi.new("smfc_q *")
    rc = lib.smfc_tr_reduce_q(getattr(lib, f"SMFC_TR_{m.upper()}"), cl, ch, fl, fh, len(cl), q,
                              77, -77, work, yl, yr)
    return rc, yl[0], yr[0]


def km_exact(x: list[int], f_lo: list[int], f_hi: list[int], left: bool) -> Fraction:
    """The exact type-reduced end: min (left) or max over the switch points of (3.24)."""
    order = sorted(range(len(x)), key=lambda i: x[i])
    best = None
    for k in range(len(x) + 1):
        w = [0] * len(x)
        for pos, i in enumerate(order):
            first = pos < k
            w[i] = (f_hi[i] if first else f_lo[i]) if left else (f_lo[i] if first else f_hi[i])
        if sum(w) > 0:
            y = Fraction(sum(wi * xi for wi, xi in zip(w, x)), sum(w))
            best = y if best is None else (min(best, y) if left else max(best, y))
    assert best is not None
    return best


def test_every_reducer_ties_away_on_crisp_rules(qrt) -> None:
    """Crisp consequents and firings (c_lo = c_hi, f_lo = f_hi): every method is the weighted
    average, rounded once, ties away from zero."""
    for c, f in (([1, 0], [ONE, ONE]), ([-1, 0], [ONE, ONE]), ([3, 0], [ONE, ONE]),
                 ([-3, 0], [ONE, ONE]), ([1, 0, 0], [ONE, 1 << 29, 1 << 29]),
                 ([5, -2], [1 << 29, 1 << 29]), ([-5, 2], [1 << 29, 1 << 29])):
        want = half_away(Fraction(sum(a * b for a, b in zip(c, f)), sum(f)))
        for m in METHODS:
            assert _reduce(qrt, m, c, c, f, f) == (0, want, want), (m, c, f)


def test_exact_reducers_ties_on_intervals(qrt) -> None:
    """Interval rules whose exact y_l or y_r lies on x.5: the five exact methods and
    first_order round it away from zero; nt's exact midpoint average likewise."""
    rng = random.Random(316)
    ties = {"l": 0, "r": 0, "nt": 0, "neg": 0}
    for _ in range(1500):
        n = rng.choice([2, 3, 4])
        cl = [rng.randint(-6, 6) for _ in range(n)]
        ch = [c + rng.randint(0, 4) for c in cl]
        fh = [rng.choice([0, 1 << 28, 1 << 29, 3 << 28, ONE]) for _ in range(n)]
        fl = [rng.choice([0, f // 2, f]) for f in fh]
        if not any(fh):
            continue
        yl_x, yr_x = km_exact(cl, fl, fh, True), km_exact(ch, fl, fh, False)
        w = [a + b for a, b in zip(fl, fh)]
        nt_x = Fraction(sum(wi * (a + b) for wi, a, b in zip(w, cl, ch)), 2 * sum(w))
        tie_l, tie_r = yl_x.denominator == 2, yr_x.denominator == 2
        if tie_l or tie_r:
            for m in EXACT_METHODS:
                rc, yl, yr = _reduce(qrt, m, cl, ch, fl, fh)
                assert (rc, yl, yr) == (0, half_away(yl_x), half_away(yr_x)), (m, cl, ch, fl, fh)
            ties["l"] += tie_l
            ties["r"] += tie_r
            ties["neg"] += (tie_l and yl_x < 0) or (tie_r and yr_x < 0)
        if nt_x.denominator == 2:
            assert _reduce(qrt, "nt", cl, ch, fl, fh) == (0, half_away(nt_x), half_away(nt_x))
            ties["nt"] += 1
    assert min(ties.values()) >= 20, ties


def first_order_exact(x: list[int], f_lo: list[int], f_hi: list[int]) -> Fraction:
    """The left end of 3.83 on exact integers (the C formula: weights 2 f_lo above the mean,
    2 f_hi below, f_lo + f_hi at it)."""
    sa = sum(f * c for f, c in zip(f_hi, x))
    sb = sum(f_hi)
    u = [2 * lo if c * sb - sa > 0 else (2 * hi if c * sb - sa < 0 else lo + hi)
         for c, lo, hi in zip(x, f_lo, f_hi)]
    return Fraction(sum(a * c for a, c in zip(u, x)), sum(u)) if sum(u) else Fraction(sa, sb)


def test_first_order_ties_away(qrt) -> None:
    rng = random.Random(83)
    seen = 0
    for _ in range(1500):
        n = rng.choice([2, 3])
        cl = [rng.randint(-6, 6) for _ in range(n)]
        ch = [c + rng.randint(0, 3) for c in cl]
        fh = [rng.choice([1 << 28, 1 << 29, ONE]) for _ in range(n)]
        fl = [rng.choice([0, f // 2, f]) for f in fh]
        yl_x = first_order_exact(cl, fl, fh)
        yr_x = -first_order_exact([-c for c in ch], fl, fh)
        if yl_x.denominator == 2 or yr_x.denominator == 2:
            assert _reduce(qrt, "first_order", cl, ch, fl, fh) == \
                (0, half_away(yl_x), half_away(yr_x)), (cl, ch, fl, fh)
            seen += 1
    assert seen >= 20


def test_bmm_mix_ties_up_and_weights_not_swapped(qrt) -> None:
    """BMM: y = round((q y_lo + (1 - q) y_hi) / 2^30), ties up, y_lo from the lower firings;
    q != 1/2 tells the two weights apart."""
    f_lo, f_hi = [ONE, 0], [ONE, ONE]  # y_lo = c0, y_hi = (c0 + c1) / 2
    for c0, c1, q in ((1, 1, 1 << 29), (-1, -1, 1 << 29), (3, 3, 1 << 29), (-3, -3, 1 << 29),
                      (2, 0, 1 << 29), (-2, 0, 1 << 29), (10, 0, q_raw(0.3, 30)),
                      (10, 0, q_raw(0.7, 30)), (-10, 0, q_raw(0.3, 30)), (1000, -1000, 0),
                      (1000, -1000, ONE), (7, 1, 1 << 28), (-7, -1, 3 << 28)):
        y_lo = half_away(Fraction(c0))
        y_hi = half_away(Fraction(c0 + c1, 2))
        want = half_up(Fraction(q * y_lo + (ONE - q) * y_hi, ONE))
        assert _reduce(qrt, "bmm", [c0, c1], [c0, c1], f_lo, f_hi, q) == (0, want, want), \
            (c0, c1, q)
    q3 = q_raw(0.3, 30)
    assert _reduce(qrt, "bmm", [100, 0], [100, 0], f_lo, f_hi, q3)[1] == 65  # 0.3 100 + 0.7 50
    assert _reduce(qrt, "bmm", [1, 1], [1, 1], f_lo, f_hi, 1 << 29)[1] == 1
    assert _reduce(qrt, "bmm", [2, 0], [2, 0], f_lo, f_hi, 1 << 29)[1] == 2   # 1.5 -> 2
    assert _reduce(qrt, "bmm", [-2, 0], [-2, 0], f_lo, f_hi, 1 << 29)[1] == -1  # -1.5 -> -1


def test_wm_midpoint_ties_up(qrt) -> None:
    """Wu-Mendel: y_l = round((lower + upper) / 2), ties up, from its own four bounds."""
    rng = random.Random(61)
    b = qrt.ffi.new("smfc_q[4]")
    odd = {"l": 0, "r": 0}
    for _ in range(400):
        n = rng.choice([2, 3, 5])
        cl = [rng.randint(-1000, 1000) for _ in range(n)]
        ch = [c + rng.randint(0, 300) for c in cl]
        fh = [rng.randint(1, ONE) for _ in range(n)]
        fl = [rng.randint(0, f) for f in fh]
        assert qrt.lib.smfc_tr_wm_bounds_q(cl, ch, fl, fh, n, 0, 0, b) == 0
        rc, yl, yr = _reduce(qrt, "wm", cl, ch, fl, fh)
        assert (rc, yl, yr) == (0, half_up(Fraction(b[0] + b[1], 2)), half_up(Fraction(b[2] + b[3], 2)))
        odd["l"] += (b[0] + b[1]) % 2
        odd["r"] += (b[2] + b[3]) % 2
    assert min(odd.values()) >= 50, odd


class IT2:
    """An IT2 system of cffi tables: rules firing on right shoulders as in :class:`T1`."""

    def __init__(self, qrt, mfs: list[list[tuple[int, int, int]]], ante: list[list[int]],
                 c_lo: list[int], c_hi: list[int], reducer: str = "km", q: int = 1 << 29) -> None:
        ffi, lib = qrt.ffi, qrt.lib
        self.qrt = qrt
        self.mf = [ffi.new("smfc_mf_q[]", [{"kind": lib.SMFC_MF_RSHOULDER, "p": [a, k, 0, 0],
                                            "sh": [sh, 0]} for a, k, sh in inp] or 1)
                   for inp in mfs]
        self.inputs = ffi.new("smfc_it2_input_q[]", [{"mfs": m, "n_mfs": len(inp)}
                                                     for m, inp in zip(self.mf, mfs)])
        self.ante = ffi.new("signed char[]", [i for r in ante for i in r])
        self.c = (ffi.new("smfc_q[]", c_lo), ffi.new("smfc_q[]", c_hi))
        n, g = len(c_lo), max(1, sum(len(m) for m in mfs))
        self.fs = ffi.new("smfc_it2_system_q *", {
            "n_inputs": len(mfs), "inputs": self.inputs, "n_rules": n, "antecedents": self.ante,
            "c_lo": self.c[0], "c_hi": self.c[1], "tnorm": lib.SMFC_TNORM_PROD,
            "reducer": getattr(lib, f"SMFC_TR_{reducer.upper()}"), "q": q, "no_fire": 99})
        self.buf = [ffi.new("smfc_q[]", k) for k in (g, g, n, n)]
        self.slots = ffi.new("smfc_tr_slot_q[]", n)
        self.w = ffi.new("smfc_it2_work_q *", {"g_lo": self.buf[0], "g_hi": self.buf[1],
                                              "f_lo": self.buf[2], "f_hi": self.buf[3],
                                              "work": self.slots})

    def eval(self, x: list[int]) -> tuple[int, int, int, int]:
        ffi = self.qrt.ffi
        y, yl, yr = ffi.new("smfc_q *"), ffi.new("smfc_q *"), ffi.new("smfc_q *")
        flag = self.qrt.lib.smfc_it2_eval_q(self.fs, x, self.w, y, yl, yr)
        return flag, y[0], yl[0], yr[0]


def test_it2_output_midpoint_ties_up(qrt) -> None:
    """y = (y_l + y_r) / 2 rounded half up; the IT2 product t-norm ties up too."""
    for lo, hi in ((0, 1), (-1, 0), (2, 5), (-5, -2), (-3, 0), (QMAX - 1, QMAX)):
        for m in ("km", "nt", "wm", "bmm"):
            fs = IT2(qrt, [[]], [[-1]], [lo], [hi], reducer=m)
            flag, y, yl, yr = fs.eval([0])
            assert flag == 0
            assert y == half_up(Fraction(yl + yr, 2)), (lo, hi, m)
        flag, y, yl, yr = IT2(qrt, [[]], [[-1]], [lo], [hi]).eval([0])
        assert (yl, yr, y) == (lo, hi, half_up(Fraction(lo + hi, 2)))
    assert IT2(qrt, [[]], [[-1]], [-1], [0]).eval([0])[1] == 0
    assert IT2(qrt, [[]], [[-1]], [0], [1]).eval([0])[1] == 1
    # firing 3 * 2^29 / 2^30 = 1.5 -> 2 (vs a rule firing 3): y = (2 * 1000 + 3 * 0) / 5
    fs = IT2(qrt, [[(0, 1, 0)], [(0, 1, 1)]], [[0, 0], [0, -1]], [1000, 0], [1000, 0])
    assert fs.eval([3, 1 << 30]) == (0, 400, 400, 400)
    assert list(fs.buf[2]) == [2, 3] and list(fs.buf[3]) == [2, 3]
