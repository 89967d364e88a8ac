"""The compiled master's check of the recorded and checked signal slots (c_runtime/cosim/
smfc_cosim.c system_ok) at the edge: slot n_slots - 1 is the last one and runs, slot n_slots
(one past the signal table) is refused before any call, with the message naming the bound."""

from __future__ import annotations

import numpy as np
import pytest
from test_cmaster import _run, _system

from smfc_fmi.build.cosim_build import build_cosim

pytestmark = pytest.mark.c

N_SLOTS = 3


@pytest.fixture(scope="module")
def mod():
    return build_cosim()


def _record_system(mod, record: int, check: int | None):
    sys_, keep = _system(mod, [], [(mod.lib.SMFC_CM_RECORD, 0, 0, 0)], n_slots=N_SLOTS,
                         record=(record,))
    if check is not None:
        keep.append(mod.ffi.new("unsigned[]", [check]))
        sys_.n_check, sys_.check = 1, keep[-1]
    return sys_, keep


@pytest.mark.parametrize("record, check", [(N_SLOTS, None), (0, N_SLOTS)])
def test_slot_one_past_the_table_refused(mod, record: int, check: int | None) -> None:
    sys_, _keep = _record_system(mod, record, check)
    n, res, rows = _run(mod, sys_)
    assert n == 0 and res.status == mod.lib.SMFC_CM_INVALID
    assert mod.ffi.string(res.message) == (b"invalid system: one record operation and recorded "
                                           b"or checked slots below 3 are needed")
    assert np.all(rows == -1.0)


def test_last_slot_runs(mod) -> None:
    sys_, _keep = _record_system(mod, N_SLOTS - 1, N_SLOTS - 1)
    n, res, rows = _run(mod, sys_)
    assert res.status == mod.lib.SMFC_CM_OK and n == 1 and rows.shape == (4, 1)
