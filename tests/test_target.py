"""The generated controllers on an emulated LPC1768 (Cortex-M3): cross build, bit-exactness
against the host build over a recorded 10 s closed loop, cost report, integration skeleton.

Needs arm-none-eabi-gcc and the unicorn emulator: skipped locally when missing, failed in CI
(``require_tool`` / SMFC_REQUIRE_TOOLS).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT, load_example, require_tool, require_unicorn

from smfc_fmi import target as tgt
from smfc_fmi.backends.fixed import formats
from smfc_fmi.build import arm
from smfc_fmi.sim.target import target_report
from smfc_fmi.target.emulate import emulate
from smfc_fmi.target.profile import profile, table

EX = load_example()
KINDS = ("fuzzy_gain", "conventional", "adaptive_gain")
PLANS = {k: EX.controller(k).lower() for k in KINDS}
#: steps whose cycles are counted in the tests (the bit-exact check covers all 10001)
PROFILE_STEPS = 1500
#: budgets of the issue, for one pendulum controller at its own 1 ms period
FLASH_MAX, RAM_MAX = 16 * 1024, 2 * 1024


@pytest.fixture(scope="session")
def reports(tmp_path_factory: pytest.TempPathFactory) -> dict[tuple[str, str], dict]:
    require_tool("arm-none-eabi-gcc")
    require_unicorn()
    out = {}
    for numeric in tgt.TARGET_NUMERICS:
        for kind in KINDS:
            d = tmp_path_factory.mktemp(f"target_{numeric}_{kind}")
            out[(numeric, kind)] = target_report(PLANS[kind], numeric, d,
                                                     run=EX.EXPERIMENT.run(kind),
                                                     profile_steps=PROFILE_STEPS)
    return out


@pytest.mark.slow
@pytest.mark.parametrize("numeric", tgt.TARGET_NUMERICS)
@pytest.mark.parametrize("kind", KINDS)
def test_bit_exact_on_the_emulated_cortex_m3(reports, numeric: str, kind: str) -> None:
    rep = reports[(numeric, kind)]
    assert rep["steps"] == 10001 and "closed loop" in rep["sequence"]
    assert rep["bit_exact"], rep
    assert rep["mismatched_steps"] == 0


@pytest.mark.slow
@pytest.mark.parametrize("numeric", tgt.TARGET_NUMERICS)
@pytest.mark.parametrize("kind", KINDS)
def test_cost_report(reports, numeric: str, kind: str) -> None:
    rep = reports[(numeric, kind)]
    assert 0 < rep["flash_bytes"] <= FLASH_MAX and rep["ram_bytes"] + rep["stack_bytes"] <= RAM_MAX
    assert 0 < rep["stack_bytes"] < 1024
    assert rep["profiled_steps"] == PROFILE_STEPS
    assert 0 < rep["instructions_per_step"] <= rep["cycles_per_step"]
    assert rep["cycles_per_step_mean"] <= rep["cycles_per_step"] < rep["cycles_per_step_pessimistic"]
    assert rep["flash_reads_per_step"] > 0  # literal pools at least: all in flash
    assert rep["period_s"] == PLANS[kind].sample_time
    assert rep["cpu_share"] == pytest.approx(rep["cycles_per_step"] / (100e6 * rep["period_s"]))
    assert rep["cpu_share_pessimistic"] == pytest.approx(
        rep["cycles_per_step_pessimistic"] / (100e6 * rep["period_s"]))
    assert rep["fits"] is (rep["cpu_share_pessimistic"] <= 0.5)
    assert rep["libm_calls"] == []
    d = Path(rep["out_dir"])
    assert json.loads((d / "target.json").read_text())["bit_exact"] is True
    assert (d / "main_lpc1768.elf").is_file() and rep["skeleton_flash_bytes"] > rep["flash_bytes"] / 2


@pytest.mark.slow
def test_fixed_point_is_cheaper_than_soft_float(reports) -> None:
    for kind in KINDS:
        q, f = reports[("q16.16", kind)], reports[("float32", kind)]
        assert q["cycles_per_step"] < f["cycles_per_step"], kind


@pytest.mark.slow
def test_target_uses_no_soft_double_nor_libm(reports) -> None:
    for (numeric, kind), rep in reports.items():
        d = Path(rep["out_dir"])
        objs = sorted((d / "obj_arm").glob("*.o"))
        ctrl = [o for o in objs if not o.name.startswith(("bench_", "main_"))]
        und = arm.undefined_symbols(ctrl)
        assert not any(s.startswith("__aeabi_d") for s in und), (numeric, kind, und)
        if numeric == "q16.16":
            assert not any(s.startswith("__aeabi_f") for s in und), (numeric, und)


@pytest.mark.slow
def test_skeleton_registers_and_period(reports) -> None:
    rep = reports[("q16.16", "fuzzy_gain")]
    src = (Path(rep["out_dir"]) / "main_lpc1768.c").read_text()
    assert "pendulum_fuzzy_gain_step(&ctl, &in, &out)" in src
    assert "LPC_SYST_RVR = 99999u" in src  # T = 1 ms of the plan at 100 MHz
    assert "in.dtheta = first ? 0 :" in src
    assert "duty[0] = duty_of(out.u, pendulum_fuzzy_gain_PWM_FULL_SCALE_u);" in src
    assert "LPC_PWM1_MR1 = duty[0]; /* u */" in src
    hdr = (Path(rep["out_dir"]) / "smfc_lpc1768.h").read_text()
    for reg in ("0x40018018u", "0x4002C010u", "0x2009C000u", "0x400FC0C4u", "0xE000E010u"):
        assert reg in hdr
    frac = formats(PLANS["fuzzy_gain"])["inputs"]["theta"]["frac"]
    assert f"Q{32 - frac}.{frac}" in src


#: the issue's budget for the 25-rule IT2 controller with an adaptive gain (it2_pendulum):
#: <= 1.5 % of a 15 ms period at 100 MHz, flash <= 16 KB, RAM (data + stack) <= 2 KB
IT2_CYCLES_MAX = int(0.015 * 0.015 * 100e6)


@pytest.fixture(scope="session")
def it2_report(tmp_path_factory: pytest.TempPathFactory) -> dict:
    require_tool("arm-none-eabi-gcc")
    require_unicorn()
    it2 = load_example(ROOT / "examples" / "it2_pendulum.py")
    run = it2.EXPERIMENT.runs[0]
    return target_report(run.controller.lower(), "q16.16",
                             tmp_path_factory.mktemp("target_it2_q"), run=run,
                             profile_steps=PROFILE_STEPS)


@pytest.mark.slow
def test_it2_controller_in_fixed_point_meets_the_budget(it2_report) -> None:
    """The IT2 example (5x5 uncertain-mean Gaussians, sorting-free reducer, adaptive gain) in
    Q16.16: bit-exact over the whole 10 s closed loop and within the issue's budget."""
    rep = it2_report
    assert rep["steps"] == 10001 and rep["bit_exact"] and rep["mismatched_steps"] == 0
    assert rep["cycles_per_step"] <= IT2_CYCLES_MAX, rep["cycles_per_step"]
    assert rep["cpu_share_at_15ms"] <= 0.015
    # the tables and literal pools are read from flash every step: the pessimistic figure
    # charges them (and every taken branch) the 4 wait states
    assert rep["flash_reads_per_step"] > 100
    assert rep["cpu_share_pessimistic_at_15ms"] <= 0.03 and rep["fits"]
    assert rep["flash_bytes"] <= FLASH_MAX and rep["ram_bytes"] + rep["stack_bytes"] <= RAM_MAX
    assert rep["libm_calls"] == []
    d = Path(rep["out_dir"])
    ctrl = [o for o in sorted((d / "obj_arm").glob("*.o"))
            if not o.name.startswith(("bench_", "main_"))]
    assert not any(s.startswith(("__aeabi_d", "__aeabi_f")) for s in arm.undefined_symbols(ctrl))


def test_cycle_model() -> None:
    cost = tgt.insn_cost
    assert cost("adds", "r0, r1") == (1, False)
    assert cost("smull", "r0, r1, r2, r3") == (5, False)
    assert cost("udiv", "r0, r1, r2") == (12, False)
    assert cost("ldr.w", "r0, [r1, #4]") == (2, False)
    assert cost("push", "{r4, r5, r6, lr}") == (5, False)
    assert cost("pop", "{r4, r5, pc}") == (4, True)
    assert cost("bne.n", "1c <x>") == (1, True) and cost("bl", "40 <f>") == (1, True)
    assert cost("bics", "r0, r1") == (1, False) and cost("bfi", "r0, r1, #0, #4") == (1, False)
    assert cost("ldmia.w", "r0!, {r1-r4}") == (5, False)


def test_cli_target_json(tmp_path: Path) -> None:
    require_tool("arm-none-eabi-gcc")
    require_unicorn()
    proc = subprocess.run([sys.executable, "-m", "smfc_fmi", "target",
                           str(ROOT / "examples" / "pendulum_fuzzy_gain.py"), "--mcu", "lpc1768",
                           "--numeric", "float32", "--run", "conventional", "--json",
                           "--steps", "300", "--out", str(tmp_path)],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    rep = json.loads(proc.stdout)
    for key in ("flash_bytes", "ram_bytes", "stack_bytes", "instructions_per_step",
                "cycles_per_step", "period_s", "cpu_share", "bit_exact"):
        assert key in rep
    assert rep["bit_exact"] is True and rep["steps"] == 300


@pytest.mark.parametrize("numeric", ["q16.16", "float32"])
def test_skeleton_builds_without_rate_inputs(numeric, tmp_path):
    """main_lpc1768.c compiles (-Werror) when no input is the rate of an encoder angle."""
    require_tool("arm-none-eabi-gcc")
    from smfc_fmi.describe import Controller, sign

    c = Controller("norate", 0.015)
    x, y = c.input("x", range=(-3, 3)), c.input("y", range=(-3, 3))
    c.output("u", c.signal("u", -2.0 * sign(x) - y))
    c.output("v", c.signal("v", x + y))
    tgt.build_target(c.lower(), numeric, tmp_path)
    text = (tmp_path / "main_lpc1768.c").read_text()
    assert "prev_" not in text and "int first" not in text


def _fake_build(tmp_path: Path, sample_time: float) -> tgt.TargetBuild:
    """A TargetBuild with made-up sizes, for the arithmetic of the report."""
    from smfc_fmi.describe import Controller

    c = Controller("fake", sample_time)
    c.output("u", c.signal("u", 2.0 * c.input("x", range=(-1.0, 1.0))))
    size = arm.ImageSize(flash=1000, ram=100, sections={})
    return tgt.TargetBuild(c.lower(), "q16.16", tmp_path, tmp_path / "x.elf", b"", {}, {}, size,
                           tmp_path / "m.elf", size)


def test_mcu_table_is_the_lpc1768_datasheet() -> None:
    """LPC1768: 100 MHz, 512 kB flash, 64 kB SRAM (32 kB local + 2 x 16 kB AHB)."""
    assert tgt.MCUS["lpc1768"] == {"clock_hz": 100e6, "flash": 512 * 1024, "ram": 64 * 1024}


def test_pessimistic_cycles_shares_and_fits(tmp_path: Path) -> None:
    """By hand: steps (cycles, taken branches, flash reads) = (100, 10, 5), (90, 40, 20): the
    nominal worst is 100 (mean 95; instructions 50, 45: worst 50, mean 47.5), the pessimistic
    worst 90 + 4 (40 + 20) = 330 cycles; at 1e-5 s and 100 MHz that is 1000 cycles per period:
    shares 10 % and 33 %, so it fits at 50 % and not at 30 %; a 2e-6 s period asked for gives
    50 %."""
    from smfc_fmi.errors import DescriptionError
    from smfc_fmi.target.emulate import Emulation

    tb = _fake_build(tmp_path, 1e-5)
    em = Emulation([(0,), (0,)], [0, 0], [50, 45], [100, 90], [10, 40], 64, [5, 20])
    rep = tgt.cost_report(tb, em, [(0,), (0,)], [0, 0], "test", period=2e-6)
    assert rep["cycles_per_step"] == 100 and rep["cycles_per_step_pessimistic"] == 330
    assert rep["flash_reads_per_step"] == 20 and rep["worst_step"] == 0
    assert rep["cycles_per_step_mean"] == 95.0 and rep["profiled_steps"] == 2
    assert rep["instructions_per_step"] == 50 and rep["instructions_per_step_mean"] == 47.5
    assert rep["cpu_share"] == pytest.approx(0.10) and rep["cpu_share_pessimistic"] == pytest.approx(0.33)
    assert rep["cpu_share_at_period"] == pytest.approx(0.5) and rep["asked_period_s"] == 2e-6
    assert rep["fits"] is True and rep["max_share"] == 0.5
    assert tgt.cost_report(tb, em, [(0,), (0,)], [0, 0], "test", max_share=0.3)["fits"] is False
    assert tgt.cost_report(tb, em, [(0,), (0,)], [0, 0], "test", max_share=0.33)["fits"] is True
    for bad in (0.0, 1.5, float("nan")):
        with pytest.raises(DescriptionError, match="max_share"):
            tgt.cost_report(tb, em, [(0,), (0,)], [0, 0], "test", max_share=bad)
    with pytest.raises(DescriptionError, match="period"):
        tgt.cost_report(tb, em, [(0,), (0,)], [0, 0], "test", period=0.0)


def test_cli_target_float32_it2_does_not_fit() -> None:
    """`smfc target examples/it2_pendulum.py --numeric float32`: over half its 1 ms period
    (pessimistic), so it says so and exits 1; progress goes to stderr; no --out: no out_dir in the report."""
    require_tool("arm-none-eabi-gcc")
    require_unicorn()
    proc = subprocess.run([sys.executable, "-m", "smfc_fmi", "target",
                           str(ROOT / "examples" / "it2_pendulum.py"), "--numeric", "float32",
                           "--steps", "40", "--json"],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 1, proc.stderr
    rep = json.loads(proc.stdout)
    # about 55 % of the period nominal, 70 % pessimistic: over the 50 % a step may take
    assert rep["fits"] is False and 0.3 < rep["cpu_share"] < 1.0 < 2 * rep["cpu_share_pessimistic"]
    assert rep["out_dir"] is None
    assert "does not fit" in proc.stderr and "emulation (profile): 100%" in proc.stderr


@pytest.mark.c
def test_function_profile_accounts_for_every_cycle(tmp_path: Path) -> None:
    """smfc_fmi.target.profile: the per-function cycles of each step add up to the emulator's
    cycles of that run (self, and with the soft-float helpers charged to their callers), and
    the step function is charged."""
    require_tool("arm-none-eabi-gcc")
    require_unicorn()
    plan = EX.controller("adaptive_gain").lower()
    tb = tgt.build_target(plan, "float32", tmp_path)
    rows = [[0.01 * k, 0.1, 0.0, 0.05, 0.0][:len(plan.inputs)] for k in range(12)]
    own, charged, cycles = profile(tb, rows)
    assert cycles == emulate(tb, rows).cycles
    assert sum(own.values()) == sum(charged.values()) == sum(cycles)
    step = f"{plan.name}_step"
    assert own[step] > 0 and charged[step] > own[step]  # float32: soft-float helpers
    assert any(f.startswith("__aeabi_f") for f in own) and not any(
        f.startswith("__") for f, c in charged.items() if c)
    assert f"12 steps, worst {max(cycles)} cycles" in table(own, charged, cycles)
