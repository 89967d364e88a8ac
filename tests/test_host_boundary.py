"""The host side of a generated controller (templates/controller/host.c.j2, main.c.j2): a q16.16
step fed a NaN or an infinite double flags FLAG_NONFINITE and steps on its saturated Q value
(NaN as 0) -- README "Step semantics"; and the stand-alone replay driver main_NAME FILE prints
one row per input row, numbered from step 0, names the step of an incomplete row and
refuses a file it cannot open (exit status 1)."""

from __future__ import annotations

import math
import subprocess
from pathlib import Path

import pytest

import smfc_fmi as sf
from smfc_fmi.build.cffi_build import build_controller, build_executable
from smfc_fmi.reference import ReferenceController

pytestmark = pytest.mark.c


def _plan() -> sf.plan.Plan:
    c = sf.Controller("hostb", 0.01)
    x, z = c.input("x", range=(-4.0, 4.0)), c.input("z", range=(-4.0, 4.0))
    c.output("y", c.signal("y", 0.5 * x - z))
    return c.lower()


PLAN = _plan()


def test_q16_nonfinite_input_flags_the_step(tmp_path: Path) -> None:
    c = build_controller(PLAN, "q16.16", build_root=tmp_path)
    assert c.step([1.0, 0.25]) == ((0.25,), 0)
    assert c.step([math.nan, 0.25]) == ((-0.25,), sf.FLAG_NONFINITE)  # x read as 0
    assert c.step([1.0, math.nan]) == ((0.5,), sf.FLAG_NONFINITE)
    for big in (math.inf, -math.inf):  # as the largest Q value of x's format, flagged
        (y_sat,), clean = c.step([math.copysign(1e30, big), 0.0])  # finite: saturates, no flag
        assert clean == 0 and abs(y_sat) > 3.9
        assert c.step([big, 0.0]) == ((y_sat,), sf.FLAG_NONFINITE)
    assert c.step([1.0, 0.25]) == ((0.25,), 0)  # the flag is the step's, not sticky


def test_replay_driver_rows(tmp_path: Path) -> None:
    exe = build_executable(PLAN, "float64", tmp_path / "exe", cc="gcc")
    rows = [[0.1, 0.2], [-3.0, 1.5], [2.5, -0.75]]
    ref = ReferenceController(PLAN)
    want = []
    for k, r in enumerate(rows):
        (y,), f = ref.step(r)
        want.append((k, y, f))
    good = tmp_path / "rows.txt"
    good.write_text("".join(f"{a!r} {b!r}\n" for a, b in rows))
    proc = subprocess.run([str(exe), str(good)], capture_output=True, text=True, check=True)
    got = [ln.split() for ln in proc.stdout.splitlines()]  # "k y flags", y as %.17g
    assert [(int(k), float(y), int(f)) for k, y, f in got] == want
    bad = tmp_path / "bad.txt"
    bad.write_text("0.1 0.2\n-3.0 1.5\n2.5\n")
    proc = subprocess.run([str(exe), str(bad)], capture_output=True, text=True)
    assert proc.returncode == 1
    assert len(proc.stdout.splitlines()) == 2
    assert proc.stderr == "main_hostb: step 2: incomplete input row\n"
    empty = tmp_path / "empty.txt"
    empty.write_text("")
    proc = subprocess.run([str(exe), str(empty)], capture_output=True, text=True)
    assert (proc.returncode, proc.stdout, proc.stderr) == (0, "", "")
    missing = tmp_path / "missing.txt"
    proc = subprocess.run([str(exe), str(missing)], capture_output=True, text=True)
    assert (proc.returncode, proc.stdout, proc.stderr) == (1, "", f"main_hostb: cannot open {missing}\n")
