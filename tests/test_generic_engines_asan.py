"""The generic fuzzy engines that generated steps reach only for some systems, run under
-fsanitize=address,undefined with every membership-function table, grade buffer and firing
buffer in its own heap allocation of exactly its size: a read of mfs[n_mfs] or a write of a
grade past the buffer is a sanitizer report (a sentinel MF would not do: a grade computed past
an input's table lands in a slot no rule reads).

Fixed point (c_runtime/smfc_fuzzy_q.c): smfc_t1_wavg_q and smfc_t1_tsk_q on Q2.30 grades;
float IT2 (c_runtime/smfc_fzx.c): smfc_it2_eval_f. Each system: two inputs, grades 1, 1/2
and 0 (right shoulders), rules firing 1 and 1/2 on outputs 1000 and 4000 and a silent rule
on -9999, so y = (1000 + 2000) / 1.5 = 2000 exactly (Q16.16 raw: 2000, float: 2000.0)."""

from __future__ import annotations

import shutil
import subprocess
from collections.abc import Sequence
from pathlib import Path

import pytest

from smfc_fmi.build.cc import SANITIZE_FLAGS
from smfc_fmi.codegen.render import render_config
from smfc_fmi.paths import runtime_dir

pytestmark = pytest.mark.c

#: C: DUP(a, n), a heap copy of exactly n elements of a (the sanitizer sees every overrun)
HEAP_DUP = r"""/* a heap copy of exactly n elements of size `size` */
static void *dup(const void *p, size_t n, size_t size)
{
    void *q = malloc(n * size);
    if (q == NULL) {
        exit(2);
    }
    memcpy(q, p, n * size);
    return q;
}
#define DUP(a, n) dup((a), (n), sizeof *(a))
"""

HARNESS = r"""
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#ifdef ENGINE_Q
#include "smfc_fuzzy_q.h"
typedef smfc_mf_q mf_t;
typedef smfc_t1_input_q input_t;
typedef smfc_q value_t;
#else
#include "smfc_fzx.h"
typedef smfc_it2_mf_f mf_t;
typedef smfc_it2_input_f input_t;
typedef smfc_real value_t;
#endif

@HEAP_DUP@
int main(void)
{
#ifdef ENGINE_Q
    /* right shoulders clip01(((x - a) k) >> sh) in Q2.30 at x = 2^30 */
    static const mf_t mf0[3] = {{SMFC_MF_RSHOULDER, {0, 1, 0, 0}, {0, 0}},
                                {SMFC_MF_RSHOULDER, {0, 1, 0, 0}, {1, 0}},
                                {SMFC_MF_RSHOULDER, {1 << 30, 1, 0, 0}, {0, 0}}};
    static const mf_t mf1[1] = {{SMFC_MF_RSHOULDER, {0, 1, 0, 0}, {0, 0}}};
    const value_t x0[2] = {1 << 30, 1 << 30};
#else
    /* right shoulders clip((x - a) k) at x = 0, type-1 MFs in an IT2 table: [mu, mu] */
    static const mf_t mf0[3] = {{{SMFC_MF_RSHOULDER, {-10.0, 1.0, 0.0, 0.0}}, {0.0, 0.0}},
                                {{SMFC_MF_RSHOULDER, {-0.5, 1.0, 0.0, 0.0}}, {0.0, 0.0}},
                                {{SMFC_MF_RSHOULDER, {1.0, 1.0, 0.0, 0.0}}, {0.0, 0.0}}};
    static const mf_t mf1[1] = {{{SMFC_MF_RSHOULDER, {-10.0, 1.0, 0.0, 0.0}}, {0.0, 0.0}}};
    const value_t x0[2] = {0.0, 0.0};
#endif
    static const signed char ante0[6] = {0, 0, 1, -1, 2, 0};
    const value_t cons0[3] = {1000, 4000, -9999};
    input_t in0[2];
    input_t *in;
    const value_t *x = DUP(x0, 2);
    const value_t *cons = DUP(cons0, 3);
    unsigned flags;
    value_t y = 0;
    in0[0].mfs = DUP(mf0, 3);
    in0[0].n_mfs = 3;
    in0[1].mfs = DUP(mf1, 1);
    in0[1].n_mfs = 1;
    in = DUP(in0, 2);
#ifdef ENGINE_Q
    {
        smfc_t1_system_q fs0 = {2, NULL, 3, NULL, NULL, SMFC_TNORM_PROD, 12345};
        smfc_t1_system_q *fs = DUP(&fs0, 1);
        smfc_q *f = malloc(3 * sizeof *f);
        fs->inputs = in;
        fs->antecedents = DUP(ante0, 6);
        fs->consequents = cons;
        flags = smfc_t1_wavg_q(fs, x, &y);
        printf("wavg %u %ld\n", flags, (long)y);
        flags = smfc_t1_tsk_q(fs, NULL, x, f, &y);
        printf("tsk %u %ld %ld %ld %ld\n", flags, (long)y, (long)f[0], (long)f[1], (long)f[2]);
    }
#else
    {
        smfc_it2_system_f fs0 = {2, NULL, 3, NULL, NULL, NULL, SMFC_TNORM_PROD, SMFC_TR_KM,
                                 0.5, -7.0};
        smfc_it2_system_f *fs = DUP(&fs0, 1);
        smfc_it2_work_f w;
        value_t yl = 0.0, yr = 0.0;
        fs->inputs = in;
        fs->antecedents = DUP(ante0, 6);
        fs->c_lo = cons;
        fs->c_hi = DUP(cons0, 3);
        w.g_lo = malloc(4 * sizeof *w.g_lo); /* 3 + 1 grades */
        w.g_hi = malloc(4 * sizeof *w.g_hi);
        w.f_lo = malloc(3 * sizeof *w.f_lo);
        w.f_hi = malloc(3 * sizeof *w.f_hi);
        w.work = malloc(SMFC_TR_WORK_F(3) * sizeof *w.work);
        flags = smfc_it2_eval_f(fs, x, &w, &y, &yl, &yr);
        printf("it2 %u %.17g %.17g %.17g %.17g %.17g\n", flags, y, yl, yr, w.f_lo[1], w.f_hi[2]);
    }
#endif
    return 0;
}
""".replace("@HEAP_DUP@", HEAP_DUP)

#: engine -> (numeric, define, runtime sources, the expected output)
ENGINES = {
    "fixed": ("q16.16", "-DENGINE_Q", ("smfc_fix.c", "smfc_fuzzy_q.c"),
              f"wavg 0 2000\ntsk 0 2000 {1 << 30} {1 << 29} 0\n"),
    "it2": ("float64", "-UENGINE_Q", ("smfc_fzx.c", "smfc_fuzzy.c", "smfc_tr.c"),
            "it2 0 2000 2000 2000 0.5 0\n"),
}


def run_harness(tmp_path: Path, numeric: str, harness: str, sources: Sequence[str],
                flags: Sequence[str] = ("-O1", *SANITIZE_FLAGS), timeout: float = 120) -> str:
    """`harness` (C, with main) compiled by gcc with `flags` and the c_runtime `sources` in
    `numeric`'s configuration, run: its stdout (a non-zero exit or any stderr fails)."""
    gcc = shutil.which("gcc")
    if gcc is None:
        pytest.fail("gcc is needed for the sanitizer build")
    for p in runtime_dir().glob("smfc_*"):
        shutil.copy(p, tmp_path)
    (tmp_path / "smfc_config.h").write_text(render_config(numeric), encoding="utf-8")
    (tmp_path / "harness.c").write_text(harness, encoding="utf-8")
    exe = tmp_path / "harness"
    subprocess.run([gcc, "-std=c99", "-g", *flags, f"-I{tmp_path}", str(tmp_path / "harness.c"),
                    *(str(tmp_path / s) for s in sources), "-lm", "-o", str(exe)],
                   check=True, capture_output=True, text=True)
    env = {"ASAN_OPTIONS": "detect_leaks=0:abort_on_error=0:exitcode=90",
           "UBSAN_OPTIONS": "print_stacktrace=1:halt_on_error=1:exitcode=91"}
    proc = subprocess.run([str(exe)], capture_output=True, text=True, timeout=timeout, env=env)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert proc.stderr == ""
    return proc.stdout


@pytest.mark.parametrize("engine", sorted(ENGINES))
def test_generic_engine_reads_no_table_past_its_end(engine: str, tmp_path: Path) -> None:
    numeric, define, sources, want = ENGINES[engine]
    assert run_harness(tmp_path, numeric, HARNESS, sources, ("-O1", *SANITIZE_FLAGS, define)) \
        == want
