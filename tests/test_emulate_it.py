"""Profiling never changes what the emulated core computes: a flash read hooked inside a Thumb
IT block (unicorn 2 leaves its IT state behind, unicorn-engine/unicorn#2309) must not make
the next translation block conditional. The reduced case of the fel_it2 mismatch at step 238
(``ite mi; ldrmi r4, [pc, ...]; lsrpl ...`` in ``fel_it2_step``)."""

from __future__ import annotations

import struct

import pytest

from smfc_fmi.target.emulate import STACK_PAINT, XPSR_IT, Profiler, machine

#: 0x08 cmp r1, #0 / ite mi / ldrmi r4, [r5] / lsrpl r4, r4, #1 / movs r3, #1 / b.n 0x14
#: 0x14 adds r2, #1 / adds r2, #1 / b.n 0x1a / 0x1a nop
CODE = bytes.fromhex("00294cbf2c6864080123ffe701320132ffe700bf")
START, STOP, WORD = 0x08, 0x1A, 0x40


def run(profiled: bool, r5: int) -> tuple[int, int, int]:
    """(r2, r4, IT bits of the xPSR) after the code, with r1 = -1 (MI true)."""
    image = struct.pack("<2I", 0x10001000, START | 1) + CODE
    image += bytes(WORD - len(image)) + struct.pack("<I", 8)
    uc, unicorn, A = machine(image)
    uc.reg_write(A.UC_ARM_REG_R1, 0xFFFFFFFF)
    uc.reg_write(A.UC_ARM_REG_R5, r5)
    prof = Profiler(uc, unicorn, {}, START, STOP) if profiled else None
    uc.emu_start(START | 1, STOP)
    if prof is not None:
        assert prof.flash_reads == [] and prof._st[5] == (1 if r5 == WORD else 0)
    return (uc.reg_read(A.UC_ARM_REG_R2), uc.reg_read(A.UC_ARM_REG_R4),
            uc.reg_read(A.UC_ARM_REG_CPSR) & XPSR_IT)


@pytest.mark.parametrize("r5", [WORD, 0x10000000], ids=["flash", "sram"])
def test_a_hooked_load_in_an_it_block_leaves_no_it_state(r5: int) -> None:
    loaded = 8 if r5 == WORD else int.from_bytes(bytes([STACK_PAINT]) * 4, "little")
    assert run(False, r5) == (2, loaded, 0)
    assert run(True, r5) == (2, loaded, 0)  # unfixed: (1, loaded, 0): the first adds skipped


@pytest.mark.parametrize("page", [0x400, 0x1000])
def test_an_it_block_across_a_translation_block_keeps_its_state(page: int) -> None:
    """``ite mi; ldrmi`` ends a page (so a translation block) and ``addpl`` starts the next:
    the state the first block stores must survive the clearing, ``addpl`` stays skipped."""
    start = page - 6
    # cmp r1, #0 / ite mi / ldrmi r4, [r5] / addpl r2, #1 / adds r3, #1 / nop
    code = bytes.fromhex("00294cbf2c680132013300bf")
    image = bytearray(2 * page)
    image[:8] = struct.pack("<2I", 0x10001000, start | 1)
    image[WORD:WORD + 4] = struct.pack("<I", 8)
    image[start:start + len(code)] = code
    uc, unicorn, A = machine(bytes(image))
    uc.reg_write(A.UC_ARM_REG_R1, 0xFFFFFFFF)
    uc.reg_write(A.UC_ARM_REG_R5, WORD)
    Profiler(uc, unicorn, {}, start, start + 10)
    uc.emu_start(start | 1, start + 10)
    assert [uc.reg_read(r) for r in (A.UC_ARM_REG_R2, A.UC_ARM_REG_R3, A.UC_ARM_REG_R4)] == [0, 1, 8]
