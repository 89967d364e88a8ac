"""Cost of one sweep point (a closed loop with overrides, :func:`smfc_fmi.sim.evaluate.evaluate`)
per master, and the wall time of a small sweep in this process, in local processes and (with
``--dask``) on a Dask LocalCluster of the same size. Times are wall-clock medians; on a shared
machine they move with the load. Example::

    python benchmarks/bench_sweep.py [--example examples/pendulum_fuzzy_gain.py] \\
        [--run conventional] [--points 8] [--workers 2] [--dask]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import smfc_fmi as sf  # noqa: E402
from smfc_fmi.tuning.space import dimension  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--example", default="examples/pendulum_fuzzy_gain.py")
    ap.add_argument("--run", default="conventional")
    ap.add_argument("--param", default="lam")
    ap.add_argument("--points", type=int, default=8)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--dask", action="store_true")
    a = ap.parse_args()
    job = sf.make_job(a.example, a.run)
    run, plan = job.load()
    job.prepare()
    sf.evaluate(run, {}, "sil")  # build the cffi module too
    steps = round(run.stop_time / plan.sample_time)
    out: dict[str, float] = {"macro_steps_per_run": steps}
    for master in ("fmu", "sil"):
        ts = []
        for _ in range(a.repeats):
            t = time.perf_counter()
            sf.evaluate(run, {}, master, plan)
            ts.append(time.perf_counter() - t)
        out[f"{master}_s_per_run"] = statistics.median(ts)
        out[f"{master}_us_per_macro_step"] = statistics.median(ts) / steps * 1e6
    q = next(p for p in plan.parameters if p.name == a.param)
    dims = [dimension(a.param, q.value * 0.5, q.value * 1.5, a.points)]
    for label, kw in (("serial", {"workers": 1}), (f"processes_{a.workers}", {"workers": a.workers})):
        t = time.perf_counter()
        sf.sweep(job, dims, **kw)
        out[f"sweep_{label}_s"] = time.perf_counter() - t
    if a.dask:
        from distributed import LocalCluster

        with LocalCluster(n_workers=a.workers, threads_per_worker=1, dashboard_address=None) as c:
            sf.sweep(job, dims, scheduler=c.scheduler_address)  # workers load the SPEC
            t = time.perf_counter()
            sf.sweep(job, dims, scheduler=c.scheduler_address)
            out[f"sweep_dask_{a.workers}_s"] = time.perf_counter() - t
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
