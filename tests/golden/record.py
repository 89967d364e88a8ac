"""Golden recording of the code generator's behaviour: SIL trace digests and LPC1768 target costs.

    python tests/golden/record.py            # (re)write tests/golden/digests.json
    python tests/golden/record.py --check    # recompute and compare, write nothing
    python tests/golden/record.py --no-target --out /tmp/d.json
    python tests/golden/record.py --only-new  # record the keys --out lacks, keep the others

``tests/test_golden.py`` imports this module and recomputes every entry with the current code.
Re-record only when a change of behaviour is intended, and say so in the commit.

Cases
-----
Every example ``examples/<EXAMPLES>`` (its ``EXPERIMENT``, loaded with ``smfc_fmi.spec_file.
load_spec`` as ``smfc run`` does), every run of it, and every numeric of
``smfc_fmi.backends.NUMERICS`` (float64, float32, q16.16) that the run's plan supports,
decided as ``smfc run`` decides it: ``smfc_fmi.sim.run.unsupported(plan, numeric) is None``.
Keys are ``"<example stem>/<run name>/<numeric>"``, e.g. ``"it2_pendulum/it2_adaptive/q16.16"``.
An example listed in ``ONLY_RUNS`` is recorded for those runs only.

``sil`` entries: one SIL closed loop per key
-------------------------------------------
The run goes through ``smfc_fmi.sim.run.sil(run, plan, numeric)``, the function ``smfc run``
calls: the cffi build of the plan (``smfc_fmi.sim.sil.sil_controller``, with the float64
reference in lockstep) against the plant FMU, ``run.stop_time / sample_time + 1`` samples
(k = 0 .. n, t = k T; 10001 for the 10 s examples). While it runs, the C controller's stepper
(``SteppedController.impl``) is wrapped by a transparent proxy that records what each call of
``step(inputs) -> (outputs, flags)`` returned (one call per sample). Digested, all with SHA-256:

* ``outputs_sha256``: step-major, for k = 0 .. steps-1, for each output in plan order
  (``plan.names("outputs")``, listed in ``outputs``): the value ``step`` returned as an IEEE-754
  binary64, little-endian (``struct.pack("<d", v)``, 8 bytes). float32 outputs are the exact
  widening to double, q16.16 outputs the host boundary's exact double of the Q value.
* ``flags_sha256``: for k = 0 .. steps-1 the step's flag word (SMFC_FLAG_* bits: 1 = no rule
  fired, 2 = non-finite/saturated output) as an unsigned 32-bit little-endian integer (``"<I"``).
* ``trajectory_sha256``: the closed-loop ``Trajectory`` the SIL returns, step-major: for
  k = 0 .. steps-1, for each column in ``trajectory_columns`` (time, the measured plant outputs
  = the plant state theta/dtheta, the references, the controller outputs), ``"<d"`` bytes.
* ``sha256``: the digest of the three byte streams above concatenated in that order
  (outputs, flags, trajectory).

Next to them, to explain the digests (``test_golden`` checks ``steps``, ``outputs`` and
``trajectory_columns`` before the digests so a layout change is named as such): ``steps``,
``outputs``, ``trajectory_columns``, ``sample_time``, ``stop_time``, ``controller``,
``flag_steps`` (steps with a nonzero flag word), ``flags_or``, ``lockstep`` (the SIL report of
``sil``: max_rel_diff, max_abs_diff_<output>, flag_mismatches, outlier_steps, no_fire_steps,
steps; exact floats, compared exactly too) and, for information only (not compared),
``plan_digest`` and ``host_cc``. The digests depend on the host C compiler and, for float64,
its libm: they were recorded with ``host_cc``; on another toolchain re-record first.

``sil_unsupported``: keys whose numeric the plan cannot be rendered in, with the reason.

``target`` entries: ``smfc target`` per example run and target numeric (q16.16, float32)
---------------------------------------------------------------------------------------------
``smfc_fmi.sim.target.target_report(plan, numeric, out_dir, run=run, profile_steps=
PROFILE_STEPS)`` (as ``benchmarks/bench_target.py`` and ``tests/test_target.py`` call it):
bit-exactness host vs emulated Cortex-M3 over the whole recorded closed loop (``steps``),
instructions and cycles counted on the first ``profiled_steps`` = ``PROFILE_STEPS`` steps.
Recorded: the keys of ``TARGET_FIELDS`` plus ``profile_steps`` and ``arm_cc`` (information).
``test_golden`` requires ``steps``/``profiled_steps`` unchanged, ``bit_exact`` true with no
mismatched step, no new libm call, and every field of ``NOT_WORSE`` <= the recorded value.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import struct
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from functools import cache
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:  # run as a script: import smfc_fmi from this tree, not an install
    sys.path.insert(0, str(ROOT))

DIGESTS = Path(__file__).resolve().parent / "digests.json"
EXAMPLES = ("pendulum_fuzzy_gain.py", "it2_pendulum.py", "mamdani_pendulum.py", "terminal_smc.py",
            "furuta_tune.py", "pendulum_automaton.py", "fel_it2.py", "indirect_adaptive_fuzzy.py",
            "direct_adaptive_fuzzy.py", "least_squares_fuzzy.py", "helicopter_fel.py")
#: examples whose golden entries are only some of their runs (the others are variants of the
#: same blocks; recording all would multiply the 20 s closed loops and their emulated target
#: runs, 20 to 80 s each): example -> run names
ONLY_RUNS = {"indirect_adaptive_fuzzy.py": ("t1",), "direct_adaptive_fuzzy.py": ("t1",)}
#: cycles are counted on the first PROFILE_STEPS steps (tests/test_target.py's count)
PROFILE_STEPS = 1500
TARGET_FIELDS = (
    "controller", "plan", "numeric", "mcu", "flash_bytes", "ram_bytes", "stack_bytes",
    "skeleton_flash_bytes", "skeleton_ram_bytes", "instructions_per_step",
    "instructions_per_step_mean", "cycles_per_step", "cycles_per_step_mean",
    "cycles_per_step_pessimistic", "worst_step", "clock_hz", "period_s", "cpu_share",
    "cpu_share_at_15ms", "steps", "profiled_steps", "sequence", "bit_exact", "mismatched_steps",
    "libm_calls", "sections",
)
#: target numbers a change may lower but never raise
NOT_WORSE = ("flash_bytes", "ram_bytes", "stack_bytes", "cycles_per_step", "cycles_per_step_mean",
             "cycles_per_step_pessimistic")
FORMAT = 1


def check_tree() -> None:
    """Raise unless smfc_fmi (and its templates/runtime) are imported from this tree."""
    import smfc_fmi
    from smfc_fmi.paths import data_root

    pkg = Path(smfc_fmi.__file__).resolve()
    if not pkg.is_relative_to(ROOT) or data_root().resolve() != ROOT:
        raise RuntimeError(f"smfc_fmi is imported from {pkg} (data {data_root()}), not from {ROOT}: "
                           f"run from {ROOT} (python -m pytest / python tests/golden/record.py)")


def key(example: str, run: str, numeric: str) -> str:
    return f"{Path(example).stem}/{run}/{numeric}"


def split_key(k: str) -> tuple[str, str, str]:
    example, run, numeric = k.split("/")
    return f"{example}.py", run, numeric


@cache
def experiment(example: str):
    """The EXPERIMENT of ``examples/<example>``, loaded as ``smfc run`` loads a SPEC."""
    from smfc_fmi.spec_file import load_spec

    exp = load_spec(ROOT / "examples" / example).experiment
    if exp is None:
        raise RuntimeError(f"examples/{example} defines no EXPERIMENT")
    return exp


def run_and_plan(example: str, run_name: str):
    """(run, plan) of run ``run_name`` of ``example``; DescriptionError if the run is gone."""
    run = experiment(example).run(run_name)
    return run, run.controller.lower()


def cases() -> tuple[dict[str, tuple[str, str, str]], dict[str, str]]:
    """Supported keys -> (example, run, numeric), and unsupported keys -> reason."""
    from smfc_fmi.backends import NUMERICS as ALL_NUMERICS
    from smfc_fmi.sim.run import unsupported

    ok: dict[str, tuple[str, str, str]] = {}
    skipped: dict[str, str] = {}
    for example in EXAMPLES:
        for run in experiment(example).runs:
            if run.name not in ONLY_RUNS.get(example, (run.name,)):
                continue
            plan = run.controller.lower()
            for numeric in ALL_NUMERICS:
                why = unsupported(plan, numeric)
                if why is None:
                    ok[key(example, run.name, numeric)] = (example, run.name, numeric)
                else:
                    skipped[key(example, run.name, numeric)] = why
    return ok, skipped


def target_cases() -> dict[str, tuple[str, str, str]]:
    from smfc_fmi.target.build import TARGET_NUMERICS

    ok, _ = cases()
    return {k: c for k, c in ok.items() if c[2] in TARGET_NUMERICS}


# -- SIL ------------------------------------------------------------------------------------------
class _Tap:
    """Transparent proxy of a Stepper that keeps every step's (outputs, flags)."""

    def __init__(self, impl: Any) -> None:
        self.impl = impl
        self.outputs: list[tuple[float, ...]] = []
        self.flags: list[int] = []

    def step(self, inputs):
        y, f = self.impl.step(inputs)
        self.outputs.append(tuple(y))
        self.flags.append(int(f))
        return y, f

    def reset(self) -> None:
        self.impl.reset()

    def __getattr__(self, name: str) -> Any:
        return getattr(self.impl, name)


@contextmanager
def _tapped_sil() -> Iterator[list[_Tap]]:
    """While active, every controller ``smfc_fmi.sim.run.sil`` builds has its stepper tapped."""
    from smfc_fmi.sim import run as simrun

    original = simrun.sil_controller
    taps: list[_Tap] = []

    def tapped(plan, numeric="float64"):
        ctrl = original(plan, numeric)
        if not hasattr(ctrl, "impl"):
            raise RuntimeError("SteppedController has no .impl any more: update tests/golden/record.py")
        ctrl.impl = _Tap(ctrl.impl)
        taps.append(ctrl.impl)
        return ctrl

    simrun.sil_controller = tapped
    try:
        yield taps
    finally:
        simrun.sil_controller = original


def _f64(rows) -> bytes:
    return b"".join(struct.pack(f"<{len(r)}d", *r) for r in rows)


def sil_entry(example: str, run_name: str, numeric: str) -> dict[str, Any]:
    """The SIL entry of one key (see the module docstring)."""
    from smfc_fmi.build.cc import find_cc
    from smfc_fmi.build.cffi_build import compiler_id
    from smfc_fmi.sim.run import sil

    run, plan = run_and_plan(example, run_name)
    with _tapped_sil() as taps:
        traj, rep = sil(run, plan, numeric, log=lambda _msg: None)
    if len(taps) != 1:
        raise RuntimeError(f"expected one tapped SIL controller, got {len(taps)}: "
                           f"smfc_fmi.sim.run.sil no longer calls sil_controller?")
    tap = taps[0]
    outputs = list(plan.names("outputs"))
    columns = list(traj.columns)
    steps = len(tap.outputs)
    if steps != len(traj.time) or steps != rep["steps"]:
        raise RuntimeError(f"{key(example, run_name, numeric)}: {steps} C steps, "
                           f"{len(traj.time)} trajectory rows, lockstep {rep['steps']}")
    for i, name in enumerate(outputs):  # the trajectory shows what the tap saw
        if name in traj.columns and [r[i] for r in tap.outputs] != list(traj[name]):
            raise RuntimeError(f"{key(example, run_name, numeric)}: output {name} differs "
                               f"between the C steps and the trajectory")
    out_b = _f64(tap.outputs)
    flag_b = struct.pack(f"<{steps}I", *tap.flags)
    traj_b = _f64(zip(*(traj[c].tolist() for c in columns)))
    flags_or = 0
    for f in tap.flags:
        flags_or |= f
    return {
        "example": example, "run": run_name, "numeric": numeric, "controller": plan.name,
        "steps": steps, "outputs": outputs, "trajectory_columns": columns,
        "sample_time": plan.sample_time, "stop_time": run.stop_time,
        "outputs_sha256": hashlib.sha256(out_b).hexdigest(),
        "flags_sha256": hashlib.sha256(flag_b).hexdigest(),
        "trajectory_sha256": hashlib.sha256(traj_b).hexdigest(),
        "sha256": hashlib.sha256(out_b + flag_b + traj_b).hexdigest(),
        "flag_steps": sum(1 for f in tap.flags if f), "flags_or": flags_or,
        "lockstep": rep, "plan_digest": plan.digest, "host_cc": compiler_id(find_cc()),
    }


# -- target ---------------------------------------------------------------------------------------
def target_entry(example: str, run_name: str, numeric: str,
                 profile_steps: int = PROFILE_STEPS) -> dict[str, Any]:
    """The ``smfc target`` report of one key, reduced to TARGET_FIELDS (see the docstring)."""
    from smfc_fmi.build import arm
    from smfc_fmi.build.cffi_build import compiler_id
    from smfc_fmi.sim.target import target_report

    run, plan = run_and_plan(example, run_name)
    with tempfile.TemporaryDirectory(prefix="smfc_golden_target_") as td:
        rep = target_report(plan, numeric, Path(td), run=run, profile_steps=profile_steps)
    entry = {k: rep[k] for k in TARGET_FIELDS}
    entry.update(example=example, run=run_name, profile_steps=profile_steps,
                 arm_cc=compiler_id(arm.find_arm_cc()))
    return entry


def target_regressions(now: dict[str, Any], then: dict[str, Any]) -> list[str]:
    """What makes the target report ``now`` worse than the recorded ``then`` (empty: fine)."""
    bad = []
    for k in ("steps", "profiled_steps"):
        if now[k] != then[k]:
            bad.append(f"{k} = {now[k]} (recorded {then[k]}): not comparable")
    if now["bit_exact"] is not True or now["mismatched_steps"] != 0:
        bad.append(f"bit_exact = {now['bit_exact']}, mismatched_steps = {now['mismatched_steps']}")
    new_libm = sorted(set(now["libm_calls"]) - set(then["libm_calls"]))
    if new_libm:
        bad.append(f"new libm calls {new_libm}")
    for k in NOT_WORSE:
        if now[k] > then[k]:
            bad.append(f"{k} = {now[k]} > recorded {then[k]}")
    return bad


# -- the file -------------------------------------------------------------------------------------
def record_all(with_target: bool = True, log=print) -> dict[str, Any]:
    check_tree()
    ok, skipped = cases()
    sil_entries = {}
    for k, c in ok.items():
        log(f"SIL    {k}")
        sil_entries[k] = sil_entry(*c)
    target = {}
    if with_target:
        for k, c in target_cases().items():
            log(f"target {k}")
            target[k] = target_entry(*c)
    return {"format": FORMAT, "doc": "see tests/golden/record.py", "profile_steps": PROFILE_STEPS,
            "sil": sil_entries, "sil_unsupported": skipped, "target": target}


def record_new(out: Path, with_target: bool = True, log=print) -> int:
    """Add the entries ``out`` lacks (SIL keys, target keys, unsupported reasons) and keep every
    recorded one unchanged: what adding an example to EXAMPLES needs."""
    check_tree()
    data = json.loads(out.read_text())
    ok, skipped = cases()
    new = [k for k in ok if k not in data["sil"]]
    for k in new:
        log(f"SIL    {k}")
        data["sil"][k] = sil_entry(*ok[k])
    data["sil_unsupported"] = skipped
    targets = [k for k in target_cases() if k not in data["target"]] if with_target else []
    for k in targets:
        log(f"target {k}")
        data["target"][k] = target_entry(*ok[k])
    out.write_text(dumps(data))
    log(f"wrote {out}: {len(new)} new SIL digests, {len(targets)} new target reports")
    return 0


def dumps(data: dict[str, Any]) -> str:
    return json.dumps(data, indent=2, sort_keys=True) + "\n"


def load() -> dict[str, Any]:
    return json.loads(DIGESTS.read_text())


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=DIGESTS, help=f"default {DIGESTS}")
    ap.add_argument("--check", action="store_true", help="compare with --out, write nothing")
    ap.add_argument("--no-target", action="store_true", help="SIL digests only")
    ap.add_argument("--target-only", action="store_true",
                    help="re-record the target reports, keep the SIL digests of --out")
    ap.add_argument("--only-new", action="store_true",
                    help="record only the keys --out does not hold (a new example), keep the rest")
    args = ap.parse_args(argv)
    if args.only_new:
        return record_new(args.out, with_target=not args.no_target)
    if args.target_only:
        data = load() if args.out == DIGESTS else json.loads(args.out.read_text())
        data["target"] = {}
        for k, c in target_cases().items():
            print(f"target {k}")
            data["target"][k] = target_entry(*c)
        args.out.write_text(dumps(data))
        print(f"wrote {args.out}: {len(data['target'])} target reports (SIL digests kept)")
        return 0
    data = record_all(with_target=not args.no_target)
    if args.check:
        old = json.loads(args.out.read_text())
        diff = [f"sil {k}" for k in sorted(set(old["sil"]) | set(data["sil"]))
                if old["sil"].get(k, {}).get("sha256") != data["sil"].get(k, {}).get("sha256")]
        if not args.no_target:
            for k in sorted(set(old["target"]) | set(data["target"])):
                a, b = old["target"].get(k), data["target"].get(k)
                if a is None or b is None:
                    diff.append(f"target {k}: {'new' if a is None else 'gone'}")
                else:
                    diff += [f"target {k}: {m}" for m in target_regressions(b, a)]
        print("\n".join(diff) if diff else f"all entries match {args.out}")
        return 1 if diff else 0
    args.out.write_text(dumps(data))
    print(f"wrote {args.out}: {len(data['sil'])} SIL digests, {len(data['target'])} target reports")
    return 0


if __name__ == "__main__":
    sys.exit(main())
