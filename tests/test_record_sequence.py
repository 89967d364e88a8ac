"""The recorded sequence a target build is replayed on (smfc_fmi/sim/record): without a run,
``steps`` steps (default 1000) of the host build at the start inputs, raw values in and out
as the C sees them; the raw-output scales are 2^-frac in fixed point, 1 for floats."""

from __future__ import annotations

import pytest

from smfc_fmi.backends.fixed import formats
from smfc_fmi.build.cffi_build import build_controller
from smfc_fmi.describe import Controller
from smfc_fmi.sim.record import output_scales, record

pytestmark = pytest.mark.c


def _plan():
    c = Controller("recd", 1e-3)
    x = c.input("x", 1.25, range=(-4, 4))
    y = c.input("y", -0.5, range=(-4, 4))
    s = c.state("s", 0.0, (-100, 100))
    c.update(s, s + x, method="assign")  # the output moves every step: recorded in order
    c.output("u", c.signal("u", 3.0 * x - y + s))
    c.output("v", c.signal("v", x * y))
    return c.lower()


PLAN = _plan()


def test_output_scales() -> None:
    assert output_scales(PLAN, False) == [1.0, 1.0]
    fr = formats(PLAN)["outputs"]
    assert output_scales(PLAN, True) == [2.0 ** -fr["u"]["frac"], 2.0 ** -fr["v"]["frac"]]
    assert all(s < 1.0 for s in output_scales(PLAN, True))


@pytest.mark.parametrize("numeric", ["q16.16", "float32"])
def test_steps_at_the_start_inputs(numeric: str) -> None:
    rec = record(PLAN, numeric, steps=4)
    assert rec.source == "4 steps at the start inputs"
    host = build_controller(PLAN, numeric)
    host.reset()
    raw = host.raw_inputs([1.25, -0.5])
    assert rec.inputs == [raw] * 4
    expected = [host.step_raw(raw) for _ in range(4)]
    assert rec.outputs == [y for y, _ in expected] and rec.flags == [f for _, f in expected]
    assert len(set(rec.outputs)) == 4  # the state advanced: four different steps
    scale = output_scales(PLAN, host.fixed)
    # s grows by x = 1.25 every step, u = 3 x - y + s with it
    u = [v[0] * scale[0] for v in rec.outputs]
    assert [b - a for a, b in zip(u, u[1:])] == pytest.approx([1.25] * 3, abs=1e-4)


def test_a_thousand_steps_by_default() -> None:
    rec = record(PLAN, "float32")
    assert rec.source == "1000 steps at the start inputs"
    assert len(rec.inputs) == len(rec.outputs) == len(rec.flags) == 1000
