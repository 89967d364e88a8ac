"""Systems on the compiled co-simulation master (smfc_fmi/sim/csystem.py): examples/
two_pendulums.py bit for bit as the Python system master computes it, Gauss–Seidel and
Jacobi; every channel fault kind (stuck at a value, hold the last output, NaN); a NaN
output stops the run at the same row with the same ``stopped``; a failing FMU call is named
with its component, call and time; ``smfc run --engine c|python`` gives the same files for a
System; the C runs clean under -fsanitize=undefined,address."""

from __future__ import annotations

import hashlib
import json
import math
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, asan_child

from smfc_fmi.describe.system import Channel, Fault, System
from smfc_fmi.errors import SimulationError
from smfc_fmi.sim.csystem import CompiledSystemMaster, compilable, run_system_compiled, system_program
from smfc_fmi.sim.loop import Trajectory
from smfc_fmi.sim.system_master import run_system
from smfc_fmi.spec_file import load_spec

TWO = ROOT / "examples" / "two_pendulums.py"
MASTERS = ("gauss-seidel", "jacobi")


def same(a: Trajectory, b: Trajectory) -> bool:
    """Same columns in the same order, every value bit for bit, the same ``stopped``."""
    return list(a.columns) == list(b.columns) and a.stopped == b.stopped and all(
        a[k].dtype == b[k].dtype and a[k].tobytes() == b[k].tobytes() for k in a.columns)


@pytest.fixture(scope="module")
def two() -> System:
    system = load_spec(TWO).experiment.runs[0]
    assert isinstance(system, System)
    return system


def _faulted(two: System, master: str, **channels: Channel) -> System:
    return replace(two, components={**two.components, **channels}, stop_time=1.0,
                   master=master)


@pytest.mark.parametrize("master", MASTERS)
def test_two_pendulums_bit_identical(two: System, master: str) -> None:
    system = two.with_master(master)
    c, p = run_system_compiled(system), run_system(system, "fmu", engine="python")
    assert len(c.time) == 2001 and c.stopped is None
    assert same(c, p) and same(run_system(system), c)  # engine="c" is the default
    assert compilable(system) is None
    # the exchange: Gauss-Seidel reads ctrl1 after sensor1 after pend1 in one step,
    # Jacobi every output with the inputs of the step before (after 6 initial rounds)
    prog = system_program(system)
    if master == "jacobi":
        assert len(prog.init) == 6 * (7 + 6) and prog.nanosecond  # 7 reads, 6 with inputs
    else:
        reads = [op.signals[1] if op.kind == "channel" else op.component for op in prog.ops
                 if op.kind in ("get", "channel")]
        assert reads.index("pend1") < reads.index("sensor1.out") < reads.index("ctrl1")
        assert not prog.init and not prog.nanosecond


@pytest.mark.parametrize("master", MASTERS)
def test_stuck_and_held_faults(two: System, master: str) -> None:
    """sensor1 stuck at 0.25 from t = 0.5, torque2 held at its last output from t = 0.6."""
    system = _faulted(two, master, sensor1=Channel(fault=Fault(0.5, 0.25)),
                      torque2=Channel(fault=Fault(0.6)))
    c, p = run_system_compiled(system), run_system(system, "fmu", engine="python")
    assert same(c, p)
    assert np.all(c["sensor1.out"][500:] == 0.25) and c["sensor1.out"][499] != 0.25
    assert np.all(c["torque2.out"][600:] == c["torque2.out"][599])
    assert not np.all(c["ctrl2.u"][600:] == c["ctrl2.u"][599])  # the controller goes on


@pytest.mark.parametrize("master", MASTERS)
def test_a_nan_output_stops_the_run_where_the_python_master_does(two: System,
                                                                master: str) -> None:
    """A dead actuator channel (NaN from t = 0.5) on a plant input no output depends on:
    the row with the NaN is the last, ``stopped`` names the signal and the time."""
    system = _faulted(two, master, torque2=Channel(fault=Fault(0.5, math.nan)))
    c, p = run_system_compiled(system), run_system(system, "fmu", engine="python")
    assert same(c, p)
    assert len(c.time) == 501 and c.stopped == "non-finite torque2.out at t = 0.5"
    assert math.isnan(c["torque2.out"][-1]) and np.all(np.isfinite(c["torque2.out"][:-1]))


def test_a_failing_fmu_call_is_named(two: System) -> None:
    """A NaN into a controller FMU (fmi2SetReal returns Error) and a plant whose state
    overflows (fmi2DoStep returns Discard): the component, the call and the time, as the
    Python master names them."""
    dead = _faulted(two, "gauss-seidel", sensor1=Channel(fault=Fault(0.5, math.nan)))
    with pytest.raises(SimulationError) as c:
        run_system_compiled(dead)
    assert str(c.value).startswith("run[two_pendulums]: ctrl1: fmi2SetReal returned Error "
                                   "at t = 0.5")
    with pytest.raises(SimulationError, match="ctrl1: fmi2SetReal returned Error"):
        run_system(dead, "fmu", engine="python")
    heavy = replace(two, parameters={**two.parameters, "pend2.g": 1e308}, stop_time=0.1)
    with pytest.raises(SimulationError) as c:
        run_system_compiled(heavy)
    msg = str(c.value)
    assert msg.startswith("run[two_pendulums]: pend2: fmi2DoStep(") and "Discard at t = " in msg
    t = msg.split("Discard at t = ")[1].split(":")[0]
    with pytest.raises(SimulationError, match=rf"pend2: fmi2DoStep\({t}, 0\.001\) returned Discard"):
        run_system(heavy, "fmu", engine="python")


def test_cli_engine_gives_the_same_files_for_a_system(tmp_path: Path) -> None:
    outs = {}
    for engine in ("c", "python"):
        out = tmp_path / engine
        proc = subprocess.run([sys.executable, "-m", "smfc_fmi", "run", str(TWO), "--out",
                               str(out), "--no-plots", "--jacobi", "--engine", engine],
                              cwd=ROOT, capture_output=True, text=True, timeout=600)
        assert proc.returncode == 0, proc.stderr[-3000:]
        outs[engine] = out
    c, p = (json.loads((outs[e] / "summary.json").read_text()) for e in ("c", "python"))
    assert (c["engine"], p["engine"]) == ("c", "python") and c["runs"] == p["runs"]
    assert c["runs"]["two_pendulums"]["iae_theta1"] > 0.0
    assert ((outs["c"] / "two_pendulums.csv").read_bytes()
            == (outs["python"] / "two_pendulums.csv").read_bytes())


def _asan_systems(two: System) -> list[System]:
    """An OK run with held and stuck faults, a run stopped by a NaN, a failing FMU call."""
    return [_faulted(two, "gauss-seidel", torque2=Channel(fault=Fault(0.3)),
                     sensor1=Channel(fault=Fault(0.4, 0.1))),
            _faulted(two, "jacobi", torque2=Channel(fault=Fault(0.3, math.nan))),
            _faulted(two, "gauss-seidel", sensor1=Channel(fault=Fault(0.4, math.nan)))]


def _outcomes(two: System, sanitize: bool) -> list[str]:
    """Each run's columns' digest (with ``stopped``) or its error."""
    out = []
    for s in _asan_systems(two):
        with CompiledSystemMaster(replace(s, stop_time=0.5), sanitize=sanitize) as m:
            o = m.run([{}])[0]
        out.append(str(o) if isinstance(o, Exception) else hashlib.sha256(
            b"".join(v.tobytes() for v in o.columns.values())).hexdigest() + f" {o.stopped}")
    return out


_ASAN_CHILD = """
import json, sys
sys.path.insert(0, {tests!r})
from test_cmaster_systems import _outcomes, load_spec
from pathlib import Path
print(json.dumps(_outcomes(load_spec(Path({spec!r})).experiment.runs[0], True)))
"""


def test_system_master_is_clean_under_address_and_undefined_sanitizers(two: System) -> None:
    got = json.loads(asan_child(_ASAN_CHILD.format(tests=str(ROOT / "tests"), spec=str(TWO))))
    want = _outcomes(two, False)
    assert got == want
    assert want[0].endswith(" None") and want[1].endswith(" non-finite torque2.out at t = 0.3")
    assert "ctrl1: fmi2SetReal returned Error at t = 0.4" in want[2]
