"""The warning count of a run (Trajectory.warnings): the FMI calls that returned Warning.

The pendulum controller FMU clamps an input outside its declared range and returns Warning
from that fmi2SetReal / fmi3SetFloat64 (c_runtime/fmu/smfc_fmu_core.c set_one). The run's
reference ddtheta_d (declared range [-500, 500]) is 1000 at the first SPIKED macro steps and
the book's reference after, so exactly SPIKED controller set calls return Warning: the
compiled master (c_runtime/cosim/smfc_cosim.c res->warnings, through cmaster.py) and the
Python master (FmuComponent.warnings, through loop.closed_loop) both report SPIKED, every run
of a batch its own count (not the batch's running sum), and a clean run 0. The system masters
(csystem.py, system_master.py) count the set calls of both controllers of
examples/two_pendulums.py: 2 SPIKED under Gauss-Seidel, 2 (SPIKED + 6) under Jacobi (its
6 initial exchange rounds at t = 0 set the spiked reference too), also on a run a NaN
stops."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from conftest import ROOT

from smfc_fmi.build.fmu import controller_fmu, plant_fmu
from smfc_fmi.describe.system import Channel, Fault, Source, System
from smfc_fmi.sim.cmaster import CompiledMaster, run_compiled
from smfc_fmi.sim.csystem import run_system_compiled
from smfc_fmi.sim.evaluate import python_trajectory
from smfc_fmi.sim.loop import Trajectory
from smfc_fmi.sim.system_master import run_system
from smfc_fmi.spec_file import load_spec

pytestmark = pytest.mark.c

SPIKED = 11  # macro steps k = 0 .. 10 (t_k = k 1 ms < 10.5 ms)
STOP = 0.05  # 50 macro steps of 1 ms


def spike(references):
    """``references`` with ddtheta_d = 1000 at the first SPIKED macro steps."""
    book = references["ddtheta_d"]
    return {**references, "ddtheta_d": lambda t: 1000.0 if t < 0.0105 else book(t)}


@pytest.fixture(scope="module")
def runs(pendulum):
    run = replace(pendulum.EXPERIMENT.run("adaptive_gain"), stop_time=STOP)
    return run, replace(run, references=spike(run.references))


def test_a_clean_run_has_no_warnings(runs) -> None:
    clean, _ = runs
    assert run_compiled(clean).warnings == 0
    assert python_trajectory(clean).warnings == 0


def test_clamped_inputs_are_counted_by_both_masters(runs) -> None:
    _, spiked = runs
    c, p = run_compiled(spiked), python_trajectory(spiked)
    assert int(np.count_nonzero(c["ddtheta_d"] > 500.0)) == SPIKED
    assert c.warnings == SPIKED
    assert p.warnings == SPIKED
    assert c["u"].tobytes() == p["u"].tobytes()


def test_each_run_of_a_batch_counts_its_own_warnings(runs) -> None:
    clean, spiked = runs
    with CompiledMaster(spiked) as m:
        out = m.run_overrides([{}, {"lam": 12.0}, {}])
    assert all(isinstance(t, Trajectory) for t in out)
    assert [t.warnings for t in out] == [SPIKED] * 3
    with CompiledMaster(clean) as m:
        assert [t.warnings for t in m.run_overrides([{}, {"lam": 12.0}])] == [0, 0]


def test_fmi3_fmus_count_the_same_warnings(runs) -> None:
    _, spiked = runs
    ctrl = controller_fmu(spiked.controller.lower(), fmi_version=3)
    plant = plant_fmu("pendulum", 3)
    assert run_compiled(spiked, controller=ctrl, plant=plant).warnings == SPIKED
    assert python_trajectory(spiked, controller=ctrl, plant=plant).warnings == SPIKED


@pytest.mark.parametrize("master, expected", [("gauss-seidel", 2 * SPIKED),
                                              ("jacobi", 2 * (SPIKED + 6))])
def test_system_masters_count_both_controllers(master: str, expected: int) -> None:
    two = load_spec(ROOT / "examples" / "two_pendulums.py").experiment.runs[0]
    assert isinstance(two, System)
    two = replace(two, stop_time=STOP, master=master)
    spiked = {**two.components, "ref": Source(spike(two.components["ref"].outputs))}
    dead = {**spiked, "torque2": Channel(fault=Fault(0.03, math.nan))}
    for comps, warnings, stopped in ((two.components, 0, None), (spiked, expected, None),
                                     (dead, expected, "non-finite torque2.out at t = 0.03")):
        system = replace(two, components=comps)
        c, p = run_system_compiled(system), run_system(system, "fmu", engine="python")
        assert (c.warnings, c.stopped) == (p.warnings, p.stopped) == (warnings, stopped)
