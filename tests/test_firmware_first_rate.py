"""The skeleton firmware's rate input at its first step (templates/lpc1768/main_lpc1768.c.j2):
with no previous encoder sample the backward difference is exactly zero, not one LSB of it.
The sign of an output u = -dth shows it on the emulated board: -0 (or 0) leaves the direction
pin P2.6 low, a single positive LSB of dth would make u negative and raise it, while its duty
(1 LSB of a 4 V full scale) would still be 0 counts."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from conftest import require_tool
from test_firmware import FULL_SCALE, _angle

from smfc_fmi.describe import Controller
from smfc_fmi.target import build as tbuild
from smfc_fmi.target.peripherals import run_firmware

pytestmark = pytest.mark.c

DIR_U = 1 << 6  # the direction pin of PWM1.1 (u), P2.6


@pytest.mark.parametrize("numeric", ["q16.16", "float32"])
def test_first_rate_is_exactly_zero(numeric: str, tmp_path: Path) -> None:
    require_tool("arm-none-eabi-gcc")
    pytest.importorskip("unicorn")
    c = Controller("fwz", 0.015)
    th = c.input("th", range=(-math.pi, math.pi), unit="rad")
    dth = c.input("dth", range=(-20.0, 20.0), unit="rad/s")
    ph = c.input("ph", range=(-math.pi, math.pi), unit="rad")
    c.output("u", c.signal("u", -dth), unit="V")
    c.output("v", c.signal("v", ph - th), unit="V")
    tb = tbuild.build_target(c.lower(), numeric, tmp_path, full_scale=FULL_SCALE)
    # encoder 0 far from zero at the first step (a rate from a zero previous sample would be
    # -1340 rad/s: saturated, negative u), then still, then moving up (u < 0)
    counts = [(2000, 0), (2000, 0), (2010, 0)]
    run = run_firmware(tb, counts, ticks=len(counts))
    assert run.port2[0] & DIR_U == 0 and run.match[0][1] == 0, (run.port2[0], run.match[0])
    assert run.port2[1] & DIR_U == 0 and run.match[1][1] == 0
    rate = (_angle(2010) - _angle(2000)) / 0.015
    assert run.port2[2] & DIR_U and abs(run.match[2][1] - math.floor(rate / 4.0 * 2500)) <= 1
    assert run.counters["steps"] == 3 and run.counters["safe_actions"] == 0
