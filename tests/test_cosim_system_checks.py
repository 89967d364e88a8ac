"""The compiled master's check of a system (c_runtime/cosim/smfc_cosim.c system_ok) at the
edges of the step size and the signal count: h must be finite and > 0 (0, -0, negative, inf,
NaN refused, the smallest positive double taken) and at least one signal slot is needed;
a refused system runs nothing and says why."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_cmaster import _run, _system

from smfc_fmi.build.cosim_build import build_cosim

pytestmark = pytest.mark.c


@pytest.fixture(scope="module")
def mod():
    return build_cosim()


@pytest.mark.parametrize("h", [0.0, -0.0, -0.5, math.inf, -math.inf, math.nan])
def test_step_size_refused(mod, h: float) -> None:
    sys_, _keep = _system(mod, [], [(mod.lib.SMFC_CM_RECORD, 0, 0, 0)])
    sys_.h = h
    n, res, rows = _run(mod, sys_)
    assert n == 0 and res.status == mod.lib.SMFC_CM_INVALID
    assert mod.ffi.string(res.message) == b"invalid system: step size or signal count"
    assert np.all(rows == -1.0)


def test_smallest_step_size_runs(mod) -> None:
    sys_, _keep = _system(mod, [], [(mod.lib.SMFC_CM_RECORD, 0, 0, 0)])
    sys_.h = 5e-324
    n, res, rows = _run(mod, sys_)
    assert n == 1 and res.status == mod.lib.SMFC_CM_OK and rows.tolist() == [[0.0]] * 4


def test_no_signal_slot_refused(mod) -> None:
    sys_, _keep = _system(mod, [], [(mod.lib.SMFC_CM_RECORD, 0, 0, 0)], n_slots=0)
    n, res, _ = _run(mod, sys_)
    assert n == 0 and res.status == mod.lib.SMFC_CM_INVALID
    assert mod.ffi.string(res.message) == b"invalid system: step size or signal count"


@pytest.mark.parametrize("kind", ["SMFC_CM_GET", "SMFC_CM_SET", "SMFC_CM_STEP"])
def test_operation_on_a_missing_component_refused(mod, kind: str) -> None:
    """Component 0 is declared but its FMU pointer is NULL: refused before any call."""
    sys_, _keep = _system(mod, [mod.ffi.NULL], [(getattr(mod.lib, kind), 0, 0, 1),
                                                (mod.lib.SMFC_CM_RECORD, 0, 0, 0)])
    n, res, _ = _run(mod, sys_)
    assert n == 0 and res.status == mod.lib.SMFC_CM_INVALID
    assert mod.ffi.string(res.message) == b"invalid system: operation 0"
