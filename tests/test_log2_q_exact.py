"""smfc_log2u_q (c_runtime/smfc_fix.c, log2 v in Q32.32 for a 32-bit integer v) bit-exact against
a Python integer oracle whose tables are computed here from their definitions: the mantissa
m = v 2^clz(v), j = its top four bits after the leading one, s = m / (2^31 (1 + j/16)) - 1 in
Q34 by the reciprocal table ceil(2^32 / (1 + j/16)), ln(1 + s) by its Taylor polynomial with
coefficients round(2^34 / k), times round(log2 e 2^32), plus log2(2^32 / rtab[j]) (Q34,
rounded) and the exponent, rounded to Q32.32. Every v = 1 .. 2^32 - 1 of every j and magnitude.
test_fixed_point.py bounds the same function against float log2 (1.1 LSB); this pins each
rounding and each table entry."""

from __future__ import annotations

import random

import mpmath
import pytest

from smfc_fmi.build import cffi_build

pytestmark = pytest.mark.c

mpmath.mp.prec = 120
MASK64 = 2**64 - 1
#: ceil(2^32 / (1 + j/16)) = ceil(2^36 / (16 + j)), j = 1..15 (j = 0 is not used)
RTAB = [0] + [-(-(2**36) // (16 + j)) for j in range(1, 16)]
#: log2(2^32 / RTAB[j]) 2^34, rounded (0 for j = 0)
LTAB = [0] + [int(mpmath.nint(mpmath.log(mpmath.mpf(2**32) / RTAB[j], 2) * 2**34))
              for j in range(1, 16)]
LN1P = [int(mpmath.nint(mpmath.mpf(2**34) / k)) for k in range(1, 9)]
LOG2E_Q32 = int(mpmath.nint(mpmath.log(mpmath.e, 2) * 2**32))


def log2u(v: int) -> int:
    z = 32 - v.bit_length()
    m = v << z
    j = (m >> 27) & 15
    if j == 0:
        s = (m - 2**31) << 3
    else:
        s = ((m * RTAB[j] + 2**28) >> 29) - 2**34
    h = LN1P[7]
    for k in range(6, -1, -1):
        h = LN1P[k] - (((s * h) & MASK64) + 2**33 >> 34)
    h = ((s * h) & MASK64) + 2**33 >> 34
    h = (h * LOG2E_Q32 + 2**31) >> 32
    h += LTAB[j] + ((31 - z) << 34)
    return (h + 2) >> 2


@pytest.fixture(scope="module")
def lib():
    names = ("smfc_runtime.h", "smfc_enums.h", "smfc_fix.h", "smfc_fix.c", "smfc_fuzzy_q.h",
             "smfc_fuzzy_q.c")
    return cffi_build.build_runtime_module("log2_exact", "q16.16", names,
                                           cffi_build.fix_cdef(("smfc_log2u_q",)),
                                           ["smfc_fuzzy_q.h"],
                                           build_root=cffi_build.cache_root()).lib


def test_log2u_bit_exact_for_every_table_entry_and_magnitude(lib) -> None:
    rng = random.Random(31)
    vs = list(range(1, 16)) + [2**31, 2**32 - 1]
    for bits in range(5, 33):  # v in [2^(bits-1), 2^bits): each of the 16 j at each magnitude
        step = 1 << (bits - 5)
        for j in range(16):
            top = (16 + j) * step
            vs += [top, top + step - 1] + [top + rng.randrange(step) for _ in range(40)]
    for v in vs:
        assert lib.smfc_log2u_q(v) == log2u(v), v
    assert log2u(1) == 0 and log2u(1 << 20) == 20 << 32
