"""``smfc target``: the generated controller on an emulated LPC1768 (Cortex-M3), its cost and
a bit-exactness check against the host build, composed from :mod:`smfc_fmi.sim.record` (the
closed-loop sequence) and :mod:`smfc_fmi.target` (cross build, emulation, cycle model)."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from ..plan import Plan
from ..target.build import actuated, build_target, check_numeric
from ..target.cortex_m3 import MAX_SHARE
from ..target.emulate import emulate
from ..target.report import cost_report
from .record import record


def target_report(plan: Plan, numeric: str, out_dir: str | Path, run: Any = None,
                  mcu: str = "lpc1768", steps: int | None = None,
                  profile_steps: int | None = None, cc: str | None = None,
                  period: float | None = None, max_share: float = MAX_SHARE,
                  progress: Callable[[str, float], None] | None = None,
                  full_scale: Mapping[str, float] | None = None,
                  fault_action: str = "zero") -> dict[str, Any]:
    """Build, record, emulate and measure: the numbers ``smfc target`` prints.

    The bit-exactness check covers every recorded step; instructions and cycles are counted
    on the first ``profile_steps`` steps (all when None; the profiler costs ~1 us per basic
    block in Python, so a 10000-step run takes seconds). Shares are of the plan's sample time
    and, when given, of ``period``; the report ``fits`` when the pessimistic worst step takes
    at most ``max_share`` of the sample time. ``progress(stage, fraction)`` reports the
    emulation runs ("bit-exactness", "profile"). ``full_scale``/``fault_action`` configure the
    integration skeleton (:func:`smfc_fmi.target.build.render_skeleton`), whose PWM outputs
    are the ones ``run`` actuates its plant with."""
    check_numeric(numeric)
    tb = build_target(plan, numeric, out_dir, mcu, cc, full_scale=full_scale,
                      fault_action=fault_action, pwm=actuated(run))
    rec = record(plan, numeric, run, steps)

    def stage(name: str) -> Callable[[float], None] | None:
        return None if progress is None else (lambda frac: progress(name, frac))

    # one profiled run gives both when every step is profiled (the profiler's flash-read hook
    # executes exactly: smfc_fmi.target.emulate.clear_stale_it)
    em = emulate(tb, rec.inputs, profile=profile_steps is None,
                 progress=stage("bit-exactness" if profile_steps is not None else "profile"))
    if profile_steps is not None:
        prof = emulate(tb, rec.inputs[:profile_steps], profile=True, progress=stage("profile"))
        em.instructions, em.cycles, em.taken_branches, em.flash_reads = (
            prof.instructions, prof.cycles, prof.taken_branches, prof.flash_reads)
    return cost_report(tb, em, rec.outputs, rec.flags, rec.source, mcu, period=period,
                       max_share=max_share)


__all__ = ["target_report"]
