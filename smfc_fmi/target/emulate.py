"""The target image on the emulated LPC1768: one unicorn run over a whole input sequence.

:func:`emulate` loads the image into the unicorn emulator (Cortex-M3 CPU model, the LPC1768
memory map: flash at 0, 32 KB SRAM at 0x10000000, AHB SRAM at 0x2007C000, plus a test window
at 0x60000000 for the sequence), runs the whole sequence in one emulator run and counts,
between ``smfc_bench_begin`` and ``smfc_bench_end``, the instructions and the cycles of every
step with the cycle model of :mod:`.cortex_m3`, with the taken branches and the data reads from
flash that the pessimistic figure charges wait states for. The stack high-water mark comes from
a painted stack.
"""

from __future__ import annotations

import struct
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from ..build import arm
from ..errors import BuildError, SimulationError
from .build import TargetBuild, is_fixed
from .cortex_m3 import BRANCH_P

IO_BASE = 0x60000000
IO_MAGIC = 0x534D4643
STACK_PAINT = 0xA5
#: the IT (If-Then) state bits of the xPSR: ICI/IT[7:2] at 15:10, IT[1:0] at 26:25
XPSR_IT = 0x0600FC00
#: instruction budgets of an emulated run, so a hung image stops with an error: the start-up
#: (reset handler, .data/.bss, controller init) and each step (or tick), about 100 x the
#: costliest recorded step (tests/golden: 43.6 k instructions, it2_pendulum float32)
INIT_INSTRUCTIONS = 5_000_000
STEP_INSTRUCTIONS = 5_000_000


@dataclass
class Emulation:
    outputs: list[tuple[int | float, ...]]
    flags: list[int]
    instructions: list[int]
    cycles: list[int]
    taken_branches: list[int]
    stack_bytes: int
    #: data reads from flash per profiled step (tables, literal pools)
    flash_reads: list[int] = field(default_factory=list)


def _pack(numeric: str, values: Sequence[int | float]) -> bytes:
    return struct.pack(f"<{len(values)}{'i' if is_fixed(numeric) else 'f'}", *values)


def reset_pc(image: bytes) -> int:
    """The reset vector of an image (Thumb bit set), where emulation starts."""
    return struct.unpack("<2I", image[:8])[1] | 1


def machine(image: bytes) -> tuple[Any, Any, Any]:
    """A unicorn Cortex-M3 with the LPC1768 memory (flash with ``image``, both SRAMs, the stack
    painted): ``(uc, unicorn, arm_const)``, the stack pointer at the reset vector's (start it
    at :func:`reset_pc`)."""
    try:
        import unicorn
        from unicorn import arm_const as A
    except ImportError as exc:  # pragma: no cover - the test extra installs it
        raise BuildError("the unicorn emulator is needed: pip install unicorn") from exc
    if len(image) > arm.FLASH_SIZE:
        raise BuildError(f"image of {len(image)} bytes exceeds the flash")
    uc = unicorn.Uc(unicorn.UC_ARCH_ARM, unicorn.UC_MODE_THUMB | unicorn.UC_MODE_MCLASS)
    uc.ctl_set_cpu_model(A.UC_CPU_ARM_CORTEX_M3)
    uc.mem_map(arm.FLASH_ORIGIN, arm.FLASH_SIZE, unicorn.UC_PROT_READ | unicorn.UC_PROT_EXEC)
    uc.mem_map(arm.SRAM_ORIGIN, arm.SRAM_SIZE)
    uc.mem_map(arm.AHB_ORIGIN, arm.AHB_SIZE)
    uc.mem_write(0, image)
    uc.mem_write(arm.SRAM_ORIGIN, bytes([STACK_PAINT]) * arm.SRAM_SIZE)
    uc.reg_write(A.UC_ARM_REG_SP, struct.unpack("<I", image[:4])[0])
    return uc, unicorn, A


def instruction_budget(steps: int, per_step: int = STEP_INSTRUCTIONS) -> int:
    """The instructions a run of ``steps`` steps may execute: the start-up and ``per_step``
    for each step."""
    return INIT_INSTRUCTIONS + per_step * steps


def function_at(syms: Mapping[str, int], pc: int) -> str:
    """The symbol at or nearest below ``pc`` (the function a stopped core was in)."""
    below = [(a & ~1, name) for name, a in syms.items() if a & ~1 <= pc]
    return max(below)[1] if below else "?"


def run_bounded(uc: Any, unicorn: Any, start: int, until: int, budget: int, name: str) -> int:
    """``uc.emu_start`` from ``start`` to ``until`` executing at most ``budget`` instructions
    (0: unbounded); the pc where it stopped. A fault is a :class:`SimulationError`."""
    try:
        uc.emu_start(start, until, count=budget)
    except unicorn.UcError as exc:
        raise SimulationError(f"emulation of {name} failed at pc=0x"
                              f"{_pc(uc, unicorn):08x}: {exc}") from exc
    return _pc(uc, unicorn)


def _pc(uc: Any, unicorn: Any) -> int:
    return int(uc.reg_read(unicorn.arm_const.UC_ARM_REG_PC))


def hung(name: str, budget: int, pc: int, syms: Mapping[str, int], when: str) -> SimulationError:
    """The error of a run stopped by its instruction budget (``when``: how far it got)."""
    return SimulationError(f"{name} hung: its budget of {budget} instructions ran out at "
                           f"pc=0x{pc:08x} ({function_at(syms, pc)}) {when}")


def load_sequence(uc: Any, tb: TargetBuild, inputs: Sequence[Sequence[int | float]]
                  ) -> tuple[int, int]:
    """Map the test window of the harness image and write the sequence ``inputs`` (raw values)
    into it: (address of the outputs, address of the flags)."""
    n_in, n_out, steps = len(tb.plan.inputs), len(tb.plan.outputs), len(inputs)
    in_addr = IO_BASE + 0x100
    out_addr = in_addr + 4 * max(n_in, 1) * steps
    flag_addr = out_addr + 4 * n_out * steps
    uc.mem_map(IO_BASE, (flag_addr + 4 * steps - IO_BASE + 0xFFF) & ~0xFFF)
    uc.mem_write(IO_BASE, struct.pack("<6I", IO_MAGIC, steps, in_addr, out_addr, flag_addr, 0))
    uc.mem_write(in_addr, b"".join(_pack(tb.numeric, row) for row in inputs))
    return out_addr, flag_addr


def steps_done(uc: Any) -> int:
    """The steps the harness image has completed (its counter in the test window)."""
    return int(struct.unpack("<I", uc.mem_read(IO_BASE + 20, 4))[0])


class Profiler:
    """Instructions, cycles (:mod:`.cortex_m3`), taken branches and flash data reads of every
    run between ``smfc_bench_begin`` and ``smfc_bench_end`` of an image, one entry per step.

    The flash data reads need a memory-read hook; unicorn (2.1.4, issue #2309) leaves the IT
    state of a hooked load inside a Thumb-2 IT block in xPSR, which :func:`clear_stale_it`
    clears at every hooked read, so a profiled run computes what the core computes
    (``flash_reads=False``: the block hook only, for runs that do not report them)."""

    def __init__(self, uc: Any, unicorn: Any, insns: dict[int, tuple[int, int, bool]],
                 begin: int, end: int, flash_reads: bool = True) -> None:
        self.instructions: list[int] = []
        self.cycles: list[int] = []
        self.taken_branches: list[int] = []
        self.flash_reads: list[int] = []
        self._insns, self._begin, self._end = insns, begin, end
        self._uc, self._A = uc, unicorn.arm_const
        self._blocks: dict[int, tuple[int, int, int, bool]] = {}
        # counters: on, instructions, cycles, taken branches, end of the previous block if it
        # may branch (else -1), flash data reads
        self._st: list[int] = [False, 0, 0, 0, -1, 0]
        uc.hook_add(unicorn.UC_HOOK_BLOCK, self._block)
        if flash_reads:
            uc.hook_add(unicorn.UC_HOOK_MEM_READ, self._flash_read, begin=arm.FLASH_ORIGIN,
                        end=arm.FLASH_ORIGIN + arm.FLASH_SIZE - 1)

    def _block_cost(self, addr: int, size: int) -> tuple[int, int, int, bool]:
        n = c = 0
        a = addr
        br = False
        while a < addr + size:
            sz, cost, may = self._insns.get(a, (2, 1, False))
            n += 1
            c += cost
            br = may
            a += sz
        return n, c, addr + size, br

    def _block(self, uc_: object, address: int, size: int, _user: object) -> None:
        st = self._st
        if st[0]:
            if st[4] >= 0 and address != st[4]:
                st[2] += BRANCH_P
                st[3] += 1
            if address == self._end:
                st[0] = False
                self.instructions.append(st[1])
                self.cycles.append(st[2])
                self.taken_branches.append(st[3])
                self.flash_reads.append(st[5])
                return
        elif address == self._begin:
            st[0] = True
            st[1] = st[2] = st[3] = st[5] = 0
        else:
            return
        b = self._blocks.get(address)
        if b is None or b[2] != address + size:
            b = self._blocks[address] = self._block_cost(address, size)
        st[1] += b[0]
        st[2] += b[1]
        st[4] = b[2] if b[3] else -1

    def _flash_read(self, uc_: object, access: int, address: int, size: int, value: int,
                    _user: object) -> None:
        if self._st[0]:
            self._st[5] += 1
        clear_stale_it(self._uc, self._A)


def clear_stale_it(uc: Any, A: Any) -> None:
    """Call from every UC_HOOK_MEM_READ callback of an image: unicorn 2 (2.1.4, issue
    unicorn-engine/unicorn#2309) stores the IT state of a hooked load inside a Thumb IT block
    into the CPU state and never clears it after the block, so the next translation block
    looked up is translated as if in an IT block and its first instructions are wrongly
    skipped. Clearing the bits here is exact: inside one translation block the conditions are
    fixed at translation, and a block ending inside an IT block stores its own state."""
    x = uc.reg_read(A.UC_ARM_REG_CPSR)
    if x & XPSR_IT:
        uc.reg_write(A.UC_ARM_REG_CPSR, x & ~XPSR_IT)


def stack_bytes(uc: Any, ram_used: int) -> int:
    """The stack high-water mark: the painted SRAM the run has touched, above .data/.bss."""
    sram = bytes(uc.mem_read(arm.SRAM_ORIGIN, arm.SRAM_SIZE))
    low = next((i for i, b in enumerate(sram) if b != STACK_PAINT), arm.SRAM_SIZE)
    return arm.SRAM_SIZE - max(low, ram_used)


def emulate(tb: TargetBuild, inputs: Sequence[Sequence[int | float]], profile: bool = True,
            progress: Callable[[float], None] | None = None,
            max_instructions: int | None = None) -> Emulation:
    """Run the harness image on ``inputs`` (raw values) in one unicorn run; ``progress`` is
    called with the fraction of steps done, every 5 %. The run may execute
    ``max_instructions`` (default :func:`instruction_budget` of the steps); an image that
    needs more is reported as hung (:class:`SimulationError`)."""
    n_out = len(tb.plan.outputs)
    steps = len(inputs)
    uc, unicorn, _ = machine(tb.image)
    out_addr, flag_addr = load_sequence(uc, tb, inputs)
    begin, end, done = (tb.syms["smfc_bench_begin"], tb.syms["smfc_bench_end"],
                        tb.syms["smfc_bench_done"])
    if progress is not None:
        every = max(1, steps // 20)
        done_count = [0]

        def on_end(uc_: object, address: int, size: int, _user: object) -> None:
            done_count[0] += 1
            if done_count[0] % every == 0 or done_count[0] == steps:
                progress(done_count[0] / steps)

        uc.hook_add(unicorn.UC_HOOK_CODE, on_end, begin=end, end=end)
    prof = Profiler(uc, unicorn, tb.insns, begin, end) if profile else None
    budget = instruction_budget(steps) if max_instructions is None else max_instructions
    pc = run_bounded(uc, unicorn, reset_pc(tb.image), done, budget, tb.elf.name)
    if pc != done:
        raise hung(tb.elf.name, budget, pc, tb.syms, f"after {steps_done(uc)} of {steps} steps")
    done_steps = steps_done(uc)
    if done_steps != steps:
        raise SimulationError(f"{tb.elf.name}: {done_steps} of {steps} steps ran")
    fmt = "i" if is_fixed(tb.numeric) else "f"
    raw = struct.unpack(f"<{n_out * steps}{fmt}", uc.mem_read(out_addr, 4 * n_out * steps))
    outs = [tuple(raw[k * n_out:(k + 1) * n_out]) for k in range(steps)]
    flags = list(struct.unpack(f"<{steps}I", uc.mem_read(flag_addr, 4 * steps)))
    if prof is None:
        return Emulation(outs, flags, [], [], [], stack_bytes(uc, tb.size.ram))
    return Emulation(outs, flags, prof.instructions, prof.cycles, prof.taken_branches,
                     stack_bytes(uc, tb.size.ram), prof.flash_reads)


def bits(numeric: str, rows: Sequence[Sequence[int | float]]) -> list[tuple[int, ...]]:
    """The bit patterns of raw values (int32 as is, float32 as its 32 bits)."""
    if is_fixed(numeric):
        return [tuple(int(v) for v in r) for r in rows]
    return [struct.unpack(f"<{len(r)}I", struct.pack(f"<{len(r)}f", *r)) for r in rows]


__all__ = ["INIT_INSTRUCTIONS", "IO_BASE", "IO_MAGIC", "STACK_PAINT", "STEP_INSTRUCTIONS",
           "XPSR_IT", "Emulation", "Profiler", "bits", "clear_stale_it", "emulate",
           "function_at", "hung", "instruction_budget", "load_sequence", "machine", "reset_pc",
           "run_bounded", "stack_bytes", "steps_done"]
