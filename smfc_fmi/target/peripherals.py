"""The integration skeleton (``main_lpc1768.elf``) on the emulated LPC1768 with models of the
peripherals it drives, so that its sensor, actuator and fault code runs as on the board:

- system control (UM10360 ch. 3-4): the main oscillator and PLL0 report ready when polled;
- GPIO port 0 (ch. 9): two AS5045 encoders behind the bit-banged SSI (CSn P0.6, CLK P0.7,
  DO0 P0.8, DO1 P0.9): a falling CSn (after it was high) starts an 18-bit frame (12 position
  bits, MSB first, then 6 status bits), each rising CLK edge (after a falling one) puts the
  next bit on both DO lines; the shortest time between two edges of a frame (CSn fall, CLK
  fall, CLK rise) is measured in instructions (each takes at least one 10 ns cycle at 100 MHz);
- GPIO port 2: the direction bits (FIO2SET / FIO2CLR);
- PWM1 (ch. 24): writes to MR1..MR6 go to shadow registers; at the end of a PWM period the
  channels whose LER bit is set take their shadow value and LER clears (24.6.13). A second
  LER write before the period ends replaces the first: the latch bug of writing one bit per
  channel is visible;
- SysTick: each ``wfi`` of the main loop is one tick: one PWM period ends, the state of the
  outputs is recorded, the firmware's ``tick`` counter advances and the ``wfi`` is skipped.
"""

from __future__ import annotations

import struct
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from ..build import arm
from ..errors import SimulationError
from .build import TargetBuild
from .emulate import (
    INIT_INSTRUCTIONS,
    STEP_INSTRUCTIONS,
    clear_stale_it,
    hung,
    machine,
    reset_pc,
    run_bounded,
)

SC_BASE, PINCON_BASE, GPIO_BASE, PWM1_BASE, SCS_BASE = (0x400FC000, 0x4002C000, 0x2009C000,
                                                         0x40018000, 0xE000E000)
SCS_REG, PLL0STAT = SC_BASE + 0x1A0, SC_BASE + 0x088
FIO0PIN, FIO0SET, FIO0CLR = GPIO_BASE + 0x14, GPIO_BASE + 0x18, GPIO_BASE + 0x1C
FIO2SET, FIO2CLR = GPIO_BASE + 0x58, GPIO_BASE + 0x5C
#: PWM1 match register n -> address (UM10360 table 446)
PWM_MR = {1: PWM1_BASE + 0x1C, 2: PWM1_BASE + 0x20, 3: PWM1_BASE + 0x24, 4: PWM1_BASE + 0x40,
          5: PWM1_BASE + 0x44, 6: PWM1_BASE + 0x48}
PWM_LER = PWM1_BASE + 0x50
#: the counters of the skeleton's smfc_fw, in order
FW_COUNTERS = ("steps", "overruns", "missed_ticks", "no_fire", "nonfinite", "safe_actions")
#: AS5045 status bits sent after the position: OCF = 1 (offset compensation finished), the rest 0
AS5045_STATUS = 0b100000


@dataclass
class FirmwareRun:
    """Per tick k (from 1): the latched PWM match values and the port-2 pins after the update
    of tick k - 1; ``counters``: the firmware's smfc_fw at the end."""

    match: list[dict[int, int]]
    port2: list[int]
    counters: dict[str, int]
    #: every (address, value) written to a peripheral before the first tick
    init_writes: list[tuple[int, int]]
    #: the fewest instructions between two successive edges of an SSI frame
    ssi_min_edge_gap: int


class _Board:
    def __init__(self, counts: Sequence[tuple[int, int]]) -> None:
        self.counts = counts
        self.sample = 0  # the encoder sample of the next SSI frame
        self.frame = (0, 0)
        self.bit = 0
        self.csn_low = False
        self.clk_low = False
        self.now = 0  # instructions executed
        self.last_edge = 0
        self.min_gap = 1 << 62
        self.do = (0, 0)
        self.port2 = 0
        self.shadow: dict[int, int] = {}
        self.active: dict[int, int] = {ch: 0 for ch in PWM_MR}
        self.ler = 0

    def _edge(self) -> None:
        self.min_gap = min(self.min_gap, self.now - self.last_edge)
        self.last_edge = self.now

    def write(self, address: int, value: int) -> None:
        if address == FIO0CLR:
            if value & (1 << 6) and not self.csn_low:  # a falling CSn: the next frame
                k = min(self.sample, len(self.counts) - 1)
                c0, c1 = self.counts[k]
                self.frame = ((c0 & 0xFFF) << 6 | AS5045_STATUS, (c1 & 0xFFF) << 6 | AS5045_STATUS)
                self.bit, self.csn_low = 0, True
                self.sample += 1
                self.last_edge = self.now
            if value & (1 << 7) and not self.clk_low:
                self.clk_low = True
                if self.csn_low:
                    self._edge()
        elif address == FIO0SET:
            if value & (1 << 6):
                self.csn_low = False
            if value & (1 << 7) and self.clk_low:
                self.clk_low = False
                if self.csn_low and self.bit < 18:
                    self._edge()
                    shift = 17 - self.bit
                    self.do = ((self.frame[0] >> shift) & 1, (self.frame[1] >> shift) & 1)
                    self.bit += 1
        elif address == FIO2SET:
            self.port2 |= value
        elif address == FIO2CLR:
            self.port2 &= ~value & 0xFFFFFFFF
        elif address == PWM_LER:
            self.ler = value
        else:
            for ch, a in PWM_MR.items():
                if a == address:
                    self.shadow[ch] = value

    def period_end(self) -> None:
        for ch in PWM_MR:
            if self.ler & (1 << ch) and ch in self.shadow:
                self.active[ch] = self.shadow[ch]
        self.ler = 0


def run_firmware(tb: TargetBuild, counts: Sequence[tuple[int, int]], ticks: int,
                 extra_ticks_in_step: Callable[[int], int] | None = None,
                 tick_instructions: int = STEP_INSTRUCTIONS) -> FirmwareRun:
    """Run the skeleton image of ``tb`` for ``ticks`` SysTick periods with encoder positions
    ``counts[k]`` (0..4095 each) read at step k. ``extra_ticks_in_step(k)`` ticks arrive while
    step k runs (an overrun: the step took longer than the period). The start-up may execute
    :data:`~.emulate.INIT_INSTRUCTIONS` before its first ``wfi``, every tick
    ``tick_instructions`` up to the next: a firmware that needs more is reported as hung."""
    if not counts or ticks < 1:
        raise SimulationError("run_firmware needs encoder counts and at least one tick")
    image = arm.binary(tb.skeleton_elf)
    syms = arm.symbols(tb.skeleton_elf)
    wfis = [a for a, _, m, _ in arm.disassembly(tb.skeleton_elf) if m == "wfi"]
    step_fn = syms.get(f"{tb.plan.name}_step")
    if not wfis or "tick" not in syms or "smfc_fw" not in syms or step_fn is None:
        raise SimulationError(f"{tb.skeleton_elf.name}: no main loop to drive (wfi, tick, "
                              "smfc_fw, the step)")
    uc, unicorn, A = machine(image)
    for base in (SC_BASE, PINCON_BASE, GPIO_BASE, PWM1_BASE, SCS_BASE):
        uc.mem_map(base, 0x1000)
    board = _Board(counts)
    run = FirmwareRun([], [], {}, [], 0)
    tick_addr = syms["tick"]
    # the instruction count at which the run is stopped as hung, the budget it had, the pc
    # where it was stopped (-1: not stopped)
    budget = [INIT_INSTRUCTIONS, INIT_INSTRUCTIONS, -1]

    def add_ticks(n: int) -> None:
        t = struct.unpack("<I", uc.mem_read(tick_addr, 4))[0]
        uc.mem_write(tick_addr, struct.pack("<I", (t + n) & 0xFFFFFFFF))

    def on_write(uc_: object, access: int, address: int, size: int, value: int, _u: object) -> None:
        if not run.match and not board.sample:
            run.init_writes.append((address, value & 0xFFFFFFFF))
        board.write(address, value & 0xFFFFFFFF)

    def on_insn(uc_: object, address: int, size: int, _u: object) -> None:
        board.now += 1
        if board.now > budget[0] and budget[2] < 0:
            budget[2] = address
            uc.emu_stop()

    def on_read(uc_: object, access: int, address: int, size: int, value: int, _u: object) -> None:
        if address == SCS_REG:
            uc.mem_write(SCS_REG, struct.pack("<I", 1 << 6))  # OSCSTAT
        elif address == PLL0STAT:
            uc.mem_write(PLL0STAT, struct.pack("<I", 1 << 26))  # PLOCK0
        elif address == FIO0PIN:
            uc.mem_write(FIO0PIN, struct.pack("<I", board.do[0] << 8 | board.do[1] << 9))
        clear_stale_it(uc, A)

    def on_wfi(uc_: object, address: int, size: int, _u: object) -> None:
        board.period_end()
        if run.match or board.sample:
            run.match.append(dict(board.active))
            run.port2.append(board.port2)
        if len(run.match) >= ticks:
            uc.emu_stop()
            return
        budget[0], budget[1] = board.now + tick_instructions, tick_instructions
        add_ticks(1)
        uc.reg_write(A.UC_ARM_REG_PC, (address + size) | 1)

    def on_step(uc_: object, address: int, size: int, _u: object) -> None:
        if extra_ticks_in_step is not None:
            n = extra_ticks_in_step(board.sample - 1)
            if n:
                add_ticks(n)

    for base in (SC_BASE, PINCON_BASE, GPIO_BASE, PWM1_BASE, SCS_BASE):
        uc.hook_add(unicorn.UC_HOOK_MEM_WRITE, on_write, begin=base, end=base + 0xFFF)
    uc.hook_add(unicorn.UC_HOOK_CODE, on_insn, begin=0, end=0xFFFFFFFF)
    uc.hook_add(unicorn.UC_HOOK_MEM_READ, on_read, begin=SC_BASE, end=SC_BASE + 0xFFF)
    uc.hook_add(unicorn.UC_HOOK_MEM_READ, on_read, begin=GPIO_BASE, end=GPIO_BASE + 0xFFF)
    for a in wfis:
        uc.hook_add(unicorn.UC_HOOK_CODE, on_wfi, begin=a, end=a)
    uc.hook_add(unicorn.UC_HOOK_CODE, on_step, begin=step_fn, end=step_fn)
    run_bounded(uc, unicorn, reset_pc(image), 0xFFFFFFFE, 0, tb.skeleton_elf.name)
    if budget[2] >= 0:
        raise hung(tb.skeleton_elf.name, budget[1], budget[2], syms,
                   f"after {len(run.match)} of {ticks} ticks")
    if len(run.match) < ticks:
        raise SimulationError(f"{tb.skeleton_elf.name}: stopped after {len(run.match)} of "
                              f"{ticks} ticks")
    raw = struct.unpack(f"<{len(FW_COUNTERS)}I", uc.mem_read(syms["smfc_fw"], 4 * len(FW_COUNTERS)))
    run.counters = dict(zip(FW_COUNTERS, raw))
    run.ssi_min_edge_gap = board.min_gap if board.sample else 0
    return run


__all__ = ["FW_COUNTERS", "FirmwareRun", "PWM_LER", "PWM_MR", "run_firmware"]
