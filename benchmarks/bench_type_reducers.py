"""Nanoseconds per call of each C type reducer (c_runtime/smfc_tr.c) at N = 9, 25, 49, 100 rules,
next to pyit2fls's EIASC (and this package's pure-Python reference) on the same inputs.

Two input families: random interval consequents (the headline numbers) and the same rule bases
with crisp consequents (c_hi = c_lo, the common case in controllers, where the y_r end reuses the
y_l sort order).

The C functions are timed inside C: a generated harness, compiled with the strict flags and
-O2 and run as a subprocess, loops each reducer over the same input sets (doubling the
repetitions until a run lasts --target-ms, best of 3), so no Python call overhead is counted.
pyit2fls and the Python reference are timed with time.perf_counter around a Python loop.

    python benchmarks/bench_type_reducers.py [--numeric float64] [--sets 64] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from smfc_fmi.build.cc import compile_objects, find_cc, run  # noqa: E402
from smfc_fmi.fuzzy import METHODS, type_reduce  # noqa: E402
from smfc_fmi.sim.sil_tr import write_sources  # noqa: E402

SIZES = (9, 25, 49, 100)

HARNESS = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "smfc_tr.h"

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

/* reps passes over the sets with method m: the elapsed ns (y_l + y_r summed into *sink) */
static double timed(smfc_tr_method m, const smfc_real *data, size_t sets, size_t n, size_t reps,
                    smfc_tr_slot_f *work, double *sink)
{
    size_t r, s;
    smfc_real yl, yr;
    double acc = 0.0;
    const double t0 = now_ns();
    for (r = 0; r < reps; r++) {
        for (s = 0; s < sets; s++) {
            const smfc_real *b = data + s * 4u * n;
            smfc_tr_reduce_f(m, b, b + n, b + 2u * n, b + 3u * n, n, SMFC_R(0.5), SMFC_R(0.0),
                             SMFC_R(0.0), work, &yl, &yr);
            acc += (double)yl + (double)yr;
        }
    }
    *sink += acc;
    return now_ns() - t0;
}

int main(int argc, char **argv)
{
    static const smfc_tr_method methods[9] = {SMFC_TR_KM, SMFC_TR_EKM, SMFC_TR_IASC,
                                              SMFC_TR_EIASC, SMFC_TR_SORTFREE, SMFC_TR_NT,
                                              SMFC_TR_BMM, SMFC_TR_FIRST_ORDER, SMFC_TR_WM};
    static const char *names[9] = {"km", "ekm", "iasc", "eiasc", "sortfree", "nt", "bmm",
                                   "first_order", "wm"};
    FILE *f;
    size_t sets, n, i, k;
    smfc_real *data;
    smfc_tr_slot_f *work;
    double target, sink = 0.0;
    if (argc != 3 || (f = fopen(argv[1], "r")) == NULL || fscanf(f, "%zu %zu", &sets, &n) != 2) {
        return 2;
    }
    target = atof(argv[2]) * 1e6;
    data = malloc(sets * 4u * n * sizeof(smfc_real));
    work = malloc(SMFC_TR_WORK(n) * sizeof(smfc_tr_slot_f));
    if (data == NULL || work == NULL) {
        return 2;
    }
    for (i = 0; i < sets * 4u * n; i++) {
        double d;
        if (fscanf(f, "%lf", &d) != 1) {
            return 2;
        }
        data[i] = (smfc_real)d;
    }
    fclose(f);
    for (k = 0; k < 9; k++) {
        size_t reps = 1, trial;
        double best = 1e300, dt;
        for (;;) { /* calibrate */
            dt = timed(methods[k], data, sets, n, reps, work, &sink);
            if (dt >= target || reps > ((size_t)1 << 30)) {
                break;
            }
            reps *= 2u;
        }
        for (trial = 0; trial < 3; trial++) {
            dt = timed(methods[k], data, sets, n, reps, work, &sink) / ((double)reps * (double)sets);
            if (dt < best) {
                best = dt;
            }
        }
        printf("%s %.3f\n", names[k], best);
    }
    fprintf(stderr, "checksum %g\n", sink);
    free(data);
    free(work);
    return 0;
}
"""


def make_sets(n: int, sets: int, seed: int) -> list[tuple[list[float], ...]]:
    """Random rule bases: unsorted interval consequents, ~20% unfired rules, f_lo = f_hi * u."""
    rng = random.Random(seed * 1000 + n)
    out = []
    for _ in range(sets):
        cl = [rng.uniform(-1.0, 1.0) for _ in range(n)]
        ch = [c + rng.uniform(0.0, 0.3) for c in cl]
        fh = [0.0 if rng.random() < 0.2 else rng.random() for _ in range(n)]
        fl = [f * rng.random() for f in fh]
        out.append((cl, ch, fl, fh))
    return out


def crisp_sets(sets: list[tuple[list[float], ...]]) -> list[tuple[list[float], ...]]:
    """The same rule bases with crisp consequents: c_hi = c_lo."""
    return [(cl, list(cl), fl, fh) for cl, _ch, fl, fh in sets]


def build_harness(numeric: str, work: Path, cc: str | None) -> Path:
    src = write_sources(work / "src", numeric)
    (src / "bench_main.c").write_text(HARNESS, encoding="utf-8")
    objs = compile_objects([src / "smfc_tr.c", src / "bench_main.c"], work / "obj", include=[src],
                           cc=cc, pic=False, opt="-O2")
    exe = work / "bench_tr"
    run([find_cc(cc), *map(str, objs), "-lm", "-o", str(exe)])
    return exe


def time_c(exe: Path, sets: list[tuple[list[float], ...]], work: Path, target_ms: float) -> dict[str, float]:
    n = len(sets[0][0])
    path = work / f"sets_{n}.txt"
    with path.open("w") as f:
        f.write(f"{len(sets)} {n}\n")
        for arrs in sets:
            for a in arrs:
                f.write(" ".join(repr(v) for v in a) + "\n")
    out = subprocess.run([str(exe), str(path), str(target_ms)], capture_output=True, text=True, check=True)
    return {name: float(v) for name, v in (line.split() for line in out.stdout.splitlines())}


def time_py(fn, calls: list, min_s: float = 0.2) -> float:
    """ns per call of fn(*args) over the argument tuples, best of 3."""
    reps = 1
    while True:
        t0 = time.perf_counter()
        for _ in range(reps):
            for a in calls:
                fn(*a)
        if time.perf_counter() - t0 >= min_s / 3 or reps > 1 << 20:
            break
        reps *= 2
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        for _ in range(reps):
            for a in calls:
                fn(*a)
        best = min(best, (time.perf_counter() - t0) / (reps * len(calls)))
    return best * 1e9


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--numeric", choices=("float64", "float32"), default="float64")
    ap.add_argument("--sets", type=int, default=64, help="input sets per N (cycled in the loop)")
    ap.add_argument("--target-ms", type=float, default=100.0, help="C: run length per measurement")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--cc", default=None)
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()

    try:
        import numpy as np
        from pyit2fls import EIASC_algorithm
    except ImportError:
        EIASC_algorithm = None
        print("pyit2fls is not installed (pip install pyit2fls): its column is left out")

    res: dict = {"numeric": args.numeric, "sizes": list(SIZES), "c_ns": {m: {} for m in METHODS},
                 "c_ns_crisp": {m: {} for m in METHODS},
                 "python_eiasc_ns": {}, "pyit2fls_eiasc_ns": {}, "ratio_pyit2fls_to_c_eiasc": {},
                 "pyit2fls_eiasc_ns_crisp": {}, "ratio_pyit2fls_to_c_eiasc_crisp": {},
                 "pyit2fls_max_abs_diff": {},
                 "method": "C: generated harness, -O2 + strict flags, C loop over the input sets; "
                           "Python: perf_counter around a Python loop"}
    with tempfile.TemporaryDirectory(prefix="smfc_bench_tr_") as tmp:
        work = Path(tmp)
        exe = build_harness(args.numeric, work, args.cc)
        for n in SIZES:
            sets = make_sets(n, args.sets, args.seed)
            for key, family in (("", sets), ("_crisp", crisp_sets(sets))):
                for m, ns in time_c(exe, family, work, args.target_ms).items():
                    res["c_ns" + key][m][n] = ns
                if EIASC_algorithm is not None:
                    intervals = [np.array(list(zip(*s))) for s in family]
                    py = time_py(EIASC_algorithm, [(iv,) for iv in intervals])
                    res["pyit2fls_eiasc_ns" + key][n] = py
                    res["ratio_pyit2fls_to_c_eiasc" + key][n] = py / res["c_ns" + key]["eiasc"][n]
            res["python_eiasc_ns"][n] = time_py(lambda *a: type_reduce("eiasc", *a), sets[:16])
            if EIASC_algorithm is not None:
                intervals = [np.array(list(zip(*s))) for s in sets]
                res["pyit2fls_max_abs_diff"][n] = max(
                    max(abs(a - b) for a, b in zip(EIASC_algorithm(iv), type_reduce("eiasc", *s)))
                    for iv, s in zip(intervals, sets))

    def row(label: str, vals: dict, fmt: str) -> str:
        return label.ljust(22) + "".join(f"{vals[n]:{12}{fmt}}" for n in SIZES)

    for key, title in (("", "random interval consequents"), ("_crisp", "crisp consequents (c_hi = c_lo)")):
        print(f"\nns per call ({args.numeric}), {title}; C timed in a C loop over {args.sets} input sets")
        print("method".ljust(22) + "".join(f"N={n}".rjust(12) for n in SIZES))
        for m in METHODS:
            print(row(f"C {m}", res["c_ns" + key][m], ".1f"))
        if not key:
            print(row("Python ref eiasc", res["python_eiasc_ns"], ".0f"))
        if res["pyit2fls_eiasc_ns" + key]:
            print(row("pyit2fls EIASC", res["pyit2fls_eiasc_ns" + key], ".0f"))
            print(row("pyit2fls / C eiasc", res["ratio_pyit2fls_to_c_eiasc" + key], ".0f"))
            if not key:
                print(row("|pyit2fls - ours|", res["pyit2fls_max_abs_diff"], ".1e"))
    if args.json:
        args.json.write_text(json.dumps(res, indent=2) + "\n")


if __name__ == "__main__":
    main()
