"""Processor in the loop: the controller's image (``pil_NAME.elf``) on the emulated Cortex-M3,
stepped one sample at a time by the host.

The core runs until it reaches ``smfc_pil_wait``; :meth:`PilSession.step` writes one sample of
raw inputs into the test window, resumes it, and stops it at the next ``smfc_pil_wait``: the
outputs and flags the image wrote, and the cycles of the step (:class:`~.emulate.Profiler`),
which the closed loop can turn into a computation delay.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence

from ..build import arm
from ..errors import SimulationError
from .build import TargetBuild, is_fixed
from .cortex_m3 import insn_cost
from .emulate import (
    INIT_INSTRUCTIONS,
    IO_BASE,
    IO_MAGIC,
    STEP_INSTRUCTIONS,
    Profiler,
    hung,
    machine,
    reset_pc,
    run_bounded,
)


class PilSession:
    """One emulated core running the PIL image of ``tb`` (its state persists across steps);
    the start-up may execute ``init_instructions``, each step ``step_instructions``: an image
    that needs more is reported as hung."""

    def __init__(self, tb: TargetBuild, step_instructions: int = STEP_INSTRUCTIONS,
                 init_instructions: int = INIT_INSTRUCTIONS) -> None:
        if tb.pil_elf is None:
            raise SimulationError(f"{tb.plan.name}: the target build has no PIL image")
        self.tb = tb
        self.n_in, self.n_out = len(tb.plan.inputs), len(tb.plan.outputs)
        self._fmt = "i" if is_fixed(tb.numeric) else "f"
        image = arm.binary(tb.pil_elf)
        self._syms = syms = arm.symbols(tb.pil_elf)
        self.step_instructions = step_instructions
        insns = {a: (n, *insn_cost(m, o)) for a, n, m, o in arm.disassembly(tb.pil_elf)}
        self.uc, self._unicorn, _ = machine(image)
        unicorn = self._unicorn
        self.uc.mem_map(IO_BASE, 0x1000)
        self.uc.mem_write(IO_BASE, struct.pack("<I", IO_MAGIC))
        self.profiler = Profiler(self.uc, unicorn, insns, syms["smfc_bench_begin"],
                                 syms["smfc_bench_end"], flash_reads=False)  # exact execution
        self._wait = syms["smfc_pil_wait"]
        self._armed = True
        self._waiting = False
        self.steps = 0
        self.uc.hook_add(unicorn.UC_HOOK_CODE, self._at_wait, begin=self._wait, end=self._wait)
        # init, up to the first smfc_pil_wait
        self._run(reset_pc(image), init_instructions, "in the start-up")

    def _at_wait(self, uc_: object, address: int, size: int, _user: object) -> None:
        if self._armed:
            self._waiting = True
            self.uc.emu_stop()
        self._armed = True

    def _run(self, start: int, budget: int, when: str) -> None:
        self._waiting = False
        name = f"PIL image of {self.tb.plan.name}"
        pc = run_bounded(self.uc, self._unicorn, start, 0xFFFFFFFE, budget, name)
        if not self._waiting:
            raise hung(name, budget, pc, self._syms, when)

    def step(self, raw: Sequence[int | float]) -> tuple[tuple[int | float, ...], int, int]:
        """One sample on raw inputs: (raw outputs, flags, cycles of the step)."""
        if len(raw) != self.n_in:
            raise SimulationError(f"PIL step: expected {self.n_in} inputs, got {len(raw)}")
        base = IO_BASE + 16
        self.uc.mem_write(base, struct.pack(f"<{self.n_in}{self._fmt}", *raw))
        self._armed = False  # the resume point itself is smfc_pil_wait
        self._run(self._wait | 1, self.step_instructions, f"in step {self.steps + 1}")
        done, flags = struct.unpack("<2I", self.uc.mem_read(IO_BASE + 4, 8))
        self.steps += 1
        if done != self.steps or len(self.profiler.cycles) != self.steps:
            raise SimulationError(f"PIL step {self.steps}: the image did not complete the step")
        out_addr = base + 4 * max(self.n_in, 1)
        outs = struct.unpack(f"<{self.n_out}{self._fmt}", self.uc.mem_read(out_addr, 4 * self.n_out))
        return tuple(outs), int(flags), self.profiler.cycles[-1]


__all__ = ["PilSession"]
