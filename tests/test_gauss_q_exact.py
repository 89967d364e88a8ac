"""smfc_gauss_q (c_runtime/smfc_fuzzy_q.c, the Q2.30 Gaussian grade 2^-(z^2)) bit-exact against
its integer oracle: z = round(|x - m| s 2^-sh) (Q29), t = round(z^2 2^-26) (Q32.32), the grade
exp2n(t) (test_fix_q_exact.py's oracle); from z = ceil(sqrt(31) 2^29) on, where that rounds to
0, the function returns 0 without squaring. Symmetric in x and m bit for bit (only |x - m|,
exact in int64, is read)."""

from __future__ import annotations

import math
import random

import pytest
from test_fix_q_exact import QMAX, exp2n, round_shr

from smfc_fmi.build import cffi_build

pytestmark = pytest.mark.c

ONE = 1 << 30
#: the first z whose grade rounds to 0: ceil(sqrt(31 2^58))
ZMAX = math.isqrt(31 << 58) + 1


def gauss(x: int, m: int, s: int, sh: int) -> int:
    z = round_shr(abs(x - m) * s, sh)
    return 0 if z >= ZMAX else exp2n(round_shr(z * z, 26))


@pytest.fixture(scope="module")
def lib():
    names = ("smfc_runtime.h", "smfc_enums.h", "smfc_fix.h", "smfc_fix.c", "smfc_fuzzy_q.h",
             "smfc_fuzzy_q.c")
    return cffi_build.build_runtime_module(
        "gauss_exact", "q16.16", names,
        cffi_build.fix_cdef(("smfc_exp2n_q",))
        + cffi_build.prototypes("smfc_fuzzy_q.h", ["smfc_gauss_q"]), ["smfc_fuzzy_q.h"],
        build_root=cffi_build.cache_root()).lib


def test_gauss_q_bit_exact_and_symmetric(lib) -> None:
    rng = random.Random(41)
    cases = []
    for _ in range(6000):
        x, m = rng.randint(-QMAX, QMAX), rng.randint(-QMAX, QMAX) >> rng.randint(0, 31)
        s, sh = rng.randint(1, ONE - 1) >> rng.randint(0, 29), rng.randint(0, 40)
        cases.append((x, m, s, sh))
    # at the cut: |x - m| = z exactly (s = 1, sh = 0) around ZMAX, and at the saturated ends
    cases += [(z - (1 << 31), -(1 << 31), 1, 0) for z in (ZMAX - 2, ZMAX - 1, ZMAX, ZMAX + 1)]
    cases += [(QMAX, -QMAX, ONE - 1, 40), (-QMAX, QMAX, 1, 0), (0, 0, ONE - 1, 0)]
    for x, m, s, sh in cases:
        want = gauss(x, m, s, sh)
        assert lib.smfc_gauss_q(x, m, s, sh) == want, (x, m, s, sh)
        assert lib.smfc_gauss_q(m, x, s, sh) == want, (m, x, s, sh)
    assert gauss(ZMAX - 1, 0, 1, 0) == 1 and gauss(ZMAX, 0, 1, 0) == 0
