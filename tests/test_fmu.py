"""FMI 2.0 and FMI 3.0 CS FMUs: the pendulum plant and the pendulum controllers.

One module for both versions: the tests that are the same for FMI 2 and FMI 3 are
parametrised over the version (``version``); the version-specific ones say so in their name.

Static validity (fmpy validate, every FMI function exported, unique value references, one
independent variable in FMI 3, buildDescription.xml, Float32 where the controller runs in
float32), strict builds with gcc and clang, numerics (plant vs solve_ivp and energy,
controllers vs the float64 reference), fmpy.simulate_fmu against the project's own master
(identical trajectories), and the behaviour of the shared layer (interleaved instances of one
loaded binary, FMU states, GUID / instantiation token, time checks, NaN, clamping, Reset,
tunable parameters, resource locations), and source FMUs rebuilt with CMake (``fmpy compile``)
giving bit-identical trajectories.
"""

from __future__ import annotations

import dataclasses
import html
import math
import shutil
import subprocess
import zipfile
from ctypes import byref, c_char_p, c_double, c_float, c_int, c_uint
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import require_tool
from fmu_raw import NO_LOGGER, NO_UPDATE, Raw, Raw3, raw

from smfc_fmi.build import fmu as fmub
from smfc_fmi.errors import BuildError, DescriptionError, SimulationError
from smfc_fmi.paths import runtime_dir
from smfc_fmi.reference import ReferenceController
from smfc_fmi.sim.fmu_component import FmuComponent
from smfc_fmi.sim.loop import closed_loop

KINDS = ("fuzzy_gain", "conventional", "adaptive_gain")
VERSIONS = (2, 3)
#: constant controller inputs of the comparisons (inside every declared range)
CONST_IN = {"theta": 0.3, "dtheta": -0.5, "theta_d": 0.1, "dtheta_d": 0.2, "ddtheta_d": 0.05}
#: the fmi2 functions of a co-simulation FMU, the fmi3 functions of fmi3Functions.h
N_FMI2_CS_FUNCTIONS = 34
N_FMI3_FUNCTIONS = 75


@pytest.fixture(scope="module")
def out_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("fmus")


@pytest.fixture(scope="module")
def plant(out_dir: Path) -> Path:
    """The FMI 2 pendulum plant."""
    return fmub.build_plant_fmu("pendulum", out_dir)


@pytest.fixture(scope="module")
def controllers(out_dir: Path, pendulum_plans: dict) -> dict[str, Path]:
    """The three FMI 2 pendulum controllers (float64)."""
    return {k: fmub.build_controller_fmu(pendulum_plans[k], out_dir / f"{k}.fmu")
            for k in KINDS}


@pytest.fixture(scope="module")
def fmus(out_dir: Path, plant: Path, controllers: dict[str, Path],
         pendulum_plans: dict) -> dict[str, Path]:
    """Per version the plant and the adaptive controller (float64; FMI 3 also float32)."""
    plan = pendulum_plans["adaptive_gain"]
    return {
        "plant3": fmub.build_plant_fmu("pendulum", out_dir / "p3", fmi_version=3),
        "ctrl3": fmub.build_controller_fmu(plan, out_dir / "c3.fmu", fmi_version=3),
        "ctrl3_f32": fmub.build_controller_fmu(plan, out_dir / "c3f.fmu", numeric="float32",
                                               fmi_version=3),
        "plant2": plant,
        "ctrl2": controllers["adaptive_gain"],
    }


@pytest.fixture(scope="module")
def unzipped(fmus: dict[str, Path], controllers: dict[str, Path],
             tmp_path_factory: pytest.TempPathFactory) -> dict[str, str]:
    from fmpy import extract

    base = tmp_path_factory.mktemp("unzipped")
    paths = {**fmus, "fuzzy_gain": controllers["fuzzy_gain"],
             "conventional": controllers["conventional"]}
    out = {k: extract(str(p), str(base / k)) for k, p in paths.items()}
    return {**out, "pendulum": out["plant2"], "adaptive_gain": out["ctrl2"]}


def _ref_inputs(plan: Any, values: dict[str, float]) -> list[float]:
    return [values[q.name] for q in plan.inputs]


def _plant_key(version: int) -> str:
    return f"plant{version}"


def _ctrl_key(version: int) -> str:
    """The adaptive controller of each version (float64)."""
    return f"ctrl{version}"


# -- static checks ------------------------------------------------------------------------------
@pytest.mark.parametrize("version", VERSIONS)
def test_validate(version: int, fmus: dict[str, Path], controllers: dict[str, Path]) -> None:
    from fmpy.validation import validate_fmu

    paths = ({"plant2": fmus["plant2"], **controllers} if version == 2 else
             {k: fmus[k] for k in ("plant3", "ctrl3", "ctrl3_f32")})
    for key, p in paths.items():
        assert validate_fmu(str(p)) == [], key


def test_fmpy_validate_cli(fmus: dict[str, Path]) -> None:
    fmpy_cli = require_tool("fmpy")
    for key in ("plant3", "ctrl3_f32", "ctrl2"):
        proc = subprocess.run([fmpy_cli, "validate", str(fmus[key])], capture_output=True,
                              text=True)
        assert proc.returncode == 0 and "No problems found" in proc.stdout, (key, proc.stdout)


def _exported(so: Path) -> list[str]:
    nm = require_tool("nm")
    out = subprocess.run([nm, "-D", "--defined-only", str(so)], capture_output=True, text=True,
                         check=True).stdout
    return [ln.split()[-1] for ln in out.splitlines() if " T " in ln]


@pytest.mark.parametrize("version", VERSIONS)
def test_exports_every_fmi_function(version: int, unzipped: dict[str, str]) -> None:
    """FMI 2: the 34 co-simulation functions; FMI 3: every function of fmi3Functions.h; the
    model_* functions stay hidden, names are unprefixed."""
    if version == 2:
        for key in ("pendulum", "adaptive_gain"):
            funcs = _exported(next(Path(unzipped[key], "binaries", "linux64").glob("*.so")))
            assert len([f for f in funcs if f.startswith("fmi2")]) == N_FMI2_CS_FUNCTIONS
            assert all(f.startswith("fmi2") for f in funcs), funcs  # model_* stay hidden
        return
    header = (fmub.fmi_headers_dir() / "fmi3Functions.h").read_text()
    declared = {ln.split("fmi3")[1].split("TYPE")[0] for ln in header.splitlines()
                if ln.startswith("FMI3_Export")}
    assert len(declared) == N_FMI3_FUNCTIONS
    for key in ("plant3", "ctrl3_f32"):
        funcs = _exported(next(Path(unzipped[key], "binaries", "x86_64-linux").glob("*.so")))
        assert {f[4:] for f in funcs} == declared, key  # unprefixed, nothing else exported


def test_archive_layout_fmi2(plant: Path, controllers: dict[str, Path]) -> None:
    with zipfile.ZipFile(controllers["adaptive_gain"]) as zf:
        names = set(zf.namelist())
        doc = zf.read("documentation/index.html").decode()
        xml = zf.read("modelDescription.xml").decode()
    ident = "pendulum_adaptive_gain"
    assert {"modelDescription.xml", f"binaries/linux64/{ident}.so", "sources/model.c",
            "sources/smfc_fmi2.c", f"sources/{ident}.c", "sources/fmi2Functions.h"} <= names
    assert "t0 + k*T" in doc and "[t, t+h)" in doc
    assert html.escape(fmub.FMU_STATE_NOTE) in doc
    assert '<File name="smfc_fmi2.c"/>' in xml
    assert '<DefaultExperiment startTime="0.0" stepSize="0.001"/>' in xml


def test_model_description_fmi3(fmus: dict[str, Path]) -> None:
    from fmpy import read_model_description

    md = read_model_description(str(fmus["ctrl3_f32"]))
    assert md.fmiVersion == "3.0" and md.guid.startswith("{")
    indep = [v for v in md.modelVariables if v.causality == "independent"]
    assert [(v.name, v.type, v.valueReference) for v in indep] == [("time", "Float64", 0)]
    vrs = [v.valueReference for v in md.modelVariables]
    assert len(vrs) == len(set(vrs))
    assert {v.type for v in md.modelVariables if v.causality != "independent"} == {"Float32"}
    assert {v.type for v in read_model_description(str(fmus["ctrl3"])).modelVariables} == \
        {"Float64"}
    plant = read_model_description(str(fmus["plant3"]))
    assert [v.valueReference for v in plant.modelVariables if v.name == "time"] == [9]
    theta = next(v for v in md.modelVariables if v.name == "theta")
    assert float(np.float32(theta.max)) == float(np.float32(math.pi))  # rounded to float32
    with zipfile.ZipFile(fmus["ctrl3_f32"]) as zf:
        names = set(zf.namelist())
        bd = zf.read("sources/buildDescription.xml").decode()
        doc = zf.read("documentation/index.html").decode()
    assert "binaries/x86_64-linux/pendulum_adaptive_gain.so" in names
    assert {"sources/smfc_fmi3.c", "sources/smfc_fmu_core.c", "sources/fmi3Functions.h",
            "sources/model.c", "sources/smfc_fmu_config.h"} <= names
    assert '<SourceFile name="smfc_fmi3.c"/>' in bd and "FMI3_FUNCTION_PREFIX" in bd
    assert "Bad inputs" in doc and "instantiationToken" in doc and "t0 + k*T" in doc


@pytest.mark.parametrize("version", VERSIONS)
def test_strict_build_gcc_and_clang(version: int, tmp_path: Path, pendulum_plans: dict) -> None:
    """The layer, plant and a controller build with the strict flags on both compilers."""
    for cc in ("gcc", "clang"):
        path = require_tool(cc)
        fmub.build_plant_fmu("pendulum", tmp_path / cc, cc=path, fmi_version=version)
        fmub.build_controller_fmu(pendulum_plans["fuzzy_gain"], tmp_path / cc / "c.fmu",
                                  numeric="float32", cc=path, fmi_version=version)


def test_fmu_core_headers_compile_as_cxx(tmp_path: Path) -> None:
    """c_runtime/fmu/ headers have extern "C" guards: a C++ caller links to the C symbols."""
    cxx = require_tool("clang++")
    src = tmp_path / "probe.cpp"
    src.write_text('#include "smfc_fmu_core.h"\n'
                   "int probe(smfc_fmu *c, void **s) { return smfc_fmu_free_state(c, \"x\", s); }\n")
    subprocess.run([cxx, "-std=c++11", "-Wall", "-Wextra", "-Werror",
                    f"-I{runtime_dir() / 'fmu'}", "-c", str(src), "-o", str(tmp_path / "p.o")],
                   check=True, capture_output=True, text=True)
    undefined = subprocess.run([require_tool("nm"), "-u", str(tmp_path / "p.o")],
                               capture_output=True, text=True, check=True).stdout.split()
    assert "smfc_fmu_free_state" in undefined  # not a mangled C++ name


def test_deterministic_and_cached(tmp_path: Path, monkeypatch, pendulum_plans: dict) -> None:
    a = fmub.build_controller_fmu(pendulum_plans["conventional"], tmp_path / "a.fmu")
    b = fmub.build_controller_fmu(pendulum_plans["conventional"], tmp_path / "b.fmu")
    xml = [zipfile.ZipFile(p).read("modelDescription.xml") for p in (a, b)]
    assert xml[0] == xml[1]
    assert fmub.controller_guid(pendulum_plans["conventional"]) in xml[0].decode()
    monkeypatch.setenv("SMFC_CACHE", str(tmp_path / "cache"))
    p1 = fmub.plant_fmu("pendulum")
    mtime = p1.stat().st_mtime_ns
    assert fmub.plant_fmu("pendulum") == p1 and p1.stat().st_mtime_ns == mtime
    assert p1.parent.parent == tmp_path / "cache"


@pytest.mark.unit
def test_bad_fmi_version(pendulum_plans: dict, tmp_path: Path) -> None:
    with pytest.raises(BuildError, match="fmi_version"):
        fmub.build_controller_fmu(pendulum_plans["conventional"], tmp_path / "x.fmu",
                                  fmi_version=1)


@pytest.mark.unit
@pytest.mark.parametrize("version", VERSIONS)
def test_unknown_numeric_fmu_refused_before_compiling(version: int, pendulum_plans: dict,
                                                      tmp_path: Path) -> None:
    """An unknown numeric: a DescriptionError naming it, never a compiler error (fixed-point
    FMUs are built: tests/test_fmu_fixed.py)."""
    with pytest.raises(DescriptionError) as exc:
        fmub.build_controller_fmu(pendulum_plans["fuzzy_gain"], tmp_path / "q.fmu",
                                  numeric="q8.8", fmi_version=version)
    assert (exc.value.field, exc.value.value) == ("numeric", "q8.8")
    assert not (tmp_path / "q.fmu").exists()


# -- numerics -----------------------------------------------------------------------------------
def test_plant_free_response(plant: Path) -> None:
    from scipy.integrate import solve_ivp

    h, stop = 0.01, 10.0
    c = FmuComponent(plant, "free")
    try:
        ts, xs = [0.0], [c.get(["theta", "dtheta"])]
        for k in range(int(round(stop / h))):
            c.set({"u": 0.0})
            c.do_step(k * h, h)
            ts.append((k + 1) * h)
            xs.append(c.get(["theta", "dtheta"]))
    finally:
        c.close()
    x = np.array(xs)
    sol = solve_ivp(lambda t, y: [y[1], 9.8 * math.sin(y[0])], (0.0, stop), [0.0, 0.2],
                    method="DOP853", rtol=1e-13, atol=1e-13, t_eval=ts)
    assert np.abs(sol.y.T - x).max() < 1e-6  # measured 1.0e-10 (RK4, dt_max = 1e-3)
    energy = 0.5 * x[:, 1] ** 2 + 9.8 * np.cos(x[:, 0])
    assert np.abs(energy - energy[0]).max() < 1e-9  # measured 1.2e-11 over 10 s
    assert x[-1, 0] > 2 * math.pi  # it did fall over (upright is unstable)


def test_plant_substeps_independent_of_h(plant: Path) -> None:
    """n = ceil(h/dt_max) substeps: one 0.01 step equals 10 internal 1e-3 steps."""
    a, b = FmuComponent(plant, "a"), FmuComponent(plant, "b")
    try:
        a.do_step(0.0, 0.01)
        for k in range(10):
            b.do_step(k * 0.001, 0.001)
        assert a.get(["theta", "dtheta"]) == pytest.approx(b.get(["theta", "dtheta"]),
                                                           abs=1e-15)
    finally:
        a.close()
        b.close()


@pytest.mark.parametrize("kind", KINDS)
def test_controller_simulate_matches_reference(kind: str, controllers, pendulum_plans) -> None:
    """fmpy.simulate_fmu with constant inputs: row k is the reference's output of sample k.

    fmpy records the outputs after doStep(t_k, h); at t_{k+1} the FMU computes them on demand
    from the inputs still set (those of t_k, equal here) and x_{k+1}, which is exactly the
    reference's sample k+1.
    """
    import fmpy

    plan = pendulum_plans[kind]
    names = plan.names("outputs")
    res = fmpy.simulate_fmu(str(controllers[kind]), stop_time=0.2, output_interval=1e-3,
                            start_values=CONST_IN, output=names)
    ref = ReferenceController(plan)
    want = np.array([ref.step(_ref_inputs(plan, CONST_IN))[0] for _ in range(len(res))])
    got = np.array([[row[n] for n in names] for row in res])
    assert len(res) == 201
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)


@pytest.mark.parametrize("kind", KINDS)
def test_controller_lockstep_feedthrough(kind: str, controllers, pendulum_plans, pendulum):
    """Set inputs at t_k, read outputs: u_k with no delay, equal to the reference."""
    plan = pendulum_plans[kind]
    names = plan.names("outputs")
    ref = ReferenceController(plan)
    T = plan.sample_time
    c = FmuComponent(controllers[kind], "ls")
    try:
        worst = 0.0
        for k in range(300):
            t = k * T
            ins = {"theta": 0.4 * math.sin(3 * t), "dtheta": 1.2 * math.cos(3 * t)}
            ins.update({n: f(t) for n, f in pendulum.REFERENCES.items()})
            c.set(ins)
            got = c.get(names)
            want = ref.step(_ref_inputs(plan, ins))[0]
            worst = max(worst, max(abs(a - b) for a, b in zip(got, want)))
            c.do_step(t, T)
        assert worst <= 1e-12
    finally:
        c.close()


@pytest.mark.parametrize("version", VERSIONS)
def test_controller_multi_sample_step_holds_outputs(version: int, fmus, pendulum_plans) -> None:
    """doStep over 2.5 T runs samples 0, 1, 2; outputs are held until the next instant."""
    plan = pendulum_plans["adaptive_gain"]
    T = plan.sample_time
    ref = ReferenceController(plan)
    outs = [ref.step(_ref_inputs(plan, CONST_IN))[0] for _ in range(4)]
    c = FmuComponent(fmus[_ctrl_key(version)], "ms", start_values=CONST_IN)
    try:
        c.do_step(0.0, 2.5 * T)  # samples 0, 1, 2
        assert c.get(plan.names("outputs")) == pytest.approx(outs[2], abs=1e-12)  # held
        c.do_step(2.5 * T, 0.5 * T)  # reaches sample 3
        assert c.get(plan.names("outputs")) == pytest.approx(outs[3], abs=1e-12)
    finally:
        c.close()


def test_float32_controller_fmi3(fmus, pendulum_plans) -> None:
    """The Float32 FMU follows the float64 reference within float32 precision."""
    plan = pendulum_plans["adaptive_gain"]
    ref = ReferenceController(plan)
    c = FmuComponent(fmus["ctrl3_f32"], "f32", start_values=CONST_IN)
    try:
        assert c.types["u"] == "Float32"
        worst = 0.0
        for k in range(200):
            got = c.get(["u", "s", "K"])
            want = ref.step([CONST_IN[q.name] for q in plan.inputs])[0]
            worst = max(worst, max(abs(a - b) / (1 + abs(b)) for a, b in zip(got, want)))
            c.do_step(k * 1e-3, 1e-3)
        assert worst < 1e-5
    finally:
        c.close()


# -- the two masters ------------------------------------------------------------------------------
def _short_run(pendulum, stop: float = 1.0):
    run = next(r for r in pendulum.EXPERIMENT.runs if r.name == "adaptive_gain")
    return dataclasses.replace(run, stop_time=stop)


def _closed_loop(ctrl: Path, plant: Path, run) -> Any:
    c = FmuComponent(ctrl, "controller")
    p = FmuComponent(plant, "plant", start_values=run.plant.parameters)
    try:
        return closed_loop(run, c, p, 1e-3)
    finally:
        c.close()
        p.close()


@pytest.mark.parametrize("version", VERSIONS)
def test_simulate_fmu_equals_own_master(version: int, fmus, pendulum) -> None:
    """fmpy.simulate_fmu and closed_loop(FmuComponent) give identical trajectories.

    The closed loop runs both FMUs in our master. Replaying its u through simulate_fmu gives
    the plant trajectory bit for bit; replaying its controller inputs gives the controller's
    state-only output K bit for bit and u at t0 (fmpy records the other outputs after doStep,
    from the inputs of the previous step: the one-step delay of co-simulation).
    """
    import fmpy

    run = _short_run(pendulum, 10.0)  # the whole experiment: 10 000 steps
    ctrl, plant = fmus[_ctrl_key(version)], fmus[_plant_key(version)]
    traj = _closed_loop(ctrl, plant, run)
    n = len(traj.time)
    u_in = np.zeros(n, dtype=[("time", np.float64), ("u", np.float64)])
    u_in["time"], u_in["u"] = traj.time, traj["u"]
    res = fmpy.simulate_fmu(str(plant), stop_time=run.stop_time, output_interval=1e-3,
                            start_values=run.plant.parameters, input=u_in,
                            output=["theta", "dtheta"])
    assert len(res) == n
    np.testing.assert_array_equal(res["theta"], traj["theta"])
    np.testing.assert_array_equal(res["dtheta"], traj["dtheta"])
    names = ["theta", "dtheta", "theta_d", "dtheta_d", "ddtheta_d"]
    c_in = np.zeros(n, dtype=[("time", np.float64)] + [(k, np.float64) for k in names])
    c_in["time"] = traj.time
    for k in names:
        c_in[k] = traj[k]
    res = fmpy.simulate_fmu(str(ctrl), stop_time=run.stop_time, output_interval=1e-3,
                            input=c_in, output=["u", "s", "K"])
    np.testing.assert_array_equal(res["K"], traj["K"])
    assert res["u"][0] == traj["u"][0] and res["s"][0] == traj["s"][0]


def test_fmi2_and_fmi3_closed_loops_identical(fmus, pendulum) -> None:
    run = _short_run(pendulum, 0.5)
    a = _closed_loop(fmus["ctrl2"], fmus["plant2"], run)
    b = _closed_loop(fmus["ctrl3"], fmus["plant3"], run)
    for k in a.columns:
        np.testing.assert_array_equal(a[k], b[k])


# -- the shared layer ---------------------------------------------------------------------------
@pytest.mark.parametrize("version", VERSIONS)
def test_two_interleaved_instances_of_one_library(version: int, fmus, unzipped,
                                                  pendulum_plans) -> None:
    """Two instances of the same loaded binary, interleaved, equal two separate runs."""
    names = pendulum_plans["adaptive_gain"].names("outputs")
    key = _ctrl_key(version)
    d, path = unzipped[key], fmus[key]

    def inputs(i: int, k: int) -> dict[str, float]:
        return {**CONST_IN, "theta": 0.1 * i + 0.01 * k, "dtheta": 0.3 - 0.02 * k * i}

    def run(raws: list[Raw | Raw3]) -> list[list[list[float]]]:
        out: list[list[list[float]]] = [[] for _ in raws]
        for r in raws:
            r.init()
        for k in range(100):
            for i, r in enumerate(raws):
                assert r.set(inputs(i + 1, k)) == 0
                out[i].append(r.get(names)[1])
                assert r.step(k * 1e-3, 1e-3) == 0
        return out

    a, b = raw(version, path, d, name="a"), raw(version, path, d, name="b")
    assert a.dll._handle == b.dll._handle  # one loaded binary
    together = run([a, b])
    a.free()
    b.free()
    solo1 = raw(version, path, d, name="s1")
    alone1 = run([solo1])[0]
    solo1.free()
    solo2 = raw(version, path, d, name="s2")
    alone2 = run([raw(version, path, d, name="pad"), solo2])[1]
    solo2.free()
    assert together[0] == alone1 and together[1] == alone2
    assert together[0] != together[1]


@pytest.mark.parametrize("version,key", [(2, "plant2"), (2, "ctrl2"), (3, "plant3"),
                                         (3, "ctrl3_f32")])
def test_fmu_state_round_trip(version: int, key: str, fmus) -> None:
    plant = key.startswith("plant")
    names = ["theta", "dtheta"] if plant else ["u", "s", "K", "K_hat"]
    h = 1e-3
    c = FmuComponent(fmus[key], "st", start_values={} if plant else CONST_IN)
    try:
        assert c.fmi_version == version
        for k in range(50):
            c.do_step(k * h, h)
        state = c.get_fmu_state()
        blob = c.serialize_fmu_state(state)
        first = []
        for k in range(50, 100):
            c.do_step(k * h, h)
            first.append(c.get(names))
        c.set_fmu_state(state)
        assert c.time == 50 * h
        again = []
        for k in range(50, 100):
            c.do_step(k * h, h)
            again.append(c.get(names))
        assert again == first  # bit-exact
        restored = c.deserialize_fmu_state(blob)
        assert c.serialize_fmu_state(restored) == blob
        c.set_fmu_state(restored)
        third = []
        for k in range(50, 100):
            c.do_step(k * h, h)
            third.append(c.get(names))
        assert third == first
        c.free_fmu_state(state)
        c.free_fmu_state(restored)
        with pytest.raises(SimulationError, match="expected"):
            c.deserialize_fmu_state(blob[:-1])
        bad = bytearray(blob)
        bad[-1] ^= 1
        with pytest.raises(SimulationError, match="corrupted"):
            c.deserialize_fmu_state(bytes(bad))
    finally:
        c.close()


def test_guid_mismatch_fails_fmi2(plant: Path, unzipped) -> None:
    with pytest.raises(Exception, match="Failed to instantiate"):
        Raw(plant, unzipped["pendulum"], guid="{00000000-0000-0000-0000-000000000000}")


def test_instantiate_checks_type_and_logger_fmi2(plant: Path, unzipped) -> None:
    from fmpy import read_model_description

    r = Raw(plant, unzipped["pendulum"])
    guid = read_model_description(str(plant)).guid.encode()
    inst = r.dll.fmi2Instantiate
    assert inst(b"me", 0, guid, b"", byref(r.cb), 0, 0) is None  # fmi2ModelExchange
    assert any("co-simulation only" in m for _, _, m in r.messages)
    assert inst(b"x", 1, guid, b"", None, 0, 0) is None
    r.free()


def test_token_mismatch_fmi3(fmus, unzipped) -> None:
    with pytest.raises(Exception, match="Failed to instantiate"):
        Raw3(fmus["plant3"], unzipped["plant3"], token="{00000000-0000-0000-0000-000000000000}")
    r = Raw3(fmus["plant3"], unzipped["plant3"])
    tok = r.token.encode()
    assert r.dll.fmi3InstantiateModelExchange(b"me", tok, None, False, True, None, r.cb) is None
    inst = r.dll.fmi3InstantiateCoSimulation
    assert inst(b"x", b"{bad}", None, False, True, False, False, None, 0, None, r.cb,
                NO_UPDATE) is None
    assert inst(b"x", tok, None, False, True, True, False, None, 0, None, r.cb,
                NO_UPDATE) is None  # eventModeUsed
    quiet = inst(b"x", tok, None, False, True, False, False, None, 0, None, NO_LOGGER, NO_UPDATE)
    assert quiet is not None  # no logger: allowed in FMI 3, the FMU just stays silent
    r.dll.fmi3FreeInstance(quiet)
    msgs = " ".join(m for _, _, m in r.messages)
    assert "co-simulation only" in msgs and "does not match" in msgs and "eventModeUsed" in msgs
    r.free()


def test_do_step_checks_time_and_h_fmi2(plant: Path, unzipped) -> None:
    r = Raw(plant, unzipped["pendulum"])
    assert r.step(0.0, 0.01) == 3  # before initialisation
    r.init()
    assert r.step(0.0, 0.0) == 3
    assert r.step(0.0, -0.01) == 3
    assert r.step(0.5, 0.01) == 3  # wrong communication point
    assert any("does not match" in m for _, _, m in r.messages)
    assert r.step(0.0, 0.1) == 0
    assert r.step(0.1 + 3e-17, 0.1) == 0  # fmpy-style jitter is tolerated
    tl = c_double()
    assert r.dll.fmi2GetRealStatus(r.c, 2, byref(tl)) == 0 and tl.value == pytest.approx(0.2)
    r.free()


@pytest.mark.parametrize("version", VERSIONS)
def test_discard_on_nonfinite_plant_state(version: int, fmus, unzipped) -> None:
    """A non-finite result: Discard, nothing committed, terminated with lastSuccessfulTime =
    t; doStep refused afterwards, Terminate allowed, always logged under logStatusDiscard."""
    key = _plant_key(version)
    r = raw(version, fmus[key], unzipped[key])
    r.init()
    assert r.set({"u": 1e308}) == 0
    assert r.step_full(0.0, 1.0) == (2, True, 0.0)  # Discard: the state overflowed
    assert r.get(["theta", "dtheta"]) == (0, [0.0, 0.2])  # nothing was committed
    assert r.step(0.0, 1.0) == 3  # doStep refused after a discard ...
    assert r.terminate() == 0  # ... Terminate (or Reset / SetFMUState) allowed
    assert any(s == 2 and c == "logStatusDiscard" for s, c, _ in r.messages)
    r.free()


@pytest.mark.parametrize("version,key", [(2, "fuzzy_gain"), (3, "ctrl3_f32")])
def test_nan_input_rejected(version: int, key: str, fmus, controllers, unzipped) -> None:
    r = raw(version, {**fmus, **controllers}[key], unzipped[key], logging_on=False)
    r.init()
    assert r.set({"theta": 0.1, "dtheta": float("nan")}) == 3
    assert any(s == 3 and "dtheta" in m for s, _, m in r.messages)  # errors always log
    assert r.get(["theta"]) == (0, [0.0])  # the whole call was rejected
    assert r.set({"lam": float("inf")}) == 3
    r.free()


@pytest.mark.parametrize("version,key", [(2, "fuzzy_gain"), (3, "ctrl3_f32")])
def test_out_of_range_input_clamped(version: int, key: str, fmus, controllers,
                                    unzipped) -> None:
    r = raw(version, {**fmus, **controllers}[key], unzipped[key])
    r.init()
    assert r.set({"dtheta": 80.0}) == 1  # range (-50, 50)
    assert r.get(["dtheta"]) == (0, [50.0])
    assert any(s == 1 and c == "logStatusWarning" and "dtheta" in m for s, c, m in r.messages)
    assert r.set({"lam": 2000.0}) == 3  # parameters are checked, not clamped
    r.free()


def test_bad_inputs_fmi3(fmus, unzipped) -> None:
    """FMI 3 only: the type of a call, nValues, the read-only time and doStep's checks."""
    r = Raw3(fmus["ctrl3_f32"], unzipped["ctrl3_f32"])
    r.init()
    assert r.set({"theta": 0.1, "dtheta": float("nan")}) == 3  # whole call rejected
    assert r.get(["theta"]) == (0, [0.0])
    assert r.set({"theta": 0.1}, typ="Float64") == 3  # wrong type
    vrs, vals = (c_uint * 2)(1, 2), (c_float * 2)(0.0, 0.0)
    assert r.dll.fmi3SetFloat32(r.c, vrs, 2, vals, 1) == 3  # nValues mismatch
    tvr, tval = (c_uint * 1)(0), (c_double * 1)(1.0)
    assert r.dll.fmi3SetFloat64(r.c, tvr, 1, tval, 1) == 3  # time is read-only
    assert r.dll.fmi3GetFloat64(r.c, tvr, 1, tval, 1) == 0 and tval[0] == 0.0
    assert r.step(0.0, 0.0) == 3 and r.step(0.0, -1e-3) == 3
    assert r.step(0.5, 1e-3) == 3  # wrong communication point
    assert r.step(0.0, 1e-3) == 0 and r.step(1e-3 + 2e-17, 1e-3) == 0  # jitter ok
    assert r.step(2e-3, 1e6) == 3  # > 1e6 samples: refused, unchanged
    assert r.dll.fmi3GetFloat64(r.c, tvr, 1, tval, 1) == 0 and tval[0] == 1e-3 + 2e-17 + 1e-3
    assert r.set({"lam": 20.0}) == 0  # tunable between steps
    assert r.set({"m_hat": 2.0}) == 0
    assert r.dll.fmi3Reset(r.c) == 0
    r.init()
    assert r.get(["lam", "m_hat", "dtheta"]) == (0, [10.0, 1.0, 0.0])  # start values back
    assert all(s == 3 for s, c, _ in r.messages if c == "logStatusError")
    r.free()


def test_logging_categories_fmi2(controllers, unzipped) -> None:
    r = Raw(controllers["fuzzy_gain"], unzipped["fuzzy_gain"], logging_on=False)
    r.init()
    assert r.set({"dtheta": 80.0}) == 1
    assert r.messages == []  # logging off: warnings are only in the status
    cats = (c_char_p * 1)(b"logStatusWarning")
    assert r.dll.fmi2SetDebugLogging(r.c, 1, 1, cats) == 0
    assert r.set({"dtheta": 80.0}) == 1 and len(r.messages) == 1
    bad = (c_char_p * 1)(b"logNonsense")
    assert r.dll.fmi2SetDebugLogging(r.c, 1, 1, bad) == 3
    r.free()


def test_reset_restores_start_values_fmi2(plant: Path, unzipped) -> None:
    r = Raw(plant, unzipped["pendulum"])
    r.init({"dtheta0": 0.5, "g": 1.0})
    assert r.set({"u": 2.0}) == 0
    assert r.step(0.0, 0.1) == 0
    assert r.dll.fmi2Reset(r.c) == 0
    assert r.get(["u"])[0] == 3  # Instantiated again: no GetReal before initialisation
    r.init()
    assert r.get(["g", "dtheta0", "u", "theta", "dtheta"]) == (0, [9.8, 0.2, 0.0, 0.0, 0.2])
    assert r.step(0.0, 0.1) == 0  # time restarted at 0
    r.free()


def test_tunable_parameter_between_steps(controllers, pendulum_plans) -> None:
    plan = pendulum_plans["conventional"]
    c = FmuComponent(controllers["conventional"], "tune", start_values=CONST_IN)
    try:
        c.do_step(0.0, 1e-3)
        u0 = c.get(["u"])[0]
        c.set({"lam": 20.0})
        u1 = c.get(["u"])[0]
        ref = ReferenceController(plan)
        ref.step(_ref_inputs(plan, CONST_IN))
        ref.set_parameter("lam", 20.0)
        assert u1 != u0 and u1 == pytest.approx(ref.step(_ref_inputs(plan, CONST_IN))[0][0],
                                                abs=1e-12)
    finally:
        c.close()


def test_fixed_parameter_and_output_not_settable_fmi2(plant: Path, unzipped) -> None:
    r = Raw(plant, unzipped["pendulum"])
    assert r.get(["theta"])[0] == 3  # GetReal before initialisation
    r.init({"m": 2.0})  # allowed before ExitInitializationMode
    assert r.set({"m": 3.0}) == 3
    assert r.messages[-1][2] == "fmi2SetReal: m is not tunable after initialization"
    assert r.set({"theta": 1.0}) == 3
    assert r.get(["m"]) == (0, [2.0])
    zero = (c_uint * 0)()
    assert r.dll.fmi2GetInteger(r.c, zero, 0, (c_int * 0)()) == 0
    assert r.dll.fmi2SetInteger(r.c, (c_uint * 1)(0), 1, (c_int * 1)(1)) == 3
    assert r.dll.fmi2CancelStep(r.c) == 3
    assert r.dll.fmi2Terminate(r.c) == 0
    assert r.step(0.0, 0.1) == 3  # terminated
    r.free()


def test_initialization_mode_outputs_fmi2(plant: Path, unzipped) -> None:
    """In Initialization Mode GetReal returns consistent initial unknowns."""
    r = Raw(plant, unzipped["pendulum"])
    assert r.dll.fmi2SetupExperiment(r.c, 0, 0.0, 0.0, 0, 0.0) == 0
    assert r.dll.fmi2EnterInitializationMode(r.c) == 0
    assert r.set({"theta0": 0.25}) == 0
    assert r.get(["theta", "dtheta"]) == (0, [0.25, 0.2])
    r.free()


def test_component_errors(plant: Path) -> None:
    c = FmuComponent(plant, "err")
    try:
        with pytest.raises(SimulationError, match="does not match"):
            c.do_step(1.0, 0.1)
        with pytest.raises(SimulationError, match="unknown variable"):
            c.get(["nope"])
        with pytest.raises(SimulationError, match="not finite"):
            c.set({"u": float("nan")})
    finally:
        c.close()
    c.close()  # idempotent


def test_component_instantiate_error(plant: Path, tmp_path: Path) -> None:
    """A GUID that does not match the binary: SimulationError with the FMU's reason."""
    bad = tmp_path / "bad.fmu"
    with zipfile.ZipFile(plant) as zi, zipfile.ZipFile(bad, "w") as zo:
        for info in zi.infolist():
            data = zi.read(info)
            if info.filename == "modelDescription.xml":
                data = data.replace(b'guid="{', b'guid="{0')
            zo.writestr(info, data)
    with pytest.raises(SimulationError, match="GUID"):
        FmuComponent(bad, "bad")


def test_component_rejects_other_fmi_versions(tmp_path: Path, fmus) -> None:
    bad = tmp_path / "v1.fmu"
    with zipfile.ZipFile(fmus["plant3"]) as zi, zipfile.ZipFile(bad, "w") as zo:
        for info in zi.infolist():
            data = zi.read(info)
            if info.filename == "modelDescription.xml":
                data = data.replace(b'fmiVersion="3.0"', b'fmiVersion="1.0"')
            zo.writestr(info, data)
    with pytest.raises(Exception):  # noqa: B017 - fmpy or our check, either refuses
        FmuComponent(bad, "v1")


def test_nonfinite_output_never_ok_fmi2(controllers, unzipped) -> None:
    """An output that overflows is returned with fmi2Error (and logged), never as OK."""
    r = Raw(controllers["conventional"], unzipped["conventional"], logging_on=False)
    r.init({"g_hat": 1e308, "m_hat": 1e6})
    assert r.set({"theta": 1.5}) == 0
    status, values = r.get(["u"])
    assert status == 3 and not math.isfinite(values[0])
    assert any(s == 3 and "u is not finite" in m for s, _, m in r.messages)
    assert r.step(0.0, 1e-3) == 2  # doStep discards the non-finite step
    r.free()


def test_too_many_samples_refused_fmi2(controllers, unzipped) -> None:
    r = Raw(controllers["conventional"], unzipped["conventional"])
    r.init(CONST_IN)
    assert r.step(0.0, 2000.0) == 3  # 2e6 sample periods of 1 ms
    assert any("more than 1e6 sample periods" in m for _, _, m in r.messages)
    assert r.step(0.0, 1e-3) == 0  # unchanged, still at t = 0
    r.free()


# -- resource locations ---------------------------------------------------------------------------
@pytest.mark.parametrize("location,shown", [
    ("/tmp/x/resources/", "/tmp/x/resources/"),
    ("/tmp/x/resources", "/tmp/x/resources/"),
    ("file:///tmp/a%20b/resources", "/tmp/a b/resources/"),
    ("file://localhost/tmp/r/", "/tmp/r/"),
    ("file:/tmp/r", "/tmp/r/"),
    (None, None), ("", None), ("http://example.com/r", None), ("file:///x%zz", None),
    ("file://server/share", None), ("\x01\x02", None),
])
def test_resource_locations_fmi3(location: str | None, shown: str | None, fmus,
                                 unzipped) -> None:
    """FMI 3 accepts file: URIs (with and without trailing slash, percent-encoded) and native
    paths, and logs garbage without failing (FMI 2: the next test)."""
    r = Raw3(fmus["plant3"], unzipped["plant3"], resource=location)
    assert r.c is not None
    msgs = [m for _, _, m in r.messages]
    if shown is None:
        assert any("is not usable; ignored" in m for m in msgs), msgs
    else:
        assert f"resources: {shown} (not used by this FMU)" in msgs, msgs
    r.init()
    assert r.step(0.0, 1e-3) == 0  # usable either way
    r.free()


def test_resource_location_uris_fmi2(fmus) -> None:
    from fmpy.fmi2 import fmi2CallbackFunctions

    c = FmuComponent(fmus["plant2"], "res", logging_on=True)
    try:
        assert any(m.startswith("resources: ") and m.endswith("resources/ (not used by this FMU)")
                   for _, _, m in c.messages)  # fmpy: file:///.../resources, no slash
        cb: fmi2CallbackFunctions = c._callbacks
        inst = c._fmu.dll.fmi2Instantiate
        guid = c.model_description.guid.encode()
        for loc in (b"file:///tmp/a%20b/", b"\x01\x02 garbage", None):
            comp = inst(b"x", 1, guid, loc, byref(cb), 0, 1)
            assert comp is not None
            c._fmu.dll.fmi2FreeInstance(comp)
        msgs = [m for _, _, m in c.messages]
        assert "resources: /tmp/a b/ (not used by this FMU)" in msgs
        assert sum("is not usable" in m for m in msgs) == 2
    finally:
        c.close()


# -- source FMUs ----------------------------------------------------------------------------------
def _trajectory(ctrl: Path, plant: Path, pendulum) -> Any:
    return _closed_loop(ctrl, plant, _short_run(pendulum, 0.3))


@pytest.mark.parametrize("version", VERSIONS)
def test_rebuilt_source_fmu_matches_shipped(version: int, fmus, pendulum, tmp_path) -> None:
    """CMake (fmpy's build_platform_binary, what `fmpy compile` runs) rebuilds working
    binaries from sources/ only; their trajectories are bit-identical to the shipped ones."""
    require_tool("cmake")
    ctrl, plant = fmus[_ctrl_key(version)], fmus[_plant_key(version)]
    new_ctrl = fmub.rebuild_from_sources(ctrl, tmp_path / "ctrl.fmu")
    new_plant = fmub.rebuild_from_sources(plant, tmp_path / "plant.fmu")
    plat = fmub.platform_dir(version)
    for old, new in ((ctrl, new_ctrl), (plant, new_plant)):
        with zipfile.ZipFile(old) as a, zipfile.ZipFile(new) as b:
            so = [n for n in a.namelist() if n.startswith(f"binaries/{plat}/")]
            assert so and so == [n for n in b.namelist() if n.startswith("binaries/")]
            assert a.read(so[0]) != b.read(so[0])  # really a different build
    want = _trajectory(ctrl, plant, pendulum)
    got = _trajectory(new_ctrl, new_plant, pendulum)
    for k in want.columns:
        np.testing.assert_array_equal(got[k], want[k])


def test_fmpy_compile_cli_fmi3(fmus, tmp_path: Path, pendulum) -> None:
    """`fmpy compile` itself, on a copy of the FMI 3 controller: loads without prefix flags."""
    require_tool("cmake")
    fmpy_cli = require_tool("fmpy")
    copy = tmp_path / "c3.fmu"
    shutil.copyfile(fmus["ctrl3"], copy)
    proc = subprocess.run([fmpy_cli, "compile", str(copy)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    want = _trajectory(fmus["ctrl3"], fmus["plant3"], pendulum)
    got = _trajectory(copy, fmus["plant3"], pendulum)
    np.testing.assert_array_equal(got["u"], want["u"])


def test_bad_inputs_markdown_matches_documentation(fmus) -> None:
    md = fmub.bad_inputs_markdown()
    assert md.count("\n") == len(fmub.BAD_INPUTS) + 2
    assert md in (Path(__file__).parent.parent / "README.md").read_text()  # README: the same
    with zipfile.ZipFile(fmus["ctrl2"]) as zf:
        doc = zf.read("documentation/index.html").decode()
    for situation, status, _ in fmub.BAD_INPUTS:
        assert html.escape(situation) in doc and f"<td>{html.escape(status)}</td>" in doc
