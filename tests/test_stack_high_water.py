"""The emulated LPC1768's memory and the stack high-water mark (smfc_fmi/target/emulate):
flash, both SRAMs mapped at the UM10360 addresses, the 32 KB SRAM painted, the stack pointer
from the vector table; the mark is the painted SRAM touched above .data/.bss, exactly."""

from __future__ import annotations

import struct

import pytest

from smfc_fmi.build import arm
from smfc_fmi.errors import BuildError
from smfc_fmi.target.emulate import STACK_PAINT, machine, reset_pc, stack_bytes

pytestmark = pytest.mark.unit

TOP = arm.SRAM_ORIGIN + arm.SRAM_SIZE
IMAGE = struct.pack("<2I", TOP, 0x101) + bytes(8)


def test_the_memory_map_and_the_reset_state() -> None:
    uc, _, A = machine(IMAGE)
    assert uc.reg_read(A.UC_ARM_REG_SP) == TOP and reset_pc(IMAGE) == 0x101
    assert bytes(uc.mem_read(0, 16)) == IMAGE
    assert bytes(uc.mem_read(arm.SRAM_ORIGIN, arm.SRAM_SIZE)) == bytes([STACK_PAINT]) * arm.SRAM_SIZE
    assert bytes(uc.mem_read(arm.AHB_ORIGIN + arm.AHB_SIZE - 4, 4)) == bytes(4)
    assert stack_bytes(uc, 0) == 0
    with pytest.raises(BuildError, match="exceeds the flash"):
        machine(bytes(arm.FLASH_SIZE + 1))


@pytest.mark.parametrize(("depth", "ram_used", "expected"),
                         [(64, 0, 64), (64, 1024, 64), (64, arm.SRAM_SIZE - 32, 32),
                          (arm.SRAM_SIZE, 0, arm.SRAM_SIZE), (1, 0, 4)])
def test_stack_bytes_is_the_deepest_touched_byte(depth: int, ram_used: int, expected: int) \
        -> None:
    uc, _, _ = machine(IMAGE)
    uc.mem_write(TOP - depth, b"\x00")
    uc.mem_write(TOP - 4, b"\x12\x34\x56\x78")  # a pushed word: 4 bytes deep
    assert stack_bytes(uc, ram_used) == expected
