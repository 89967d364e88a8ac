"""The LPC1768 (Cortex-M3) target: cross build (:mod:`.build`), emulation with unicorn
(:mod:`.emulate`), the cycle model (:mod:`.cortex_m3`) and the cost report (:mod:`.report`).

Nothing here simulates a closed loop: the recorded input sequence comes from
:mod:`smfc_fmi.sim.record` and :func:`smfc_fmi.sim.target.target_report` composes the whole
``smfc target`` report.
"""

from .build import MCUS, TARGET_NUMERICS, TargetBuild, build_target, render_skeleton
from .cortex_m3 import CYCLE_MODEL, cpu_share, insn_cost
from .emulate import Emulation, emulate
from .report import cost_report

__all__ = ["CYCLE_MODEL", "MCUS", "TARGET_NUMERICS", "Emulation", "TargetBuild", "build_target",
           "cost_report", "cpu_share", "emulate", "insn_cost", "render_skeleton"]
