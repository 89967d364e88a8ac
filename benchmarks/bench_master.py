"""Cost of a co-simulation macro step, side by side in one run (CPU time, median of repeats),
for one run of an example (default: the pendulum's fuzzy_gain, controller and plant FMUs):

- ``c``: the compiled master (:class:`smfc_fmi.sim.cmaster.CompiledMaster`) loaded once,
  ``--runs`` runs per call: the cost of a sweep or tuning evaluation;
- ``c_single``: :func:`smfc_fmi.sim.cmaster.run_compiled` of one run, everything included
  (FMU extraction and loading, the reference functions evaluated in Python);
- ``python``: the Python master (:func:`smfc_fmi.sim.loop.closed_loop` on fmpy's FMU
  classes), the FMUs instantiated before the clock starts;
- ``fmpy_plant``: ``fmpy.simulate_fmu`` of the plant FMU alone (same step, no controller).

Ratios are to ``c``; the target of issue 13 is ``c`` <= 1 us per macro step. Then the same
for a System (``--system``, default examples/two_pendulums.py: two controller and two plant
FMUs, a source, two channels), in each master (Gauss–Seidel, Jacobi): ``c``
(:class:`smfc_fmi.sim.csystem.CompiledSystemMaster` loaded once, ``--runs`` runs per call),
``c_single`` (:func:`smfc_fmi.sim.csystem.run_system_compiled`, everything included) and
``python`` (:func:`smfc_fmi.sim.system_master.simulate_system`, the components opened before
the clock starts). Example::

    python benchmarks/bench_master.py [--example examples/pendulum_fuzzy_gain.py] [--run fuzzy_gain]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from smfc_fmi.build.fmu import controller_fmu  # noqa: E402
from smfc_fmi.describe.system import System  # noqa: E402
from smfc_fmi.sim.cmaster import CompiledMaster, run_compiled, steps_of  # noqa: E402
from smfc_fmi.sim.csystem import CompiledSystemMaster, run_system_compiled  # noqa: E402
from smfc_fmi.sim.fmu_component import FmuComponent  # noqa: E402
from smfc_fmi.sim.loop import closed_loop  # noqa: E402
from smfc_fmi.sim.plant import plant_component, plant_fmu_file  # noqa: E402
from smfc_fmi.sim.system_master import open_components, simulate_system  # noqa: E402
from smfc_fmi.spec_file import load_spec  # noqa: E402


def _median_cpu(fn: Callable[[Any], object], repeats: int,
                setup: Callable[[], Any] = lambda: None) -> float:
    """Median CPU seconds of ``fn(setup())``, ``setup`` outside the clock."""
    times = []
    for _ in range(repeats):
        arg = setup()
        t0 = time.process_time()
        fn(arg)
        times.append(time.process_time() - t0)
    return statistics.median(times)


def _system_cost(s: System, runs: int, repeats: int) -> dict:
    """µs per macro step of ``s`` on each master (its own exchange)."""
    steps = steps_of(s.name, s.stop_time, float(s.step or 0.0))
    with CompiledSystemMaster(s) as m:
        m.run([{}])  # warm
        c = _median_cpu(lambda _: m.run([{}] * runs), repeats)
    c_single = _median_cpu(lambda _: run_system_compiled(s), repeats)

    def python(comps: dict) -> None:
        try:
            simulate_system(s, comps)
        finally:
            for comp in comps.values():
                comp.close()

    py = _median_cpu(python, repeats, lambda: open_components(s))
    us = {"c": 1e6 * c / (runs * steps), "c_single": 1e6 * c_single / steps,
          "python": 1e6 * py / steps}
    return {"steps": steps, "us_per_macro_step": us,
            "ratio_to_c": {k: v / us["c"] for k, v in us.items()}}


def system_costs(system: System, runs: int, repeats: int) -> dict:
    """µs per macro step of ``system`` on each master, Gauss–Seidel and Jacobi."""
    return {m: _system_cost(system.with_master(m), runs, repeats)
            for m in ("gauss-seidel", "jacobi")}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--example", default=str(ROOT / "examples" / "pendulum_fuzzy_gain.py"))
    ap.add_argument("--run", default=None, help="run of the example (default: the first)")
    ap.add_argument("--stop-time", type=float, default=None, help="shorter runs (tests)")
    ap.add_argument("--runs", type=int, default=20, help="runs per compiled-master call")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--system", default=str(ROOT / "examples" / "two_pendulums.py"),
                    help="an example whose first entry is a System")
    args = ap.parse_args()
    exp = load_spec(args.example).experiment
    assert exp is not None, f"{args.example} declares no EXPERIMENT"
    run = exp.run(args.run) if args.run else exp.runs[0]
    if args.stop_time is not None:
        run = replace(run, stop_time=args.stop_time)
    plan = run.controller.lower()
    h = plan.sample_time
    steps = steps_of(run.name, run.stop_time, h)
    ctrl_path, plant_path = controller_fmu(plan), plant_fmu_file(run.plant)

    with CompiledMaster(run, ctrl_path, plant_path) as m:
        m.run_overrides([{}])  # warm
        c = _median_cpu(lambda _: m.run_overrides([{}] * args.runs), args.repeats)
    c_single = _median_cpu(lambda _: run_compiled(run, controller=ctrl_path, plant=plant_path),
                           args.repeats)

    def components() -> tuple[Any, Any]:
        return FmuComponent(ctrl_path, "controller"), plant_component(run.plant, plant_path)

    def python(pair: tuple[Any, Any]) -> None:
        try:
            closed_loop(run, pair[0], pair[1], h)
        finally:
            pair[0].close()
            pair[1].close()

    py = _median_cpu(python, args.repeats, components)

    from fmpy import simulate_fmu

    def fmpy_plant(_: None) -> None:
        simulate_fmu(str(plant_path), start_time=0.0, stop_time=run.stop_time, step_size=h,
                     output_interval=h, start_values=dict(run.plant.start_values))

    fm = _median_cpu(fmpy_plant, args.repeats)
    us = {"c": 1e6 * c / (args.runs * steps), "c_single": 1e6 * c_single / steps,
          "python": 1e6 * py / steps, "fmpy_plant": 1e6 * fm / steps}
    sys_exp = load_spec(args.system).experiment
    assert sys_exp is not None and isinstance(sys_exp.runs[0], System), \
        f"{args.system}: the first entry is not a System"
    system = sys_exp.runs[0]
    if args.stop_time is not None:
        system = replace(system, stop_time=args.stop_time)
    print(json.dumps({"example": Path(args.example).stem, "run": run.name, "steps": steps,
                      "runs_per_call": args.runs, "us_per_macro_step": us,
                      "ratio_to_c": {k: v / us["c"] for k, v in us.items()},
                      "target_us": 1.0, "meets_target": us["c"] <= 1.0,
                      "system": {"example": Path(args.system).stem, "name": system.name,
                                 **system_costs(system, args.runs, args.repeats)}}, indent=2))


if __name__ == "__main__":
    main()
