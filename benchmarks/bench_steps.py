"""Steps per second of the reference model, of the C step natively (a C loop) and through cffi,
and of closed loops (SIL and FMU co-simulation), side by side in one run, as ratios to the
reference.

    python benchmarks/bench_steps.py [--steps 20000] [--json out.json]
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _example():
    path = ROOT / "examples" / "pendulum_fuzzy_gain.py"
    spec = importlib.util.spec_from_file_location("bench_example", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _inputs(n: int, T: float) -> list[list[float]]:
    return [[0.3 * math.sin(k * T), 0.3 * math.cos(k * T), 0.15 + 0.35 * math.sin(k * T),
             0.35 * math.cos(k * T), -0.35 * math.sin(k * T)] for k in range(n)]


NATIVE = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include "{name}.h"
int main(void)
{{
    static const smfc_real in[{n}][{n_in}] = {{ {rows} }};
    smfc_real out[{n_out}];
    {name}_t c;
    struct timespec t0, t1;
    double best = 1e30, sink = 0.0;
    int rep, k;
    {name}_init(&c);
    for (rep = 0; rep < 5; ++rep) {{
        clock_gettime(CLOCK_MONOTONIC, &t0);
        for (k = 0; k < {n}; ++k) {{
            {name}_step_v(&c, in[k], out);
            sink += (double)out[0];
        }}
        clock_gettime(CLOCK_MONOTONIC, &t1);
        {{
            double s = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
            best = s < best ? s : best;
        }}
    }}
    printf("%.17g %g\n", (double){n} / best, sink);
    return 0;
}}
"""


def _native_rate(plan, numeric: str, ins: list[list[float]], tmp: Path) -> float:
    """Steps per second of the generated C step in a C loop (-O2, strict flags)."""
    from smfc_fmi.build.cc import FP_FLAGS, STRICT_FLAGS, find_cc, run
    from smfc_fmi.codegen.render import write_controller

    d = tmp / f"native_{plan.name}_{numeric}"
    files = write_controller(plan, numeric, d)
    rows = ", ".join("{" + ", ".join(repr(v) for v in x) + "}" for x in ins)
    (d / "bench_native.c").write_text(NATIVE.format(
        name=plan.name, n=len(ins), n_in=len(ins[0]), n_out=len(plan.outputs), rows=rows))
    srcs = [str(p) for p in files if p.suffix == ".c" and not p.name.startswith("main_")]
    exe = d / "bench_native"
    run([find_cc(), *STRICT_FLAGS, "-Wno-conversion", *FP_FLAGS, "-O2", f"-I{d}", *srcs,
         str(d / "bench_native.c"), "-o", str(exe), "-lm"])
    return float(run([str(exe)]).split()[0])


def _rate(fn, n: int, repeat: int = 3) -> float:
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return n / best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()

    from smfc_fmi.build.cffi_build import build_controller
    from smfc_fmi.build.fmu import build_controller_fmu, plant_fmu
    from smfc_fmi.reference import ReferenceController
    from smfc_fmi.sim.fmu_component import FmuComponent
    from smfc_fmi.sim.loop import closed_loop
    from smfc_fmi.sim.sil import SteppedController

    ex = _example()
    results: dict[str, dict[str, float]] = {}
    tmp = Path(tempfile.mkdtemp(prefix="smfc_bench_"))
    for run in ex.EXPERIMENT.runs:
        plan = run.controller.lower()
        ins = _inputs(args.steps, plan.sample_time)
        row: dict[str, float] = {}
        ref = ReferenceController(plan)
        row["reference"] = _rate(lambda ref=ref, ins=ins: [ref.step(x) for x in ins], len(ins))
        for numeric in ("float64", "float32"):
            row[f"c_native_{numeric}"] = _native_rate(plan, numeric, ins, tmp)
        for numeric in ("float64", "float32"):
            c = build_controller(plan, numeric)
            row[f"cffi_{numeric}"] = _rate(lambda c=c, ins=ins: [c.step(x) for x in ins], len(ins))
        n_loop = int(round(run.stop_time / plan.sample_time))
        fmu = build_controller_fmu(plan, tmp / f"{plan.name}.fmu")

        def cosim(run=run, fmu=fmu, plan=plan):
            ctrl = FmuComponent(fmu, "c")
            plant = FmuComponent(plant_fmu(run.plant.name), "p", start_values=run.plant.parameters)
            closed_loop(run, ctrl, plant, plan.sample_time)
            ctrl.close()
            plant.close()

        def sil(run=run, plan=plan):
            plant = FmuComponent(plant_fmu(run.plant.name), "p", start_values=run.plant.parameters)
            closed_loop(run, SteppedController(plan, build_controller(plan, "float64")), plant,
                        plan.sample_time)
            plant.close()

        row["closed_loop_sil_float64"] = _rate(sil, n_loop, repeat=1)
        row["closed_loop_fmu_cosim"] = _rate(cosim, n_loop, repeat=1)
        results[run.name] = row

    cols = list(next(iter(results.values())))
    print(f"{'run':<15}" + "".join(f"{c:>24}" for c in cols))
    for name, row in results.items():
        print(f"{name:<15}" + "".join(f"{row[c]:>13.3g} ({row[c] / row['reference']:6.1f}x)"
                                      for c in cols))
    print("steps per second (ratio to the float64 reference model in the same run)")
    if args.json:
        args.json.write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    sys.exit(main())
