"""smfc_sqrt_f32 (c_runtime/smfc_math.h) on its special operands, in a child process with a
10 s limit, so that a broken early return (a zero reaching the subnormal normalisation loop,
which never ends for m = 0) fails in seconds instead of hanging the test process:
sqrt(+-0) = +-0 (sign kept), sqrt(+inf) = +inf, sqrt(NaN) = the NaN, sqrt(-1) = the quiet NaN,
and on the subnormal path sqrt(2^-148) = 2^-74 and sqrt(2^-149) = 2^-74.5 rounded to nearest
(0x1A3504F3, as numpy.sqrt)."""

from __future__ import annotations

from pathlib import Path

import pytest
from test_generic_engines_asan import run_harness

pytestmark = pytest.mark.c

HARNESS = r"""
#include <stdio.h>
#include "smfc_math.h"

int main(void)
{
    static const uint32_t in[8] = {0x00000000u, 0x80000000u, 0x7F800000u, 0x7FC00001u,
                                   0xBF800000u, 0x00000002u, 0x00000001u, 0x40800000u};
    int i;
    for (i = 0; i < 8; i++) {
        printf("%08x\n", (unsigned)smfc_bits_f32(smfc_sqrt_f32(smfc_from_bits_f32(in[i]))));
    }
    return 0;
}
"""

#: sqrt of +0, -0, +inf, a NaN, -1, 2^-148, 2^-149, 4 (bits)
WANT = ["00000000", "80000000", "7f800000", "7fc00001", "7fc00000", "1a800000", "1a3504f3",
        "40000000"]


def test_sqrt_specials_return_at_once(tmp_path: Path) -> None:
    out = run_harness(tmp_path, "float32", HARNESS, (), timeout=10)
    assert out.split() == WANT
