"""The Cortex-M3 cycle model (smfc_fmi/target/cortex_m3) against the TRM r2p1 instruction
timing, instruction by instruction, and the Profiler's count of a hand-assembled sequence on the
emulated core (a loop: taken branches pay the pipeline refill P = 2)."""

from __future__ import annotations

import math
import struct

import pytest

from smfc_fmi.target.cortex_m3 import BRANCH_P, cpu_share, insn_cost
from smfc_fmi.target.emulate import Profiler, machine

pytestmark = pytest.mark.unit

#: (mnemonic, operands) -> (cycles when not a taken branch, may branch), TRM table 18-1
TIMING = [
    (("movs", "r0, #3"), (1, False)),
    (("mul", "r0, r1, r0"), (1, False)),
    (("it", "mi"), (1, False)),
    (("nop", ""), (1, False)),
    (("mla", "r0, r1, r2, r3"), (2, False)),
    (("mls", "r0, r1, r2, r3"), (2, False)),
    (("umull", "r0, r1, r2, r3"), (5, False)),
    (("smlal", "r0, r1, r2, r3"), (7, False)),
    (("umlal", "r0, r1, r2, r3"), (7, False)),
    (("sdiv", "r0, r1, r2"), (12, False)),
    (("ldrb.w", "r0, [r1, #1]"), (2, False)),
    (("strh", "r0, [r1, #2]"), (2, False)),
    (("str.w", "r0, [sp, #4]"), (2, False)),
    (("ldr", "pc, [sp], #4"), (2, True)),  # a load to pc is a branch
    (("ldrd", "r0, r1, [r2]"), (3, False)),
    (("strd", "r0, r1, [r2, #8]"), (3, False)),
    (("push", "{lr}"), (2, False)),
    (("stmdb", "sp!, {r4, r5, r6, r7, r8, r9, sl, fp, lr}"), (10, False)),
    (("ldmia.w", "sp!, {r4, r5, r6, r7, r8, r9, sl, fp, pc}"), (10, True)),
    (("pop", "{r4-r7, pc}"), (6, True)),
    (("ldmia", "r0!, {r8-fp}"), (5, False)),  # r8, r9, sl, fp
    (("stmia", "r0!, {sl-lr}"), (6, False)),  # sl, fp, ip, sp, lr
    (("pop", "{r0, r2-r3, ip-pc}"), (8, True)),
    (("ldmia", "r0, {sb-ip}"), (5, False)),  # sb (r9), sl, fp, ip
    (("stmia", "r0!, {r12-sp}"), (3, False)),  # ip, sp
    (("b.n", "1c <x>"), (1, True)),
    (("beq.w", "1c <x>"), (1, True)),
    (("blx", "r3"), (1, True)),
    (("bx", "lr"), (1, True)),
    (("cbnz", "r0, 20 <x>"), (1, True)),
    (("tbb", "[pc, r0]"), (2, True)),
    (("tbh", "[pc, r0, lsl #1]"), (2, True)),
    (("mov", "pc, lr"), (1, True)),
    (("add", "pc, r0"), (1, True)),
    (("add", "r0, pc"), (1, False)),
    (("bic", "r0, r1"), (1, False)),
    (("bfc", "r0, #0, #4"), (1, False)),
]


@pytest.mark.parametrize(("insn", "expected"), TIMING, ids=[" ".join(i) for i, _ in TIMING])
def test_instruction_cost_is_the_trm_timing(insn: tuple[str, str], expected: tuple[int, bool]) \
        -> None:
    assert insn_cost(*insn) == expected


def test_cpu_share() -> None:
    assert cpu_share(50_000, 1e-3) == 0.5
    assert cpu_share(50_000, 1e-3, clock_hz=50e6) == 1.0
    assert cpu_share(1, 0.0) == math.inf and cpu_share(1, math.inf) == math.inf


#: 0x08 udiv r4, r1, r2 / 0x0c ldr r3, [sp] / 0x0e movs r0, #3 / 0x10 subs r0, #1 /
#: 0x12 bne.n 0x10 / 0x14 nop (the block after the loop: the end of the profiled run)
CODE = bytes.fromhex("b1fbf2f4009b03200138fdd100bf")
LISTING = [(0x08, 4, "udiv", "r4, r1, r2"), (0x0C, 2, "ldr", "r3, [sp]"),
           (0x0E, 2, "movs", "r0, #3"), (0x10, 2, "subs", "r0, #1"), (0x12, 2, "bne.n", "10 <x>"),
           (0x14, 2, "nop", "")]


def test_a_loop_costs_its_trm_cycles_on_the_emulated_core() -> None:
    image = struct.pack("<2I", 0x10001000, 0x08 | 1) + CODE
    uc, unicorn, A = machine(image)
    uc.reg_write(A.UC_ARM_REG_R1, 100)
    uc.reg_write(A.UC_ARM_REG_R2, 7)
    insns = {a: (n, *insn_cost(m, o)) for a, n, m, o in LISTING}
    prof = Profiler(uc, unicorn, insns, 0x08, 0x14)
    uc.emu_start(0x08 | 1, 0x16)
    assert [uc.reg_read(r) for r in (A.UC_ARM_REG_R0, A.UC_ARM_REG_R4)] == [0, 14]
    # udiv 12 + ldr 2 + movs 1 + 3 x (subs 1 + bne 1) + 2 taken x P
    assert prof.instructions == [3 + 3 * 2]
    assert prof.taken_branches == [2]
    assert prof.cycles == [12 + 2 + 1 + 3 * 2 + 2 * BRANCH_P] == [25]
    assert prof.flash_reads == [0]  # the ldr reads SRAM


def test_a_block_seen_again_with_another_size_is_recounted() -> None:
    """The profiler caches each block's cost by its start; unicorn may translate the same
    start again with another length (a block cut at a stop): that one is counted as it is."""
    uc, unicorn, _ = machine(struct.pack("<2I", 0x10001000, 0x09) + bytes(32))
    insns = {a: (2, 1, False) for a in range(0x08, 0x28, 2)}
    prof = Profiler(uc, unicorn, insns, 0x08, 0x20)
    for address, size in [(0x08, 2), (0x10, 8), (0x10, 4), (0x10, 8), (0x20, 2)]:
        prof._block(uc, address, size, None)
    assert prof.instructions == [1 + 4 + 2 + 4] and prof.cycles == [11]
