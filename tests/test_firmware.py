"""The LPC1768 integration skeleton as firmware: built with the strict flags, run on the
emulated Cortex-M3 with models of its peripherals (smfc_fmi/target/peripherals.py): encoders
in, both PWM channels latched with their directions, faults mapped to the safe action and
counted, overruns counted, the CRP word reserved."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from conftest import require_tool

from smfc_fmi.build import arm
from smfc_fmi.describe import Controller
from smfc_fmi.errors import DescriptionError
from smfc_fmi.target import build as tbuild
from smfc_fmi.target.emulate import emulate
from smfc_fmi.target.peripherals import PWM_LER, PWM_MR, run_firmware

pytestmark = pytest.mark.c

FULL_SCALE = {"u": 4.0, "v": 2.0}
PERIOD = 2500  # PWM counts: PCLK 25 MHz / 10 kHz


def _plan(divide: bool = False):
    c = Controller("fw", 0.015)
    th = c.input("th", range=(-math.pi, math.pi), unit="rad")
    ph = c.input("ph", range=(-math.pi, math.pi), unit="rad")
    c.output("u", c.signal("u", 2.0 * th), unit="V")
    c.output("v", c.signal("v", (1.0 / th) if divide else ph - th), unit="V")
    return c.lower()


def _angle(counts: int) -> float:
    return (counts - (4096 if counts >= 2048 else 0)) * 2 * math.pi / 4096


def _duty(value: float, fs: float) -> int:
    return min(PERIOD, math.floor(abs(value) / fs * PERIOD))


@pytest.fixture(scope="module", params=["q16.16", "float32"])
def build(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory):
    require_tool("arm-none-eabi-gcc")
    pytest.importorskip("unicorn")
    d = tmp_path_factory.mktemp(f"fw_{request.param}")
    return tbuild.build_target(_plan(), request.param, d, full_scale=FULL_SCALE)


COUNTS = [(256, 3584), (100, 200), (4000, 1000), (2047, 2048), (0, 0)]


def test_both_channels_latched_with_directions(build) -> None:
    """Every tick the two match registers carry the duty of the previous step and the
    direction pins its sign: one LER write latches both (writing one LER bit per channel
    would lose PWM1.1's update)."""
    run = run_firmware(build, COUNTS, ticks=len(COUNTS))
    assert len(run.match) == len(COUNTS)
    for k, (c0, c1) in enumerate(COUNTS):
        th, ph = _angle(c0), _angle(c1)
        u, v = 2.0 * th, ph - th
        got = run.match[k]
        assert abs(got[1] - _duty(u, 4.0)) <= 1, (k, got)
        assert abs(got[2] - _duty(v, 2.0)) <= 1, (k, got)
        assert {ch: got[ch] for ch in (3, 4, 5, 6)} == {3: 0, 4: 0, 5: 0, 6: 0}
        dirs = run.port2[k]
        assert bool(dirs & (1 << 6)) == (u < 0) and bool(dirs & (1 << 7)) == (v < 0), (k, dirs)
    assert run.match[0][1] > 0 and run.match[0][2] > 0  # both channels moved on the first update
    assert run.counters["steps"] == len(COUNTS) and run.counters["overruns"] == 0
    assert run.counters["safe_actions"] == 0 and run.counters["missed_ticks"] == 0


@pytest.mark.parametrize("numeric", ["q16.16", "float32"])
def test_rate_input_is_the_backward_difference(numeric: str, tmp_path: Path) -> None:
    """An input dth next to the encoder input th is its backward difference over T (0 at the
    first step): u = dth drives PWM1.1 with its sign on P2.6."""
    require_tool("arm-none-eabi-gcc")
    pytest.importorskip("unicorn")
    c = Controller("fwr", 0.015)
    th = c.input("th", range=(-math.pi, math.pi), unit="rad")
    dth = c.input("dth", range=(-20.0, 20.0), unit="rad/s")
    ph = c.input("ph", range=(-math.pi, math.pi), unit="rad")
    c.output("u", c.signal("u", dth), unit="V")
    c.output("v", c.signal("v", ph - th), unit="V")
    tb = tbuild.build_target(c.lower(), numeric, tmp_path, full_scale=FULL_SCALE)
    counts = [(256, 0), (264, 0), (250, 0), (250, 0), (4090, 0)]
    run = run_firmware(tb, counts, ticks=len(counts))
    for k in range(len(counts)):
        rate = 0.0 if k == 0 else (_angle(counts[k][0]) - _angle(counts[k - 1][0])) / 0.015
        assert abs(run.match[k][1] - _duty(rate, 4.0)) <= 1, (k, rate, run.match[k])
        assert bool(run.port2[k] & (1 << 6)) == (rate < 0), (k, rate)
    assert run.match[1][1] > 500 and run.match[4][1] == PERIOD  # -262 counts: saturated


def test_overruns_and_missed_ticks_are_counted(build) -> None:
    """Two ticks arrive while step 2 runs: the step overran (counted once) and one tick had no
    step of its own (counted as missed)."""
    run = run_firmware(build, COUNTS, ticks=4, extra_ticks_in_step=lambda k: 2 if k == 2 else 0)
    assert run.counters["overruns"] == 1 and run.counters["missed_ticks"] == 1


@pytest.mark.parametrize("action", ["zero", "hold"])
@pytest.mark.parametrize("numeric", ["q16.16", "float32"])
def test_fault_maps_to_the_safe_action(numeric: str, action: str, tmp_path: Path) -> None:
    """v = 1 / th: th = 0 at step 2 gives a non-finite (float) or saturated (fixed) value; the
    step flags it, the update is replaced by the safe action and counted."""
    require_tool("arm-none-eabi-gcc")
    pytest.importorskip("unicorn")
    tb = tbuild.build_target(_plan(divide=True), numeric, tmp_path, full_scale=FULL_SCALE,
                             fault_action=action)
    counts = [(256, 0), (512, 0), (0, 0), (128, 0)]
    run = run_firmware(tb, counts, ticks=len(counts))
    assert run.counters["nonfinite"] == 1 and run.counters["safe_actions"] == 1
    before, fault, after = run.match[1], run.match[2], run.match[3]
    if action == "zero":
        assert fault[1] == 0 and fault[2] == 0
    else:
        assert fault == before
    assert abs(after[1] - _duty(2.0 * _angle(128), 4.0)) <= 1  # back to normal


def test_emulation_reports_progress_every_5_percent(build) -> None:
    """Progress is the fraction of steps done, after every max(1, steps // 20) steps and after
    the last one: 45 steps -> 2/45, 4/45, ..., 44/45, then 1."""
    seen: list[float] = []
    emulate(build, [(0, 0)] * 45, profile=False, progress=seen.append)
    assert seen == [2 * k / 45 for k in range(1, 23)] + [1.0]
    seen.clear()
    emulate(build, [(0, 0)] * 7, profile=False, progress=seen.append)
    assert seen == [k / 7 for k in range(1, 8)]


#: registers of UM10360 (system control ch. 3-4, pin connect 8, GPIO 9, PWM1 24) and the
#: Cortex-M3 SysTick
SC, PINSEL4 = 0x400FC000, 0x4002C010
FLASHCFG, PLL0CON, PLL0CFG, PLL0FEED = SC, SC + 0x080, SC + 0x084, SC + 0x08C
CCLKCFG, CLKSRCSEL, SCS, PCLKSEL0, PCONP = SC + 0x104, SC + 0x10C, SC + 0x1A0, SC + 0x1A8, SC + 0x0C4
FIO0DIR, FIO0SET, FIO0CLR, FIO2DIR = 0x2009C000, 0x2009C018, 0x2009C01C, 0x2009C040
PWM_TCR, PWM_PR, PWM_MCR, PWM_MR0, PWM_PCR = 0x40018004, 0x4001800C, 0x40018014, 0x40018018, 0x4001804C
SYST_CSR, SYST_RVR = 0xE000E010, 0xE000E014
CRYSTAL, SAMPLE_TIME = 12e6, 0.015


def test_init_configures_clocks_pins_pwm_and_systick(build) -> None:
    """What the skeleton writes before its first tick, against the manual: PLL0 from the 12 MHz
    crystal at FCCO = 2 M f / N within 275-550 MHz, CCLK = FCCO / 3 = 100 MHz with 5 clocks
    per flash access; PLL0CON enable then connect, each followed by the feed sequence; PCLK =
    CCLK / 4 for PWM1 and every other PCLKSEL0 peripheral, 10 kHz PWM (MR0 + 1 = 2500 counts)
    reset on MR0, single-edge PWM1.1 and PWM1.2 on P2.0 and P2.1, counter and PWM mode on;
    the encoder CSn and CLK pins outputs idling high, DO0 and DO1 inputs; the direction pins
    outputs; SysTick every T from the core clock with its interrupt."""
    w = run_firmware(build, COUNTS[:1], ticks=1).init_writes
    last = dict(w)
    order = [a for a, _ in w]
    assert last[SCS] & (1 << 5) and last[CLKSRCSEL] == 1
    m, n = (last[PLL0CFG] & 0x7FFF) + 1, ((last[PLL0CFG] >> 16) & 0xFF) + 1
    fcco = 2 * m * CRYSTAL / n
    assert 275e6 <= fcco <= 550e6
    cclk = fcco / (last[CCLKCFG] + 1)
    assert cclk == 100e6 and (last[FLASHCFG] >> 12) + 1 == 5
    con = [i for i, a in enumerate(order) if a == PLL0CON]
    assert [w[i][1] for i in con] == [1, 3]
    for i in [order.index(PLL0CFG), *con]:
        assert w[i + 1:i + 3] == [(PLL0FEED, 0xAA), (PLL0FEED, 0x55)], i
    assert order.index(PLL0CFG) < con[0] < order.index(CCLKCFG) < con[1]  # divide, then connect
    assert last[PCLKSEL0] == 0  # every PCLKSEL0 peripheral (PCLK_PWM1 too) at CCLK / 4
    pclk = cclk / 4
    assert last[FIO0DIR] & 0x3C0 == 0xC0
    assert w[order.index(FIO0SET)][1] & 0xC0 == 0xC0 and order.index(FIO0SET) < order.index(FIO0CLR)
    assert last[FIO2DIR] & 0xC0 == 0xC0  # the direction pins P2.6, P2.7
    assert last[PCONP] & (1 << 6) and last[PINSEL4] & 0xF == 0b0101
    assert last[PWM_PR] == 0 and pclk / (last[PWM_MR0] + 1) == 10e3 == pclk / PERIOD
    assert last[PWM_MR[1]] == 0 and last[PWM_MR[2]] == 0 and last[PWM_LER] & 0b111 == 0b111
    assert last[PWM_MCR] == 1 << 1 and last[PWM_PCR] == (1 << 9) | (1 << 10)
    assert last[PWM_TCR] == 0b1001
    assert last[SYST_CSR] == 0b111 and last[SYST_RVR] + 1 == round(SAMPLE_TIME * cclk)


def test_ssi_edges_at_most_1_mhz(build) -> None:
    """The AS5045 clock may run at 1 MHz at most: every edge of a frame (CSn fall, CLK fall,
    CLK rise) at least 500 ns after the one before, 50 cycles at 100 MHz (each instruction
    takes at least one)."""
    run = run_firmware(build, COUNTS, ticks=2)
    assert run.ssi_min_edge_gap >= 50, run.ssi_min_edge_gap


def test_crp_word_reserved_and_strict_build(build) -> None:
    """The firmware image has 0xFFFFFFFF (no code read protection) at 0x2FC; the emulator
    harness image (never flashed) does not spend flash on it."""
    image = arm.binary(build.skeleton_elf)
    assert image[0x2FC:0x300] == b"\xff\xff\xff\xff"
    assert "0x2FC" not in (build.out_dir / "lpc1768.ld").read_text()
    assert "0x2FC" in (build.out_dir / "lpc1768_fw.ld").read_text()
    src = (build.out_dir / "main_lpc1768.c").read_text()
    assert src.count("LPC_PWM1_LER = PWM_LATCH;") == 1
    assert "#define PWM_LATCH ((1u << 1) | (1u << 2))" in src


def test_skeleton_options_are_checked(tmp_path: Path) -> None:
    plan = _plan()
    with pytest.raises(DescriptionError, match="fault_action"):
        tbuild.render_skeleton(plan, "q16.16", fault_action="coast")
    with pytest.raises(DescriptionError, match=r"full_scale\[w\]"):
        tbuild.render_skeleton(plan, "q16.16", full_scale={"w": 1.0})
    with pytest.raises(DescriptionError, match=r"full_scale\[u\]"):
        tbuild.render_skeleton(plan, "q16.16", full_scale={"u": -1.0})
    with pytest.raises(DescriptionError, match="pwm"):
        tbuild.render_skeleton(plan, "q16.16", pwm=["u", "u"])
