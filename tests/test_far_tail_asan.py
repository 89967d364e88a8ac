"""The far-tail recomputation of a fixed-point type-1 system (c_runtime/smfc_fuzzy_q.c
smfc_t1_far_q) under -fsanitize=address,undefined with the input table, each MF table, the
inputs, the rule tables and the firing buffer in heap blocks of exactly their sizes: its
loops over the inputs, their MFs and the rules read nothing past them. One input, two
Gaussians whose grades at x are about 2^-40 and 2^-41 (far below a Q2.30 LSB), rules on 1000
and 4000: y is their average weighted by the exact grade ratio, f the grades scaled by the
larger one (Q2.30: 1 and about 1/2)."""

from __future__ import annotations

from pathlib import Path

import pytest
from test_fix_q_exact import QMAX, exp2n, round_shr
from test_generic_engines_asan import HEAP_DUP, run_harness

pytestmark = pytest.mark.c

S = (850_000_000, 860_000_000)  # Gaussian coefficients (shift 30); x - m = 2^32 - 2

HARNESS = r"""
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "smfc_fuzzy_q.h"
@HEAP_DUP@
int main(void)
{
    static const smfc_mf_q mf0[2] = {{SMFC_MF_GAUSS, {-2147483647, @S0@, 0, 0}, {30, 0}},
                                     {SMFC_MF_GAUSS, {-2147483647, @S1@, 0, 0}, {30, 0}}};
    static const signed char ante0[2] = {0, 1};
    const smfc_q cons0[2] = {1000, 4000};
    const smfc_q x0[1] = {2147483647};
    smfc_t1_input_q in0[1];
    smfc_t1_system_q fs0 = {1, NULL, 2, NULL, NULL, SMFC_TNORM_PROD, 12345};
    smfc_t1_system_q *fs = DUP(&fs0, 1);
    smfc_q *f = malloc(2 * sizeof *f);
    smfc_q y = 0;
    unsigned flags;
    in0[0].mfs = DUP(mf0, 2);
    in0[0].n_mfs = 2;
    fs->inputs = DUP(in0, 1);
    fs->antecedents = DUP(ante0, 2);
    fs->consequents = DUP(cons0, 2);
    flags = smfc_t1_far_q(fs, NULL, DUP(x0, 1), f, &y);
    printf("%u %ld %ld %ld\n", flags, (long)y, (long)f[0], (long)f[1]);
    return 0;
}
""".replace("@HEAP_DUP@", HEAP_DUP)


def test_far_tail_reads_only_its_tables(tmp_path: Path) -> None:
    out = run_harness(tmp_path, "q16.16", HARNESS.replace("@S0@", str(S[0]))
                      .replace("@S1@", str(S[1])), ("smfc_fix.c", "smfc_fuzzy_q.c"))
    flags, y, f0, f1 = (int(v) for v in out.split())
    # the grades as mantissa 2^-frac and exponent (smfc_gauss_me_q)
    grades = []
    for s in S:
        t = round_shr(round_shr((2 * QMAX) * s, 30) ** 2, 26)
        grades.append((exp2n(t & 0xFFFFFFFF), t >> 32))
    e = min(g[1] for g in grades)
    assert 38 <= e <= 42 and grades[1][1] > e  # far below 2^-31, different exponents
    assert flags == 0 and f0 == grades[0][0] >> (grades[0][1] - e)
    assert f1 == round_shr(grades[1][0], grades[1][1] - e)
    assert abs(y - (1000 * f0 + 4000 * f1) / (f0 + f1)) <= 0.5
