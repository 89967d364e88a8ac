"""Systems (describe/system.py, sim/system_master.py): several controllers, plants, sources and
channels in one run; exchange order from the declared feedthrough; Gauss–Seidel and Jacobi."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from smfc_fmi.describe import Controller
from smfc_fmi.describe.experiment import Plant
from smfc_fmi.describe.system import Channel, Fault, Noise, Source, System, plant_feedthrough
from smfc_fmi.errors import DescriptionError
from smfc_fmi.sim.system_master import ChannelComponent, SourceComponent
from smfc_fmi.spec_file import load_spec

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "pendulum_fuzzy_gain.py"
TWO = ROOT / "examples" / "two_pendulums.py"


@pytest.fixture(scope="module")
def two() -> System:
    system = load_spec(TWO).experiment.runs[0]
    assert isinstance(system, System)
    return system


def _gain(name: str = "k") -> Controller:
    c = Controller(name, sample_time=1e-3)
    c.output("y", 2.0 * c.input("x"))
    return c


# -- description ------------------------------------------------------------------------------
def test_order_from_feedthrough(two: System) -> None:
    # plants have no feedthrough (dependencies []), so they come first; each channel after its
    # source, each controller after its channel and the reference
    assert two.order == ("pend1", "pend2", "ref", "ctrl2", "sensor1", "ctrl1", "torque2")
    assert plant_feedthrough(Plant("pendulum")) == set()
    assert two.step == 1e-3


def test_parameter_overrides(two: System) -> None:
    pend2 = two.parts["pend2"]
    assert isinstance(pend2, Plant)
    assert pend2.parameters["g"] == 9.81 and pend2.parameters["m"] == 1.5
    assert two.controller_parameters("ctrl2") == {"m_hat": 1.5}
    assert two.controller_parameters("ctrl1") == {}
    original = two.components["pend2"]
    assert isinstance(original, Plant) and "g" not in original.parameters  # as given
    again = replace(two, parameters={"pend2.m": 2.0})
    p2 = again.parts["pend2"]
    assert isinstance(p2, Plant) and p2.parameters["m"] == 2.0 and "g" not in p2.parameters


def test_algebraic_loop_names_the_cycle() -> None:
    with pytest.raises(DescriptionError) as e:
        System("loop", {"a": _gain("a"), "b": _gain("b")},
               [("a.y", "b.x"), ("b.y", "a.x")], 1.0)
    assert "a -> b -> a" in str(e.value) or "b -> a -> b" in str(e.value)
    assert "algebraic loop" in str(e.value)
    # a plant without feedthrough breaks the loop
    ok = System("ok", {"k": _gain(), "f": Channel(), "p": Plant("pendulum")},
                [("p.theta", "f.in"), ("f.out", "k.x"), ("k.y", "p.u")], 1.0)
    assert ok.order == ("p", "f", "k")


@pytest.mark.parametrize("conns, match", [
    ([("p.theta", "k.x"), ("p.dtheta", "k.x")], "fed twice"),
    ([("p.nope", "k.x")], "not an output of p"),
    ([("p.theta", "k.nope")], "not an input of k"),
    ([("q.theta", "k.x")], "no component 'q'"),
    ([], "k.x"),  # the controller input stays unconnected
    ([("ptheta", "k.x")], "component.port"),
])
def test_bad_connections(conns: list, match: str) -> None:
    with pytest.raises(DescriptionError, match=match):
        System("s", {"k": _gain(), "p": Plant("pendulum")}, conns, 1.0)


def test_bad_systems() -> None:
    comps = {"k": _gain(), "p": Plant("pendulum"), "r": Source({"w": math.sin})}
    conns = [("p.theta", "k.x")]
    with pytest.raises(DescriptionError, match="only controllers and plants"):
        System("s", comps, conns, 1.0, parameters={"r.w": 1.0})
    with pytest.raises(DescriptionError, match="not a parameter of controller k"):
        System("s", comps, conns, 1.0, parameters={"k.gain": 1.0})
    with pytest.raises(DescriptionError, match="is not a variable of plant"):
        System("s", comps, conns, 1.0, parameters={"p.mass": 1.0})
    with pytest.raises(DescriptionError, match="whole number of macro steps"):
        System("s", comps, conns, 1.0005)
    with pytest.raises(DescriptionError, match="must be one of"):
        System("s", comps, conns, 1.0, master="parallel")
    with pytest.raises(DescriptionError, match="not an output of a Controller"):
        System("s", comps, conns, 1.0, surfaces={"s": "p.theta"}, boundary=0.1)
    with pytest.raises(DescriptionError, match="must be > 0"):
        System("s", comps, conns, 1.0, surfaces=["k.y"])
    with pytest.raises(DescriptionError, match="gives no boundary"):
        System("s", comps, conns, 1.0, surfaces={"s1": "k.y"}, boundary={"s2": 1.0})
    slow = Controller("slow", sample_time=2e-3)
    slow.output("y", slow.input("x"))
    with pytest.raises(DescriptionError, match="sample times"):
        System("s", {**comps, "z": slow}, [*conns, ("p.theta", "z.x")], 1.0)
    with pytest.raises(DescriptionError, match="expected a Controller"):
        System("s", {**comps, "bad": 3.0}, conns, 1.0)  # type: ignore[dict-item]
    with pytest.raises(DescriptionError, match="connects unit"):
        System("s", {"k": _unit_gain(), "p": Plant("pendulum")}, [("p.theta", "k.x")], 1.0)


def _unit_gain() -> Controller:
    c = Controller("k", sample_time=1e-3)
    c.output("y", c.input("x", unit="m"))
    return c


def test_labelled_metrics_names(two: System) -> None:
    assert two.tracks() == {"theta1": ("pend1.theta", "ref.theta_d"),
                            "theta2": ("pend2.theta", "ref.theta_d")}
    assert two.ports_of("surfaces") == {"s1": "ctrl1.s", "s2": "ctrl2.s"}
    s = System("s", {"k": _gain(), "p": Plant("pendulum")}, [("p.theta", "k.x")], 1.0,
               control=["k.y"])
    assert s.ports_of("control") == {"k_y": "k.y"}


# -- sources and channels (pure Python) ------------------------------------------------------
def test_noise_is_seeded_and_order_free() -> None:
    a, b = Noise(0.5, seed=3, period=0.01), Noise(0.5, seed=3, period=0.01)
    late = [b(t) for t in (0.995, 0.5, 0.0)]  # the other order: the table grows at once
    assert [a(0.0), a(0.5), a(0.995)] == late[::-1]
    z = np.random.default_rng(3).standard_normal(100)
    assert a(0.5) == 0.5 * z[50] and a(0.509) == 0.5 * z[50] and a(0.51) == 0.5 * z[51]
    assert Noise(0.5, seed=4, period=0.01)(0.5) != a(0.5)
    with pytest.raises(DescriptionError, match="noise.seed"):
        Noise(1.0, seed=-1, period=0.1)


def test_csv_source_holds_rows(tmp_path: Path) -> None:
    p = tmp_path / "d.csv"
    p.write_text("time,w,v\n0,1.5,0\n0.5,-2,1\n1.0,3,2\n")
    src = Source.csv(p, columns=["w"])
    fn = src.outputs["w"]
    assert [fn(0.0), fn(0.2), fn(0.5), fn(0.7), fn(5.0)] == [1.5, 1.5, -2.0, -2.0, 3.0]
    assert list(Source.csv(p).outputs) == ["w", "v"]
    with pytest.raises(DescriptionError, match="no such column"):
        Source.csv(p, columns=["x"])
    (tmp_path / "bad.csv").write_text("time,w\n0,1\n0,2\n")
    with pytest.raises(DescriptionError, match="strictly increasing"):
        Source.csv(tmp_path / "bad.csv")


def test_channel_faults() -> None:
    def run(ch: Channel, xs: list[float]) -> list[float]:
        comp, out = ChannelComponent(ch, 0.5), []
        for k, x in enumerate(xs):
            comp.set({"in": x})
            out.append(comp.get(["out"])[0])
            comp.do_step(k * 0.5, 0.5)
        return out

    xs = [1.0, 2.0, 3.0, 4.0]
    assert run(Channel(lambda t: 10 * t), xs) == [1.0, 7.0, 13.0, 19.0]
    assert run(Channel(fault=Fault(1.0, 9.0)), xs) == [1.0, 2.0, 9.0, 9.0]
    assert run(Channel(fault=Fault(1.0)), xs) == [1.0, 2.0, 2.0, 2.0]  # stuck at the last value
    # stuck for 1 s (t = 1.0 and 1.5), then working again
    assert run(Channel(fault=Fault(1.0, duration=1.0)), xs + [5.0]) == [1.0, 2.0, 2.0, 2.0, 5.0]
    dead = run(Channel(fault=Fault(0.5, math.nan)), xs)
    assert dead[0] == 1.0 and all(math.isnan(v) for v in dead[1:])
    src = SourceComponent(Source({"w": lambda t: t}), 0.1)
    src.do_step(0.0, 0.1)
    src.do_step(0.1, 0.1000001)  # the master's step does not move the source's grid
    assert src.get(["w"]) == [2 * 0.1]
    with pytest.raises(DescriptionError, match="fault.value"):
        Fault(1.0, math.inf)


# -- simulation (FMUs and SIL) ---------------------------------------------------------------
@pytest.mark.c
def test_single_run_through_the_system_master_is_bit_identical(tmp_path: Path) -> None:
    from smfc_fmi.sim.run import cosimulate
    from smfc_fmi.sim.system_master import run_system

    run = replace(load_spec(EXAMPLE).experiment.runs[0], stop_time=1.0)
    a = cosimulate(run, run.controller.lower(), tmp_path, log=lambda s: None)
    b = run_system(run.system())
    for col, port in [("theta", "plant.theta"), ("dtheta", "plant.dtheta"), ("u", "controller.u"),
                      ("s", "controller.s"), ("K", "controller.K"),
                      ("theta_d", "references.theta_d")]:
        assert np.array_equal(a[col], b[port]), col


@pytest.fixture(scope="module")
def two_runs(two: System) -> dict:
    from smfc_fmi.sim.system_master import run_system

    return {"gs": run_system(two), "jacobi": run_system(two.with_master("jacobi")),
            "sil": run_system(two, "sil")}


@pytest.mark.c
def test_two_loops_exchange_order(two: System, two_runs: dict) -> None:
    gs, ja = two_runs["gs"], two_runs["jacobi"]
    noise = two.components["sensor1"].add
    t = gs.time
    n1 = np.array([noise(k * 1e-3) for k in range(len(t))])
    # Gauss-Seidel: the sensor reads the plant at the same sample
    assert np.array_equal(gs["sensor1.out"], 1.0 * gs["pend1.theta"] + n1)
    # Jacobi: each feedthrough link adds one macro step
    assert np.array_equal(ja["sensor1.out"][1:], 1.0 * ja["pend1.theta"][:-1] + n1[1:])
    assert np.array_equal(ja["torque2.out"][2:],
                          ja["ctrl2.u"][1:-1] + (t[2:] >= 1.0 - 1e-9) * 0.5)
    # SIL float64 against the FMUs: the same C, the same values
    for k in gs.columns:
        assert np.array_equal(gs[k], two_runs["sil"][k]), k
    assert not np.any(two_runs["sil"]["ctrl1.flags"])


@pytest.mark.c
def test_jacobi_vs_gauss_seidel_numbers(two_runs: dict) -> None:
    """The numbers README "Systems" quotes for examples/two_pendulums.py."""
    gs, ja = two_runs["gs"], two_runs["jacobi"]
    d1 = float(np.max(np.abs(gs["pend1.theta"] - ja["pend1.theta"])))
    d2 = float(np.max(np.abs(gs["pend2.theta"] - ja["pend2.theta"])))
    assert f"{d1:.2e} {d2:.2e}" == "1.19e-03 1.47e-03"


@pytest.mark.c
def test_example_jacobi_difference(example_run) -> None:
    """README "Systems": the pendulum example's fuzzy_gain run, Jacobi against the run's
    Gauss-Seidel co-simulation (its CSV): |dtheta| <= 3.7e-4 rad."""
    from smfc_fmi.sim.loop import Trajectory
    from smfc_fmi.sim.system_master import run_system

    run = load_spec(EXAMPLE).experiment.run("fuzzy_gain")
    gs = Trajectory.read_csv(example_run.out / "fuzzy_gain.csv")
    ja = run_system(run.system().with_master("jacobi"))
    assert f"{float(np.max(np.abs(gs['theta'] - ja['plant.theta']))):.2e}" == "3.71e-04"


@pytest.mark.c
def test_metrics_per_label(two: System, two_runs: dict) -> None:
    from smfc_fmi.sim.metrics import summarize_system

    m = summarize_system(two, two_runs["gs"])
    assert sorted(m) == sorted(f"{k}_{x}" for k, xs in [
        ("iae", ("theta1", "theta2")), ("final_abs_error", ("theta1", "theta2")),
        ("reaching_time", ("s1", "s2")), ("chattering", ("u1", "u2")),
        ("max_abs_u", ("u1", "u2"))] for x in xs)
    gs = two_runs["gs"]
    assert m["max_abs_u_u2"] == float(np.max(np.abs(gs["ctrl2.u"])))
    assert m["reaching_time_s2"] is not None and m["reaching_time_s2"] < m["reaching_time_s1"]


@pytest.mark.c
def test_noise_seed_and_overrides_change_the_run(two: System, two_runs: dict) -> None:
    from smfc_fmi.sim.system_master import run_system

    same = run_system(two)
    assert np.array_equal(same["pend1.theta"], two_runs["gs"]["pend1.theta"])
    comps = dict(two.components)
    comps["sensor1"] = Channel(Noise(sigma=1e-3, seed=8, period=1e-3))
    other = run_system(replace(two, components=comps))
    assert not np.array_equal(other["pend1.theta"], two_runs["gs"]["pend1.theta"])
    assert np.array_equal(other["pend2.theta"], two_runs["gs"]["pend2.theta"])  # loops apart
    plain = run_system(replace(two, parameters={}))
    assert not np.array_equal(plain["pend2.theta"], two_runs["gs"]["pend2.theta"])
    assert np.array_equal(plain["pend1.theta"], two_runs["gs"]["pend1.theta"])


@pytest.mark.c
def test_faults_reach_the_controller(two: System) -> None:
    from smfc_fmi.errors import SimulationError
    from smfc_fmi.sim.system_master import run_system

    comps = dict(two.components)
    comps["sensor1"] = Channel(fault=Fault(0.5, 0.25))
    stuck = run_system(replace(two, components=comps, stop_time=1.0), "sil")
    k = int(round(0.5 / 1e-3))
    assert np.all(stuck["sensor1.out"][k:] == 0.25)
    assert np.array_equal(stuck["sensor1.out"][:k], stuck["pend1.theta"][:k])
    comps["sensor1"] = Channel(fault=Fault(0.5, math.nan))
    dead = run_system(replace(two, components=comps, stop_time=1.0), "sil")
    assert len(dead.time) == k + 1 and dead.stopped is not None
    assert "ctrl1.u" in dead.stopped and "t = 0.5" in dead.stopped
    assert int(dead["ctrl1.flags"][-1]) & 2  # non-finite output (2)
    assert not np.any(dead["ctrl1.flags"][:-1]) and not np.any(dead["ctrl2.flags"])
    with pytest.raises(SimulationError, match="ctrl1"):  # the FMU refuses a NaN input
        run_system(replace(two, components=comps, stop_time=1.0), "fmu")
    with pytest.raises(SimulationError, match="Jacobi"):
        run_system(two.with_master("jacobi"), "sil")


@pytest.mark.c
def test_smfc_run_of_a_system(two: System, two_runs: dict, tmp_path: Path) -> None:
    import json

    from smfc_fmi.describe.experiment import Experiment
    from smfc_fmi.sim.loop import Trajectory
    from smfc_fmi.sim.metrics import summarize_system
    from smfc_fmi.sim.run import run_experiment

    exp = Experiment("e", [two])
    summary = run_experiment(exp, tmp_path, log=lambda s: None, plots=False)
    m = summary["runs"]["two_pendulums"]
    assert m == {**summarize_system(two, two_runs["gs"]), "fmu_vs_sil_max_abs_diff": 0.0}
    assert json.loads((tmp_path / "summary.json").read_text())["runs"] == summary["runs"]
    csv = Trajectory.read_csv(tmp_path / "two_pendulums.csv")
    assert np.array_equal(csv["ctrl2.u"], two_runs["gs"]["ctrl2.u"])
    assert (tmp_path / "fmus" / "pendulum_conventional.fmu").is_file()
    j = run_experiment(exp, tmp_path / "j", log=lambda s: None, plots=False, master="jacobi")
    assert j["runs"]["two_pendulums"] == summarize_system(two, two_runs["jacobi"])
    assert "skipped" in j["sil"]["two_pendulums"]["float64"]


@pytest.mark.c
def test_jacobi_run_keeps_its_columns(tmp_path: Path) -> None:
    from smfc_fmi.sim.run import cosimulate
    from smfc_fmi.sim.system_master import run_system

    run = replace(load_spec(EXAMPLE).experiment.runs[1], stop_time=0.5, master="jacobi")
    traj = cosimulate(run, run.controller.lower(), tmp_path, log=lambda s: None)
    sys_traj = run_system(run.system())
    assert list(traj.columns) == ["time", "theta", "dtheta", "theta_d", "dtheta_d", "ddtheta_d",
                                  "u", "s", "K"]
    assert np.array_equal(traj["theta"], sys_traj["plant.theta"])
    assert np.array_equal(traj["u"], sys_traj["controller.u"])
    gs = cosimulate(replace(run, master="gauss-seidel"), run.controller.lower(), tmp_path,
                    log=lambda s: None)
    assert not np.array_equal(gs["theta"], traj["theta"])
