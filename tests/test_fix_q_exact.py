"""Fixed-point runtime blocks bit-exact against Python integer oracles over their whole range,
and the type-1 Q2.30 loops at a firing sum of one LSB.

* smfc_atan2_q: the vectoring CORDIC of c_runtime/smfc_fix.c (both operands aligned, a half
  turn for x < 0, normalised so that the larger magnitude has its top bit at 2^60, 34
  rotations by atan(2^-i) in Q40 with floor shifts, rounded half up to fr bits), its angle
  table computed here from mpmath, on operands of every magnitude 2^0 .. 2^31 and every
  alignment; it is also exactly invariant under a common power-of-two scale of x and y, and
  within its stated 0.7 LSB of mpmath (tests/test_expressions.py) at every magnitude;
* smfc_sin_q / smfc_cos_q: the angle to a binary angle (turns 2^32, rounded, from 2^62 / (2 pi)
  split in two 32-bit halves), the octant reduction and the Taylor polynomials of sin and cos
  in Q31 with coefficients round(2^31 / n!) (computed here), at every input format and over
  the whole input range;
* smfc_exp2n_q (2^-t: k = the integer part, the table 2^-j/16 and e^-rho by its Taylor
  polynomial in Q32, coefficients round(2^32 / n!)), and through it smfc_exp_q, smfc_tanh_q,
  smfc_logistic2_q (its quotient rounded half up, exactly) and the Gaussian grade as a
  mantissa and an exponent (smfc_gauss_me_q), over their whole ranges;
* smfc_less_me_q: m_a 2^-e_a < m_b 2^-e_b exactly, for every pair of exponents 0..63;
* smfc_t1_wavg_q / smfc_t1_tsk_q: a sum of firings of exactly 1 LSB (2^-30) is a firing: the
  weighted average is the rule's own output, no no_fire.
"""

from __future__ import annotations

import math
import random
from fractions import Fraction

import mpmath
import pytest
from test_rounding_ties import T1

from smfc_fmi.build import cffi_build

pytestmark = pytest.mark.c

QMAX = 2**31 - 1
ONE = 1 << 30
FAR_BIT = 0x100
ATAN2_LSB = 0.7
mpmath.mp.prec = 120
#: round(atan(2^-i) 2^40), i = 0..33, and round(pi 2^40)
ATAN_Q40 = [int(mpmath.nint(mpmath.atan(mpmath.mpf(2) ** -i) * 2**40)) for i in range(34)]
PI_Q40 = int(mpmath.nint(mpmath.pi * 2**40))


def round_shr(v: int, s: int) -> int:
    return (v + (1 << (s - 1))) >> s if s > 0 else v


def atan2_oracle(y: int, ly: int, x: int, lx: int, fr: int) -> int:
    vx, vy, z = x << lx, y << ly, 0
    if vx == 0 and vy == 0:
        return 0
    if vx < 0:
        z = PI_Q40 if vy >= 0 else -PI_Q40
        vx, vy = -vx, -vy
    s = 61 - (vx | abs(vy)).bit_length()
    vx, vy = vx << s, vy << s
    for i in range(34):
        dx, dy = vy >> i, vx >> i  # Python's >> is the floor
        if vy > 0:
            vx, vy, z = vx + dx, vy - dy, z + ATAN_Q40[i]
        else:
            vx, vy, z = vx - dx, vy + dy, z - ATAN_Q40[i]
    return max(-QMAX, min(QMAX, round_shr(z, 40 - fr)))


# -- sin / cos -----------------------------------------------------------------------------
TURN = mpmath.mpf(2) ** 62 / (2 * mpmath.pi)
TURN_Q34 = int(mpmath.nint(TURN / 2**28))
TURN_HI, TURN_LO = divmod(int(mpmath.nint(TURN)), 1 << 32)
PIO2_Q31 = int(mpmath.nint(mpmath.pi / 2 * 2**31))
SIN_C = [round(Fraction(2**31, math.factorial(n))) for n in (11, 9, 7, 5, 3, 1)]
COS_C = [round(Fraction(2**31, math.factorial(n))) for n in (10, 8, 6, 4, 2, 0)]


def mulq31(a: int, b: int) -> int:
    return (a * b + (1 << 30)) >> 31


def binary_angle(a: int, fa: int) -> int:
    """a 2^-fa radians in turns 2^32, modulo 2^32, rounded half up."""
    if fa < 3:
        return round_shr(a * TURN_Q34, fa + 2) % 2**32
    h = a * TURN_HI + ((a * TURN_LO) >> 32)
    return round_shr(h, fa - 2) % 2**32


def sin_bam(b: int) -> int:
    quadrant, p = b >> 30, b & (ONE - 1)
    if quadrant & 1:
        p = ONE - p
    cos = p > ONE // 2
    r = (((ONE - p) if cos else p) * PIO2_Q31 + (1 << 29)) >> 30  # the angle, Q31
    z = mulq31(r, r)
    coeffs = COS_C if cos else SIN_C
    h = coeffs[0]
    for c in coeffs[1:]:
        h = c - mulq31(z, h)
    v = (h + 1) >> 1 if cos else (r * h + (1 << 31)) >> 32
    return -v if quadrant & 2 else v


def test_sin_cos_q_bit_exact_over_the_range_of_every_format(fix) -> None:
    L = fix.lib
    rng = random.Random(23)
    for fa in range(0, 31):
        xs = [0, 1, -1, QMAX, -QMAX] + [rng.randint(-QMAX, QMAX) >> rng.randint(0, 31)
                                        for _ in range(300)]
        for a in xs:
            b = binary_angle(a, fa)
            assert L.smfc_sin_q(a, fa) == sin_bam(b), (a, fa)
            assert L.smfc_cos_q(a, fa) == sin_bam((b + ONE) % 2**32), (a, fa)
    # the binary angle itself: quarter turns land on the axes exactly
    assert [sin_bam(k << 30) for k in range(4)] == [0, ONE, 0, -ONE]
    assert TURN_Q34 == int(mpmath.nint(2**34 / (2 * mpmath.pi)))


# -- the exp family --------------------------------------------------------------------------
FIX_FUNCTIONS = tuple(f"smfc_{n}_q" for n in ("atan2", "sin", "cos", "exp2n", "exp", "tanh",
                                              "logistic2"))
EXP2_TAB = [int(mpmath.nint(mpmath.mpf(2) ** (31 - mpmath.mpf(j) / 16))) for j in range(16)]
LN2_Q32 = int(mpmath.nint(mpmath.log(2) * 2**32))
LOG2E_Q30 = int(mpmath.nint(2**30 / mpmath.log(2)))
EXP_C = [round(Fraction(2**32, math.factorial(n))) for n in (5, 4, 3, 2, 1, 0)]


def mulq32(a: int, b: int) -> int:
    return (a * b + (1 << 31)) >> 32


def exp2n(t: int) -> int:
    """2^(-t / 2^32) in Q2.30: 2^-k 2^-j/16 e^-rho, rho = (the rest) ln 2."""
    k, phi = t >> 32, t & 0xFFFFFFFF
    if k >= 31:
        return 0
    rho = mulq32(phi & 0x0FFFFFFF, LN2_Q32)
    h = EXP_C[0]
    for c in EXP_C[1:]:
        h = c - mulq32(rho, h)
    return round_shr(EXP2_TAB[phi >> 28] * h, 33 + k)


def rescale(v: int, sh: int) -> int:
    return max(-QMAX, min(QMAX, round_shr(v, sh) if sh > 0 else v << -sh))


def exp_q(a: int, fa: int, fr: int) -> int:
    p = a * LOG2E_Q30
    n = -((-p) >> (fa + 30))  # ceil
    v = (n << (fa + 30)) - p
    m = exp2n(round_shr(v, fa - 2) if fa >= 2 else v << (2 - fa))
    sh = 30 - fr - n
    return 0 if sh > 62 else QMAX if sh < -31 else rescale(m, sh)


def logistic2(t: int) -> int:
    """1 / (1 + 2^(t / 2^32)) in Q2.30, the quotient rounded half up."""
    c = max(-(32 << 32), min(32 << 32, t))
    e = exp2n(abs(c))
    num = e << 30 if c >= 0 else 1 << 60
    return math.floor(Fraction(num, ONE + e) + Fraction(1, 2))


def tanh_q(a: int, fa: int) -> int:
    x = min(abs(a), QMAX)
    if x >= 16 << fa:
        r = ONE
    else:
        p = x * LOG2E_Q30
        r = ONE - 2 * logistic2(round_shr(p, fa - 3) if fa >= 3 else p << (3 - fa))
    return -r if a < 0 else r


def test_exp_family_bit_exact_over_the_range(fix) -> None:
    L = fix.lib
    rng = random.Random(24)
    ts = [0, 1, 2**32 - 1, 2**32, 31 << 32, (31 << 32) - 1, 2**64 - 1] + \
        [rng.randint(0, 2**rng.randint(1, 64) - 1) for _ in range(3000)]
    for t in ts:
        assert L.smfc_exp2n_q(t) == exp2n(t), t
    assert [exp2n(j << 28) for j in range(16)] == [round_shr(v, 1) for v in EXP2_TAB]
    for t in [rng.randint(-(40 << 32), 40 << 32) >> rng.randint(0, 40) for _ in range(3000)]:
        assert L.smfc_logistic2_q(t) == logistic2(t), t
    for fa in range(0, 31):
        for _ in range(100):
            a = rng.randint(-QMAX, QMAX) >> rng.randint(0, 31)
            fr = rng.randint(0, 30)
            assert L.smfc_exp_q(a, fa, fr) == exp_q(a, fa, fr), (a, fa, fr)
            assert L.smfc_tanh_q(a, fa) == tanh_q(a, fa), (a, fa)
        assert L.smfc_tanh_q(-QMAX - 1, fa) == tanh_q(-QMAX - 1, fa) == -tanh_q(QMAX, fa)
        if fa <= 26:
            assert L.smfc_tanh_q(16 << fa, fa) == ONE
    assert logistic2(0) == ONE // 2 and L.smfc_logistic2_q(0) == ONE // 2


def test_gaussian_grade_mantissa_and_exponent(fix) -> None:
    """z = round(|x - m| s 2^-sh) (Q16), t = round(z^2 2^-26) (Q32.32): the grade is
    exp2n(t mod 2^32) 2^-(t >> 32); z >= 2^32 (z^2 >= 64) is 0 with exponent 0."""
    ffi, L = fix.ffi, fix.lib
    rng = random.Random(25)
    e = ffi.new("uint32_t *")
    for _ in range(4000):
        x, m = rng.randint(-QMAX, QMAX), rng.randint(-QMAX, QMAX) >> rng.randint(0, 31)
        s, sh = rng.randint(1, ONE - 1) >> rng.randint(0, 29), rng.randint(0, 40)
        z = round_shr(abs(x - m) * s, sh)
        if z >= 1 << 32:
            want = (0, 0)
        else:
            t = round_shr(z * z, 26)
            want = (exp2n(t & 0xFFFFFFFF), t >> 32)
        assert (L.smfc_gauss_me_q(x, m, s, sh, e), e[0]) == want, (x, m, s, sh)


def test_less_me_is_the_exact_comparison(fix) -> None:
    L = fix.lib
    rng = random.Random(26)
    mants = [0, 1, 2, ONE // 2, ONE - 1, ONE, 2**31 - 1]  # a, b < 2^31
    for ea in range(64):
        for eb in range(64):
            for _ in range(4):
                a = rng.choice(mants + [rng.randint(0, ONE)])
                b = rng.choice(mants + [rng.randint(0, ONE)])
                want = Fraction(a, 2**ea) < Fraction(b, 2**eb)
                assert L.smfc_less_me_q(a, ea, b, eb) == want, (a, ea, b, eb)
            assert L.smfc_less_me_q(0, ea, 1, eb) == 1 and L.smfc_less_me_q(1, ea, 0, eb) == 0


@pytest.fixture(scope="module")
def fix():
    names = ("smfc_runtime.h", "smfc_enums.h", "smfc_fix.h", "smfc_fix.c", "smfc_fuzzy_q.h",
             "smfc_fuzzy_q.c")
    return cffi_build.build_runtime_module("fix_exact", "q16.16", names,
                                           cffi_build.fix_cdef(FIX_FUNCTIONS) + cffi_build.prototypes(
                                               "smfc_fuzzy_q.h", ["smfc_less_me_q", "smfc_gauss_me_q"]),
                                           ["smfc_fuzzy_q.h"],
                                           build_root=cffi_build.cache_root())


def _operand(rng: random.Random, bits: int) -> int:
    """A raw value of magnitude 2^(bits - 1) .. 2^bits - 1 (0 for bits 0), either sign."""
    v = 0 if bits == 0 else rng.randint(1 << (bits - 1), (1 << bits) - 1)
    return min(v, QMAX) * rng.choice((1, -1))


def test_atan2_q_bit_exact_at_every_magnitude_and_alignment(fix) -> None:
    L = fix.lib
    rng = random.Random(21)
    n = 0
    for by in range(32):
        for bx in range(32):
            for _ in range(3):
                y, x = _operand(rng, by), _operand(rng, bx)
                ly, lx = rng.randint(0, 30), rng.randint(0, 30)
                fr = rng.randint(16, 30)
                assert L.smfc_atan2_q(y, ly, x, lx, fr) == atan2_oracle(y, ly, x, lx, fr), \
                    (y, ly, x, lx, fr)
                n += 1
    # the table: for i >= 14 the C uses 2^(40 - i), equal to the rounded angle
    assert ATAN_Q40[14:] == [1 << (40 - i) for i in range(14, 34)]
    assert n == 3 * 32 * 32


def test_atan2_q_scale_invariant_and_within_bound_at_every_magnitude(fix) -> None:
    """atan2(y 2^s, x 2^s) == atan2(y, x) bit for bit (the normalisation removes any common
    power of two), and |error| <= 0.7 LSB against mpmath, for operands from 1 LSB up."""
    L = fix.lib
    rng = random.Random(22)
    worst = 0.0
    for bits in range(1, 32):
        for _ in range(12):
            y, x = _operand(rng, rng.randint(0, bits)), _operand(rng, bits)
            fr = 28
            got = L.smfc_atan2_q(y, 0, x, 0, fr)
            want = mpmath.atan2(y, x) * 2**fr
            worst = max(worst, abs(got - float(want)))
            for s in range(0, 31 - bits + 1, 5):
                assert L.smfc_atan2_q(y * 2**s, 0, x * 2**s, 0, fr) == got, (y, x, s)
                assert L.smfc_atan2_q(y, s, x, s, fr) == got, (y, x, s)
    assert worst <= ATAN2_LSB, worst
    assert L.smfc_atan2_q(1, 0, 1, 0, 30) == round(float(mpmath.pi / 4 * 2**30))
    assert L.smfc_atan2_q(1, 0, 0, 0, 29) == round(float(mpmath.pi / 2 * 2**29))
    assert L.smfc_atan2_q(-1, 0, 0, 0, 29) == -round(float(mpmath.pi / 2 * 2**29))


# -- type-1 Q2.30 loops: a sum of firings of one LSB ------------------------------------------
@pytest.mark.parametrize("c", [QMAX, -QMAX, 12345, 0])
def test_weighted_average_of_a_single_one_lsb_firing(qrt, c: int) -> None:
    """grade = x (right shoulder a = 0, k = 1, sh = 0) at x = 1: firing 2^-30, sum(f) = 1 LSB;
    y = (f c) / f = c exactly, no no_fire (flag 0 once the internal far-tail bit is masked)."""
    t = T1(qrt, [[(0, 1, 0)]], [[0]], [c])
    assert t.wavg([1]) == (0, c)
    assert t.tsk_eval([1]) == (0, c, [1])
    t2 = T1(qrt, [[(0, 1, 0)], [(0, 1, 0)]], [[0, -1], [-1, 0]], [c, 0])  # two firings of 1 LSB
    assert t2.wavg([1, 0]) == (0, c)
    assert t2.wavg([0, 1]) == (0, 0)
    assert t2.wavg([0, 0]) == (1, 12345)  # sum(f) = 0: no_fire, flag 1
    assert t2.tsk_eval([0, 0]) == (1, 12345, [0, 0])


def test_far_tail_bit_exactly_below_a_firing_sum_of_one_half(qrt) -> None:
    """The loops add SMFC_T1_FAR_Q (smfc_t1_eval_q then recomputes with a shared exponent)
    exactly when sum(f) < 1/2: 2^29 - 1 LSB sets it, 2^29 does not; the value is the same."""
    ffi, lib = qrt.ffi, qrt.lib
    t = T1(qrt, [[(0, 1, 0)]], [[0]], [777])
    y, f = ffi.new("smfc_q *"), ffi.new("smfc_q[]", 1)
    for x, bit in ((ONE // 2, 0), (ONE // 2 - 1, FAR_BIT), (1, FAR_BIT), (ONE, 0)):
        assert lib.smfc_t1_wavg_q(t.fs, [x], y) == bit and y[0] == 777, x
        assert lib.smfc_t1_tsk_q(t.fs, ffi.NULL, [x], f, y) == bit and y[0] == 777, x
        assert f[0] == x
