"""The Cortex-M3 cycle model: cycles of every executed instruction of a target image.

Cycle model (ARM Cortex-M3 TRM r2p1, "Instruction timing"), per executed instruction:
  1 for data processing, MUL, IT, NOP; 2 for MLA/MLS; 5 for SMULL/UMULL and 7 for
  SMLAL/UMLAL (upper ends of 3-5 / 4-7, early termination not modelled); 12 for SDIV/UDIV
  (upper end of 2-12); 2 for a single LDR/STR (any width); 1 + N for LDM/STM/PUSH/POP and
  LDRD/STRD (N registers); branches (B, BL, BX, BLX, CBZ/CBNZ, TBB/TBH, POP/LDR/MOV to pc)
  cost 1 (+1 for TBB/TBH) and P = 2 more when taken (pipeline refill, 1-3 in the TRM).
  Nominal (``cycles_per_step``): zero-wait-state memory, as when the LPC1768 flash
  accelerator hides the 4 flash wait states at 100 MHz (FLASHTIM = 5 CPU clocks per access,
  UM10360 section 5.4). Pessimistic (``cycles_per_step_pessimistic``): the accelerator misses
  on every taken branch (an instruction fetch from flash) and on every data read from flash
  (tables and literal pools, counted by the emulator), each paying the 4 wait states: an upper
  bound of the LPC1768 at 100 MHz.
The emulator executes instructions of IT blocks whose condition fails; they are counted at
full cost (upper bound).
"""

from __future__ import annotations

import math
import re

#: pipeline refill of a taken branch (TRM: 1-3 cycles); flash wait states per access that
#: misses the accelerator (FLASHTIM = 5 CPU clocks at 100 MHz)
BRANCH_P = 2
FLASH_MISS = 4
CONDS = {"eq", "ne", "cs", "hs", "cc", "lo", "mi", "pl", "vs", "vc", "hi", "ls", "ge", "lt",
         "gt", "le", "al"}
CYCLE_MODEL = {"branch_refill": BRANCH_P, "flash_wait_states": FLASH_MISS,
               "pessimistic": "nominal + flash_wait_states x (taken branches + flash data reads)",
               "source": "ARM Cortex-M3 TRM r2p1 instruction timing, upper ends of ranges; "
                         "NXP UM10360 flash accelerator"}
#: the share of the sample period a controller step may take, by default, to "fit"
MAX_SHARE = 0.5


#: the core registers objdump names other than rN
REG_ALIASES = {"sb": 9, "sl": 10, "fp": 11, "ip": 12, "sp": 13, "lr": 14, "pc": 15}


def _regno(name: str) -> int:
    name = name.strip()
    return REG_ALIASES[name] if name in REG_ALIASES else int(name[1:])


def _nregs(ops: str) -> int:
    """Registers in the list of ``ops`` (ranges ``rA-rB`` counted in full); 1 without a list."""
    m = re.search(r"\{([^}]*)\}", ops)
    if not m:
        return 1
    n = 0
    for part in m.group(1).split(","):
        a, _, b = part.partition("-")
        if b:
            n += _regno(b) - _regno(a) + 1
        elif a.strip():
            n += 1
    return n


def insn_cost(mnem: str, ops: str) -> tuple[int, bool]:
    """(cycles when not a taken branch, may branch) of one instruction (see the module doc)."""
    m = mnem.split(".")[0]
    to_pc = bool(re.match(r"^pc\b", ops)) or ("pc}" in ops.replace(" ", "")) or \
        bool(re.search(r"\bpc\}", ops))
    if m in ("b", "bl", "blx", "bx") or (m[0] == "b" and m[1:] in CONDS):
        return 1, True
    if m in ("cbz", "cbnz"):
        return 1, True
    if m in ("tbb", "tbh"):
        return 2, True
    for prefix, cost in (("smlal", 7), ("umlal", 7), ("smull", 5), ("umull", 5), ("sdiv", 12),
                         ("udiv", 12), ("mla", 2), ("mls", 2)):
        if m.startswith(prefix):
            return cost, False
    if m.startswith(("push", "pop", "ldm", "stm")):
        return 1 + _nregs(ops), "pc" in ops
    if m.startswith(("ldrd", "strd")):
        return 3, False
    if m.startswith(("ldr", "str")):
        return 2, m.startswith("ldr") and to_pc
    if m.startswith(("mov", "add")) and to_pc:
        return 1, True
    return 1, False


def cpu_share(cycles: float, period_s: float, clock_hz: float = 100e6) -> float:
    """cycles / (clock x period)."""
    return cycles / (clock_hz * period_s) if period_s > 0 and math.isfinite(period_s) else math.inf


__all__ = ["BRANCH_P", "CONDS", "CYCLE_MODEL", "FLASH_MISS", "MAX_SHARE", "cpu_share",
           "insn_cost"]
