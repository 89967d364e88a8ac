"""The integration skeleton's constants (smfc_fmi/target/build._skeleton_context, rendered
without a compiler): PWM1 period PCLK 25 MHz / 10 kHz = 2500 counts, the SysTick reload of
the sample time at 100 MHz, and the Q16.16 encoder scale: one AS5045 count (of 4096 a turn)
is 2 pi / 4096 rad, to the rounding of the scale (counts x scale >> 20)."""

from __future__ import annotations

import math
import re

import pytest

from smfc_fmi.backends.fixed import formats
from smfc_fmi.describe import Controller
from smfc_fmi.target.build import ENC_COUNTS, PCLK_HZ, PWM_HZ, render_skeleton

pytestmark = pytest.mark.unit


def _plan():
    c = Controller("skc", 0.002)
    th = c.input("th", range=(-math.pi, math.pi), unit="rad")
    ph = c.input("ph", range=(-math.pi, math.pi), unit="rad")
    c.output("u", c.signal("u", 2.0 * th - ph), unit="V")
    return c.lower()


def test_pwm_period_and_systick_reload() -> None:
    assert (ENC_COUNTS, PCLK_HZ, PWM_HZ) == (4096, 25_000_000, 10_000)
    text = render_skeleton(_plan(), "float32")
    assert "#define PWM_PERIOD 2500u" in text
    assert "LPC_SYST_RVR = 199999u;" in text  # 100 MHz x 2 ms - 1


def test_encoder_scale_is_one_count_in_radians() -> None:
    plan = _plan()
    text = render_skeleton(plan, "q16.16")
    frac = formats(plan)["inputs"]["th"]["frac"]
    scale = int(re.search(r"centred\(pos\[0\]\) \* (\d+), 20u\)", text).group(1))
    # a quarter turn (1024 counts) is pi / 2 within one LSB of the input's format
    assert abs((1024 * scale) / 2 ** 20 - math.pi / 2 * 2 ** frac) <= 1.0
    assert abs(scale / 2 ** 20 - 2 * math.pi / 4096 * 2 ** frac) <= 2 ** -20
