"""``smfc target``: the generated controller on an emulated LPC1768 (Cortex-M3), its cost and
a bit-exactness check against the host build.

1. :func:`build_target` writes the controller's C (numeric ``q16.16`` or ``float32``), the
   emulator harness ``bench_NAME.c``, the start-up ``smfc_lpc1768.c``, the linker script
   ``lpc1768.ld`` and the integration skeleton ``main_lpc1768.c``; cross-compiles everything
   with :mod:`smfc_fmi.build.arm` (the skeleton as its own image, to prove it builds).
2. :func:`record` runs a closed loop on the host (the cffi build of the same numeric against
   the plant FMU of an experiment run, or a constant-input sequence without one) and records
   the raw inputs the C saw and the raw outputs and flags it gave.
3. :func:`emulate` loads the image into the unicorn emulator (Cortex-M3 CPU model, the
   LPC1768 memory map: flash at 0, 32 KB SRAM at 0x10000000, AHB SRAM at 0x2007C000, plus a
   test window at 0x60000000 for the sequence), runs the whole sequence in one emulator run
   and counts, between ``smfc_bench_begin`` and ``smfc_bench_end``, the instructions and the
   cycles of every step with :data:`CYCLE_MODEL`. The stack high-water mark comes from a
   painted stack.

Cycle model (ARM Cortex-M3 TRM r2p1, "Instruction timing"), per executed instruction:
  1 for data processing, MUL, IT, NOP; 2 for MLA/MLS; 5 for SMULL/UMULL and 7 for
  SMLAL/UMLAL (upper ends of 3-5 / 4-7, early termination not modelled); 12 for SDIV/UDIV
  (upper end of 2-12); 2 for a single LDR/STR (any width); 1 + N for LDM/STM/PUSH/POP and
  LDRD/STRD (N registers); branches (B, BL, BX, BLX, CBZ/CBNZ, TBB/TBH, POP/LDR/MOV to pc)
  cost 1 (+1 for TBB/TBH) and P = 2 more when taken (pipeline refill, 1-3 in the TRM).
  Zero-wait-state memory: the LPC1768 flash accelerator hides the 4 flash wait states at
  100 MHz on sequential fetches; ``cycles_per_step_flash_worst`` adds 4 cycles per taken
  branch as the bound for a prefetch-buffer miss on every branch.
The emulator executes instructions of IT blocks whose condition fails; they are counted at
full cost (upper bound).
"""

from __future__ import annotations

import json
import math
import re
import struct
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..codegen.numeric import is_fixed, q_raw
from ..codegen.jinja import environment
from ..codegen.render import render_controller, write_controller
from ..errors import BuildError, DescriptionError, SimulationError
from ..paths import runtime_dir
from ..plan import Plan
from . import arm

#: numerics a target build supports
TARGET_NUMERICS = ("q16.16", "float32")
MCUS = {"lpc1768": {"clock_hz": 100e6, "flash": arm.FLASH_SIZE, "ram": arm.SRAM_SIZE + arm.AHB_SIZE}}
IO_BASE = 0x60000000
IO_MAGIC = 0x534D4643
STACK_PAINT = 0xA5
#: pipeline refill of a taken branch (TRM: 1-3 cycles) and the flash-miss bound per branch
BRANCH_P = 2
FLASH_MISS = 4
CONDS = {"eq", "ne", "cs", "hs", "cc", "lo", "mi", "pl", "vs", "vc", "hi", "ls", "ge", "lt",
         "gt", "le", "al"}


def _nregs(ops: str) -> int:
    m = re.search(r"\{([^}]*)\}", ops)
    if not m:
        return 1
    n = 0
    for part in m.group(1).split(","):
        part = part.strip()
        if "-" in part:
            a, b = part.split("-")
            n += int(b.strip()[1:]) - int(a.strip()[1:]) + 1 if a.strip()[1:].isdigit() else 2
        elif part:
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


CYCLE_MODEL = {"branch_refill": BRANCH_P, "flash_miss_per_taken_branch": FLASH_MISS,
               "source": "ARM Cortex-M3 TRM r2p1 instruction timing, upper ends of ranges"}


@dataclass
class TargetBuild:
    plan: Plan
    numeric: str
    out_dir: Path
    elf: Path
    image: bytes
    syms: dict[str, int]
    insns: dict[int, tuple[int, int, bool]]  # address -> (size, cycles, may branch)
    size: arm.ImageSize
    skeleton_elf: Path
    skeleton_size: arm.ImageSize
    undefined: set[str] = field(default_factory=set)


def _skeleton_context(plan: Plan, numeric: str, encoders: Sequence[str] | None,
                      pwm: Sequence[str] | None) -> dict[str, Any]:
    from ..codegen.render_q import lower_plan

    ins = plan["inputs"]
    outs = plan["outputs"]
    if encoders is None:
        encoders = [q["name"] for q in ins if q.get("unit") == "rad"
                    and not q["name"].endswith("_d")][:2] or [ins[0]["name"]]
    if pwm is None:
        pwm = [o["name"] for o in outs if o.get("unit")][:2] or [outs[0]["name"]]
    names_in = [q["name"] for q in ins]
    names_out = [o["name"] for o in outs]
    for e in encoders:
        if e not in names_in:
            raise DescriptionError("encoders", e, f"not an input of {plan.name}")
    for o in pwm:
        if o not in names_out:
            raise DescriptionError("pwm", o, f"not an output of {plan.name}")
    if not 1 <= len(encoders) <= 2 or not 1 <= len(pwm) <= 2:
        raise DescriptionError("encoders/pwm", (encoders, pwm), "one or two of each")
    rates = {f"d{e}": e for e in encoders if f"d{e}" in names_in}
    fixed = is_fixed(numeric)
    fr = {}
    if fixed:
        rep = lower_plan(plan)["report"]
        fr = {**{f"in:{k}": v["frac"] for k, v in rep["inputs"].items()},
              **{f"out:{k}": v["frac"] for k, v in rep["outputs"].items()}}
    T = float(plan.sample_time)
    reload = int(round(MCUS["lpc1768"]["clock_hz"] * T)) - 1
    if not 0 < reload < 1 << 24:
        raise DescriptionError("sample_time", T, "SysTick (24 bits at 100 MHz) needs "
                               "10 ns < T <= 167 ms")
    enc_scale = {}
    rate_scale = {}
    for e in encoders:
        f = fr.get(f"in:{e}")
        if fixed:
            enc_scale[e] = round(2 * math.pi / 4096 * 2.0 ** (f + 20))
            r = f"d{e}"
            if r in names_in:
                rate_scale[r] = round(2.0 ** (fr[f"in:{r}"] - f + 16) / T)
    return {"name": plan.name, "digest": plan.digest, "numeric": numeric, "fixed": fixed,
            "T_repr": repr(T), "encoders": [{"name": e, "index": names_in.index(e),
                                             "frac": fr.get(f"in:{e}")} for e in encoders],
            "rates": [{"name": r, "index": names_in.index(r), "of": e,
                       "frac": fr.get(f"in:{r}")} for r, e in rates.items()],
            "pwm": [{"name": o, "index": names_out.index(o), "frac": fr.get(f"out:{o}")}
                    for o in pwm],
            "inputs": [{"name": q["name"], "value": repr(float(q["value"])),
                        "raw": q_raw(float(q["value"]), fr[f"in:{q['name']}"]) if fixed else None}
                       for q in ins],
            "n_in": len(ins), "n_out": len(outs), "enc_scale": enc_scale,
            "rate_scale": rate_scale, "inv_T": repr(1.0 / T),
            "systick_reload": reload,
            "enc_counts": 4096, "pwm_hz": 10000, "pclk_hz": 25000000,
            "pwm_period": 25000000 // 10000}


def render_skeleton(plan: Plan, numeric: str, encoders: Sequence[str] | None = None,
                    pwm: Sequence[str] | None = None) -> str:
    """Text of ``main_lpc1768.c``: the 15 ms loop around ``NAME_step`` (see its header)."""
    return environment().get_template("lpc1768/main_lpc1768.c.j2").render(
        _skeleton_context(plan, numeric, encoders, pwm))


def _check_numeric(numeric: str) -> None:
    if numeric not in TARGET_NUMERICS:
        raise DescriptionError("numeric", numeric, f"target builds take {TARGET_NUMERICS}")


def build_target(plan: Plan, numeric: str, out_dir: str | Path, mcu: str = "lpc1768",
                 cc: str | None = None) -> TargetBuild:
    """Write and cross-compile the controller, the harness and the integration skeleton."""
    _check_numeric(numeric)
    if mcu not in MCUS:
        raise DescriptionError("mcu", mcu, f"must be one of {tuple(MCUS)}")
    compiler = cc or arm.find_arm_cc()
    out = Path(out_dir)
    write_controller(plan, numeric, out)
    env = environment()
    ctx = {"name": plan.name}
    (out / f"bench_{plan.name}.c").write_text(env.get_template("lpc1768/bench_lpc1768.c.j2").render(ctx))
    (out / "lpc1768.ld").write_text(env.get_template("lpc1768/lpc1768.ld.j2").render(ctx))
    (out / "main_lpc1768.c").write_text(render_skeleton(plan, numeric))
    for f in ("smfc_lpc1768.c", "smfc_lpc1768.h"):
        (out / f).write_text((runtime_dir() / f).read_text())
    from .cffi_build import controller_sources

    ctrl = controller_sources(plan, numeric, out, host=False)
    objs = arm.compile_arm([*ctrl, out / "smfc_lpc1768.c"], out / "obj_arm", [out], compiler)
    undefined = arm.undefined_symbols(objs, compiler)
    bench_o = arm.compile_arm([out / f"bench_{plan.name}.c"], out / "obj_arm", [out], compiler)
    elf = arm.link_arm([*objs, *bench_o], out / "lpc1768.ld", out / f"bench_{plan.name}.elf",
                       compiler)
    skel_o = arm.compile_arm([out / "main_lpc1768.c"], out / "obj_arm", [out], compiler)
    skel = arm.link_arm([*objs, *skel_o], out / "lpc1768.ld", out / "main_lpc1768.elf", compiler)
    insns = {a: (n, *insn_cost(m, o)) for a, n, m, o in arm.disassembly(elf, compiler)}
    return TargetBuild(plan, numeric, out, elf, arm.binary(elf, compiler), arm.symbols(elf, compiler),
                       insns, arm.image_size(elf, compiler), skel, arm.image_size(skel, compiler),
                       undefined)


# -- the recorded sequence -----------------------------------------------------------------------
@dataclass
class Recording:
    """Raw inputs the host C saw, and its raw outputs and flags, per step."""

    inputs: list[list[int | float]]
    outputs: list[tuple[int | float, ...]]
    flags: list[int]
    source: str


def record(plan: Plan, numeric: str, run: Any = None, steps: int | None = None) -> Recording:
    """A closed-loop sequence on the host build of ``numeric``: against the plant FMU of
    experiment ``run`` when given, else ``steps`` steps (default 1000) at the start inputs."""
    from ..sim.sil import SteppedController
    from .cffi_build import build_controller

    host = build_controller(plan, numeric)
    host.reset()
    rec = Recording([], [], [], "")
    scale = _output_scales(plan, numeric)

    class Recorder:
        def step(self, inputs):
            raw = host.raw_inputs(inputs)
            y, f = host.step_raw(raw)
            rec.inputs.append(raw)
            rec.outputs.append(y)
            rec.flags.append(f)
            return tuple(float(v) * s for v, s in zip(y, scale)), f

        def reset(self):
            host.reset()

    if run is not None:
        from ..build.fmu import plant_fmu
        from ..sim.fmu_component import FmuComponent
        from ..sim.loop import closed_loop

        ctrl = SteppedController(plan, Recorder())
        plant = FmuComponent(plant_fmu(run.plant.name), "plant", start_values=run.plant.parameters)
        try:
            closed_loop(run, ctrl, plant, plan.sample_time, None)
        finally:
            plant.close()
        rec.source = f"closed loop {run.name} ({run.stop_time} s, plant {run.plant.name})"
        if steps is not None:
            for lst in (rec.inputs, rec.outputs, rec.flags):
                del lst[steps:]
    else:
        n = 1000 if steps is None else steps
        start = [float(q["value"]) for q in plan["inputs"]]
        r = Recorder()
        for _ in range(n):
            r.step(start)
        rec.source = f"{n} steps at the start inputs"
    return rec


def _output_scales(plan: Plan, numeric: str) -> list[float]:
    """Raw output -> value factors (2^-frac in fixed point, 1 for floats)."""
    if not is_fixed(numeric):
        return [1.0] * len(plan["outputs"])
    from ..codegen.numeric import formats

    rep = formats(plan)
    return [2.0 ** -rep["outputs"][o["name"]]["frac"] for o in plan["outputs"]]


# -- the emulator --------------------------------------------------------------------------------
@dataclass
class Emulation:
    outputs: list[tuple[int | float, ...]]
    flags: list[int]
    instructions: list[int]
    cycles: list[int]
    taken_branches: list[int]
    stack_bytes: int


def _pack(numeric: str, values: Sequence[int | float]) -> bytes:
    return struct.pack(f"<{len(values)}{'i' if is_fixed(numeric) else 'f'}", *values)


def emulate(tb: TargetBuild, inputs: Sequence[Sequence[int | float]], profile: bool = True) -> Emulation:
    """Run the harness image on ``inputs`` (raw values) in one unicorn run."""
    try:
        import unicorn
        from unicorn import arm_const as A
    except ImportError as exc:  # pragma: no cover - the test extra installs it
        raise BuildError("the unicorn emulator is needed: pip install unicorn") from exc
    n_in, n_out = len(tb.plan["inputs"]), len(tb.plan["outputs"])
    steps = len(inputs)
    uc = unicorn.Uc(unicorn.UC_ARCH_ARM, unicorn.UC_MODE_THUMB | unicorn.UC_MODE_MCLASS)
    uc.ctl_set_cpu_model(A.UC_CPU_ARM_CORTEX_M3)
    uc.mem_map(arm.FLASH_ORIGIN, arm.FLASH_SIZE, unicorn.UC_PROT_READ | unicorn.UC_PROT_EXEC)
    uc.mem_map(arm.SRAM_ORIGIN, arm.SRAM_SIZE)
    uc.mem_map(arm.AHB_ORIGIN, arm.AHB_SIZE)
    in_addr = IO_BASE + 0x100
    out_addr = in_addr + 4 * max(n_in, 1) * steps
    flag_addr = out_addr + 4 * n_out * steps
    io_size = (flag_addr + 4 * steps - IO_BASE + 0xFFF) & ~0xFFF
    uc.mem_map(IO_BASE, io_size)
    if len(tb.image) > arm.FLASH_SIZE:
        raise BuildError(f"image of {len(tb.image)} bytes exceeds the flash")
    uc.mem_write(0, tb.image)
    uc.mem_write(arm.SRAM_ORIGIN, bytes([STACK_PAINT]) * arm.SRAM_SIZE)
    uc.mem_write(IO_BASE, struct.pack("<6I", IO_MAGIC, steps, in_addr, out_addr, flag_addr, 0))
    uc.mem_write(in_addr, b"".join(_pack(tb.numeric, row) for row in inputs))
    sp, pc = struct.unpack("<2I", tb.image[:8])
    uc.reg_write(A.UC_ARM_REG_SP, sp)
    begin, end, done = (tb.syms["smfc_bench_begin"], tb.syms["smfc_bench_end"],
                        tb.syms["smfc_bench_done"])
    instr: list[int] = []
    cycles: list[int] = []
    taken: list[int] = []
    if profile:
        blocks: dict[int, tuple[int, int, int, bool]] = {}
        insns = tb.insns
        # counters: on, instructions, cycles, taken branches, end of the previous block if it
        # may branch (else -1)
        st = [False, 0, 0, 0, -1]

        def block_cost(addr: int, size: int) -> tuple[int, int, int, bool]:
            n = c = 0
            a = addr
            br = False
            while a < addr + size:
                sz, cost, may = insns.get(a, (2, 1, False))
                n += 1
                c += cost
                br = may
                a += sz
            return n, c, addr + size, br

        def hook(uc_, address, size, _user):
            if st[0]:
                if st[4] >= 0 and address != st[4]:
                    st[2] += BRANCH_P
                    st[3] += 1
                if address == end:
                    st[0] = False
                    instr.append(st[1])
                    cycles.append(st[2])
                    taken.append(st[3])
                    return
            elif address == begin:
                st[0] = True
                st[1] = st[2] = st[3] = 0
            else:
                return
            b = blocks.get(address)
            if b is None or b[2] != address + size:
                b = blocks[address] = block_cost(address, size)
            st[1] += b[0]
            st[2] += b[1]
            st[4] = b[2] if b[3] else -1

        uc.hook_add(unicorn.UC_HOOK_BLOCK, hook)
    try:
        uc.emu_start(pc | 1, done, count=0)
    except unicorn.UcError as exc:
        raise SimulationError(f"emulation of {tb.elf.name} failed at pc=0x"
                              f"{uc.reg_read(A.UC_ARM_REG_PC):08x}: {exc}") from exc
    done_steps = struct.unpack("<I", uc.mem_read(IO_BASE + 20, 4))[0]
    if done_steps != steps:
        raise SimulationError(f"{tb.elf.name}: {done_steps} of {steps} steps ran")
    fmt = "i" if is_fixed(tb.numeric) else "f"
    raw = struct.unpack(f"<{n_out * steps}{fmt}", uc.mem_read(out_addr, 4 * n_out * steps))
    outs = [tuple(raw[k * n_out:(k + 1) * n_out]) for k in range(steps)]
    flags = list(struct.unpack(f"<{steps}I", uc.mem_read(flag_addr, 4 * steps)))
    sram = bytes(uc.mem_read(arm.SRAM_ORIGIN, arm.SRAM_SIZE))
    low = next((i for i, b in enumerate(sram) if b != STACK_PAINT), arm.SRAM_SIZE)
    ram_used = tb.size.ram
    stack = arm.SRAM_SIZE - max(low, ram_used)
    return Emulation(outs, flags, instr, cycles, taken, stack)


def _bits(numeric: str, rows: Sequence[Sequence[int | float]]) -> list[tuple[int, ...]]:
    if is_fixed(numeric):
        return [tuple(int(v) for v in r) for r in rows]
    return [struct.unpack(f"<{len(r)}I", struct.pack(f"<{len(r)}f", *r)) for r in rows]


def target_report(plan: Plan, numeric: str, out_dir: str | Path, run: Any = None,
                  mcu: str = "lpc1768", steps: int | None = None,
                  profile_steps: int | None = None, cc: str | None = None) -> dict[str, Any]:
    """Build, record, emulate and measure: the numbers ``smfc target`` prints.

    The bit-exactness check covers every recorded step; instructions and cycles are counted
    on the first ``profile_steps`` steps (all when None; the profiler costs ~1 us per basic
    block in Python, so a 10000-step run takes seconds)."""
    tb = build_target(plan, numeric, out_dir, mcu, cc)
    rec = record(plan, numeric, run, steps)
    em = emulate(tb, rec.inputs, profile=profile_steps is None)
    if profile_steps is not None:
        prof = emulate(tb, rec.inputs[:profile_steps], profile=True)
        em.instructions, em.cycles, em.taken_branches = (prof.instructions, prof.cycles,
                                                         prof.taken_branches)
    host_bits = _bits(numeric, rec.outputs)
    tgt_bits = _bits(numeric, em.outputs)
    mismatch = [k for k, (a, b, fa, fb) in enumerate(zip(host_bits, tgt_bits, rec.flags, em.flags))
                if a != b or fa != fb]
    clock = MCUS[mcu]["clock_hz"]
    period = float(plan.sample_time)
    cyc = max(em.cycles) if em.cycles else 0
    k_max = em.cycles.index(cyc) if em.cycles else 0
    worst_flash = max((c + FLASH_MISS * t for c, t in zip(em.cycles, em.taken_branches)),
                      default=0)
    libm = sorted(s for s in tb.undefined if s in {"sin", "cos", "exp", "sinf", "cosf", "expf",
                                                   "tanh", "tanhf", "sqrt", "sqrtf", "pow",
                                                   "powf", "__fpclassifyf", "__fpclassifyd"})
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
        "steps": len(rec.inputs), "profiled_steps": len(em.cycles), "sequence": rec.source,
        "bit_exact": not mismatch, "mismatched_steps": len(mismatch),
        "first_mismatch": mismatch[0] if mismatch else None,
        "libm_calls": libm, "cycle_model": CYCLE_MODEL,
        "sections": tb.size.sections, "out_dir": str(Path(out_dir)),
    }
    (Path(out_dir) / "target.json").write_text(json.dumps(rep, indent=1, sort_keys=True) + "\n")
    return rep


def cpu_share(cycles: float, period_s: float, clock_hz: float = 100e6) -> float:
    """cycles / (clock x period)."""
    return cycles / (clock_hz * period_s) if period_s > 0 and math.isfinite(period_s) else math.inf


__all__ = ["CYCLE_MODEL", "TARGET_NUMERICS", "Emulation", "Recording", "TargetBuild",
           "build_target", "cpu_share", "emulate", "insn_cost", "record", "render_skeleton",
           "render_controller", "target_report"]
