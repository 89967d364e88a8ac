"""Golden behaviour: the current code reproduces tests/golden/digests.json.

Every SIL trace (example x run x numeric) must be bit-identical to the recorded one, and every
``smfc target`` report must be equal or better (flash, RAM, stack, cycles <= recorded, still
bit-exact). What is digested, and how to re-record after an intended change, is documented in
tests/golden/record.py. A recorded run or numeric that disappears fails, it is never skipped.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest
from conftest import require_tool, require_unicorn

from smfc_fmi.errors import DescriptionError

_RECORDER = Path(__file__).resolve().parent / "golden" / "record.py"


def _load_recorder():
    name = "smfc_golden_record"
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, _RECORDER)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        spec.loader.exec_module(mod)
    return sys.modules[name]


rec = _load_recorder()
GOLDEN = rec.load()
SIL_KEYS = sorted(GOLDEN["sil"])
TARGET_KEYS = sorted(GOLDEN["target"])
RERECORD = "if the change is intended, re-record with `python tests/golden/record.py`"


def _run_plan_or_fail(key: str):
    """(example, run, numeric, run object, plan) of a recorded key; fails if any part is gone."""
    from smfc_fmi.sim.run import unsupported

    example, run_name, numeric = rec.split_key(key)
    if not (rec.ROOT / "examples" / example).is_file():
        pytest.fail(f"{key}: example examples/{example} is gone")
    try:
        run, plan = rec.run_and_plan(example, run_name)
    except DescriptionError as exc:
        pytest.fail(f"{key}: run {run_name!r} is gone from examples/{example}: {exc}")
    why = unsupported(plan, numeric)
    if why is not None:
        pytest.fail(f"{key}: numeric {numeric} is no longer supported for run {run_name}: {why}")
    return example, run_name, numeric, run, plan


def test_package_is_imported_from_this_tree() -> None:
    rec.check_tree()


def test_recording_is_complete() -> None:
    assert GOLDEN["format"] == rec.FORMAT
    assert len(SIL_KEYS) >= 12 and len(TARGET_KEYS) >= 8, (SIL_KEYS, TARGET_KEYS)
    assert set(TARGET_KEYS) <= set(SIL_KEYS)


def test_no_recorded_case_disappeared() -> None:
    """Every recorded example/run/numeric still exists and is still supported (SIL and target)."""
    ok, skipped = rec.cases()
    gone = {k: skipped.get(k, "run or example gone") for k in SIL_KEYS if k not in ok}
    targets = rec.target_cases()
    gone.update({f"target {k}": "no longer a target case" for k in TARGET_KEYS if k not in targets})
    assert not gone, f"recorded cases disappeared: {gone}"


def test_no_unrecorded_case() -> None:
    """A new run or newly supported numeric is not covered by the recording: record it."""
    ok, skipped = rec.cases()
    new = sorted(set(ok) - set(SIL_KEYS)) + [f"target {k}" for k in sorted(set(rec.target_cases())
                                                                        - set(TARGET_KEYS))]
    assert not new, f"cases without a golden recording: {new}; {RERECORD}"
    assert skipped == GOLDEN["sil_unsupported"]


@pytest.mark.parametrize("key", SIL_KEYS)
def test_sil_trace_is_bit_identical(key: str) -> None:
    then = GOLDEN["sil"][key]
    example, run_name, numeric, _run, plan = _run_plan_or_fail(key)
    where = f"example {example}, run {run_name}, numeric {numeric}"
    now = rec.sil_entry(example, run_name, numeric)
    for field in ("steps", "outputs", "trajectory_columns"):
        assert now[field] == then[field], (f"{where}: trace layout changed: {field} = {now[field]!r}, "
                                           f"recorded {then[field]!r}; {RERECORD}")
    differ = [f for f in ("outputs_sha256", "flags_sha256", "trajectory_sha256", "sha256")
              if now[f] != then[f]]
    hints = []
    if now["plan_digest"] != then["plan_digest"]:
        hints.append("the plan itself changed")
    if now["host_cc"] != then["host_cc"]:
        hints.append(f"host compiler {now['host_cc']!r}, recorded with {then['host_cc']!r}")
    assert not differ, (f"{where}: SIL trace is not bit-identical ({', '.join(differ)} differ); "
                        f"lockstep now {now['lockstep']}, recorded {then['lockstep']}; "
                        f"flag steps now {now['flag_steps']}, recorded {then['flag_steps']}"
                        + (f"; note: {'; '.join(hints)}" if hints else ""))
    assert now["lockstep"] == then["lockstep"], f"{where}: SIL lockstep report changed"
    assert (now["flag_steps"], now["flags_or"]) == (then["flag_steps"], then["flags_or"]), where


@pytest.mark.parametrize("key", TARGET_KEYS)
def test_target_report_is_not_worse(key: str) -> None:
    from smfc_fmi.target.build import TARGET_NUMERICS

    then = GOLDEN["target"][key]
    example, run_name, numeric, _run, _plan = _run_plan_or_fail(key)
    if numeric not in TARGET_NUMERICS:
        pytest.fail(f"{key}: {numeric} is no longer a target numeric {TARGET_NUMERICS}")
    require_tool("arm-none-eabi-gcc")
    require_unicorn()
    now = rec.target_entry(example, run_name, numeric, then["profile_steps"])
    bad = rec.target_regressions(now, then)
    assert not bad, (f"example {example}, run {run_name}, numeric {numeric}: target report worse "
                     f"than recorded: {'; '.join(bad)}")
