"""Where a target step's cycles go: the cycles of every profiled step (the model of
:mod:`.cortex_m3`, as :class:`~.emulate.Profiler` counts them), attributed to the function
whose code ran (self cycles, by the ELF's function symbols), summed over the steps.
(``benchmarks/profile_target.py`` prints it for an example run).
"""

from __future__ import annotations

import bisect
from collections import Counter
from collections.abc import Sequence
from typing import Any

from ..build import arm
from ..build.cc import run
from ..errors import SimulationError
from .build import TargetBuild
from .emulate import (
    Profiler,
    hung,
    instruction_budget,
    load_sequence,
    machine,
    reset_pc,
    run_bounded,
    steps_done,
)


def functions(tb: TargetBuild) -> tuple[list[int], list[str]]:
    """Start addresses (sorted) and names of the image's functions (text symbols)."""
    out = run([arm.tool(arm.find_arm_cc(), "nm"), "-n", str(tb.elf)])
    starts: list[int] = []
    names: list[str] = []
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[1] in "tTW" and not parts[2].startswith("$"):
            starts.append(int(parts[0], 16) & ~1)
            names.append(parts[2])
    return starts, names


class FunctionProfiler(Profiler):
    """A :class:`Profiler` that also sums the cycles of every executed block per function
    (``by_function``), and with the run-time library's helpers (``__*``: soft-float, long
    division) charged to the function that called them (``with_helpers``)."""

    def __init__(self, uc: Any, unicorn: Any, tb: TargetBuild) -> None:
        self.starts, self.names = functions(tb)
        self.by_function: Counter[str] = Counter()
        self.with_helpers: Counter[str] = Counter()
        self._caller = self._last = "?"
        super().__init__(uc, unicorn, tb.insns, tb.syms["smfc_bench_begin"],
                         tb.syms["smfc_bench_end"])

    def _block(self, uc_: object, address: int, size: int, _user: object) -> None:
        was_on = self._st[0]
        before = 0 if address == self._begin else self._st[2]
        super()._block(uc_, address, size, _user)
        if self._st[0]:
            k = bisect.bisect_right(self.starts, address) - 1
            name = self.names[k] if k >= 0 else "?"
            self._charge(name, self._st[2] - before)
        elif was_on:  # the step ended: the taken branch into smfc_bench_end, to the brancher
            self._charge(self._last, self.cycles[-1] - before)

    def _charge(self, name: str, cycles: int) -> None:
        if not name.startswith("__"):
            self._caller = name
        self._last = name
        self.by_function[name] += cycles
        self.with_helpers[self._caller] += cycles


def profile(tb: TargetBuild, inputs: Sequence[Sequence[int | float]],
            max_instructions: int | None = None
            ) -> tuple[Counter[str], Counter[str], list[int]]:
    """(self cycles per function and cycles with helpers charged to their callers, both summed
    over the steps, cycles of every step) of the harness image run on ``inputs`` (raw values),
    in at most ``max_instructions`` (default :func:`~.emulate.instruction_budget`)."""
    steps = len(inputs)
    uc, unicorn, _ = machine(tb.image)
    load_sequence(uc, tb, inputs)
    prof = FunctionProfiler(uc, unicorn, tb)
    budget = instruction_budget(steps) if max_instructions is None else max_instructions
    done = tb.syms["smfc_bench_done"]
    pc = run_bounded(uc, unicorn, reset_pc(tb.image), done, budget, tb.elf.name)
    if pc != done:
        raise hung(tb.elf.name, budget, pc, tb.syms, f"after {steps_done(uc)} of {steps} steps")
    if len(prof.cycles) != steps:
        raise SimulationError(f"{tb.elf.name}: {len(prof.cycles)} of {steps} steps profiled")
    return prof.by_function, prof.with_helpers, prof.cycles


def table(by_function: Counter[str], with_helpers: Counter[str], cycles: Sequence[int]) -> str:
    """The profile as text: cycles per step of every function, self and with helpers charged
    to it, largest first."""
    n = max(len(cycles), 1)
    total = sum(by_function.values()) or 1
    rows = [f"{len(cycles)} steps, worst {max(cycles, default=0)} cycles, mean "
            f"{sum(cycles) / n:.0f}",
            f"{'function':36s} {'self/step':>9s} {'share':>6s} {'+helpers':>9s} {'share':>6s}"]
    names = sorted(by_function, key=lambda f: (-with_helpers[f], -by_function[f], f))
    rows += [f"{f:36s} {by_function[f] / n:9.0f} {by_function[f] / total:6.1%} "
             f"{with_helpers[f] / n:9.0f} {with_helpers[f] / total:6.1%}" for f in names]
    return "\n".join(rows)


__all__ = ["FunctionProfiler", "functions", "profile", "table"]
