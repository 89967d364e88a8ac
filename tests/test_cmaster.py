"""The compiled co-simulation master (smfc_fmi/sim/cmaster.py on c_runtime/cosim/): the same
trajectories as the Python master bit for bit on every run of every example, in FMI 2 and
FMI 3, with parameter overrides in batches; a failing FMU call ends that run only, with the
call and the time named; malformed systems and libraries are refused without a crash; and
the C runs clean under -fsanitize=undefined,address."""

from __future__ import annotations

import hashlib
import json
import shutil
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from conftest import EXAMPLES, ROOT, asan_child, load_example

from smfc_fmi.build.cc import compile_objects
from smfc_fmi.build.cosim_build import build_cosim, cosim_dir
from smfc_fmi.build.fmu import controller_fmu, fmi_headers_dir, plant_fmu
from smfc_fmi.describe.experiment import Run
from smfc_fmi.describe.plant import Plant
from smfc_fmi.errors import SimulationError
from smfc_fmi.sim.cmaster import CompiledMaster, CompiledSystem, Op, gauss_seidel, run_compiled
from smfc_fmi.sim.evaluate import evaluate_batch, python_trajectory
from smfc_fmi.sim.loop import Trajectory
from smfc_fmi.sim.metrics import summarize

RUNS = {f"{p.stem}/{r.name}": r for p in EXAMPLES for r in load_example(p).EXPERIMENT.runs
        if isinstance(r, Run)}  # a System runs on the system master (tests/test_systems.py)
MAMDANI = ROOT / "examples" / "mamdani_pendulum.py"


def same(a: Trajectory, b: Trajectory) -> bool:
    """Same columns in the same order, every value bit for bit."""
    return list(a.columns) == list(b.columns) and all(
        a[k].dtype == b[k].dtype and a[k].tobytes() == b[k].tobytes() for k in a.columns)


@pytest.mark.parametrize("key", sorted(RUNS))
def test_bit_identical_to_the_python_master(key: str) -> None:
    run = RUNS[key]
    c, p = run_compiled(run), python_trajectory(run)
    assert len(c.time) == round(run.stop_time / run.controller.sample_time) + 1
    assert same(c, p)
    assert summarize(run, c) == summarize(run, p)


def test_overrides_in_one_batch_equal_the_python_master(pendulum) -> None:
    """Controller parameters, plant parameters and plant start values per run; the default
    value given as an override changes nothing; a second call on the same loaded system
    repeats the first."""
    run = pendulum.EXPERIMENT.run("adaptive_gain")
    sets = [{}, {"lam": 12.0, "controller.gamma": 2.0}, {"plant.m": 1.2, "plant.theta0": 0.05},
            {"lam": 10.0}]
    with CompiledMaster(run) as m:
        out = m.run_overrides(sets)
        again = m.run_overrides(sets[1:2])
    for ov, traj in zip(sets, out):
        assert isinstance(traj, Trajectory)
        assert same(traj, python_trajectory(run, ov)), ov
    assert same(out[0], out[3]) and same(out[1], again[0])
    assert not np.array_equal(out[0]["u"], out[1]["u"])
    assert out[2]["theta"][0] == 0.05 and not np.array_equal(out[0]["u"], out[2]["u"])


def test_evaluate_gives_the_python_masters_metrics(pendulum) -> None:
    run = pendulum.EXPERIMENT.run("fuzzy_gain")
    sets = [{"lam": 5.0}, {"lam": 20.0}, {"plant.m": 0.0}]
    c, p = evaluate_batch(run, sets, chunk=2), evaluate_batch(run, sets, engine="python")
    assert c[:2] == p[:2] and set(p[2]) == {"error"}
    assert c[0] == summarize(run, python_trajectory(run, sets[0]))
    assert c[0]["iae"] > c[1]["iae"]  # the steeper surface tracks more tightly
    assert c[2]["error"].startswith("run[fuzzy_gain]: plant: fmi2SetReal returned Error at t = 0.0")


def test_a_failing_fmu_call_ends_that_run_only(pendulum) -> None:
    """fmi2SetReal returning Error before initialisation, fmi2DoStep returning Discard when
    the plant state overflows: each names the call, its arguments and the time, with the
    FMU's message, as the Python master's error does; the OK run between them is the normal
    run; a single run raises."""
    run = pendulum.EXPERIMENT.run("fuzzy_gain")
    bad_m, ok, bad_g = run_compiled(run, [{"plant.m": 0.0}, {}, {"plant.g": 1e308}])
    assert isinstance(bad_m, SimulationError) and isinstance(bad_g, SimulationError)
    assert str(bad_m) == ("run[fuzzy_gain]: plant: fmi2SetReal returned Error at t = 0.0: "
                          "fmi2SetReal: m = 0 is outside [9.9999999999999998e-13, inf]")
    assert str(bad_g).startswith("run[fuzzy_gain]: plant: fmi2DoStep(0.002, 0.001) returned "
                                 "Discard at t = 0.002: fmi2DoStep(0.002, 0.001) discarded")
    with pytest.raises(SimulationError) as py:
        python_trajectory(run, {"plant.g": 1e308})
    assert "fmi2DoStep(0.002, 0.001) returned Discard" in str(py.value)
    assert isinstance(ok, Trajectory) and same(ok, run_compiled(run))
    massless = replace(run, plant=Plant("pendulum", {**run.plant.parameters, "m": 0.0}))
    with pytest.raises(SimulationError, match=r"fmi2SetReal returned Error at t = 0\.0"):
        run_compiled(massless)


def test_fmi3_fmus_give_the_same_trajectories(pendulum) -> None:
    run = pendulum.EXPERIMENT.run("adaptive_gain")
    ctrl, plant = controller_fmu(run.controller.lower(), fmi_version=3), plant_fmu("pendulum", 3)
    c = run_compiled(run, controller=ctrl, plant=plant)
    assert same(c, python_trajectory(run, controller=ctrl, plant=plant))
    assert same(c, run_compiled(run))


def test_variables_the_master_cannot_exchange_are_named(pendulum) -> None:
    """An unknown variable in a program, and the Float32 variables of an FMI 3 float32
    controller: a SimulationError naming the component and the variable, before any run."""
    run = pendulum.EXPERIMENT.run("fuzzy_gain")
    plan = run.controller.lower()
    prog = gauss_seidel(run, controller_fmu(plan), plant_fmu("pendulum"))
    bad = replace(prog, ops=(Op("get", "plant", ("phi",), ("phi",)), *prog.ops[1:]))
    known = r"\['dt_max', 'dtheta', 'dtheta0', 'g', 'l', 'm', 'theta', 'theta0', 'u'\]$"
    with pytest.raises(SimulationError, match=r"^plant: unknown variable 'phi'; known: " + known):
        CompiledSystem(bad, 1e-3, 10)
    for op, why in ((Op("source", None, ("nope",), ("nope",)), r"unknown sources \['nope'\]"),
                    (Op("step", "solver"), "unknown kind or component"),
                    (Op("get", "plant", ("theta",), ()), "pairs 1 variables with 0 signals")):
        with pytest.raises(SimulationError, match=why):
            CompiledSystem(replace(prog, ops=(op, *prog.ops)), 1e-3, 10)
    with pytest.raises(SimulationError, match=r"^controller: variable 'theta' has type Float32; "
                                              r"the compiled master exchanges float64"):
        CompiledMaster(run, controller=controller_fmu(plan, "float32", 3))


# -- the C API directly ---------------------------------------------------------------------------
@pytest.mark.parametrize("cc", ["gcc", "clang"])
def test_master_c_is_strict_clean_and_has_no_globals(cc: str, tmp_path: Path) -> None:
    """smfc_cosim.c compiles with the strict flags (-Werror) on gcc and clang and defines
    no writable data: no symbol in .data or .bss."""
    if shutil.which(cc) is None:
        pytest.fail(f"{cc} not found")
    obj, = compile_objects([cosim_dir() / "smfc_cosim.c"], tmp_path,
                           include=[cosim_dir(), fmi_headers_dir()], cc=cc)
    syms = subprocess.run(["nm", str(obj)], capture_output=True, text=True, check=True).stdout
    assert "smfc_cm_run" in syms
    assert [ln for ln in syms.splitlines() if ln.split()[-2:-1] and ln.split()[-2] in "BbDd"] == []


def _load(mod, path: str, version: int = 2, token: bytes = b"{x}"):
    keep = [mod.ffi.new("char[]", s) for s in (b"p", token, b"file:///nowhere")]
    err = mod.ffi.new("char[]", 256)
    handle = mod.lib.smfc_cm_load(path.encode(), version, *keep, err, 256)
    return handle, mod.ffi.string(err).decode(), keep


def test_libraries_without_fmi_functions_are_refused() -> None:
    mod = build_cosim()
    h, err, _ = _load(mod, "/no/such/lib.so")
    assert h == mod.ffi.NULL and err.startswith("p: cannot load /no/such/lib.so: ")
    h, err, _ = _load(mod, "libm.so.6")
    assert h == mod.ffi.NULL and err == "p: the FMU binary exports no function fmi2Instantiate"
    h, err, _ = _load(mod, "libm.so.6", version=3)
    assert err == "p: the FMU binary exports no function fmi3InstantiateCoSimulation"
    h, err, _ = _load(mod, "libm.so.6", version=4)
    assert err == "p: FMI version 4 is not 2 or 3"


def _system(mod, fmus, ops, n_slots=1, record=(0,)):
    ffi = mod.ffi
    keep = [ffi.new("smfc_cm_fmu *[]", fmus or [ffi.NULL]), ffi.new("smfc_cm_op[]", ops or 1),
            ffi.new("unsigned[]", [0, 0]), ffi.new("unsigned[]", list(record) or [0])]
    sys_ = ffi.new("smfc_cm_system *", {
        "n_components": len(fmus), "fmus": keep[0], "n_ops": len(ops), "ops": keep[1],
        "n_entries": 2, "vr": keep[2], "slot": keep[2], "n_slots": n_slots,
        "n_record": len(record), "record": keep[3], "n_check": 0, "check": keep[3],
        "n_sources": 0, "sources": ffi.NULL, "steps": 3, "h": 0.5})
    return sys_, keep


def _run(mod, sys_) -> tuple[int, object, np.ndarray]:
    ffi = mod.ffi
    start = ffi.new("smfc_cm_start[]", 1)
    rows = np.full((4, max(sys_.n_record, 1)), -1.0)
    res = ffi.new("smfc_cm_result[]", 1)
    n = mod.lib.smfc_cm_run(sys_, 1, start, ffi.from_buffer("double[]", rows), res)
    return n, res[0], rows


def test_malformed_systems_are_refused_and_a_bad_guid_named() -> None:
    mod = build_cosim()
    lib = mod.lib
    for ops, n_slots, record, n_init in (
            ([(lib.SMFC_CM_STEP, 0, 0, 0)], 1, (0,), 0),                 # no record operation
            ([(lib.SMFC_CM_GET, 1, 0, 1), (lib.SMFC_CM_RECORD, 0, 0, 0)], 1, (0,), 0),  # component
            ([(lib.SMFC_CM_SOURCE, 0, 0, 1), (lib.SMFC_CM_RECORD, 0, 0, 0)], 1, (0,), 0),  # column
            ([(lib.SMFC_CM_RECORD, 0, 1, 2)], 1, (0,), 0),               # entries past the end
            ([(9, 0, 0, 0), (lib.SMFC_CM_RECORD, 0, 0, 0)], 1, (0,), 0),  # unknown kind
            ([(lib.SMFC_CM_RECORD, 0, 0, 0)], 1, (3,), 0),               # recorded slot
            ([(lib.SMFC_CM_CHANNEL, 0, 0, 2), (lib.SMFC_CM_RECORD, 0, 0, 0)], 1, (0,), 0),  # n != 3
            ([(lib.SMFC_CM_RECORD, 0, 0, 0)], 1, (0,), 1),             # record in the init
            ([(lib.SMFC_CM_RECORD, 0, 0, 0)], 1, (0,), 2)):            # init past the ops
        sys_, _keep = _system(mod, [], ops, n_slots, record)
        sys_.n_init = n_init
        n, res, rows = _run(mod, sys_)
        assert n == 0 and res.status == lib.SMFC_CM_INVALID, ops
        assert mod.ffi.string(res.message).startswith(b"invalid system"), ops
        assert np.all(rows == -1.0)
    # a source-only system runs: k h recorded through a slot, rows 0..3
    sys_, _keep = _system(mod, [], [(lib.SMFC_CM_RECORD, 0, 0, 0)])
    n, res, rows = _run(mod, sys_)
    assert n == 1 and res.status == lib.SMFC_CM_OK and res.step == 3 and rows.tolist() == [[0.0]] * 4
    # the plant's binary with a wrong GUID: fmi2Instantiate returns NULL, the log says why
    with CompiledMaster(RUNS["pendulum_fuzzy_gain/fuzzy_gain"]) as m:
        so = Path(m._fmus[1].dir, "binaries", "linux64", "pendulum.so")
        h, err, keep = _load(mod, str(so))
        assert h != mod.ffi.NULL, err
        sys_, _keep = _system(mod, [h], [(lib.SMFC_CM_RECORD, 0, 0, 0)])
        n, res, _ = _run(mod, sys_)
        lib.smfc_cm_unload(h)
    assert n == 0 and res.status == lib.SMFC_CM_FMI_ERROR and res.fmi_status == -1
    assert mod.ffi.string(res.call) == b"fmi2Instantiate" and b"GUID {x}" in mod.ffi.string(res.message)


_ASAN_CHILD = """
import hashlib, json, sys
sys.path.insert(0, {tests!r})
from conftest import load_example
from pathlib import Path
from smfc_fmi.sim.cmaster import CompiledMaster
run = load_example(Path({spec!r})).EXPERIMENT.runs[0]
with CompiledMaster(run, sanitize=True) as m:
    out = m.run_overrides([{{}}, {{"plant.m": 0.0}}, {{"plant.g": 1e308}}])
print(json.dumps([str(o) if isinstance(o, Exception) else
                  hashlib.sha256(b"".join(v.tobytes() for v in o.columns.values())).hexdigest()
                  for o in out]))
"""


def test_master_is_clean_under_address_and_undefined_sanitizers() -> None:
    """The master built with -fsanitize=undefined,address (no recovery) in a Python with the
    ASan runtime preloaded: the OK run gives the unsanitized trajectory's bytes, the failing
    runs their errors."""
    ok, bad_m, bad_g = json.loads(asan_child(_ASAN_CHILD.format(tests=str(ROOT / "tests"),
                                                                spec=str(MAMDANI))))
    with CompiledMaster(RUNS["mamdani_pendulum/mamdani"]) as m:
        ref = m.run_overrides([{}, {"plant.m": 0.0}, {"plant.g": 1e308}])
    assert isinstance(ref[0], Trajectory)
    assert ok == hashlib.sha256(b"".join(v.tobytes() for v in ref[0].columns.values())).hexdigest()
    assert [bad_m, bad_g] == [str(ref[1]), str(ref[2])]


def test_cli_master_option_gives_the_same_files(tmp_path: Path) -> None:
    """``smfc run --engine c`` and ``--engine python``: the same co-simulation CSV byte for
    byte and the same metrics; summary.json says which master ran."""
    outs = {}
    for master in ("c", "python"):
        out = tmp_path / master
        proc = subprocess.run([sys.executable, "-m", "smfc_fmi", "run", str(MAMDANI), "--out",
                               str(out), "--no-plots", "--numeric", "float64", "--engine",
                               master], cwd=ROOT, capture_output=True, text=True, timeout=600)
        assert proc.returncode == 0, proc.stderr[-3000:]
        outs[master] = out
    c, p = (json.loads((outs[m] / "summary.json").read_text()) for m in ("c", "python"))
    assert (c["engine"], p["engine"]) == ("c", "python")
    assert c["runs"] == p["runs"] and c["sil"] == p["sil"]
    assert (outs["c"] / "mamdani.csv").read_bytes() == (outs["python"] / "mamdani.csv").read_bytes()
