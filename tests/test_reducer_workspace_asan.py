"""Every type reducer reads and writes only its documented arrays: the rule arrays of n elements
and SMFC_TR_WORK(n) workspace slots, each its own exactly sized malloc under ASan/UBSan, so a
read one past any of them (a loop bound off by one in a sweep or a polish) is a sanitizer
error. float64 results equal the reference's type_reduce bit for bit; q16.16 results lie in
[min c_lo, max c_hi] (Q16.16 consequents, Q2.30 firings)."""
from __future__ import annotations

import random
from pathlib import Path

import pytest
from test_generic_engines_asan import run_harness

from smfc_fmi import catalog
from smfc_fmi.fuzzy.reducers import type_reduce

pytestmark = pytest.mark.c

#: (n, seed) of the random rule bases (n = 1 and 2 are the edge cases of the sweeps)
CASES = [(1, 1), (2, 2), (3, 3), (5, 4), (8, 5), (13, 6)]
METHODS = tuple(catalog.REDUCERS)

HARNESS = r"""
#include <stdio.h>
#include <stdlib.h>
#include "smfc_runtime.h"
#if defined(SMFC_NUMERIC_FIXED)
#include "smfc_tr_q.h"
#define REDUCE smfc_tr_reduce_q
typedef smfc_tr_slot_q slot;
typedef smfc_q value;
#else
#include "smfc_tr.h"
#define REDUCE smfc_tr_reduce_f
typedef smfc_tr_slot_f slot;
typedef smfc_real value;
#endif
static value *copy(const double *v, size_t n, double scale)
{
    value *p = malloc(n * sizeof *p);
    size_t i;
    for (i = 0; i < n; i++) {
        p[i] = (value)(v[i] * scale);
    }
    return p;
}
int main(void)
{
    static const int methods[] = {@METHODS@};
    static const size_t sizes[] = {@SIZES@};
    static const double data[] = {@DATA@};
    size_t c, k, off = 0;
#if defined(SMFC_NUMERIC_FIXED)
    const double sc = 65536.0, sf = 1073741824.0;
#else
    const double sc = 1.0, sf = 1.0;
#endif
    for (c = 0; c < sizeof sizes / sizeof sizes[0]; c++) {
        const size_t n = sizes[c];
        value *cl = copy(data + off, n, sc), *ch = copy(data + off + n, n, sc);
        value *fl = copy(data + off + 2 * n, n, sf), *fh = copy(data + off + 3 * n, n, sf);
        off += 4 * n;
        for (k = 0; k < sizeof methods / sizeof methods[0]; k++) {
            slot *w = malloc(SMFC_TR_WORK(n) * sizeof *w);
            value yl, yr;
            const int rc = REDUCE((smfc_tr_method)methods[k], cl, ch, fl, fh, n,
                                  (value)(0.5 * sf), 0, 0, w, &yl, &yr);
            printf("%d %.17g %.17g\n", rc, (double)yl / sc, (double)yr / sc);
            free(w);
        }
        free(cl); free(ch); free(fl); free(fh);
    }
    return 0;
}
"""


def _case(n: int, seed: int) -> tuple[list[float], ...]:
    rng = random.Random(seed)
    c_lo = [round(rng.uniform(-3.0, 2.0), 4) for _ in range(n)]
    c_hi = [a + round(rng.uniform(0.0, 1.5), 4) for a in c_lo]
    f_lo = [round(rng.uniform(0.05, 0.6), 6) for _ in range(n)]
    f_hi = [a + round(rng.uniform(0.0, 0.4), 6) for a in f_lo]
    return c_lo, c_hi, f_lo, f_hi


def harness(cases: list[tuple[list[float], ...]]) -> str:
    """HARNESS running every method on each (c_lo, c_hi, f_lo, f_hi) of `cases`."""
    data = [v for case in cases for arr in case for v in arr]
    enums = ", ".join(catalog.REDUCERS[m].enum for m in METHODS)
    return (HARNESS.replace("@METHODS@", enums)
            .replace("@SIZES@", ", ".join(f"{len(case[0])}u" for case in cases))
            .replace("@DATA@", ", ".join(repr(v) for v in data)))


def rows_of(text: str) -> list[tuple[int, float, float]]:
    return [(int(a), float(b), float(c)) for a, b, c in (r.split() for r in text.splitlines())]


@pytest.mark.parametrize("numeric", ["float64", "q16.16"])
def test_reducers_stay_inside_their_arrays(numeric: str, tmp_path: Path) -> None:
    sources = ("smfc_tr_q.c", "smfc_fix.c") if numeric == "q16.16" else ("smfc_tr.c",)
    rows = rows_of(run_harness(tmp_path, numeric, harness([_case(n, s) for n, s in CASES]),
                                sources))
    assert len(rows) == len(CASES) * len(METHODS)
    for i, (n, seed) in enumerate(CASES):
        c_lo, c_hi, f_lo, f_hi = _case(n, seed)
        for j, m in enumerate(METHODS):
            rc, y_l, y_r = rows[i * len(METHODS) + j]
            assert rc == 0, (n, m, rc)
            if numeric == "float64":
                opts = {"q": 0.5} if m == "bmm" else {}
                assert (y_l, y_r) == type_reduce(m, c_lo, c_hi, f_lo, f_hi, **opts), (n, m)
            else:
                assert min(c_lo) - 2**-16 <= y_l <= y_r <= max(c_hi) + 2**-16, (n, m, y_l, y_r)
