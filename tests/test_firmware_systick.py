"""The skeleton firmware's SysTick interrupt (templates/lpc1768/main_lpc1768.c.j2), which the
firmware emulation (smfc_fmi/target/peripherals.run_firmware) stands in for by advancing
``tick`` itself: the vector table's SysTick entry (exception 15) is the skeleton's handler,
not the startup code's default one, and one interrupt -- the handler run on the emulated
Cortex-M3 from an exception return address -- advances ``tick`` by exactly one, wrapping at
2^32, and writes nothing else."""

from __future__ import annotations

import struct
from pathlib import Path

import pytest
from conftest import require_tool
from test_firmware import FULL_SCALE, _plan

from smfc_fmi.build import arm
from smfc_fmi.target import build as tbuild
from smfc_fmi.target.emulate import machine

pytestmark = pytest.mark.c

RETURN = 0x100  # a flash address to return to (the handler ends with bx lr)


@pytest.mark.parametrize("numeric", ["q16.16", "float32"])
def test_systick_advances_tick_by_one(numeric: str, tmp_path: Path) -> None:
    require_tool("arm-none-eabi-gcc")
    pytest.importorskip("unicorn")
    tb = tbuild.build_target(_plan(), numeric, tmp_path, full_scale=FULL_SCALE)
    image = arm.binary(tb.skeleton_elf)
    syms = arm.symbols(tb.skeleton_elf)
    handler = syms["SysTick_Handler"]
    assert struct.unpack_from("<I", image, 15 * 4)[0] == handler | 1
    assert handler != syms.get("smfc_default_handler")
    uc, _unicorn, A = machine(image)
    tick = syms["tick"]
    writes: list[int] = []
    uc.hook_add(_unicorn.UC_HOOK_MEM_WRITE,
                lambda uc_, access, address, size, value, _u: writes.append(address))
    for before, after in ((0, 1), (41, 42), (2**32 - 1, 0)):
        uc.mem_write(tick, struct.pack("<I", before))
        uc.reg_write(A.UC_ARM_REG_LR, RETURN | 1)
        writes.clear()
        uc.emu_start(handler | 1, RETURN, count=1000)
        assert struct.unpack("<I", uc.mem_read(tick, 4))[0] == after
        assert set(writes) == {tick}, [hex(w) for w in writes]
