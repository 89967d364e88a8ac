"""fmi3GetFloat32 of a value the FMU core holds as a double beyond the float range
(c_runtime/fmu/smfc_fmu_core.c get_one): the float32 result is +-inf (a C conversion of an
out-of-range double to float is undefined) and the call returns Error with a logged "not
finite", as for any infinity, also just above FLT_MAX (where the conversion alone would give
FLT_MAX); FLT_MAX itself is returned, OK. A NaN or an infinity in a state is refused on
restore.

The values a Float32 variable holds are floats widened to doubles (Set refuses what is not a
float, start values and bounds are rounded to float32 at build time, the float32 controller's
outputs and states are floats), so the one way a larger double reaches the getter is an FMU
state: fmi3DeserializeFMUState checks that every settable variable of the model data is finite
and within its range, and a parameter declared without bounds (g_hat of the adaptive pendulum
controller: [-inf, inf]) takes any finite double. The test forges a serialized state (valid
checksum) whose g_hat holds the value; the getter returns the stored parameter."""

from __future__ import annotations

import math
import struct

import numpy as np
import pytest
from fmu_raw import Raw3, deserialize, get_state, serialize, set_state
from test_fmu_conformance import DYNAMIC, HEADER, LIFECYCLE, forged

from smfc_fmi.build import fmu as fmub

pytestmark = pytest.mark.c

ERROR = 3
FLT_MAX = float(np.finfo(np.float32).max)
MODEL = HEADER + LIFECYCLE + DYNAMIC  # the model data of a serialized state
G_HAT = 7.375  # set before the state is saved: its double is found in the model data


@pytest.fixture(scope="module")
def f32(pendulum_plans: dict, tmp_path_factory: pytest.TempPathFactory):
    from fmpy import extract

    path = fmub.controller_fmu(pendulum_plans["adaptive_gain"], "float32", 3)
    r = Raw3(path, extract(str(path), str(tmp_path_factory.mktemp("f32"))))
    yield r
    r.free()


def _stepped_state(r: Raw3) -> bytes:
    """A serialized state after one step with g_hat = G_HAT."""
    r.renew()
    assert r.set({"g_hat": G_HAT}) == 0 and r.types["g_hat"] == "Float32"
    assert r.enter() == 0 and r.exit() == 0 and r.step(0.0, 1e-3) == 0
    status, st = get_state(r)
    assert status == 0
    status, blob = serialize(r, st)
    assert status == 0
    return blob


@pytest.mark.parametrize("value,want,status", [
    (1e39, math.inf, ERROR), (-1e39, -math.inf, ERROR), (1.7976931348623157e308, math.inf, ERROR),
    (FLT_MAX * (1 + 2**-40), math.inf, ERROR),
    (math.nan, math.nan, ERROR), (math.inf, math.inf, ERROR), (FLT_MAX, FLT_MAX, 0), (-FLT_MAX, -FLT_MAX, 0)])
def test_get_float32_beyond_the_float_range(f32: Raw3, value: float, want: float,
                                            status: int) -> None:
    blob = _stepped_state(f32)
    model = blob[MODEL:]
    at = [i for i in range(0, len(model) - 7) if model[i:i + 8] == struct.pack("<d", G_HAT)]
    assert len(at) == 1, at  # the parameter as set (the controller's copy is a float)
    f32.renew()
    st_status, st = deserialize(f32, forged(blob, MODEL + at[0], "d", value))
    if not math.isfinite(value):  # what Set would refuse: refused on restore too
        assert st_status == ERROR
        return
    assert st_status == 0 and set_state(f32, st) == 0
    f32.messages.clear()
    got_status, (got,) = f32.get(["g_hat"])
    assert got_status == status
    assert got == want or (math.isnan(got) and math.isnan(want)), got
    if status == ERROR:
        assert any(s == ERROR and f"fmi3GetFloat32: g_hat is not finite ({want:g})" in m
                   for s, _, m in f32.messages), f32.messages
    # the forger is right: the genuine state gives G_HAT back
    st_status, st = deserialize(f32, forged(blob, MODEL + at[0], "d", G_HAT))
    assert st_status == 0 and set_state(f32, st) == 0 and f32.get(["g_hat"]) == (0, [G_HAT])
