"""The target cost report (smfc_fmi/target/report.cost_report) computed by hand from a given
emulation: worst and mean cycles and instructions, the pessimistic figure (flash wait states
on every taken branch and flash read), every CPU share, ``fits`` at its boundary, the
bit-for-bit comparison with the host (float32 -0.0 is not 0.0, flags count) and the libm calls.
No build: the TargetBuild and the Emulation are given."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from smfc_fmi.build import arm
from smfc_fmi.describe import Controller
from smfc_fmi.target.build import TargetBuild
from smfc_fmi.target.cortex_m3 import FLASH_MISS
from smfc_fmi.target.emulate import Emulation
from smfc_fmi.target.report import cost_report, mismatched_steps

pytestmark = pytest.mark.unit


def _plan(sample_time: float = 1e-3):
    c = Controller("rep", sample_time)
    x = c.input("x", range=(-1, 1))
    c.output("u", c.signal("u", 2.0 * x))
    return c.lower()


def _tb(tmp_path: Path, numeric: str = "float32", sample_time: float = 1e-3) -> TargetBuild:
    size = arm.ImageSize(4000, 300, {".text": 3900, ".data": 100})
    return TargetBuild(_plan(sample_time), numeric, tmp_path, tmp_path / "bench_rep.elf", b"",
                       {}, {}, size, tmp_path / "main_lpc1768.elf",
                       arm.ImageSize(6000, 400, {}), {"sinf", "__aeabi_fadd", "sqrt"})


def _em(cycles: list[int], taken: list[int], reads: list[int]) -> Emulation:
    n = len(cycles)
    return Emulation([(0.5,)] * n, [0] * n, [c // 2 for c in cycles], cycles, taken, 512, reads)


def test_the_numbers_of_a_report(tmp_path: Path) -> None:
    em = _em([1000, 3000, 2000], [10, 20, 100], [5, 0, 200])
    rep = cost_report(_tb(tmp_path), em, [(0.5,)] * 3, [0] * 3, "given", period=2e-3)
    # pessimistic per step: 1000 + 4 x 15, 3000 + 4 x 20, 2000 + 4 x 300 = 1060, 3080, 3200
    assert FLASH_MISS == 4
    assert rep["cycles_per_step_pessimistic"] == 3200
    assert rep["cycles_per_step"] == 3000 and rep["worst_step"] == 1
    assert rep["cycles_per_step_mean"] == 2000.0
    assert rep["instructions_per_step"] == 1500 and rep["instructions_per_step_mean"] == 1000.0
    assert rep["flash_reads_per_step"] == 200
    assert rep["cpu_share"] == 3000 / 1e5 and rep["cpu_share_pessimistic"] == 3200 / 1e5
    assert rep["cpu_share_at_15ms"] == 3000 / 1.5e6
    assert rep["cpu_share_pessimistic_at_15ms"] == 3200 / 1.5e6
    assert rep["asked_period_s"] == 2e-3 and rep["cpu_share_at_period"] == 3000 / 2e5
    assert rep["cpu_share_pessimistic_at_period"] == 3200 / 2e5
    assert (rep["flash_bytes"], rep["ram_bytes"], rep["stack_bytes"]) == (4000, 300, 512)
    assert (rep["skeleton_flash_bytes"], rep["skeleton_ram_bytes"]) == (6000, 400)
    assert rep["libm_calls"] == ["sinf", "sqrt"]
    assert rep["steps"] == 3 and rep["profiled_steps"] == 3 and rep["sequence"] == "given"
    assert rep["bit_exact"] and rep["mismatched_steps"] == 0 and rep["first_mismatch"] is None
    assert rep["period_s"] == 1e-3 and rep["clock_hz"] == 100e6 and rep["fits"]
    assert json.loads((tmp_path / "target.json").read_text()) == json.loads(json.dumps(rep))


def test_without_flash_reads_or_period(tmp_path: Path) -> None:
    em = _em([700, 900], [3, 1], [])  # 700 + 4 x 3, 900 + 4 x 1
    rep = cost_report(_tb(tmp_path), em, [(0.5,)] * 2, [0] * 2, "given")
    assert rep["cycles_per_step_pessimistic"] == 904 and rep["flash_reads_per_step"] == 0
    assert rep["worst_step"] == 1 and "cpu_share_at_period" not in rep


def test_no_profiled_step(tmp_path: Path) -> None:
    em = Emulation([(0.5,)], [0], [], [], [], 100, [])
    rep = cost_report(_tb(tmp_path), em, [(0.5,)], [0], "given")
    assert (rep["cycles_per_step"], rep["cycles_per_step_pessimistic"], rep["worst_step"]) == (0, 0, 0)
    assert rep["cycles_per_step_mean"] == 0.0 and rep["instructions_per_step_mean"] == 0.0
    assert rep["instructions_per_step"] == 0 and rep["profiled_steps"] == 0 and rep["fits"]


@pytest.mark.parametrize(("pessimistic", "max_share", "fits"),
                         [(50_000, 0.5, True), (50_001, 0.5, False), (100_000, 1.0, True),
                          (20_000, 0.2, True), (20_001, 0.2, False)])
def test_fits_at_its_boundary(tmp_path: Path, pessimistic: int, max_share: float,
                              fits: bool) -> None:
    em = _em([pessimistic], [0], [0])
    rep = cost_report(_tb(tmp_path), em, [(0.5,)], [0], "given", max_share=max_share)
    assert rep["fits"] is fits and rep["max_share"] == max_share


def test_the_default_share_a_step_may_take_is_half(tmp_path: Path) -> None:
    assert cost_report(_tb(tmp_path), _em([50_000], [0], [0]), [(0.5,)], [0], "g")["fits"]
    assert not cost_report(_tb(tmp_path), _em([50_001], [0], [0]), [(0.5,)], [0], "g")["fits"]


def test_bit_for_bit_against_the_host() -> None:
    em = Emulation([(0.0,), (1.5,), (2.0,), (-0.0,)], [0, 0, 4, 0], [], [], [], 0, [])
    host = [(0.0,), (1.5,), (2.0,), (0.0,)]
    assert mismatched_steps("float32", host, [0, 0, 0, 0], em) == [2, 3]
    assert mismatched_steps("float32", host, [0, 0, 4, 0], em) == [3]
    q = Emulation([(1,), (-2,)], [0, 1], [], [], [], 0, [])
    assert mismatched_steps("q16.16", [(1,), (-2,)], [0, 1], q) == []
    assert mismatched_steps("q16.16", [(1,), (-3,)], [0, 1], q) == [1]


def test_mismatches_in_the_report(tmp_path: Path) -> None:
    em = Emulation([(0.5,), (0.25,), (0.5,)], [0, 0, 0], [1] * 3, [10] * 3, [0] * 3, 64, [])
    rep = cost_report(_tb(tmp_path), em, [(0.5,), (0.5,), (0.5,)], [0, 0, 1], "given")
    assert not rep["bit_exact"] and rep["mismatched_steps"] == 2 and rep["first_mismatch"] == 1
