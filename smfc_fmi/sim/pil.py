"""Processor in the loop: the controller's target image on the emulated Cortex-M3
(:mod:`smfc_fmi.target.pil`) in the closed loop, the host build (SIL) in lockstep.

Values cross the boundary exactly as in SIL: the host build converts the double inputs to the
raw values the C sees (float32 or Q formats) and the raw outputs are scaled back, so PIL with
no computation delay equals SIL bit for bit. With ``delay=True`` the cycles each step took on
the core (nominal model, 100 MHz) become a computation delay: the plant keeps the previous
actuator value for that long within the sample, then gets the new one.
"""

from __future__ import annotations

import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..build.cffi_build import build_controller
from ..plan import Plan
from ..target.build import MCUS, actuated, build_target
from ..target.pil import PilSession
from .loop import Trajectory, closed_loop
from .metrics import summarize
from .plant import plant_component
from .record import output_scales
from .sil import SteppedController


class PilStepper:
    """A :class:`~smfc_fmi.sim.sil.Stepper` over the PIL image: doubles in, doubles out."""

    def __init__(self, plan: Plan, numeric: str, out_dir: Path, mcu: str = "lpc1768",
                 pwm: Sequence[str] | None = None) -> None:
        self.tb = build_target(plan, numeric, out_dir, mcu, pwm=pwm)
        self.host = build_controller(plan, numeric)  # its double boundary (conversions) only
        self.scale = output_scales(plan, self.host.fixed)
        self.clock_hz = float(MCUS[mcu]["clock_hz"])
        self.session = PilSession(self.tb)
        self.cycles: list[int] = []

    def step(self, inputs: Sequence[float]) -> tuple[tuple[float, ...], int]:
        y, flags, cycles = self.session.step(self.host.raw_inputs(inputs))
        self.cycles.append(cycles)
        return tuple(float(v) * s for v, s in zip(y, self.scale)), flags

    def reset(self) -> None:
        self.session = PilSession(self.tb)
        self.cycles = []

    def last_delay(self) -> float:
        """The computation time of the last step [s]."""
        return self.cycles[-1] / self.clock_hz if self.cycles else 0.0


def pil_run(run: Any, plan: Plan, numeric: str = "q16.16", delay: bool = False,
            out_dir: str | Path | None = None) -> tuple[Trajectory, dict[str, Any]]:
    """``run`` with the controller on the emulated core against the plant FMU, SIL in
    lockstep: the trajectory and a report (lockstep against SIL, cycles, the delay used)."""
    with tempfile.TemporaryDirectory(prefix="smfc_pil_") as td:
        stepper = PilStepper(plan, numeric, Path(out_dir) if out_dir else Path(td),
                             pwm=actuated(run))
        ctrl = SteppedController(plan, stepper, build_controller(plan, numeric))
        plant = plant_component(run.plant)
        try:
            traj = closed_loop(run, ctrl, plant, plan.sample_time, None,
                               delay=stepper.last_delay if delay else None)
        finally:
            plant.close()
    rep: dict[str, Any] = {"numeric": numeric, "computation_delay": delay,
                           "vs_sil": ctrl.lockstep.report(),
                           "cycles_per_step": max(stepper.cycles, default=0),
                           "cycles_per_step_mean": (sum(stepper.cycles) / len(stepper.cycles)
                                                    if stepper.cycles else 0.0)}
    return traj, rep


def pil_summary(run: Any, plan: Plan, numeric: str, sil_traj: Trajectory,
                out: Path | None = None) -> dict[str, Any]:
    """PIL of ``run`` without and with the computation delay: each against SIL (per step and
    as trajectories, ``sil_traj`` being the SIL run of the same numeric), the metrics of both
    and how much the delay changes them; with ``out``, both trajectories as CSV there."""
    traj, rep = pil_run(run, plan, numeric)
    d_traj, d_rep = pil_run(run, plan, numeric, delay=True)
    common = [k for k in traj.columns if k in sil_traj.columns]
    m, m_d = summarize(run, traj), summarize(run, d_traj)
    if out is not None:
        traj.write_csv(out / f"{run.name}_pil_{numeric}.csv")
        d_traj.write_csv(out / f"{run.name}_pil_{numeric}_delay.csv")
    return {**rep,
            "vs_sil_trajectory_max_abs_diff": max(
                float(abs(traj[k] - sil_traj[k]).max()) for k in common),
            "metrics": m, "metrics_with_delay": m_d,
            "delay_changes": {k: d - v for k, v in m.items()
                              if isinstance(v, float) and isinstance(d := m_d.get(k), float)}}


__all__ = ["PilStepper", "pil_run", "pil_summary"]
