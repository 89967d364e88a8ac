"""Cross builds of a controller for the LPC1768 (Cortex-M3): cross compile, link, sizes.

:func:`build_target` writes the controller's C (numeric ``q16.16`` or ``float32``), the
emulator harness ``bench_NAME.c``, the processor-in-the-loop harness ``pil_NAME.c``, the
start-up ``smfc_lpc1768.c``, the linker scripts ``lpc1768.ld`` (test images) and
``lpc1768_fw.ld`` (the firmware: CRP word reserved) and the firmware skeleton
``main_lpc1768.c`` (templates in ``templates/lpc1768/``), and cross-compiles everything with
:mod:`smfc_fmi.build.arm` (three images: harness, PIL, skeleton). The result carries the flash image, the
symbols, the image sizes and the cost of every instruction (:mod:`.cortex_m3`).

Q formats come from the fixed-point backend's report (:func:`smfc_fmi.backends.fixed.formats`,
the ``numeric.json`` of the rendered controller).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..backends import get
from ..backends.fixed import formats, q_raw
from ..build import arm
from ..build.cffi_build import controller_sources
from ..codegen.jinja import environment
from ..codegen.render import write_controller
from ..codegen.runtime_version import RUNTIME_VERSION
from ..errors import DescriptionError
from ..paths import runtime_dir
from ..plan import Plan
from .cortex_m3 import insn_cost

#: numerics a target build supports (float64 is not a target numeric: no FPU, no libm)
TARGET_NUMERICS = ("q16.16", "float32")
MCUS = {"lpc1768": {"clock_hz": 100e6, "flash": arm.FLASH_SIZE, "ram": arm.SRAM_SIZE + arm.AHB_SIZE}}


def is_fixed(numeric: str) -> bool:
    """True for a fixed-point numeric (raw int32 values), False for a float one."""
    return get(numeric).fixed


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
    #: the processor-in-the-loop image (pil_NAME.elf), see :mod:`.pil`
    pil_elf: Path | None = None


#: PWM1 channels 1..6 are on P2.0..P2.5 (PINSEL4 function 01); their direction bits on these
#: port-2 pins (P2.9 is USB_CONNECT and P2.10 the ISP entry pin, low at reset starts the boot
#: loader: UM10360 ch. 8 and 32.3, both left alone)
PWM_DIRECTION_PINS = (6, 7, 8, 11, 12, 13)
#: what the skeleton does when a step raises a flag
FAULT_ACTIONS = ("zero", "hold")
#: AS5045 counts per turn (12 bits); the PWM1 clock (PCLK = CCLK / 4) and PWM frequency
ENC_COUNTS = 4096
PCLK_HZ, PWM_HZ = 25_000_000, 10_000


def _skeleton_context(plan: Plan, numeric: str, encoders: Sequence[str] | None,
                      pwm: Sequence[str] | None, full_scale: Mapping[str, float] | None = None,
                      fault_action: str = "zero") -> dict[str, Any]:
    ins = plan.inputs
    outs = plan.outputs
    if encoders is None:
        encoders = [q.name for q in ins if q.unit == "rad"
                    and not q.name.endswith("_d")][:2] or [ins[0].name]
    if pwm is None:  # scalar outputs with a unit (a vector element is no PWM channel)
        pwm = [o.name for o in outs if o.unit and "[" not in o.name][:len(PWM_DIRECTION_PINS)] \
            or [outs[0].name]
    if fault_action not in FAULT_ACTIONS:
        raise DescriptionError("fault_action", fault_action, f"must be one of {FAULT_ACTIONS}")
    scales = dict(full_scale or {})
    for o, v in scales.items():
        if o not in pwm:
            raise DescriptionError(f"full_scale[{o}]", v, f"not a PWM output; PWM outputs: {list(pwm)}")
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise DescriptionError(f"full_scale[{o}]", v, "must be a positive number")
    names_in = [q.name for q in ins]
    names_out = [o.name for o in outs]
    for e in encoders:
        if e not in names_in:
            raise DescriptionError("encoders", e, f"not an input of {plan.name}")
    for o in pwm:
        if o not in names_out:
            raise DescriptionError("pwm", o, f"not an output of {plan.name}")
    if not 1 <= len(encoders) <= 2:
        raise DescriptionError("encoders", list(encoders), "one or two (the two AS5045 inputs)")
    if not 1 <= len(pwm) <= len(PWM_DIRECTION_PINS) or len(set(pwm)) != len(pwm):
        raise DescriptionError("pwm", list(pwm), f"1 to {len(PWM_DIRECTION_PINS)} distinct "
                               "outputs (PWM1.1 to PWM1.6)")
    rates = {f"d{e}": e for e in encoders if f"d{e}" in names_in}
    fixed = is_fixed(numeric)
    fr = {}
    if fixed:
        rep = formats(plan)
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
        if fixed:
            f = fr[f"in:{e}"]
            enc_scale[e] = round(2 * math.pi / ENC_COUNTS * 2.0 ** (f + 20))
            r = f"d{e}"
            if r in names_in:
                rate_scale[r] = round(2.0 ** (fr[f"in:{r}"] - f + 16) / T)
    return {"name": plan.name, "digest": plan.digest, "numeric": numeric, "fixed": fixed,
            "runtime_version": RUNTIME_VERSION,
            "T_repr": repr(T), "encoders": [{"name": e, "index": names_in.index(e),
                                             "frac": fr.get(f"in:{e}")} for e in encoders],
            "rates": [{"name": r, "index": names_in.index(r), "of": e,
                       "frac": fr.get(f"in:{r}")} for r, e in rates.items()],
            "pwm": [{"name": o, "index": names_out.index(o), "frac": fr.get(f"out:{o}"),
                     "channel": ch + 1, "dir_pin": PWM_DIRECTION_PINS[ch],
                     "full_scale": repr(float(scales.get(o, 1.0))),
                     "full_scale_raw": (round(float(scales.get(o, 1.0)) * 2.0 ** fr[f"out:{o}"])
                                        if fixed else None),
                     "unit": outs[names_out.index(o)].unit or "(output unit)"}
                    for ch, o in enumerate(pwm)],
            "pinsel_mask": (1 << 2 * len(pwm)) - 1,
            "pinsel_value": sum(1 << 2 * ch for ch in range(len(pwm))),
            "fault_action": fault_action,
            "inputs": [{"name": q.name, "value": repr(q.value),
                        "raw": q_raw(q.value, fr[f"in:{q.name}"]) if fixed else None}
                       for q in ins],
            "n_in": len(ins), "n_out": len(outs), "enc_scale": enc_scale,
            "rate_scale": rate_scale, "inv_T": repr(1.0 / T),
            "systick_reload": reload,
            "enc_counts": ENC_COUNTS, "pwm_hz": PWM_HZ, "pclk_hz": PCLK_HZ,
            "pwm_period": PCLK_HZ // PWM_HZ}


def render_skeleton(plan: Plan, numeric: str, encoders: Sequence[str] | None = None,
                    pwm: Sequence[str] | None = None, full_scale: Mapping[str, float] | None = None,
                    fault_action: str = "zero") -> str:
    """Text of ``main_lpc1768.c``: the loop at the sample time around ``NAME_step`` (see its
    header). ``encoders``: the inputs read from the AS5045s (default: the first two inputs in
    rad not named ``*_d``); ``pwm``: the outputs driven on PWM1.1.. (default: the scalar
    outputs with a unit; :func:`actuated` gives a run's actuator outputs); ``full_scale``: the
    value of each PWM output at 100 % duty (default 1.0); ``fault_action``: ``zero`` drive or
    ``hold`` the last good drive when a step flags."""
    return environment().get_template("lpc1768/main_lpc1768.c.j2").render(
        _skeleton_context(plan, numeric, encoders, pwm, full_scale, fault_action))


def actuated(run: Any) -> list[str] | None:
    """The controller outputs a closed-loop run drives its plant with (``run.actuate``), in
    order: the skeleton's PWM outputs; None without a run."""
    act = getattr(run, "actuate", None)
    return list(act.values()) if act else None


def check_numeric(numeric: str) -> str:
    if numeric not in TARGET_NUMERICS:
        raise DescriptionError("numeric", numeric, f"target builds take {TARGET_NUMERICS}")
    return numeric


def build_target(plan: Plan, numeric: str, out_dir: str | Path, mcu: str = "lpc1768",
                 cc: str | None = None, full_scale: Mapping[str, float] | None = None,
                 fault_action: str = "zero", pwm: Sequence[str] | None = None) -> TargetBuild:
    """Write and cross-compile the controller, the harness and the integration skeleton
    (``pwm``, ``full_scale``, ``fault_action``: see :func:`render_skeleton`; the skeleton links
    with ``lpc1768_fw.ld``, which reserves the CRP word)."""
    check_numeric(numeric)
    if mcu not in MCUS:
        raise DescriptionError("mcu", mcu, f"must be one of {tuple(MCUS)}")
    compiler = cc or arm.find_arm_cc()
    out = Path(out_dir)
    write_controller(plan, numeric, out)
    env = environment()
    ctx = {"name": plan.name, "runtime_version": RUNTIME_VERSION, "fixed": is_fixed(numeric)}
    (out / f"bench_{plan.name}.c").write_text(
        env.get_template("lpc1768/bench_lpc1768.c.j2").render(ctx))
    (out / f"pil_{plan.name}.c").write_text(env.get_template("lpc1768/pil_lpc1768.c.j2").render(ctx))
    ld = env.get_template("lpc1768/lpc1768.ld.j2")
    (out / "lpc1768.ld").write_text(ld.render(ctx, crp=False))
    (out / "lpc1768_fw.ld").write_text(ld.render(ctx, crp=True))
    (out / "main_lpc1768.c").write_text(render_skeleton(plan, numeric, pwm=pwm,
                                                        full_scale=full_scale,
                                                        fault_action=fault_action))
    for f in ("smfc_lpc1768.c", "smfc_lpc1768.h"):
        (out / f).write_text((runtime_dir() / f).read_text())
    ctrl = controller_sources(plan, numeric, out, host=False)
    objs = arm.compile_arm([*ctrl, out / "smfc_lpc1768.c"], out / "obj_arm", [out], compiler)
    undefined = arm.undefined_symbols(objs, compiler)
    bench_o = arm.compile_arm([out / f"bench_{plan.name}.c"], out / "obj_arm", [out], compiler)
    elf = arm.link_arm([*objs, *bench_o], out / "lpc1768.ld", out / f"bench_{plan.name}.elf",
                       compiler)
    skel_o = arm.compile_arm([out / "main_lpc1768.c"], out / "obj_arm", [out], compiler)
    skel = arm.link_arm([*objs, *skel_o], out / "lpc1768_fw.ld", out / "main_lpc1768.elf",
                        compiler)
    pil_o = arm.compile_arm([out / f"pil_{plan.name}.c"], out / "obj_arm", [out], compiler)
    pil = arm.link_arm([*objs, *pil_o], out / "lpc1768.ld", out / f"pil_{plan.name}.elf", compiler)
    insns = {a: (n, *insn_cost(m, o)) for a, n, m, o in arm.disassembly(elf, compiler)}
    return TargetBuild(plan, numeric, out, elf, arm.binary(elf, compiler), arm.symbols(elf, compiler),
                       insns, arm.image_size(elf, compiler), skel, arm.image_size(skel, compiler),
                       undefined, pil)


__all__ = ["FAULT_ACTIONS", "MCUS", "PWM_DIRECTION_PINS", "TARGET_NUMERICS", "TargetBuild",
           "actuated", "build_target",
           "check_numeric", "is_fixed", "render_skeleton"]
