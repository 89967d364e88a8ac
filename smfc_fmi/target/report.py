"""The cost report of a target build: sizes, stack, instructions and cycles per step, CPU
share, and the bit-exactness of the emulated outputs against the host build's."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .build import MCUS, TargetBuild
from .cortex_m3 import CYCLE_MODEL, FLASH_MISS
from .emulate import Emulation, bits

#: the libm symbols that must never appear in a target image
LIBM = frozenset({"sin", "cos", "exp", "sinf", "cosf", "expf", "tanh", "tanhf", "sqrt", "sqrtf",
                  "pow", "powf", "__fpclassifyf", "__fpclassifyd"})


def mismatched_steps(numeric: str, host_outputs: Sequence[Sequence[int | float]],
                     host_flags: Sequence[int], em: Emulation) -> list[int]:
    """Steps where the emulated outputs or flags differ (bit for bit) from the host's."""
    host_bits = bits(numeric, host_outputs)
    tgt_bits = bits(numeric, em.outputs)
    return [k for k, (a, b, fa, fb) in enumerate(zip(host_bits, tgt_bits, host_flags, em.flags))
            if a != b or fa != fb]


def cost_report(tb: TargetBuild, em: Emulation, host_outputs: Sequence[Sequence[int | float]],
                host_flags: Sequence[int], sequence: str, mcu: str = "lpc1768") -> dict[str, Any]:
    """The numbers ``smfc target`` prints, also written to ``target.json`` in the build
    directory. ``host_outputs``/``host_flags`` are the host build's raw results on the inputs
    ``em`` ran; ``sequence`` says where those inputs came from."""
    plan, numeric, out_dir = tb.plan, tb.numeric, tb.out_dir
    mismatch = mismatched_steps(numeric, host_outputs, host_flags, em)
    clock = MCUS[mcu]["clock_hz"]
    period = float(plan.sample_time)
    cyc = max(em.cycles) if em.cycles else 0
    k_max = em.cycles.index(cyc) if em.cycles else 0
    worst_flash = max((c + FLASH_MISS * t for c, t in zip(em.cycles, em.taken_branches)),
                      default=0)
    libm = sorted(s for s in tb.undefined if s in LIBM)
    rep = {
        "controller": plan.name, "plan": plan.digest, "numeric": numeric, "mcu": mcu,
        "flash_bytes": tb.size.flash, "ram_bytes": tb.size.ram, "stack_bytes": em.stack_bytes,
        "skeleton_flash_bytes": tb.skeleton_size.flash, "skeleton_ram_bytes": tb.skeleton_size.ram,
        "instructions_per_step": max(em.instructions) if em.instructions else 0,
        "instructions_per_step_mean": (sum(em.instructions) / len(em.instructions)
                                       if em.instructions else 0.0),
        "cycles_per_step": cyc, "cycles_per_step_mean": (sum(em.cycles) / len(em.cycles)
                                                         if em.cycles else 0.0),
        "cycles_per_step_flash_worst": worst_flash, "worst_step": k_max,
        "clock_hz": clock, "period_s": period, "cpu_share": cyc / (clock * period),
        "cpu_share_at_15ms": cyc / (clock * 0.015),
        "steps": len(host_outputs), "profiled_steps": len(em.cycles), "sequence": sequence,
        "bit_exact": not mismatch, "mismatched_steps": len(mismatch),
        "first_mismatch": mismatch[0] if mismatch else None,
        "libm_calls": libm, "cycle_model": CYCLE_MODEL,
        "sections": tb.size.sections, "out_dir": str(Path(out_dir)),
    }
    (Path(out_dir) / "target.json").write_text(json.dumps(rep, indent=1, sort_keys=True) + "\n")
    return rep


__all__ = ["LIBM", "cost_report", "mismatched_steps"]
