"""The skeleton firmware's fault counters for a fuzzy output (templates/lpc1768/main_lpc1768.c.j2):
u = F(th) has one triangle on [0, 1] rad, so no rule fires for an encoder angle outside it. Each
such step (flag 1) counts once in smfc_fw.no_fire and once in safe_actions (the zero action:
PWM1.1 at 0 duty), never in nonfinite; a run whose every step fires counts 0 of each and drives
u = 3 V (the rule's consequent) at 3 / 4 of the period."""

from __future__ import annotations

import math

import pytest
from conftest import require_tool
from test_firmware import FULL_SCALE, PERIOD, _angle, _duty

import smfc_fmi as sf
from smfc_fmi.describe import Controller
from smfc_fmi.target import build as tbuild
from smfc_fmi.target.peripherals import run_firmware

pytestmark = pytest.mark.c

#: encoder 0 counts: 256 (0.39 rad) and 300 (0.46 rad) fire, 3584 (-pi / 2), 1024 (pi / 2) and
#: 4000 (-0.15 rad) do not
MIXED = [(256, 0), (3584, 0), (1024, 0), (300, 0), (4000, 0)]
NO_FIRE_STEPS = [1, 2, 4]
FIRING = [(256, 0), (300, 0), (200, 0), (400, 0)]


@pytest.fixture(scope="module")
def build(tmp_path_factory: pytest.TempPathFactory):
    require_tool("arm-none-eabi-gcc")
    pytest.importorskip("unicorn")
    fs = sf.FuzzySystem("narrow", [sf.Variable("th", (0.0, 1.0), {"M": sf.Triangle(0.0, 0.5, 1.0)})],
                        [sf.Rule(("M",), 3.0)], no_fire=0.5)
    c = Controller("fwnf", 0.015)
    th = c.input("th", range=(-math.pi, math.pi), unit="rad")
    ph = c.input("ph", range=(-math.pi, math.pi), unit="rad")
    c.output("u", c.signal("u", fs(th)), unit="V")
    c.output("v", c.signal("v", ph - th), unit="V")
    return tbuild.build_target(c.lower(), "q16.16", tmp_path_factory.mktemp("fw_nf"),
                               full_scale=FULL_SCALE)


def test_no_fire_steps_are_counted_exactly(build) -> None:
    run = run_firmware(build, MIXED, ticks=len(MIXED))
    assert run.counters["steps"] == len(MIXED)
    assert run.counters["no_fire"] == len(NO_FIRE_STEPS) == run.counters["safe_actions"]
    assert run.counters["nonfinite"] == 0
    for k in range(len(MIXED)):
        if k in NO_FIRE_STEPS:  # the zero action on both channels
            assert (run.match[k][1], run.match[k][2]) == (0, 0), k
        else:  # u = 3 V of 4 V, v = -th
            assert run.match[k][1] == 3 * PERIOD // 4, k
            assert abs(run.match[k][2] - _duty(_angle(MIXED[k][0]), 2.0)) <= 1, k


def test_firing_steps_count_nothing(build) -> None:
    run = run_firmware(build, FIRING, ticks=len(FIRING))
    assert run.counters["steps"] == len(FIRING)
    assert run.counters["no_fire"] == run.counters["safe_actions"] == run.counters["nonfinite"] == 0
    assert [m[1] for m in run.match] == [3 * PERIOD // 4] * len(FIRING)
