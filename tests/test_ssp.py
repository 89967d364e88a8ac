"""SSP export (sim/ssp.py, build/source_fmu.py): the package validates against the SSP 1.0
schema, libcosim runs it with the project's Jacobi trajectory bit for bit, and the project's
master runs it with the values of ``smfc run``."""

from __future__ import annotations

import math
import os
import zipfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from smfc_fmi.describe.system import Channel, Fault, System
from smfc_fmi.errors import DescriptionError
from smfc_fmi.spec_file import load_spec

pytestmark = pytest.mark.c

ROOT = Path(__file__).resolve().parents[1]
TWO = ROOT / "examples" / "two_pendulums.py"


@pytest.fixture(scope="module")
def two() -> System:
    system = load_spec(TWO).experiment.runs[0]
    assert isinstance(system, System)
    return system


@pytest.fixture(scope="module")
def package(two: System, tmp_path_factory: pytest.TempPathFactory) -> Path:
    from smfc_fmi.sim.ssp import export_ssp

    return export_ssp(two, tmp_path_factory.mktemp("ssp") / "two.ssp")


@pytest.fixture(scope="module")
def runs(two: System) -> dict:
    from smfc_fmi.sim.system_master import run_system

    return {"gauss-seidel": run_system(two), "jacobi": run_system(two.with_master("jacobi"))}


def test_ssd_is_valid_ssp_1_0(package: Path, two: System) -> None:
    import fmpy
    from lxml import etree

    xsd = Path(fmpy.__file__).parent / "ssp" / "schema" / "SystemStructureDescription.xsd"
    with zipfile.ZipFile(package) as z:
        names = set(z.namelist())
        ssd = etree.fromstring(z.read("SystemStructure.ssd"))
    schema = etree.XMLSchema(etree.parse(str(xsd)))
    assert schema.validate(ssd), schema.error_log
    assert names == {"SystemStructure.ssd", *(f"resources/{k}.fmu" for k in two.components)}
    ns = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
          "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
    assert len(ssd.findall(".//ssd:Connection", ns)) == len(two.connections) == 14
    p2 = {p.get("name"): float(p[0].get("value")) for p in
          ssd.findall(".//ssd:Component[@name='pend2']//ssv:Parameter", ns)}
    assert p2 == {"m": 1.5, "l": 1.0, "theta0": 0.1, "dtheta0": 0.0, "g": 9.81}
    c2 = ssd.findall(".//ssd:Component[@name='ctrl2']//ssv:Parameter", ns)
    assert [(p.get("name"), p[0].get("value")) for p in c2] == [("m_hat", "1.5")]
    assert not ssd.findall(".//ssd:Component[@name='ctrl1']//ssv:Parameter", ns)


def test_source_fmus_validate(package: Path, tmp_path: Path) -> None:
    from fmpy.validation import validate_fmu

    with zipfile.ZipFile(package) as z:
        for name in ("ref", "sensor1", "torque2"):
            z.extract(f"resources/{name}.fmu", tmp_path)
            assert validate_fmu(str(tmp_path / "resources" / f"{name}.fmu")) == [], name


def test_own_master_runs_the_package(package: Path, runs: dict) -> None:
    from smfc_fmi.sim.ssp import run_ssp

    for master, want in runs.items():
        got = run_ssp(package, master)
        assert set(got.columns) == set(want.columns)
        for k in want.columns:
            assert np.array_equal(got[k], want[k]), (master, k)


def test_libcosim_equals_jacobi(package: Path, runs: dict, tmp_path: Path) -> None:
    """libcosim (libcosimpy, fixed-step, steps every FMU in parallel) on the package: every
    output after each of the 2000 macro steps equals the project's Jacobi run bit for bit
    (its last-value observer has no sample before the first step)."""
    from fmpy import read_model_description
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    from smfc_fmi.sim.ssp import extract_ssp

    log_output_level(CosimLogLevel.ERROR)
    ssd = extract_ssp(package, tmp_path)
    ex = CosimExecution.from_ssp_file(str(ssd.parent))  # the step from the OSP annotation
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    index = {info.name.decode(): info.index for info in ex.slave_infos()}
    outputs = {c: {v.name: v.valueReference for v in read_model_description(
        str(tmp_path / "resources" / f"{c}.fmu")).modelVariables if v.causality == "output"}
        for c in index}
    jacobi = runs["jacobi"]
    n = len(jacobi.time) - 1
    rows = []
    for _ in range(n):
        assert ex.step()
        rows.append({f"{c}.{p}": obs.last_real_values(index[c], [vr])[0]
                     for c, vrs in outputs.items() for p, vr in vrs.items()})
    assert set(rows[0]) == set(jacobi.columns) - {"time"}
    for k in rows[0]:
        assert np.array_equal(np.array([r[k] for r in rows]), jacobi[k][1:]), k
    # and it is not the Gauss-Seidel trajectory
    gs = runs["gauss-seidel"]
    assert float(np.max(np.abs(gs["pend1.theta"][1:] - np.array(
        [r["pend1.theta"] for r in rows])))) > 1e-4


def test_export_refuses_what_fmi_cannot_carry(two: System, tmp_path: Path) -> None:
    from smfc_fmi.sim.ssp import export_ssp, extract_ssp

    comps = dict(two.components)
    for fault in (Fault(0.5, math.nan), Fault(0.5)):
        comps["sensor1"] = Channel(fault=fault)
        with pytest.raises(DescriptionError, match="source FMU cannot"):
            export_ssp(replace(two, components=comps), tmp_path / "x.ssp")
    (tmp_path / "no.ssp").write_text("plain text")
    with pytest.raises(DescriptionError, match="not an SSP package"):
        extract_ssp(tmp_path / "no.ssp", tmp_path / "x")


def test_cli_ssp_and_run(package: Path, runs: dict, tmp_path: Path) -> None:
    from click.testing import CliRunner

    from smfc_fmi.cli import main
    from smfc_fmi.sim.loop import Trajectory

    out = tmp_path / "cli.ssp"
    res = CliRunner().invoke(main, ["ssp", str(TWO), "--run", "two_pendulums", "--out", str(out)])
    assert res.exit_code == 0, res.output
    with zipfile.ZipFile(out) as a, zipfile.ZipFile(package) as b:
        assert a.read("SystemStructure.ssd") == b.read("SystemStructure.ssd")
    res = CliRunner().invoke(main, ["run", str(out), "--jacobi", "--out", str(tmp_path / "r")])
    assert res.exit_code == 0, res.output
    got = Trajectory.read_csv(tmp_path / "r" / "cli.csv")
    assert np.array_equal(got["pend2.theta"], runs["jacobi"]["pend2.theta"])
    assert os.path.getsize(out) > 0


def test_source_rows_clamped_to_the_table(package: Path, two: System, tmp_path: Path) -> None:
    """A source FMU outputs its row round(t / h), clamped to the table: row 0 before t = 0
    (a negative start time), the last row after the last tabulated time."""
    from fmpy import extract
    from fmu_raw import Raw

    from smfc_fmi.build.source_fmu import source_tables

    outs, _, rows = source_tables(two, "ref")
    h = float(two.step or 0.0)
    with zipfile.ZipFile(package) as z:
        z.extract("resources/ref.fmu", tmp_path)
    fmu = tmp_path / "resources" / "ref.fmu"
    r = Raw(fmu, extract(str(fmu), str(tmp_path / "ref")))
    r.init(t0=-0.75)
    assert r.get(outs) == (0, rows[0])
    assert r.step(-0.75, 0.75 + 3 * h) == 0  # t = 3 h: row 3
    assert r.get(outs) == (0, rows[3])
    t = 3 * h
    assert r.step(t, two.stop_time + 10.0 - t) == 0  # far beyond the table
    assert r.get(outs) == (0, rows[-1]) and rows[-1] != rows[0]
    r.free()
