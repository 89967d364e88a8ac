"""Every emulated run of a target image is bounded (smfc_fmi/target/emulate.run_bounded): a
hung image (its step function replaced by ``b .``) or a budget too small for the work stops
with a SimulationError naming the budget, the pc, the function and how far the run got,
instead of running until the caller's timeout. The harness run, the function profile, PIL and
the firmware skeleton each have their budget."""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import pytest
from conftest import require_tool

from smfc_fmi.build import arm
from smfc_fmi.build.cffi_build import build_controller
from smfc_fmi.describe import Controller
from smfc_fmi.errors import SimulationError
from smfc_fmi.target import build as tbuild
from smfc_fmi.target.emulate import (
    INIT_INSTRUCTIONS,
    STEP_INSTRUCTIONS,
    emulate,
    function_at,
    instruction_budget,
)
from smfc_fmi.target.peripherals import run_firmware
from smfc_fmi.target.pil import PilSession
from smfc_fmi.target.profile import profile

pytestmark = pytest.mark.c

#: Thumb ``b .``: a branch to itself
HANG = bytes.fromhex("fee7")
ROWS = [[0.5, -0.25], [1.0, 0.0], [-2.0, 3.0]]
COUNTS = [(256, 3584), (100, 200)]


@pytest.fixture(scope="module")
def tb(tmp_path_factory: pytest.TempPathFactory) -> tbuild.TargetBuild:
    require_tool("arm-none-eabi-gcc")
    pytest.importorskip("unicorn")
    c = Controller("hang", 0.01)
    th = c.input("th", range=(-math.pi, math.pi), unit="rad")
    ph = c.input("ph", range=(-math.pi, math.pi), unit="rad")
    c.output("u", c.signal("u", 2.0 * th - ph), unit="V")
    return tbuild.build_target(c.lower(), "q16.16", tmp_path_factory.mktemp("hang"))


def _raw(tb: tbuild.TargetBuild) -> list[list[int]]:
    return [[round(v * 2 ** 13) for v in r] for r in ROWS]  # raw Q values (any format)


def _hung(image: bytes, at: int) -> bytes:
    return image[:at] + HANG + image[at + len(HANG):]


def _patch_elf(monkeypatch: pytest.MonkeyPatch, elf: Path, function: str) -> int:
    """arm.binary of ``elf`` gives the image with ``function`` hung; its address."""
    at = arm.symbols(elf)[function]
    real = arm.binary

    def binary(path: Path, cc: str | None = None) -> bytes:
        image = real(path, cc)
        return _hung(image, at) if Path(path) == elf else image

    monkeypatch.setattr(arm, "binary", binary)
    return at


def test_the_budget_is_the_start_up_and_every_step() -> None:
    assert INIT_INSTRUCTIONS == STEP_INSTRUCTIONS == 5_000_000
    assert instruction_budget(0) == 5_000_000
    assert instruction_budget(3) == 20_000_000
    assert instruction_budget(2, per_step=7) == 5_000_014


def test_function_at_names_the_enclosing_symbol() -> None:
    syms = {"a": 0x100, "b": 0x181, "data": 0x10000000}
    assert function_at(syms, 0x100) == "a" and function_at(syms, 0x17F) == "a"
    assert function_at(syms, 0x180) == "b" and function_at(syms, 0x9000) == "b"
    assert function_at(syms, 0xFF) == "?"


def test_a_hung_step_stops_the_harness_run(tb: tbuild.TargetBuild) -> None:
    step = tb.syms["hang_step"]
    bad = dataclasses.replace(tb, image=_hung(tb.image, step))
    with pytest.raises(SimulationError) as exc:
        emulate(bad, _raw(tb), profile=False)
    assert str(exc.value) == (f"bench_hang.elf hung: its budget of 20000000 instructions ran "
                              f"out at pc=0x{step:08x} (hang_step) after 0 of 3 steps")
    ok = emulate(tb, _raw(tb))  # the same image, not hung, in its default budget
    assert len(ok.outputs) == 3 and max(ok.instructions) < 2_000


def test_a_budget_too_small_for_the_work(tb: tbuild.TargetBuild) -> None:
    with pytest.raises(SimulationError,
                       match=r"^bench_hang\.elf hung: its budget of 20 instructions ran out "
                             r"at pc=0x[0-9a-f]{8} \(\w+\) after 0 of 3 steps$"):
        emulate(tb, _raw(tb), max_instructions=20)


def test_the_budget_is_at_most_that_many_instructions(tb: tbuild.TargetBuild) -> None:
    """The smallest budget that completes a run: one instruction fewer stops it (the last
    instructions after the third step's counter: 3 of 3 steps, not at smfc_bench_done)."""
    def ok(budget: int) -> bool:
        try:
            emulate(tb, _raw(tb), profile=False, max_instructions=budget)
        except SimulationError as exc:
            assert "hung" in str(exc)
            return False
        return True

    lo, hi = 20, 200_000
    assert not ok(lo) and ok(hi)
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if ok(mid) else (mid, hi)
    with pytest.raises(SimulationError, match=r"after 3 of 3 steps$"):
        emulate(tb, _raw(tb), profile=False, max_instructions=lo)
    ok_run = emulate(tb, _raw(tb), max_instructions=hi)
    assert hi > sum(ok_run.instructions)


def test_a_hung_step_stops_the_function_profile(tb: tbuild.TargetBuild) -> None:
    step = tb.syms["hang_step"]
    bad = dataclasses.replace(tb, image=_hung(tb.image, step))
    with pytest.raises(SimulationError) as exc:
        profile(bad, _raw(tb), max_instructions=50_000)
    assert str(exc.value) == (f"bench_hang.elf hung: its budget of 50000 instructions ran "
                              f"out at pc=0x{step:08x} (hang_step) after 0 of 3 steps")


def test_a_hung_pil_step_is_reported_with_its_step(tb: tbuild.TargetBuild,
                                                   monkeypatch: pytest.MonkeyPatch) -> None:
    good = PilSession(tb)  # the default budgets are enough
    assert good.step_instructions == 5_000_000
    y, _, cycles = good.step(_raw(tb)[0])
    assert len(y) == 1 and 0 < cycles < 2_000
    assert tb.pil_elf is not None
    step = _patch_elf(monkeypatch, tb.pil_elf, "hang_step")
    session = PilSession(tb, step_instructions=30_000)  # the start-up does not call the step
    with pytest.raises(SimulationError) as exc:
        session.step(_raw(tb)[0])
    assert str(exc.value) == (f"PIL image of hang hung: its budget of 30000 instructions ran "
                              f"out at pc=0x{step:08x} (hang_step) in step 1")


def test_a_pil_start_up_over_its_budget(tb: tbuild.TargetBuild,
                                        monkeypatch: pytest.MonkeyPatch) -> None:
    assert tb.pil_elf is not None
    init = "hang_init"  # the controller's init, called by the PIL harness's start-up
    at = _patch_elf(monkeypatch, tb.pil_elf, init)
    with pytest.raises(SimulationError) as exc:
        PilSession(tb, init_instructions=30_000)
    assert str(exc.value) == (f"PIL image of hang hung: its budget of 30000 instructions "
                              f"ran out at pc=0x{at:08x} ({init}) in the start-up")


def test_a_hung_firmware_step_stops_the_skeleton(tb: tbuild.TargetBuild,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    ok = run_firmware(tb, COUNTS, ticks=2)
    assert len(ok.match) == 2 and ok.counters["steps"] >= 1
    step = _patch_elf(monkeypatch, tb.skeleton_elf, "hang_step")
    with pytest.raises(SimulationError) as exc:
        run_firmware(tb, COUNTS, ticks=2, tick_instructions=40_000)
    msg = str(exc.value)
    assert re.fullmatch(r"main_lpc1768\.elf hung: its budget of 40000 instructions ran out at "
                        rf"pc=0x{step:08x} \(hang_step\) after [01] of 2 ticks", msg), msg


def test_the_function_profile_in_its_budget(tb: tbuild.TargetBuild) -> None:
    """Within the default budget the profile adds up to the emulator's cycles, every cycle
    charged to a named function of the image."""
    own, charged, cycles = profile(tb, _raw(tb))
    assert cycles == emulate(tb, _raw(tb)).cycles and len(cycles) == 3
    assert sum(own.values()) == sum(charged.values()) == sum(cycles)
    assert own["hang_step"] > 0 and charged["hang_step"] >= own["hang_step"]
    assert "?" not in own and "?" not in charged
    assert not any(f.startswith("__") for f, c in charged.items() if c)


def test_an_image_that_ends_before_its_steps(tb: tbuild.TargetBuild) -> None:
    """Reset straight into smfc_bench_done: the run ends in its budget, with no step done."""
    done = tb.syms["smfc_bench_done"]
    early = tb.image[:4] + (done | 1).to_bytes(4, "little") + tb.image[8:]
    with pytest.raises(SimulationError, match=r"^bench_hang\.elf: 0 of 3 steps ran$"):
        emulate(dataclasses.replace(tb, image=early), _raw(tb))


def test_a_long_run_keeps_its_regions_apart(tb: tbuild.TargetBuild) -> None:
    """40 distinct steps: the inputs, outputs and flags of the test window do not overlap and
    fit in it, every step equals the host build's on the same raw inputs."""
    rows = [[(k * 997) % 4001 - 2000, 3 * k - 60] for k in range(40)]
    em = emulate(tb, rows, profile=False)
    host = build_controller(tb.plan, "q16.16")
    host.reset()
    expected = [host.step_raw(r) for r in rows]
    assert em.outputs == [y for y, _ in expected] and em.flags == [f for _, f in expected]
    assert len(set(em.outputs)) == 40
