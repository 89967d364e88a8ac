"""Every ``raise DescriptionError`` of smfc_fmi, triggered and checked.

CASES is a table: each entry breaks one rule of a description, a plan (JSON), a backend's
format rules, an FMU variable table, a target build or a spec file, and names the field the
error must carry. The test records where each error was raised (file and line of the raise
statement) and the census test parses smfc_fmi/ for every ``raise DescriptionError(...)``
(also ``sf.DescriptionError(...)`` and the rule-text factory ``raise t.error(...)``):
each one must be reached by a case of the table or be listed in UNREACHABLE with the reason
(a defensive check that no input of the public API can reach) or in ELSEWHERE (a site that
needs a compiled controller, checked by a C test). Removing a check makes its
case fail (nothing raised, or raised elsewhere with another field); adding one without a case
fails the census.
"""

from __future__ import annotations

import ast
import copy
import dataclasses
import json
import math
import re
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from conftest import EXAMPLE, ROOT, load_example
from plants.builders import zip_fmu

import smfc_fmi as sf
from smfc_fmi import DescriptionError, catalog, cli
from smfc_fmi.backends import fixed as fx
from smfc_fmi.backends import get
from smfc_fmi.build import cross, fmu
from smfc_fmi.codegen import render_controller
from smfc_fmi.codegen.plant_scaffold import new_plant
from smfc_fmi.describe.fis import fis_text, load_fis, parse_fis
from smfc_fmi.plan import Plan
from smfc_fmi.sim import fuzzy_plots, overrides
from smfc_fmi.sim.evaluate import check_engine
from smfc_fmi.sim.run import cosimulate
from smfc_fmi.spec_file import load_spec
from smfc_fmi.target import build as tb
from smfc_fmi.target import report
from smfc_fmi.tuning import moo, space

PKG = ROOT / "smfc_fmi"
TRI = sf.Triangle(-1.0, 0.0, 1.0)


# -- builders -------------------------------------------------------------------------------------
def _fuzzy_run() -> Any:
    return load_example().EXPERIMENT.run("fuzzy_gain")


def _clash_run() -> Any:
    """The fuzzy-gain run with a controller that also has a parameter called g (as the plant)."""
    run = _fuzzy_run()
    c = load_example().controller("fuzzy_gain")
    c.parameter("g", 9.8)
    return dataclasses.replace(run, controller=c)


def var(name: str = "x", terms: dict | None = None, rng: tuple = (-1.0, 1.0)) -> sf.Variable:
    return sf.Variable(name, rng, terms or {"A": TRI, "B": sf.RightShoulder(0.0, 1.0)})


def t1(**kw: Any) -> sf.FuzzySystem:
    args: dict[str, Any] = {"name": "f", "inputs": [var()],
                            "rules": [sf.Rule(("A",), 1.0), sf.Rule(("B",), 2.0)]}
    args.update(kw)
    return sf.FuzzySystem(**args)


def it2(**kw: Any) -> sf.IT2FuzzySystem:
    args: dict[str, Any] = {"name": "g", "inputs": [var("x", {"A": sf.IT2TriangleWidth(0, 0.5, 1)})],
                            "rules": [sf.Rule(("A",), (0.0, 1.0))], "reducer": "km"}
    args.update(kw)
    return sf.IT2FuzzySystem(**args)


def mam(cls: type = sf.MamdaniSystem, **kw: Any) -> sf.MamdaniSystem:
    args: dict[str, Any] = {"name": "m", "inputs": [var()], "rules": [sf.Rule(("A",), "P")],
                            "outputs": {"P": TRI}, "output_range": (-1.0, 1.0)}
    args.update(kw)
    return cls(**args)


def ctl(name: str = "c") -> tuple[sf.Controller, Any]:
    c = sf.Controller(name, sample_time=0.01)
    return c, c.input("x", range=(-1.0, 1.0))


def plan_of(fs: sf.FuzzySystem | None = None, out: Callable[[Any], Any] | None = None,
            T: float = 0.01) -> Plan:
    """A one-input controller around ``fs`` (or ``out(x)``)."""
    c = sf.Controller("p", sample_time=T)
    x = c.input("x", range=(-1.0, 1.0))
    c.output("u", c.signal("y", fs(*[x] * len(fs.inputs))) if fs is not None else out(x))
    return c.lower()


def _base_plan() -> Plan:
    c = sf.Controller("base", sample_time=0.01)
    x = c.input("x", range=(-1.0, 1.0))
    k = c.parameter("k", 2.0)
    z = c.state("z", 0.0, (-1.0, 1.0))
    f, g = t1(), it2()
    s = c.signal("s", k * x + z)
    y = c.signal("y", f(s))
    h = c.signal("h", f.firing(0, s))
    w = c.signal("w", g(x))
    c.update(z, -z + s)
    c.output("u", y + w + h)
    return c.lower()


BASE = json.loads(_base_plan().to_json())
#: a plan around a Mamdani system (fuzzy_systems/0)
MBASE = json.loads(plan_of(mam()).to_json())


def PD(mutate: Callable[[dict], Any], base: dict = BASE) -> Callable[[], Any]:
    """Plan.from_dict of the base plan's dict after ``mutate``."""
    def thunk() -> Any:
        d = copy.deepcopy(base)
        mutate(d)
        return Plan.from_dict(d)
    return thunk


def _set(path: str, value: Any) -> Callable[[dict], None]:
    """A mutation d[k1][k2]... = value (keys separated by '/', list indices as integers)."""
    keys = [int(k) if k.isdigit() else k for k in path.split("/")]

    def m(d: dict) -> None:
        for k in keys[:-1]:
            d = d[k]
        d[keys[-1]] = value
    return m


def _do(*fns: Callable[[], Any]) -> Callable[[], Any]:
    def thunk() -> Any:
        for f in fns:
            f()
    return thunk


def _do_all(*fns: Callable[[dict], None]) -> Callable[[dict], None]:
    """Several mutations of a plan dict, in order."""
    def m(d: dict) -> None:
        for f in fns:
            f(d)
    return m


def _c(steps: Callable[[sf.Controller, Any], Any]) -> Callable[[], Any]:
    def thunk() -> Any:
        c, x = ctl()
        return steps(c, x)
    return thunk


def _ante(mf: Any, weight: float = 1.0, when: Any = "A") -> sf.FuzzySystem:
    """A one-input system around ``mf`` (adaptive antecedents when its parameters are states)."""
    return sf.FuzzySystem("a", [sf.Variable("x", (-1.0, 1.0), {"A": mf})],
                          [sf.Rule((when,), 1.0, weight=weight)])


def _ante2(c: sf.Controller, reducer: str = "bmm") -> sf.IT2FuzzySystem:
    m = c.state("m", 0.0, (-1.0, 1.0))
    return sf.IT2FuzzySystem("b", [sf.Variable("x", (-1.0, 1.0), {
        "A": sf.IT2GaussianMean(m - 0.1, m + 0.1, 0.5)})], [sf.Rule(("A",), 1.0)], reducer=reducer)


def _fel(c: sf.Controller, x: Any, **kw: Any) -> Any:
    return sf.fel_it2(c, "f", x, 0.0, kp=1.0, kd=0.1, e_range=(-1.0, 1.0), de_range=(-1.0, 1.0),
                      **kw)


def _dup_update(c: sf.Controller, x: Any) -> None:
    z = c.state("z", 0.0, (-1.0, 1.0))
    c.update(z, x)
    c.update(z, -x)


def _foreign_ref(c: sf.Controller, x: Any) -> None:
    other = sf.Controller("o", sample_time=0.01)
    c.output("u", other.input("q"))


def _two_systems(c: sf.Controller, x: Any) -> None:
    c.signal("a", t1()(x))
    c.signal("b", t1(rules=[sf.Rule(("A",), 3.0)])(x))


def _output_fuzzy(c: sf.Controller, x: Any) -> None:
    c.output("u", t1()(x))
    c.lower()


def _run() -> Any:
    return load_example().EXPERIMENT.runs[0]


def _replace_run(**kw: Any) -> Callable[[], Any]:
    return lambda: dataclasses.replace(_run(), **kw)


def _var_table(**kw: Any) -> list[dict]:
    v = fmu._variable("a", 1, "input", "continuous", start=0.0)
    w = fmu._variable("b", 2, "output", "continuous", dependencies=["a"])
    return [v, {**w, **kw}]


def _plant_renamed(tmp: Path) -> Callable[[], Any]:
    def thunk() -> Any:
        d = tmp / "plants" / "foo"
        d.mkdir(parents=True, exist_ok=True)
        (d / "plant.json").write_text(json.dumps({"name": "bar"}))
        mp = pytest.MonkeyPatch()
        mp.setattr(fmu, "plants_dir", lambda: tmp / "plants")
        try:
            fmu.build_plant_fmu("foo", out_dir=tmp)
        finally:
            mp.undo()
    return thunk


def _spec(tmp: Path, name: str, text: str | None) -> Callable[[], Any]:
    def thunk() -> Any:
        p = tmp / name
        if text is not None:
            p.write_text(text)
        return load_spec(p)
    return thunk


def _tsk(c0: float, a: float, rng: tuple = (-1.0, 1.0)) -> sf.FuzzySystem:
    return sf.FuzzySystem("f", [var(rng=rng)], rules=[sf.Rule(("A",), sf.Linear(c0, a)),
                                                      sf.Rule(("B",), sf.Linear(0.0, 0.0))])


def _plan_with_bell_args(args: list) -> Callable[[], Any]:
    """A plan (JSON) whose Bell MF has arguments the describe layer would refuse."""
    def thunk() -> Any:
        fs = t1(inputs=[var(terms={"A": sf.Bell(1.0, 1.0, 0.0), "B": TRI})])
        d = json.loads(plan_of(fs).to_json())
        d["fuzzy_systems"][0]["inputs"][0]["mfs"][0]["args"] = args
        return fx.fuzzy_system(Plan.from_dict(d).fuzzy_systems[0])
    return thunk


def _with_schema(v: int) -> Callable[[], Any]:
    return lambda: dataclasses.replace(_base_plan(), schema=v).validate()


def _five_inputs() -> Callable[[], Any]:
    vs = [var(f"x{i}") for i in range(5)]
    fs = sf.FuzzySystem("f", vs, rules=[sf.Rule(("A",) * 5, 1.0)])
    return lambda: render_controller(plan_of(fs), "float64")


def _many_mfs() -> Callable[[], Any]:
    terms = {f"T{i}": sf.Triangle(i - 1.0, float(i), i + 1.0) for i in range(17)}
    fs = sf.FuzzySystem("f", [sf.Variable("x", (0.0, 16.0), terms)], rules=[sf.Rule(("T0",), 1.0)])
    return lambda: render_controller(plan_of(fs), "float64")


def _skeleton(T: float = 0.01, **kw: Any) -> Callable[[], Any]:
    def thunk() -> Any:
        c = sf.Controller("t", sample_time=T)
        c.input("th", range=(-1.0, 1.0), unit="rad")
        c.output("u", c.input("v", range=(-1.0, 1.0)), unit="V")
        args = {"encoders": None, "pwm": None, **kw}
        return tb._skeleton_context(c.lower(), "float32", args.pop("encoders"), args.pop("pwm"),
                                    **args)
    return thunk


#: the smallest .fis file: one input, one output MF, one rule (Mamdani)
FIS = """[System]
Type='mamdani'
NumInputs=1
NumRules=1
[Input1]
Name='x'
Range=[0 1]
NumMFs=1
MF1='A':'trimf',[0 0.5 1]
[Output1]
Name='y'
Range=[0 1]
NumMFs=1
MF1='B':'trimf',[0 0.5 1]
[Rules]
1, 1 (1) : 1
"""
#: FIS as a Sugeno file (its output MF is then not a Sugeno output)
SUGENO = ("'mamdani'", "'sugeno'")


def _fis(*pairs: tuple[str, str]) -> Callable[[], Any]:
    """parse_fis of FIS with each (old, new) replaced once."""
    def thunk() -> Any:
        text = FIS
        for old, new in pairs:
            assert old in text, old
            text = text.replace(old, new, 1)
        return parse_fis(text)
    return thunk


def _mf1(new: str) -> Callable[[], Any]:
    """FIS with the input MF's type and parameters ``new``."""
    return _fis(("'trimf',[0 0.5 1]", new))


def _plant_dir(tmp: Path, name: str, text: str | None) -> Callable[[], Any]:
    """Plant.dir of ``tmp/name`` holding ``text`` as plant.json (None: no plant.json)."""
    def thunk() -> Any:
        d = tmp / name
        d.mkdir(parents=True, exist_ok=True)
        if text is not None:
            (d / "plant.json").write_text(text)
        return sf.Plant.dir(d)
    return thunk


#: an FMI 3 modelDescription.xml: {kind} is the interface element, one Int32 output
MD3 = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="q" instantiationToken="{{q}}">{kind}
<ModelVariables><Int32 name="mode" valueReference="1" causality="output" variability="discrete"/>
</ModelVariables><ModelStructure><Output valueReference="1"/></ModelStructure>
</fmiModelDescription>
"""


def _fmu_plant(tmp: Path, name: str, xml: str | None) -> sf.Plant:
    """Plant.fmu of ``tmp/name``: a zip holding only ``xml`` as modelDescription.xml (None: the
    file does not exist; "junk": not a zip)."""
    p = tmp / name
    if xml == "junk":
        p.write_bytes(b"not a zip")
    elif xml is not None:
        zip_fmu(p, {"modelDescription.xml": xml.encode()})
    return sf.Plant.fmu(p)


def _md3(kind: str = '<CoSimulation modelIdentifier="q"/>') -> str:
    return MD3.format(kind=kind)


MD1 = ('<?xml version="1.0"?><fmiModelDescription fmiVersion="1.0" modelName="o" '
       'modelIdentifier="o" guid="{o}" numberOfContinuousStates="0" numberOfEventIndicators="0">'
       '<ModelVariables/></fmiModelDescription>')


# -- systems (describe/system.py, build/source_fmu.py, sim/ssp.py) --------------------------------
def _gain_ctrl(name: str = "k", unit: str = "") -> sf.Controller:
    c = sf.Controller(name, sample_time=0.5)
    c.output("y", 2.0 * c.input("x", unit=unit))
    return c


def _sys(comps: dict | None = None, conns: Any = None, stop: float = 1.0, **kw: Any
         ) -> Callable[[], Any]:
    """A System of a controller k, the pendulum p and a source r (``comps`` added)."""
    def thunk() -> Any:
        base = {"k": _gain_ctrl(), "p": sf.Plant("pendulum"), "r": sf.Source({"w": math.cos})}
        return sf.System("s", {**base, **(comps or {})},
                         [("p.theta", "k.x")] if conns is None else conns, stop, **kw)
    return thunk


def _slow_ctrl() -> sf.Controller:
    c = sf.Controller("z", sample_time=0.25)
    c.output("y", c.input("x"))
    return c


def _export(tmp: Path, **made: Any) -> Callable[[], Any]:
    """export_ssp of :func:`_sys` with the components ``made`` (callables are called first),
    each channel fed by p.theta."""
    def thunk() -> Any:
        from smfc_fmi.sim.ssp import export_ssp
        comps = {k: v() if callable(v) else v for k, v in made.items()}
        conns = [("p.theta", "k.x"), *(("p.theta", f"{n}.in") for n, c in comps.items()
                                        if isinstance(c, sf.Channel))]
        return export_ssp(_sys(comps, conns)(), tmp / "x.ssp")
    return thunk


def _csv(tmp: Path, text: str, **kw: Any) -> Callable[[], Any]:
    def thunk() -> Any:
        (tmp / "s.csv").write_text(text)
        return sf.Source.csv(tmp / "s.csv", **kw)
    return thunk


def _ssp_file(tmp: Path, files: dict[str, str] | None) -> Callable[[], Any]:
    """extract + read an SSP package holding ``files`` (None: not a zip)."""
    def thunk() -> Any:
        from smfc_fmi.sim.ssp import extract_ssp, system_from_ssd
        p = tmp / "p.ssp"
        if files is None:
            p.write_text("no zip")
        else:
            zip_fmu(p, {k: v.encode() for k, v in files.items()})
        return system_from_ssd(extract_ssp(p, tmp / "ssp"))
    return thunk


SSD_NS = 'xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"'


def _existing_plant(tmp: Path) -> Callable[[], Any]:
    def thunk() -> Any:
        (tmp / "p").mkdir(exist_ok=True)
        return new_plant("p", tmp)
    return thunk


def _rule(text: str, n_inputs: int = 1) -> Callable[[], Any]:
    """A type-1 system over inputs x (and y) with the one rule ``text``."""
    return lambda: t1(inputs=[var("x"), var("y")][:n_inputs], rules=[text])


def _cli(tmp: Path, command: str, *args: Any) -> Callable[[], Any]:
    """The callback of ``smfc <command>`` (a DescriptionError reaches the caller); "FIS" and
    "EMPTY" in ``args`` become a .fis file and a plan.json without a fuzzy system."""
    def thunk() -> Any:
        (tmp / "f.fis").write_text(FIS)
        (tmp / "p.json").write_text(plan_of(out=lambda x: x).to_json())
        files = {"FIS": str(tmp / "f.fis"), "EMPTY": str(tmp / "p.json")}
        cmd = cli.main.get_command(None, command.split()[0])  # type: ignore[arg-type]
        for sub in command.split()[1:]:
            cmd = cmd.get_command(None, sub)  # type: ignore[union-attr,arg-type]
        return cmd.callback(*[files.get(a, a) for a in args])  # type: ignore[union-attr,misc]
    return thunk


def _split(values: dict, constant: bool = False) -> Callable[[], Any]:
    """Overrides of the example's first run (its parameters made constants with ``constant``)."""
    def thunk() -> Any:
        run = _run()
        plan = run.controller.lower()
        if constant:
            plan = dataclasses.replace(plan, parameters=tuple(
                dataclasses.replace(q, tunable=False) for q in plan.parameters))
        return overrides.split(run, plan, values)
    return thunk


_BASELINE = {"iae": 1.0, "reaching_time": 1.0, "chattering": 10.0}
_many_out = mam(outputs={f"P{i}": sf.Triangle(i - 1.0, float(i), i + 1.0) for i in range(256)},
                rules=[sf.Rule(("A",), "P0")], output_range=(-1.0, 256.0))
_steep = t1(inputs=[var(terms={"A": sf.Triangle(0.0, 1e-12, 2e-12), "B": TRI}, rng=(-3e4, 3e4))])
_far = t1(inputs=[var(terms={"A": sf.Triangle(0.0, 1e5, 2e5), "B": TRI}, rng=(0.0, 1.0))])
_ellip = it2(inputs=[var(terms={"A": sf.IT2Elliptic(0.0, 1e-12, 2.0, 0.5)})])


# -- the table ------------------------------------------------------------------------------------
def cases(tmp: Path) -> list[tuple[str, Callable[[], Any], str]]:
    """(id, thunk, regex the error's field must match)."""
    return [
        # describe/checks.py, catalog.check_identifier
        ("finite_not_a_number", lambda: sf.Triangle("a", 0, 1), r"^triangle\.a$"),
        ("finite_nan", lambda: sf.Triangle(math.nan, 0, 1), r"^triangle\.a$"),
        ("positive", lambda: sf.Gaussian(0.0, -0.5), r"^gaussian\.sigma$"),
        ("nonnegative", _c(lambda c, x: sf.adaptive_gain(c, "K", sf.abs_(x), -1.0, 0.0, (0, 5))),
         r"^adaptive_gain\[K\]\.gamma$"),
        ("interval_not_a_pair", lambda: sf.Variable("x", (1.0, 2.0, 3.0), {"A": TRI}),
         r"^variable\[x\]\.range$"),
        ("interval_empty", lambda: sf.Variable("x", (1.0, 1.0), {"A": TRI}), r"^variable\[x\]\.range$"),
        ("identifier_syntax", lambda: sf.Controller("1c", sample_time=0.1), r"^controller\.name$"),
        ("identifier_reserved", _c(lambda c, x: c.input("int")), r"^input\.name$"),
        # describe/mf.py
        ("mf_ordered", lambda: sf.Triangle(1.0, 0.0, 2.0), r"^triangle\.b$"),
        ("trapezoid_a_eq_b", lambda: sf.Trapezoid(0.0, 0.0, 1.0, 2.0), r"^trapezoid\.b$"),
        ("trapezoid_c_eq_d", lambda: sf.Trapezoid(0.0, 1.0, 2.0, 2.0), r"^trapezoid\.d$"),
        ("triangle_a_eq_b", lambda: sf.Triangle(0.0, 0.0, 1.0), r"^triangle\.b$"),
        ("triangle_b_eq_c", lambda: sf.Triangle(0.0, 1.0, 1.0), r"^triangle\.c$"),
        ("left_shoulder", lambda: sf.LeftShoulder(1.0, 1.0), r"^left_shoulder\.b$"),
        ("right_shoulder", lambda: sf.RightShoulder(1.0, 1.0), r"^right_shoulder\.b$"),
        ("gaussian_scale", lambda: sf.Gaussian(0.0, 1.0, scale="sigma"), r"^gaussian\.scale$"),
        ("sigmoid_a", lambda: sf.Sigmoid(0.0, 1.0), r"^sigmoid\.a$"),
        ("it2_gauss_scale", lambda: sf.IT2GaussianMean(0.0, 1.0, 1.0, scale="x"),
         r"\.scale$"),
        ("ellip_a1", lambda: sf.IT2Elliptic(0.0, 1.0, 0.5, 0.5), r"^it2_elliptic\.a1$"),
        ("ellip_a2", lambda: sf.IT2Elliptic(0.0, 1.0, 2.0, 1.5), r"^it2_elliptic\.a2$"),
        # describe/fuzzy.py
        ("variable_no_terms", lambda: sf.Variable("x", (0, 1), {}), r"^variable\[x\]\.terms$"),
        ("variable_not_mf", lambda: sf.Variable("x", (0, 1), {"A": 3.0}), r"^variable\[x\]\.terms\[A\]$"),
        ("grid_empty", lambda: sf.grid_rules([]), r"^rules\.table$"),
        ("fs_no_inputs", lambda: t1(inputs=[]), r"^fuzzy_system\[f\]\.inputs$"),
        ("fs_dup_inputs", lambda: t1(inputs=[var(), var()]), r"^fuzzy_system\[f\]\.inputs$"),
        ("fs_tnorm", lambda: t1(tnorm="max"), r"^fuzzy_system\[f\]\.tnorm$"),
        ("fs_no_rules", lambda: t1(rules=[]), r"^fuzzy_system\[f\]\.rules$"),
        ("grid_one_input", lambda: t1(rules=sf.grid_rules([[1.0, 2.0]])), r"^fuzzy_system\[f\]\.rules$"),
        ("grid_shape", lambda: t1(inputs=[var("x"), var("y")], rules=sf.grid_rules([[1.0, 2.0]])),
         r"^fuzzy_system\[f\]\.rules\.table$"),
        ("rule_arity", lambda: t1(rules=[sf.Rule(("A", "B"), 1.0)]),
         r"^fuzzy_system\[f\]\.rules\[0\]\.when$"),
        ("rule_label", lambda: t1(rules=[sf.Rule(("C",), 1.0)]), r"^fuzzy_system\[f\]\.rules\[0\]\.when$"),
        ("rule_all_any", lambda: t1(rules=[sf.Rule((None,), 1.0)]), r"^fuzzy_system\[f\]\.rules\[0\]\.when$"),
        ("t1_with_it2_mf", lambda: t1(inputs=[var(terms={"A": sf.IT2TriangleWidth(0, 0.5, 1)})],
                                      rules=[sf.Rule(("A",), 1.0)]),
         r"^fuzzy_system\[f\]\.inputs\[x\]\.terms\[A\]$"),
        ("linear_arity", lambda: t1(rules=[sf.Rule(("A",), sf.Linear(0.0, 1.0, 2.0))]),
         r"^fuzzy_system\[f\]\.rules\[0\]\.then$"),
        ("output_label", lambda: t1(rules=[sf.Rule(("A",), "big")]),
         r"^fuzzy_system\[f\]\.rules\[0\]\.then$"),
        ("call_arity", lambda: t1()(1.0, 2.0), r"^fuzzy_system\[f\]\(\.\.\.\)$"),
        ("firing_index", lambda: t1().firing(2, 0.0), r"^fuzzy_system\[f\]\.firing$"),
        ("it2_reducer", lambda: it2(reducer="cog"), r"^fuzzy_system\[g\]\.reducer$"),
        ("it2_q", lambda: it2(q=1.5), r"^fuzzy_system\[g\]\.q$"),
        ("it2_q_below", lambda: it2(q=-1e-12), r"^fuzzy_system\[g\]\.q$"),
        ("it2_linear", lambda: it2(rules=[sf.Rule(("A",), sf.Linear(0.0, 1.0))]),
         r"^fuzzy_system\[g\]\.rules\[0\]\.then$"),
        ("it2_pair_len", lambda: it2(rules=[sf.Rule(("A",), (0.0, 1.0, 2.0))]),
         r"^fuzzy_system\[g\]\.rules\[0\]\.then$"),
        ("it2_pair_order", lambda: it2(rules=[sf.Rule(("A",), (1.0, 0.0))]),
         r"^fuzzy_system\[g\]\.rules\[0\]\.then$"),
        ("it2_firing", lambda: it2().firing(0, 0.0), r"^fuzzy_system\[g\]\.firing$"),
        ("rule_weight", lambda: sf.Rule(("A",), 1.0, weight=1.5), r"^rule\.weight$"),
        ("rule_op", lambda: sf.Rule(("A",), 1.0, op="xor"), r"^rule\.op$"),
        ("rule_when", lambda: sf.Rule("A", 1.0), r"^rule\.when$"),  # type: ignore[arg-type]
        ("fs_snorm", lambda: t1(snorm="min"), r"^fuzzy_system\[f\]\.snorm$"),
        ("evaluate_arity", lambda: t1().evaluate(0.0, 0.0), r"^fuzzy_system\[f\]\.evaluate$"),
        ("mam_no_range", lambda: mam(output_range=None), r"^fuzzy_system\[m\]\.output_range$"),
        ("mam_implication", lambda: mam(implication="max"), r"^fuzzy_system\[m\]\.implication$"),
        ("mam_resolution", lambda: mam(resolution=1), r"^fuzzy_system\[m\]\.resolution$"),
        ("mam_no_outputs", lambda: mam(outputs={}), r"^fuzzy_system\[m\]\.outputs$"),
        ("mam_defuzz", lambda: mam(defuzz="wtaver"), r"^fuzzy_system\[m\]\.defuzz$"),
        ("mam_output_not_mf", lambda: mam(outputs={"P": 1.0}), r"^fuzzy_system\[m\]\.outputs\[P\]$"),
        ("mam_then_number", lambda: mam(rules=[sf.Rule(("A",), 1.0)]),
         r"^fuzzy_system\[m\]\.rules\[0\]\.then$"),
        ("mam_firing", lambda: mam().firing(0, 0.0), r"^fuzzy_system\[m\]\.firing$"),
        ("it2_mam_reducer", lambda: mam(sf.IT2MamdaniSystem, reducer="cog"),
         r"^fuzzy_system\[m\]\.reducer$"),
        ("it2_mam_q", lambda: mam(sf.IT2MamdaniSystem, q=2.0), r"^fuzzy_system\[m\]\.q$"),
        ("it2_mam_output", lambda: mam(sf.IT2MamdaniSystem, outputs={"P": 1.0}),
         r"^fuzzy_system\[m\]\.outputs\[P\]$"),
        # describe/rule_text.py (rules as text)
        ("text_end", _rule("IF"), r"^fuzzy_system\[f\]\.rules\[0\]$"),
        ("text_keyword", _rule("WHEN x IS A THEN 1"), r"^fuzzy_system\[f\]\.rules\[0\]$"),
        ("text_name", _rule("IF THEN 1"), r"^fuzzy_system\[f\]\.rules\[0\]$"),
        ("text_input", _rule("IF z IS A THEN 1"), r"^fuzzy_system\[f\]\.rules\[0\]$"),
        ("text_label", _rule("IF x IS C THEN 1"), r"^fuzzy_system\[f\]\.rules\[0\]$"),
        ("text_clause_paren", _rule("IF (x IS A x THEN 1"), r"^fuzzy_system\[f\]\.rules\[0\]$"),
        ("text_connectives", _rule("IF x IS A AND y IS A OR x IS B THEN 1", 2),
         r"^fuzzy_system\[f\]\.rules\[0\]$"),
        ("text_input_twice", _rule("IF x IS A AND x IS B THEN 1"), r"^fuzzy_system\[f\]\.rules\[0\]$"),
        ("text_weight", _rule("IF x IS A THEN 1 (2)"), r"^fuzzy_system\[f\]\.rules\[0\]$"),
        ("text_weight_paren", _rule("IF x IS A THEN 1 (1 x"), r"^fuzzy_system\[f\]\.rules\[0\]$"),
        ("text_trailing", _rule("IF x IS A THEN 1 x"), r"^fuzzy_system\[f\]\.rules\[0\]$"),
        ("text_then_not", _rule("IF x IS A THEN y IS NOT P"), r"^fuzzy_system\[f\]\.rules\[0\]$"),
        ("text_then_label", _rule("IF x IS A THEN P"), r"^fuzzy_system\[f\]\.rules\[0\]$"),
        ("text_then_paren", _rule("IF x IS A THEN (1 x"), r"^fuzzy_system\[f\]\.rules\[0\]$"),
        # describe/expr.py, smc.py
        ("expr_not_number", _c(lambda c, x: x + "a"), r"^expression$"),
        ("expr_not_finite", _c(lambda c, x: x + math.inf), r"^expression$"),
        ("expr_op", lambda: sf.describe.expr.Op("pow", (sf.describe.expr.Const(1.0),)), r"^expression\.op$"),
        ("expr_bool", _c(lambda c, x: bool(x)), r"^expression x$"),
        ("expr_float", _c(lambda c, x: float(x)), r"^expression x$"),
        ("expr_operand", _c(lambda c, x: x < "a"), r"^operand of <$"),
        ("expr_power_operand", _c(lambda c, x: x ** "a"), r"^operand of \*\*$"),
        ("expr_unlowerable", _c(lambda c, x: c.output("u", x % 2.0)), r"^output\[u\]$"),
        ("lower_lawless_state", _c(lambda c, x: (c.state("z", 0.0, (0.0, 1.0)), c.output("u", x),
                                                 c.lower())), r"^state\[z\]\.update$"),
        ("surface_lambdas", _c(lambda c, x: sf.linear_surface([x, x], [1.0, 2.0])),
         r"^linear_surface\.lambdas$"),
        ("switching_phi", _c(lambda c, x: sf.switching(x, "sat")), r"^switching\.phi$"),
        ("sinusoid_order", lambda: sf.sinusoid("r", 1.0, order=-1), r"^sinusoid\[r\]\.order$"),
        # describe/vector.py, the vectors of describe/controller.py, elements.py
        ("vec_reserved", _c(lambda c, x: (c.parameter("w", [1.0, 2.0]), c.parameter("w_1", 0.0))),
         r"^parameter\.name$"),
        ("vec_clash", _c(lambda c, x: (c.parameter("w_1", 0.0), c.parameter("w", [1.0, 2.0]))),
         r"^parameter\.name$"),
        ("vec_update_not_state", _c(lambda c, x: c.update(c.parameter("v", [1.0, 2.0]), x)),
         r"^update\.state$"),
        ("vec_update_length", _c(lambda c, x: c.update(c.state("w", 0.0, (-1.0, 1.0), shape=(2,)),
                                                       sf.vector([x, x, x]))), r"^update\[w\]\.rate$"),
        ("vec_output_name", _c(lambda c, x: (c.parameter("v", [1.0, 2.0]),
                                             c.output("v", sf.vector([x, x])))), r"^output\.name$"),
        ("vec_shape", _c(lambda c, x: c.state("w", 0.0, (-1.0, 1.0), shape=(0,))),
         r"^state\[w\]\.shape$"),
        ("vec_lengths", _c(lambda c, x: c.parameter("v", [1.0, 2.0], range=([0.0] * 3, 5.0))),
         r"^parameter\[v\]$"),
        ("vec_nested", _c(lambda c, x: sf.vector([x, sf.vector([x])])), r"^vector\(\)\[1\]$"),
        ("vec_empty", lambda: sf.vector([]), r"^vector\(\)$"),
        ("vec_slice_expr", _c(lambda c, x: c.parameter("v", [1.0, 2.0])[x:]), r"^v\[\.\.\.\]$"),
        ("vec_slice_empty", _c(lambda c, x: c.parameter("v", [1.0, 2.0])[5:]), r"^v\[5:None\]$"),
        # describe/matrix.py, the matrices of describe/controller.py, describe/least_squares.py
        ("mat_update_not_state", _c(lambda c, x: c.update(c.parameter("M", [[1.0]]), x)),
         r"^update\.state$"),
        ("mat_output_name", _c(lambda c, x: (c.parameter("v", 1.0),
                                             c.output("v", sf.matrix([[x]])))), r"^output\.name$"),
        ("mat_empty", lambda: sf.Mat([]), r"^matrix$"),
        ("mat_ragged", lambda: sf.matrix([[1.0], [2.0, 3.0]]), r"^matrix\(\)$"),
        ("mat_three_indices", _c(lambda c, x: c.parameter("M", [[1.0]])[0, 0, 0]), r"^M\[\.\.\.\]$"),
        ("mat_shapes", _c(lambda c, x: c.parameter("M", [[1.0, 2.0]]) + sf.vector([x, x, x])),
         r"^operand of \+$"),
        ("mat_bool", _c(lambda c, x: bool(c.parameter("M", [[1.0]]))), r"^matrix M$"),
        ("mat_float", _c(lambda c, x: float(c.parameter("M", [[1.0]]))), r"^matrix M$"),
        ("mat_slice_expr", _c(lambda c, x: c.parameter("M", [[1.0]])[x:]), r"^M\[\.\.\.\]$"),
        ("mat_slice_empty", _c(lambda c, x: c.parameter("M", [[1.0]])[3:]), r"^M\[3:None\]$"),
        ("mat_index_expr", _c(lambda c, x: c.parameter("M", [[1.0]])[x]), r"^M\[\.\.\.\]$"),
        ("mat_index_range", _c(lambda c, x: c.parameter("M", [[1.0]])[0, 4]), r"^M\[4\]$"),
        ("mat_not_matrix", _c(lambda c, x: sf.transpose(x)), r"^transpose\(\)$"),
        ("mat_outer", _c(lambda c, x: sf.outer(x, x)), r"^outer\(\) operands$"),
        ("mat_trace", lambda: sf.trace(sf.matrix([[1.0, 2.0]])), r"^trace\(\)$"),
        ("mat_matmul", lambda: sf.matrix([[1.0, 2.0]]) @ sf.matrix([[1.0, 2.0]]),
         r"^operand of @$"),
        ("ls_firings", _c(lambda c, x: sf.least_squares_law(c, "th", x, x, lam=1.0, p0=1.0,
                                                            trace_min=0.5)),
         r"^least_squares\[th\]\.firings$"),
        ("ls_trace_min", _c(lambda c, x: sf.least_squares_law(c, "th", sf.vector([x]), x, lam=1.0,
                                                              p0=1.0, trace_min=2.0)),
         r"^least_squares\[th\]\.trace_min$"),
        ("vec_index_expr", _c(lambda c, x: c.parameter("v", [1.0, 2.0])[x]), r"^v\[\.\.\.\]$"),
        ("vec_index_range", _c(lambda c, x: c.parameter("v", [1.0, 2.0])[7]), r"^v\[7\]$"),
        ("vec_lengths_op", _c(lambda c, x: c.parameter("v", [1.0, 2.0]) + sf.vector([x, x, x])),
         r"^operand of \+$"),
        ("vec_bool", _c(lambda c, x: bool(c.parameter("v", [1.0, 2.0]))), r"^vector v$"),
        ("vec_mod", _c(lambda c, x: c.parameter("v", [1.0, 2.0]) % 2), r"^vector v$"),
        # describe/fuzzy_adaptive.py and the adaptive calls of describe/fuzzy.py
        ("adapt_not_vector", _c(lambda c, x: t1()(x, consequents=[0.0, 0.0])),
         r"^fuzzy_system\[f\]\(consequents=\.\.\.\)$"),
        ("adapt_length", _c(lambda c, x: t1()(x, consequents=c.state("w", 0.0, (-1, 1), shape=(3,)))),
         r"^fuzzy_system\[f\]\(consequents=\.\.\.\)$"),
        ("adapt_not_state", _c(lambda c, x: t1()(x, consequents=c.parameter("w", [0.0, 1.0]))),
         r"^fuzzy_system\[f\]\(consequents=\.\.\.\)$"),
        ("adapt_no_fire", _c(lambda c, x: t1(no_fire=1.0)(
            x, consequents=c.state("w", 0.0, (-1, 1), shape=(2,)))), r"^fuzzy_system\[f\]\.no_fire$"),
        ("adapt_open_rule", _c(lambda c, x: t1(rules=[sf.Rule(("A",), None)])(x)),
         r"^fuzzy_system\[f\]\.rules\[0\]\.then$"),
        ("adapt_it2_firings", _c(lambda c, x: it2().firings(x)), r"^fuzzy_system\[g\]\.firings$"),
        ("adapt_first_order_slopes", _c(lambda c, x: it2()(x, consequents=sf.FirstOrder(
            c.state("w", 0.0, (-1, 1), shape=(1,))))),
         r"^fuzzy_system\[g\]\(consequents=FirstOrder\(\.\.\.\)\)$"),
        ("adapt_bmm_ends", _c(lambda c, x: it2(reducer="bmm").interval_left(
            x, consequents=c.state("w", 0.0, (-1, 1), shape=(1,)))), r"^fuzzy_system\[g\]\.y_l$"),
        ("plan_runtime_cons_type", PD(_set("steps/1/consequents", [[["num", 0.0], ["num", 0.0]]])),
         r"^step\[y\]\.consequents$"),
        ("plan_runtime_cons_count", PD(_set("steps/2/consequents", [[["num", 0.0]]])),
         r"^step\[w\]\.consequents$"),
        ("adapt_it2_pair", _c(lambda c, x: it2(reducer="bmm")(x, consequents=(c.state("w", 0.0, (-1, 1)),))),
         r"^fuzzy_system\[g\]\(consequents=\.\.\.\)$"),
        ("adapt_mf_state", _c(lambda c, x: sf.Bell(1.0, 1.0, c.state("m", 0.0, (-1, 1)))),
         r"^bell\.c$"),
        ("ante_vector", _c(lambda c, x: sf.Gaussian(c.state("v", 0.0, (-1, 1), shape=(2,)), 0.5)),
         r"^gaussian\.mean$"),
        ("ante_spread_expr", _c(lambda c, x: sf.Gaussian(0.0, c.state("s", 0.5, (0.1, 1)) + 0.1)),
         r"^gaussian\.sigma$"),
        ("ante_signal", _c(lambda c, x: sf.Gaussian(c.signal("m", 2.0 * x), 0.5)), r"^gaussian\.mean$"),
        ("ante_unbounded", _c(lambda c, x: c.signal("u", _ante(sf.Gaussian(c.parameter("m", 0.0),
                                                                            0.5))(x))),
         r"^parameter\[m\]\.range$"),
        ("ante_spread_bound", _c(lambda c, x: c.signal("u", _ante(sf.Gaussian(
            0.0, c.state("s", 0.5, (0.0, 1.0))))(x))), r"^state\[s\]\.bounds$"),
        ("ante_grade_kind", _c(lambda c, x: _ante(sf.Bell(1.0, 1.0, 0.0)).grades(x)),
         r"^fuzzy_system\[a\]\.inputs\[x\]\.terms\[A\]$"),
        ("ante_rule_weight", _c(lambda c, x: _ante(sf.Gaussian(c.state("m", 0.0, (-1, 1)), 0.5),
                                                   weight=0.5)(x)), r"^fuzzy_system\[a\]\.rules\[0\]$"),
        ("ante_rule_not", _c(lambda c, x: _ante(sf.Gaussian(c.state("m", 0.0, (-1, 1)), 0.5),
                                                when=sf.Not("A"))(x)),
         r"^fuzzy_system\[a\]\.rules\[0\]\.when$"),
        ("ante_no_plan", _c(lambda c, x: _ante(sf.Gaussian(c.state("m", 0.0, (-1, 1)), 0.5)).lower()),
         r"^fuzzy_system\[a\]$"),
        ("ante_mf_plan", _c(lambda c, x: sf.Gaussian(c.state("m", 0.0, (-1, 1)), 0.5).lower()),
         r"^gaussian$"),
        ("ante_interval", _c(lambda c, x: _ante2(c).interval_left(x)), r"^fuzzy_system\[b\]\.interval_left$"),
        ("ante_sorting_reducer", _c(lambda c, x: _ante2(c, "km")(x)), r"^fuzzy_system\[b\]\.reducer$"),
        ("ante_it2_grades", _c(lambda c, x: _ante2(c).grades(x)), r"^fuzzy_system\[b\]\.grades$"),
        ("ante_it2_strengths", _c(lambda c, x: _ante2(c).strengths(x)),
         r"^fuzzy_system\[b\]\.strengths$"),
        ("fel_terms", _c(lambda c, x: _fel(c, x, terms=(1, 3))), r"^fel_it2\[f\]\.e_terms$"),
        ("fel_terms_pair", _c(lambda c, x: _fel(c, x, terms=(3,))), r"^fel_it2\[f\]\.terms$"),
        ("fel_q", _c(lambda c, x: _fel(c, x, q=2.0)), r"^fel_it2\[f\]\.q$"),
        ("fel_spread", _c(lambda c, x: _fel(c, x, spread=0.6)), r"^fel_it2\[f\]\.spread$"),
        ("fel_sigma_bounds", _c(lambda c, x: _fel(c, x, sigma_bounds=(2.0, 3.0))),
         r"^fel_it2\[f\]\.sigma_bounds$"),
        ("fel_beta0", _c(lambda c, x: _fel(c, x, beta0=2.0, beta_max=1.0)), r"^fel_it2\[f\]\.beta0$"),
        ("fel_sigma", _c(lambda c, x: _fel(c, x, sigma=(1.0,))), r"^fel_it2\[f\]\.sigma$"),
        ("grad_signal", _c(lambda c, x: sf.derivative(c.signal("q", 2.0 * x), c.state("m", 0.0, (-1, 1)))),
         r"^derivative$"),
        ("grad_fuzzy", _c(lambda c, x: sf.derivative(t1()(x), c.state("m", 0.0, (-1, 1)))),
         r"^derivative$"),
        ("grad_op", _c(lambda c, x: sf.derivative(sf.sin(x), c.state("m", 0.0, (-1, 1)))),
         r"^derivative$"),
        ("grad_params", _c(lambda c, x: sf.antecedent_tuning(c, x, x, x, 1.0)),
         r"^antecedent_tuning\.params$"),
        ("grad_gamma", _c(lambda c, x: sf.antecedent_tuning(c, x, c.state("m", 0.0, (-1, 1)), x, -1.0)),
         r"^antecedent_tuning\.gamma$"),
        ("vec_reduce_scalar", _c(lambda c, x: sf.sum_(x)), r"^sum_\(\)$"),
        ("vec_dot_lengths", _c(lambda c, x: sf.dot(c.parameter("v", [1.0, 2.0]), [x, x, x])),
         r"^dot\(\) operands$"),
        ("vec_norm_ord", _c(lambda c, x: sf.norm(c.parameter("v", [1.0, 2.0]), 3)), r"^norm\(\)\.ord$"),
        ("vec_matvec_rows", _c(lambda c, x: sf.matvec(5, [x])), r"^matvec\(\) rows$"),
        ("plan_element_index", PD(_set("inputs/0/name", "x[5000]")), r"^input\.name$"),
        ("plan_element_layout", PD(_set("inputs/0/name", "x[1]")), r"^inputs\.names$"),
        ("plan_element_cname", PD(_do_all(_set("inputs/0/name", "k_0"),
                                          _set("parameters/0/name", "k[0]"))), r"^name$"),
        ("switching_kind", _c(lambda c, x: sf.switching(x, "cubic")), r"^switching\.kind$"),
        ("switching_phi_positive", _c(lambda c, x: sf.switching(x, "tanh", 0.0)), r"^switching\.phi$"),
        ("surface_no_roots", lambda: sf.surface_coefficients([]), r"^surface_coefficients\.poles$"),
        ("surface_root_number", lambda: sf.surface_coefficients([-1.0, None]),
         r"^surface_coefficients\.poles\[1\]$"),
        ("surface_root_unstable", lambda: sf.surface_coefficients([-1.0, 0.5]),
         r"^surface_coefficients\.poles\[1\]$"),
        ("surface_root_pairs", lambda: sf.surface_coefficients([-1 + 1j]), r"^surface_coefficients\.poles$"),
        ("surface_lambdas_and_poles", _c(lambda c, x: sf.linear_surface([x, x], [1.0], poles=[-1.0])),
         r"^linear_surface\.lambdas/poles$"),
        ("surface_poles_count", _c(lambda c, x: sf.linear_surface([x, x], poles=[-1.0, -2.0])),
         r"^linear_surface\.poles$"),
        ("tv_surface_kind", _c(lambda c, x: sf.time_varying_surface(c, "sv", x, x, 2.0, kind="both",
                                                                  s_bounds=(-1, 1))),
         r"^time_varying_surface\.kind$"),
        ("tv_surface_decay", _c(lambda c, x: sf.time_varying_surface(c, "sv", x, x, 2.0, decay="lin",
                                                                   s_bounds=(-1, 1))),
         r"^time_varying_surface\.decay$"),
        ("tv_surface_horizon", _c(lambda c, x: sf.time_varying_surface(c, "sv", x, x, 2.0, horizon=1e-9,
                                                                     s_bounds=(-1, 1))),
         r"^time_varying_surface\.horizon$"),
        ("tv_surface_lam_bounds", _c(lambda c, x: sf.time_varying_surface(c, "sv", x, x, 2.0, kind="slope",
                                                                        s_bounds=(-1, 1))),
         r"^time_varying_surface\.lam_bounds$"),
        ("tv_surface_lam_outside", _c(lambda c, x: sf.time_varying_surface(
            c, "sv", x, x, 2.0, kind="slope", s_bounds=(-1, 1), lam_bounds=(3.0, 4.0))),
         r"^time_varying_surface\.lam_bounds$"),
        ("estimates_lengths", _c(lambda c, x: sf.parameter_estimates(c, ["a", "b"], x, [x], [1.0, 1.0],
                                                                     [0.0, 0.0], [(-1, 1)] * 2)),
         r"^parameter_estimates\.regressors$"),
        ("estimates_none", _c(lambda c, x: sf.parameter_estimates(c, [], x, [], [], [], [])),
         r"^parameter_estimates\.names$"),
        ("estimates_gamma", _c(lambda c, x: sf.parameter_estimates(c, ["a"], x, [x], [-1.0], [0.0],
                                                                   [(-1, 1)])),
         r"^parameter_estimates\[a\]\.gamma$"),
        # describe/adaptive_fuzzy_smc.py
        ("afs_firings", _c(lambda c, x: sf.fuzzy_estimate(c, "f", [x], x, 1.0, 0.0, (-1, 1))),
         r"^fuzzy_estimate\[f\]\.firings$"),
        ("afs_firings_pair", _c(lambda c, x: sf.fuzzy_estimate(
            c, "f", (sf.vector([x]), sf.vector([x, x])), x, 1.0, 0.0, (-1, 1))),
         r"^fuzzy_estimate\[f\]\.firings$"),
        ("afs_gammas", _c(lambda c, x: sf.fuzzy_estimate(c, "f", sf.vector([x]), x, (1.0, 2.0),
                                                          0.0, (-1, 1))),
         r"^fuzzy_estimate\[f\]\.gamma$"),
        ("afs_eps_needs_s", _c(lambda c, x: sf.fuzzy_estimate(c, "f", sf.vector([x]), x, 1.0,
                                                               0.0, (-1, 1), eps=0.1)),
         r"^fuzzy_estimate\[f\]\.s$"),
        ("afs_g_bounds", _c(lambda c, x: sf.indirect_adaptive_fuzzy_smc(
            c, x, x, sf.vector([x]), sf.vector([x]), gammas=(1.0, 1.0), f_initial=0.0,
            f_bounds=(-1, 1), g_initial=0.0, g_bounds=(-1.0, 1.0), K=1.0)),
         r"^indirect_adaptive_fuzzy_smc\.g_bounds$"),
        ("afs_switching", _c(lambda c, x: sf.indirect_adaptive_fuzzy_smc(
            c, x, x, sf.vector([x]), sf.vector([x]), gammas=(1.0, 1.0), f_initial=0.0,
            f_bounds=(-1, 1), g_initial=1.0, g_bounds=(0.5, 2.0))),
         r"^indirect_adaptive_fuzzy_smc\.switching$"),
        ("afs_k1_floor", _c(lambda c, x: sf.fuzzy_switching_gains(c, x, 0.1, (1.0, 1.0),
                                                                   ((0.5, 2.0), (0.0, 2.0)))),
         r"^fuzzy_switching_gains\.bounds\[0\]$"),
        ("afs_k2_floor", _c(lambda c, x: sf.fuzzy_switching_gains(c, x, 0.1, (1.0, 1.0),
                                                                   ((0.0, 2.0), (-1.0, 2.0)))),
         r"^fuzzy_switching_gains\.bounds\[1\]$"),
        ("afs_direct_gammas", _c(lambda c, x: sf.direct_adaptive_fuzzy_smc(
            c, x, x, sf.vector([x]), K1=1.0, K2=1.0, gammas=(1.0, 1.0, 1.0), theta1_initial=0.0,
            theta1_bounds=(-1, 1), theta2_initial=-1.0, theta2_bounds=(-2, -0.5))),
         r"^direct_adaptive_fuzzy_smc\.gammas$"),
        ("afs_terminal_odd", _c(lambda c, x: sf.terminal_surface(x, x, 1.0, 2, 5, 1e-3)),
         r"^terminal_surface\.q$"),
        ("afs_terminal_ratio", _c(lambda c, x: sf.terminal_surface(x, x, 1.0, 7, 5, 1e-3)),
         r"^terminal_surface\.q$"),
        # describe/fuzzy_blocks.py
        ("partition_labels", lambda: sf.describe.fuzzy_blocks.partition(["A"]), r"^partition\.labels$"),
        ("incremental_values", lambda: sf.describe.fuzzy_blocks.incremental_system(values=(1.0,)),
         r"^incremental_system\.values$"),
        ("boundary_layer_phi", _c(lambda c, x: sf.fuzzy_boundary_layer(
            c, x, x, x, s_scale=1.0, chatter_scale=1.0, rate=1.0, u_bounds=(-1.0, 1.0))),
         r"^fuzzy_boundary_layer\.phi$"),
        # describe/automaton.py
        ("automaton_gain", _c(lambda c, x: sf.automaton_smc(
            c, "ua", x, x, gain=0.0, gain_min=0.0, s_bounds=(-1, 1), e_bounds=(-1, 1))),
         r"^automaton_smc\.gain$"),
        ("automaton_gain_min", _c(lambda c, x: sf.automaton_smc(
            c, "ua", x, x, gain=1.0, gain_min=2.0, s_bounds=(-1, 1), e_bounds=(-1, 1))),
         r"^automaton_smc\.gain_min$"),
        ("automaton_direction", _c(lambda c, x: sf.automaton_smc(
            c, "ua", x, x, gain=1.0, gain_min=0.5, direction=0.0, s_bounds=(-1, 1),
            e_bounds=(-1, 1))), r"^automaton_smc\.direction$"),
        # describe/controller.py, lower.py
        ("name_reused", _c(lambda c, x: c.parameter("x", 1.0)), r"^parameter\.name$"),
        ("input_start", _c(lambda c, x: c.input("y", start=2.0, range=(0.0, 1.0))), r"^input\[y\]\.start$"),
        ("input_start_below", _c(lambda c, x: c.input("y", start=-1.0, range=(0.0, 1.0))),
         r"^input\[y\]\.start$"),
        ("param_value", _c(lambda c, x: c.parameter("k", 2.0, range=(0.0, 1.0))), r"^parameter\[k\]\.value$"),
        ("state_initial", _c(lambda c, x: c.state("z", 2.0, (0.0, 1.0))), r"^state\[z\]\.initial$"),
        ("update_not_state", _c(lambda c, x: c.update("x", 1.0)), r"^update\.state$"),
        ("update_twice", _c(_dup_update), r"^update\.state$"),
        ("update_method", _c(lambda c, x: c.update(c.state("z", 0.0, (0, 1)), x, method="rk4")),
         r"^update\[z\]\.method$"),
        ("output_twice", _c(lambda c, x: (c.output("u", x), c.output("u", x))), r"^output\.name$"),
        ("output_name_used", _c(lambda c, x: (c.signal("s", x), c.output("s", x + 1.0))), r"^output\.name$"),
        ("foreign_ref", _c(_foreign_ref), r"^output\[u\]$"),
        ("two_systems_one_name", _c(_two_systems), r"^signal\[b\]$"),
        ("lower_no_output", _c(lambda c, x: c.lower()), r"^controller\[c\]\.outputs$"),
        ("lower_no_input", lambda: (lambda c: (c.output("u", c.parameter("k", 1.0)), c.lower()))(
            sf.Controller("c", sample_time=0.1)), r"^controller\[c\]\.inputs$"),
        ("lower_output_fuzzy", _c(_output_fuzzy), r"^output\[u\]$"),
        # describe/experiment.py
        ("run_wiring", _replace_run(measure={}), r"\.measure/references$"),
        ("run_actuate", _replace_run(actuate={"u": "nope"}), r"\.actuate\[u\]$"),
        ("run_surface", _replace_run(surface="nope"), r"\.surface/control$"),
        ("run_track", lambda: dataclasses.replace(_run(), track={"theta": "nope"}), r"\.track\[theta\]$"),
        ("run_events", _replace_run(events=(2.0, 1.0), band=0.1), r"\.events$"),
        ("run_events_band", _replace_run(events=(1.0,)), r"\.band$"),
        ("run_labels", _replace_run(labels={"nope": "x"}), r"\.labels\[nope\]$"),
        ("run_reference", lambda: dataclasses.replace(
            _run(), references={**_run().references, "theta_d": lambda t: math.nan}),
         r"\.references\[theta_d\]$"),
        ("experiment_no_run", lambda: sf.Experiment("e", []), r"^experiment\[e\]\.runs$"),
        ("experiment_dup_runs", lambda: sf.Experiment("e", [_run(), _run()]), r"^experiment\[e\]\.runs$"),
        ("experiment_run", lambda: load_example().EXPERIMENT.run("nope"), r"^run$"),
        ("cosimulate_jacobi_numeric",
         lambda: cosimulate(dataclasses.replace(_run(), master="jacobi"), _run().controller.lower(),
                            tmp, numeric="q16.16"), r"^run\[fuzzy_gain\]\.master$"),
        ("experiment_with_plant", lambda: load_example().EXPERIMENT.with_plant("nope", _run().plant),
         r"^plant$"),
        # describe/plant.py
        ("plant_unknown_name", lambda: sf.Plant("no_such_plant"), r"^plant\.name$"),
        ("plant_json_invalid", _plant_dir(tmp, "pj", "{"), r"/pj/plant\.json$"),
        ("plant_json_not_object", _plant_dir(tmp, "po", "[]"), r"/po/plant\.json$"),
        ("plant_json_variables", _plant_dir(tmp, "pl", '{"variables": 5}'), r"/pl/plant\.json\.variables$"),
        ("plant_json_name", _plant_dir(tmp, "pn", '{"name": "x"}'), r"/pn/plant\.json\.name$"),
        ("plant_json_causality", _plant_dir(tmp, "pc", '{"variables": [{"name": "a", "causality": "s"}]}'),
         r"/pc/plant\.json\.variables\[0\]\.causality$"),
        ("plant_json_no_variables", _plant_dir(tmp, "pv", "{}"), r"/pv/plant\.json\.variables$"),
        ("plant_fmu_missing", lambda: _fmu_plant(tmp, "missing.fmu", None), r"^plant\.fmu$"),
        ("plant_fmu_junk", lambda: _fmu_plant(tmp, "junk.fmu", "junk"), r"^plant\.fmu$"),
        ("plant_fmu_fmi1", lambda: _fmu_plant(tmp, "old.fmu", MD1), r"^plant\.fmu$"),
        ("plant_fmu_no_interface", lambda: _fmu_plant(tmp, "none.fmu", _md3(kind="")),
         r"^plant\.fmu$"),
        ("plant_at", lambda: sf.Plant.at(tmp / "x.txt"), r"^plant$"),
        ("plant_start", lambda: sf.Plant("pendulum", start={"theta": 0.0}), r"^plant\[pendulum\]\.start$"),
        ("plant_unknown_variable", _replace_run(measure={"theta": "nope", "dtheta": "dtheta"}),
         r"^run\[\w+\]\.measure\[theta\]$"),
        ("plant_causality", _replace_run(measure={"theta": "u", "dtheta": "dtheta"}),
         r"^run\[\w+\]\.measure\[theta\]$"),
        ("plant_unit", _replace_run(track={"dtheta": "theta_d"}), r"^run\[\w+\]\.track$"),
        ("plant_type", lambda: _fmu_plant(tmp, "q.fmu", _md3()).output("w", "mode"), r"^w$"),
        # plan.py (JSON and API)
        ("plan_not_json", lambda: Plan.from_json("{nope"), r"^plan$"),
        ("plan_schema", PD(_set("schema", 1)), r"^plan\.schema$"),
        ("plan_malformed", PD(lambda d: d.pop("inputs")), r"^plan$"),
        ("plan_system", lambda: _base_plan().system("nope"), r"^fuzzy_system$"),
        ("with_parameters_name", lambda: _base_plan().with_parameters(q=1.0), r"^parameter$"),
        ("with_parameters_value", lambda: _base_plan().with_parameters(k=math.inf), r"^parameter\[k\]$"),
        ("step_kind", PD(_set("steps/0/kind", "loop")), r"^step\[s\]\.kind$"),
        ("tree_constant", PD(_set("outputs/0/expr", ["num", math.nan])), r"^output\[u\]$"),
        ("tree_ref", PD(_set("outputs/0/expr", ["sig", "nope"])), r"^output\[u\]$"),
        ("tree_op", PD(_set("outputs/0/expr", ["nope", ["in", "x"]])), r"^output\[u\]\.op$"),
        ("tree_int_arg", PD(_set("outputs/0/expr", ["powi", ["in", "x"], ["num", 2.5]])),
         r"^output\[u\]\.powi$"),
        ("plan_lawless_state", PD(lambda d: d["updates"].clear()), r"^state\[z\]\.update$"),
        ("tree_arity", PD(_set("outputs/0/expr", ["sin", ["in", "x"], ["in", "x"]])), r"^output\[u\]\.op$"),
        ("system_type", PD(_set("fuzzy_systems/0/type", "t2")), r"^fuzzy_system\[f\]\.type$"),
        ("system_tnorm", PD(_set("fuzzy_systems/0/tnorm", "max")), r"^fuzzy_system\[f\]\.tnorm$"),
        ("system_inputs", PD(_set("fuzzy_systems/0/inputs", [])), r"^fuzzy_system\[f\]\.inputs$"),
        ("system_labels", PD(_set("fuzzy_systems/0/inputs/0/labels", ["A"])),
         r"^fuzzy_system\[f\]\.inputs\[x\]\.mfs$"),
        ("system_shape", PD(_set("fuzzy_systems/0/inputs/0/mfs/0/shape", "Blob")),
         r"^fuzzy_system\[f\]\.inputs\[x\]\.mfs\[A\]\.shape$"),
        ("system_args", PD(_set("fuzzy_systems/0/inputs/0/mfs/0/args", [["a", 0.0]])),
         r"^fuzzy_system\[f\]\.inputs\[x\]\.mfs\[A\]\.args$"),
        # names in another order or one too many: the coefficients would still compute
        ("system_args_names", PD(_set("fuzzy_systems/0/inputs/0/mfs/0/args",
                                      [["b", 0.0], ["a", -1.0], ["c", 1.0]])),
         r"^fuzzy_system\[f\]\.inputs\[x\]\.mfs\[A\]\.args$"),
        ("system_args_extra", PD(_set("fuzzy_systems/0/inputs/0/mfs/0/args",
                                      [["a", -1.0], ["b", 0.0], ["c", 1.0], ["d", 2.0]])),
         r"^fuzzy_system\[f\]\.inputs\[x\]\.mfs\[A\]\.args$"),
        ("system_it2_mf", PD(lambda d: d["fuzzy_systems"][0]["inputs"][0]["mfs"].__setitem__(
            0, d["fuzzy_systems"][1]["inputs"][0]["mfs"][0])), r"^fuzzy_system\[f\]\.inputs\[x\]\.mfs\[A\]$"),
        ("system_no_rules", PD(_set("fuzzy_systems/0/antecedents", [])), r"^fuzzy_system\[f\]\.antecedents$"),
        ("system_ante_index", PD(_set("fuzzy_systems/0/antecedents/1", [2])),
         r"^fuzzy_system\[f\]\.antecedents\[1\]$"),
        ("system_reducer", PD(_set("fuzzy_systems/1/reducer", "cog")), r"^fuzzy_system\[g\]\.reducer$"),
        ("system_c_lo_len", PD(_set("fuzzy_systems/1/c_lo", [])), r"^fuzzy_system\[g\]\.consequents$"),
        ("system_c_order", PD(_set("fuzzy_systems/1/c_lo", [2.0])), r"^fuzzy_system\[g\]\.consequents$"),
        ("system_q", PD(_set("fuzzy_systems/1/q", -0.1)), r"^fuzzy_system\[g\]\.q$"),
        ("system_q_above", PD(_set("fuzzy_systems/1/q", 1.0 + 1e-12)), r"^fuzzy_system\[g\]\.q$"),
        ("system_consequents", PD(_set("fuzzy_systems/0/consequents", [1.0])),
         r"^fuzzy_system\[f\]\.consequents$"),
        ("system_order", PD(_set("fuzzy_systems/0/order", 2)), r"^fuzzy_system\[f\]\.order$"),
        ("system_order_float", PD(_set("fuzzy_systems/0/order", 0.5)), r"^fuzzy_system\[f\]\.order$"),
        ("system_rows", PD(_set("fuzzy_systems/0/order", 1)), r"^fuzzy_system\[f\]\.consequents$"),
        ("validate_schema", _with_schema(1), r"^plan\.schema$"),
        ("plan_sample_time", PD(_set("sample_time", 0.0)), r"^controller\.sample_time$"),
        ("plan_sample_time_inf", PD(_set("sample_time", "inf")), r"^controller\.sample_time$"),
        ("plan_no_outputs", PD(_set("outputs", [])), r"^controller\[base\]\.outputs$"),
        ("plan_no_inputs", PD(_set("inputs", [])), r"^controller\[base\]\.inputs$"),
        ("plan_dup_name", PD(_set("parameters/0/name", "x")), r"^parameter\.name$"),
        ("plan_dup_vr", PD(_set("parameters/0/vr", 1)), r"^parameter\[k\]\.vr$"),
        ("plan_vr_float", PD(_set("parameters/0/vr", 7.5)), r"^parameter\[k\]\.vr$"),
        ("plan_output_vr_text", PD(_set("outputs/0/vr", "9")), r"^output\[u\]\.vr$"),
        ("plan_value", PD(_set("states/0/value", 3.0)), r"^state\[z\]\.value$"),
        ("plan_value_below", PD(_set("states/0/value", -1.5)), r"^state\[z\]\.value$"),
        ("plan_value_nan", PD(_set("inputs/0/value", "nan")), r"^input\[x\]\.value$"),
        ("plan_dup_systems", PD(_set("fuzzy_systems/1/name", "f")), r"^fuzzy_systems$"),
        ("plan_step_system", PD(_set("steps/1/system", "nope")), r"^step\[y\]\.system$"),
        ("plan_step_args", PD(_set("steps/1/args", [])), r"^step\[y\]\.args$"),
        ("plan_step_extra", PD(_set("steps/1/extra", [["h7", "h"]])), r"^step\[y\]\.extra$"),
        ("plan_target_twice", PD(lambda d: d["steps"].append(copy.deepcopy(d["steps"][0]))),
         r"^step\[s\]\.target$"),
        ("plan_update_state", PD(_set("updates/0/state", "k")), r"^update\.state$"),
        ("plan_update_method", PD(_set("updates/0/method", "rk4")), r"^update\[z\]\.method$"),
        ("plan_two_laws", PD(lambda d: d["updates"].append(copy.deepcopy(d["updates"][0]))),
         r"^updates$"),
        ("plan_input_name", PD(_set("fuzzy_systems/0/inputs/0/name", "1x")),
         r"^fuzzy_system\[f\]\.inputs\.name$"),
        ("plan_mf_coeffs", PD(_set("fuzzy_systems/0/inputs/0/mfs/0/args/1/1", -1.0)),
         r"^fuzzy_system\[f\]\.inputs\[x\]\.mfs\[A\]\.args$"),
        ("plan_consequent_number", PD(_set("fuzzy_systems/0/consequents/0", "a")),
         r"^fuzzy_system\[f\]\.consequents$"),
        ("plan_ante_no_term", PD(_set("fuzzy_systems/0/antecedents/1", [-1])),
         r"^fuzzy_system\[f\]\.antecedents\[1\]$"),
        ("plan_weights", PD(_set("fuzzy_systems/0/weights", [1.0])), r"^fuzzy_system\[f\]\.weights$"),
        ("plan_connectives", PD(_set("fuzzy_systems/0/connectives", ["xor", "and"])),
         r"^fuzzy_system\[f\]\.connectives$"),
        ("plan_mam_output", PD(lambda d: d["fuzzy_systems"][0].pop("output"), MBASE),
         r"^fuzzy_system\[m\]\.output$"),
        ("plan_mam_range", PD(_set("fuzzy_systems/0/output/range", [1.0, -1.0]), MBASE),
         r"^fuzzy_system\[m\]\.output\.range$"),
        ("plan_mam_resolution", PD(_set("fuzzy_systems/0/resolution", 1), MBASE),
         r"^fuzzy_system\[m\]\.resolution$"),
        ("plan_mam_resolution_float", PD(_set("fuzzy_systems/0/resolution", 50.5), MBASE),
         r"^fuzzy_system\[m\]\.resolution$"),
        ("plan_mam_consequents", PD(_set("fuzzy_systems/0/consequents", [1]), MBASE),
         r"^fuzzy_system\[m\]\.consequents$"),
        # describe/fis.py: reading (FIS changed) and writing
        ("fis_no_section", lambda: parse_fis(""), r"^fis$"),
        ("fis_line", _fis(("[Input1]", "junk\n[Input1]")), r"^fis$"),
        ("fis_string", _fis(("Name='x'", "Name=x")), r"^fis\[Input1\]\.Name$"),
        ("fis_numbers", _fis(("Range=[0 1]", "Range=[0 a]")), r"^fis\[Input1\]\.Range$"),
        ("fis_not_finite", _fis(("Range=[0 1]", "Range=[0 inf]")), r"^fis\[Input1\]\.Range$"),
        ("fis_range", _fis(("Range=[0 1]", "Range=[1 0]")), r"^fis\[Input1\]\.Range$"),
        ("fis_count", _fis(("NumMFs=1", "NumMFs=")), r"^fis\[Input1\]\.NumMFs$"),
        ("fis_num_mfs", _fis(("NumMFs=1", "NumMFs=2")), r"^fis\[Input1\]\.NumMFs$"),
        ("fis_choice", _fis(("'mamdani'", "'tsk'")), r"^fis\[System\]\.Type$"),
        ("fis_num_outputs", _fis(("NumRules=1", "NumRules=1\nNumOutputs=2")),
         r"^fis\[System\]\.NumOutputs$"),
        ("fis_num_rules", _fis(("NumRules=1", "NumRules=2")), r"^fis\[System\]\.NumRules$"),
        ("fis_mf_syntax", _mf1("x"), r"^fis\[Input1\]\.MF1$"),
        ("fis_mf_trailing", _mf1("'trimf',[0 0.5 1] x"), r"^fis\[Input1\]\.MF1$"),
        ("fis_mf_lower_count", _mf1("'trimf',[0 0.5 1],[1]"), r"^fis\[Input1\]\.MF1\.lower$"),
        ("fis_mf_type", _mf1("'pimf',[0 0.5 1]"), r"^fis\[Input1\]\.MF1$"),
        ("fis_mf_params", _mf1("'trimf',[0 1]"), r"^fis\[Input1\]\.MF1\.params$"),
        ("fis_mf_invalid", _mf1("'trimf',[1 0.5 0]"), r"^fis\[Input1\]\.MF1$"),
        ("fis_lower_scale", _mf1("'trimf',[0 0.5 1],[0 0]"), r"^fis\[Input1\]\.MF1\.LowerScale$"),
        ("fis_lower_lag", _mf1("'trimf',[0 0.5 1],[1 1]"), r"^fis\[Input1\]\.MF1\.LowerLag$"),
        ("fis_lower_inexact", _mf1("'trimf',[0 0.5 1],[0.5 0]"), r"^fis\[Input1\]\.MF1$"),
        ("fis_rule_syntax", _fis(("1, 1 (1) : 1", "1 (1) : 1")), r"^fis\[Rules\]\[0\]$"),
        ("fis_rule_indices", _fis(("1, 1 (1) : 1", "1 1, 1 (1) : 1")), r"^fis\[Rules\]\[0\]$"),
        ("fis_rule_output", _fis(("1, 1 (1) : 1", "1, 2 (1) : 1")), r"^fis\[Rules\]\[0\]$"),
        ("fis_rule_weight", _fis(("1, 1 (1) : 1", "1, 1 (2) : 1")), r"^fis\[Rules\]\[0\]$"),
        ("fis_rule_connective", _fis(("1, 1 (1) : 1", "1, 1 (1) : 3")), r"^fis\[Rules\]\[0\]$"),
        ("fis_rule_mf_index", _fis(("1, 1 (1) : 1", "2, 1 (1) : 1")), r"^fis\[Rules\]\[0\]$"),
        ("fis_sugeno_output", _fis(SUGENO), r"^fis\[Output1\]\.MF1$"),
        ("fis_sugeno_params", _fis(SUGENO, ("'B':'trimf',[0 0.5 1]", "'B':'constant',[1 2]")),
         r"^fis\[Output1\]\.MF1\.params$"),
        ("fis_missing", lambda: load_fis(tmp / "missing.fis"), r"^fis$"),
        ("fis_export_mf", lambda: fis_text(_ellip),
         r"^fuzzy_system\[g\]\.inputs\[x\]\.terms\[A\]$"),
        ("fis_export_interval", lambda: fis_text(it2()), r"^fuzzy_system\[g\]\.outputs\[c0\]$"),
        ("fis_export_reducer", lambda: fis_text(it2(reducer="sortfree")), r"^fuzzy_system\[g\]\.reducer$"),
        ("fis_export_resolution", lambda: fis_text(mam(resolution=201)),
         r"^fuzzy_system\[m\]\.resolution$"),
        # catalog.check_fuzzy_output
        ("fuzzy_out_unknown", lambda: catalog.check_fuzzy_output("e", "zz", "t1_wavg", 2), r"^e$"),
        ("fuzzy_out_index", lambda: catalog.check_fuzzy_output("e", "h2", "t1_wavg", 2), r"^e$"),
        ("fuzzy_out_y_index", lambda: catalog.check_fuzzy_output("e", "y_l1", "it2", 2), r"^e$"),
        ("fuzzy_out_kind", lambda: catalog.check_fuzzy_output("e", "y_l", "t1_wavg", 2), r"^e$"),
        # backends, codegen
        ("numeric", lambda: get("q8.8"), r"^numeric$"),
        ("float_nan_literal", lambda: get("float64").literal(math.nan), r"^literal$"),
        ("float32_literal", lambda: get("float32").literal(1e39), r"^literal$"),
        ("fixed_literal", lambda: render_controller(plan_of(out=lambda x: x + 3e12), "q16.16"),
         r"^literal$"),
        ("fixed_too_steep", lambda: fx.fuzzy_system(_steep.lower()),
         r"^fuzzy_system\[f\]\.inputs\[x\]\.mfs\[A\]$"),
        ("fixed_pow_not_positive", _plan_with_bell_args([["a", 1.0], ["b", -1.0], ["c", 0.0]]),
         r"^fuzzy_system\[f\]\.inputs\[x\]\.mfs\[A\]$"),
        ("fixed_pow_too_large", lambda: fx.fuzzy_system(
            t1(inputs=[var(terms={"A": sf.Bell(1.0, 2e9, 0.0), "B": TRI})]).lower()),
         r"^fuzzy_system\[f\]\.inputs\[x\]\.mfs\[A\]$"),
        ("fixed_pow_too_small", lambda: fx.fuzzy_system(
            t1(inputs=[var(terms={"A": sf.Bell(1.0, 1e-30, 0.0), "B": TRI})]).lower()),
         r"^fuzzy_system\[f\]\.inputs\[x\]\.mfs\[A\]$"),
        ("fixed_bell_a", _plan_with_bell_args([["a", -1.0], ["b", 1.0], ["c", 0.0]]),
         r"^fuzzy_system\[f\]\.inputs\[x\]\.mfs\[A\]$"),
        ("fixed_ellip_width", lambda: fx.it2_system(_ellip.lower()),
         r"^fuzzy_system\[g\]\.inputs\[x\]\.mfs\[A\]$"),
        ("fixed_breakpoints", lambda: fx.fuzzy_system(_far.lower()), r"^fuzzy_system\[f\]\.inputs\[x\]$"),
        ("fixed_not_t1", lambda: fx.fuzzy_system(it2().lower()), r"^fuzzy_system\[g\]\.type$"),
        # 2 rules, outputs up to 3.3e9: the sums fit at f = 0 (2 (3.3e9 + 1) < 2^33), a Q31.0 not
        ("fixed_tsk_range", lambda: fx.fuzzy_system(_tsk(0.0, 1e5, rng=(-3e4, 3e4)).lower()),
         r"^fuzzy_system\[f\]\.consequents$"),
        ("fixed_tsk_sum", lambda: fx.fuzzy_system(_tsk(0.0, 1e9, rng=(-3e4, 3e4)).lower()),
         r"^fuzzy_system\[f\]\.consequents$"),
        ("fixed_tsk_coef", lambda: fx.fuzzy_system(_tsk(0.0, 3e4, rng=(-3e4, 3e4)).lower(),
                                                   [(-1e-6, 1e-6)]),
         r"^fuzzy_system\[f\]\.consequents$"),
        ("fixed_not_it2", lambda: fx.it2_system(t1().lower()), r"^fuzzy_system\[f\]\.type$"),
        ("fixed_it2_sum", lambda: fx.it2_system(it2(rules=[sf.Rule(("A",), (0.0, 2.0**30))] * 2).lower()),
         r"^fuzzy_system\[g\]\.consequents$"),
        ("limits_inputs", _five_inputs(), r"^fuzzy_system\[f\]\.inputs$"),
        ("limits_mfs", _many_mfs(), r"^fuzzy_system\[f\]\.inputs\[x\]\.mfs$"),
        ("limits_output_mfs", lambda: render_controller(plan_of(_many_out), "float64"),
         r"^fuzzy_system\[m\]\.output\.mfs$"),
        ("fixed_mamdani_spacing", lambda: fx.mamdani_system(
            mam(output_range=(0.0, 32768.0), resolution=2).lower()), r"^fuzzy_system\[m\]\.output\.range$"),
        ("plant_new_exists", _existing_plant(tmp), r"^plant new$"),
        # sim/fuzzy_plots.py
        ("plot_surface_inputs", lambda: fuzzy_plots.surface(t1().lower()), r"^fuzzy_system\[f\]\.inputs$"),
        ("plot_firing_point", lambda: fuzzy_plots.firing(t1().lower(), [0.0, 0.0]),
         r"^fuzzy_system\[f\]\.point$"),
        # build/cross.py
        ("platforms_unknown", lambda: cross.resolve_platforms("x86_64-linux,win64"), r"^platforms$"),
        ("platforms_none", lambda: cross.resolve_platforms([]), r"^platforms$"),
        # build/fmu.py
        ("fmu_numeric", lambda: fmu.check_fmu_numeric("q8.8"), r"^numeric$"),
        ("fmu_f32", lambda: fmu._f32(1e39), r"^Float32 value$"),
        ("fmu_kind", lambda: fmu._variable("v", 1, "input", "fixed"), r"^variable\[v\]$"),
        ("fmu_vr", lambda: fmu._variable("v", -1, "input", "continuous"), r"^variable\[v\]\.valueReference$"),
        ("fmu_start", lambda: fmu._variable("v", 1, "input", "continuous", start=math.inf),
         r"^variable\[v\]\.start$"),
        ("fmu_type", lambda: fmu._variable("v", 1, "input", "continuous", typ="Int8"),
         r"^variable\[v\]\.type$"),
        ("fmu_dup", lambda: fmu._check(_var_table(name="a")), r"^variables\.name$"),
        ("fmu_ident", lambda: fmu._check(_var_table(name="b c")), r"^variable\.name$"),
        ("fmu_dependency", lambda: fmu._check(_var_table(dependencies=["q"])),
         r"^variable\[b\]\.dependencies$"),
        ("fmu2_float32", lambda: fmu.render_fmu_config("m", "{0}", _var_table(type="Float32"), 2),
         r"^variables\.type$"),
        ("fmu3_array_vrs", lambda: fmu.fmi3_arrays(
            [fmu._variable("w[0]", 1, "input", "continuous", start=0.0),
             fmu._variable("w[1]", 3, "input", "continuous", start=0.0)]),
         r"^variable\[w\]\.valueReference$"),
        ("plant_unknown", lambda: fmu.build_plant_fmu("no_such_plant"), r"^plant\.name$"),
        ("plant_renamed", _plant_renamed(tmp), r"/plants/foo/plant\.json\.name$"),
        # target/build.py
        ("target_encoder", _skeleton(encoders=["nope"]), r"^encoders$"),
        ("target_pwm", _skeleton(pwm=["nope"]), r"^pwm$"),
        ("target_count", _skeleton(encoders=["th", "v", "th"]), r"^encoders$"),
        ("target_pwm_twice", _skeleton(pwm=["u", "u"]), r"^pwm$"),
        ("target_fault_action", _skeleton(fault_action="explode"), r"^fault_action$"),
        ("target_full_scale_output", _skeleton(full_scale={"v": 1.0}), r"^full_scale\[v\]$"),
        ("target_full_scale_value", _skeleton(full_scale={"u": 0.0}), r"^full_scale\[u\]$"),
        ("report_max_share", lambda: report.cost_report(None, None, [], [], "", max_share=0.0),
         r"^max_share$"),
        ("report_period", lambda: report.cost_report(None, None, [], [], "", period=-1.0),
         r"^period$"),
        ("target_sample_time", _skeleton(T=1.0), r"^sample_time$"),
        ("target_sample_time_small", _skeleton(T=5e-9), r"^sample_time$"),
        ("target_numeric", lambda: tb.check_numeric("float64"), r"^numeric$"),
        ("target_mcu", lambda: tb.build_target(_base_plan(), "float32", tmp / "t", mcu="avr"), r"^mcu$"),
        # describe/system.py
        ("system_master", _sys(master="parallel"), r"^system\[s\]\.master$"),
        ("noise_seed", lambda: sf.Noise(1.0, seed=1.5, period=0.1), r"^noise\.seed$"),
        ("table_order", _csv(tmp, "time,w\n1,1\n0,2\n"), r"^source\.csv\[s\.csv\]\[w\]\.time$"),
        ("source_empty", lambda: sf.Source({}), r"^source\.outputs$"),
        ("source_not_fn", lambda: sf.Source({"w": 1.0}), r"^source\.outputs\[w\]$"),
        ("source_csv_missing", lambda: sf.Source.csv(tmp / "none.csv"), r"^source\.csv$"),
        ("source_csv_time", _csv(tmp, "t,w\n0,1\n"), r"^source\.csv\[s\.csv\]\.time$"),
        ("source_csv_column", _csv(tmp, "time,w\n0,1\n", columns=["v"]),
         r"^source\.csv\[s\.csv\]\.columns$"),
        ("source_csv_value", _csv(tmp, "time,w\n0,x\n"), r"^source\.csv\[s\.csv\]\[w\]$"),
        ("fault_value", lambda: sf.Fault(1.0, math.inf), r"^fault\.value$"),
        ("fault_duration", lambda: sf.Fault(1.0, duration=0.0), r"^fault\.duration$"),
        ("channel_add", lambda: sf.Channel(add=lambda t: math.nan), r"^channel\.add$"),
        ("channel_fault", lambda: sf.Channel(fault=1.0), r"^channel\.fault$"),
        ("system_port_syntax", _sys(conns=[("ptheta", "k.x")]), r"^system\[s\]\.connections$"),
        ("system_port_component", _sys(conns=[("q.theta", "k.x")]), r"^system\[s\]\.connections$"),
        ("system_no_component", lambda: sf.System("s", {}, [], 1.0), r"^system\[s\]\.components$"),
        ("system_component_type", _sys({"z": 1.0}), r"^system\[s\]\.components\[z\]$"),
        ("system_param_controller", _sys(parameters={"k.gain": 1.0}),
         r"^system\[s\]\.parameters$"),
        ("system_param_source", _sys(parameters={"r.w": 1.0}), r"^system\[s\]\.parameters$"),
        ("system_pair", _sys(conns=[("p.theta", "k.x", "x")]), r"^system\[s\]\.connections$"),
        ("system_not_output", _sys(conns=[("p.nope", "k.x")]), r"^system\[s\]\.connections$"),
        ("system_not_input", _sys(conns=[("p.theta", "k.nope")]), r"^system\[s\]\.connections$"),
        ("system_fed_twice", _sys(conns=[("p.theta", "k.x"), ("p.dtheta", "k.x")]),
         r"^system\[s\]\.connections$"),
        ("system_units", _sys({"k": _gain_ctrl(unit="m")}), r"^system\[s\]\.connections$"),
        ("system_unconnected", _sys(conns=[]), r"^system\[s\]\.connections$"),
        ("system_output_kind", _sys(surfaces={"s": "p.theta"}, boundary=1.0),
         r"^system\[s\]\.surfaces/control\[s\]$"),
        ("system_track_pair", _sys(track={"e": "p.theta"}), r"^system\[s\]\.track\[e\]$"),
        ("system_boundary", _sys(surfaces={"s1": "k.y"}, boundary={"s2": 1.0}),
         r"^system\[s\]\.boundary$"),
        ("system_step_needed", _sys({"z": _slow_ctrl()}, [("p.theta", "k.x"), ("p.theta", "z.x")]),
         r"^system\[s\]\.step$"),
        ("system_step_equal", _sys(step=0.25), r"^system\[s\]\.step$"),
        ("system_stop", _sys(stop=1.25), r"^system\[s\]\.stop_time$"),
        ("system_loop", _sys({"c": sf.Channel(), "d": sf.Channel()},
              [("p.theta", "k.x"), ("c.out", "d.in"), ("d.out", "c.in")]),
         r"^system\[s\]\.connections$"),
        # build/source_fmu.py and sim/ssp.py (all checked before anything is built)
        ("ssp_fault_nan", _export(tmp, c=sf.Channel(fault=sf.Fault(0.5, math.nan))),
         r"^system\[s\]\.components\[c\]\.fault$"),
        ("ssp_source_inf", _export(tmp, q=sf.Source({"w": lambda t: math.inf if t > 0.5 else 0.0})),
         r"^system\[s\]\.components\[q\]\.outputs\[w\]$"),
        ("ssp_channel_inf", _export(tmp, c=sf.Channel(add=lambda t: math.inf if t > 0.5 else 0.0)),
         r"^system\[s\]\.components\[c\]\.add$"),
        ("ssp_fmi3", _export(tmp, q=lambda: _fmu_plant(tmp, "q3.fmu", _md3())),
         r"^system\[s\]\.components\[q\]$"),
        ("ssp_not_zip", _ssp_file(tmp, None), r"^ssp$"),
        ("ssp_no_ssd", _ssp_file(tmp, {"a.txt": "x"}), r"^ssp$"),
        ("ssp_no_system", _ssp_file(tmp, {"SystemStructure.ssd":
                                          f'<ssd:SystemStructureDescription {SSD_NS}/>'}),
         r"SystemStructure\.ssd$"),
        ("ssp_no_experiment", _ssp_file(tmp, {"SystemStructure.ssd":
                                              f'<ssd:SystemStructureDescription {SSD_NS}>'
                                              '<ssd:System name="s"/></ssd:SystemStructureDescription>'}),
         r"SystemStructure\.ssd$"),
        # spec_file.py
        ("spec_several", lambda: load_spec(EXAMPLE).plan(), r"^--run$"),
        ("spec_unknown_run", lambda: load_spec(EXAMPLE).plan("nope"), r"^--run$"),
        ("spec_system", lambda: load_spec(EXAMPLE).system("nope"), r"^--system$"),
        ("spec_missing", _spec(tmp, "missing.py", None), r"^SPEC$"),
        # cli.py
        ("cli_plot_system", _cli(tmp, "plot", str(EXAMPLE), str(tmp), "nope", None, None), r"^--system$"),
        ("cli_plot_no_system", _cli(tmp, "plot", "EMPTY", str(tmp), None, None, None), r"^SPEC$"),
        ("cli_plot_at", _cli(tmp, "plot", str(EXAMPLE), str(tmp), None, None, "a,b"), r"^--at$"),
        ("cli_fis_out", _cli(tmp, "fis import", "FIS", str(tmp / "f.txt"), 0.01, 101), r"^--out$"),
        ("spec_not_python", _spec(tmp, "spec.txt", "x = 1\n"), r"^SPEC$"),
        ("spec_empty", _spec(tmp, "empty_spec.py", "x = 1\n"), r"^SPEC$"),
        # sim/overrides.py, sim/evaluate.py
        ("override_nan", _split({"lam": math.nan}), r"^run\[fuzzy_gain\]\.parameters\[lam\]$"),
        ("override_plant", _split({"plant.nope": 1.0}), r"\.parameters\[plant\.nope\]$"),
        ("override_unknown", _split({"nope": 1.0}), r"\.parameters\[nope\]$"),
        ("override_constant", _split({"lam": 5.0}, constant=True), r"\.parameters\[lam\]$"),
        ("override_range", _split({"lam": -1.0}), r"\.parameters\[lam\]$"),
        ("override_pil", lambda: sf.run_experiment(load_example().EXPERIMENT, tmp / "r", pil=True,
                                                   parameters={"lam": 12.0}), r"^parameters$"),
        ("evaluate_master", lambda: sf.evaluate(_run(), {}, master="nope"), r"^master$"),
        ("override_system", lambda: sf.run_experiment(sf.Experiment("e", [_sys()()]), tmp / "s",
                                                      parameters={"lam": 12.0}), r"^parameters$"),
        # tune/space.py
        ("param_syntax", lambda: space.parse_dimension("lam"), r"^--param$"),
        ("param_number", lambda: space.parse_dimension("lam=a:2"), r"^--param$"),
        ("param_interval", lambda: space.parse_dimension("lam=3:2"), r"^--param lam$"),
        ("param_count", lambda: space.parse_dimension("lam=1:2:0"), r"^--param lam$"),
        ("param_none", lambda: space.resolve(_base_plan(), []), r"^--param$"),
        ("param_twice", lambda: space.resolve(_base_plan(), [space.dimension("k", 0, 1)] * 2),
         r"^--param$"),
        ("grid_count", lambda: space.grid([space.dimension("k", 0, 1)]), r"^--param$"),
        ("sample_method", lambda: space.unit_samples("sobol", 4, 1, 0), r"^--sample$"),
        ("sample_n", lambda: space.sample([space.dimension("k", 0, 1)], "lhs"), r"^--n$"),
        # tune/moo.py
        ("objective_unknown", lambda: moo.objectives(["nope"], _BASELINE, 10.0), r"^--objectives$"),
        ("objective_twice", lambda: moo.objectives(["iae", "iae"], _BASELINE, 10.0),
         r"^--objectives$"),
        ("objective_delta", lambda: moo.objectives(["g1"], _BASELINE, 10.0, delta1=-1.0),
         r"^--delta1$"),
        ("tune_algorithm", lambda: moo._algorithm("nope", 4), r"^--algorithm$"),
        ("tune_generations", lambda: moo.tune(None, [], [], 0, 4, 0, tmp), r"^--generations"),
        ("tune_resume", lambda: moo.check_resume({"seed": 1}, {"seed": 2}, tmp / "c.pkl"),
         r"^--resume$"),
        ("engine", lambda: check_engine("rust"), r"^engine$"),
    ]


#: raise sites no input of the API reaches (file, enclosing function, first argument as written)
UNREACHABLE = {
    ("backends/fixed.py", "_coef", "where"):
        "the second check (shift > 62): the shift is at most fx + (62 - fx + target) - target",
    ("backends/fixed.py", "_lower_mf", "w"):
        "the last one (unknown MF kind): every catalogue kind has a branch",
    ("backends/fixed.py", "FixedPrinter.op", "'expression.op'"):
        "every unary catalogue operator has a fixed-point printing",
    ("backends/fixed.py", "FixedPrinter._mul", "'expression.mul'"):
        "the product's shift is in range for every pair of formats frac_for gives",
}
#: raise sites that need a C compiler, checked (with their field) by a module marked c
ELSEWHERE = {
    ("build/cffi_build.py", "CController.set_parameter", "'parameter'"):
        "tests/test_saturations.py::test_unknown_parameter",
}


# -- the tests ------------------------------------------------------------------------------------
def _site(exc: BaseException) -> tuple[str, int]:
    tb = exc.__traceback__
    assert tb is not None
    while tb.tb_next is not None:
        tb = tb.tb_next
    return str(Path(tb.tb_frame.f_code.co_filename).resolve().relative_to(PKG)), tb.tb_lineno


def _run_case(thunk: Callable[[], Any], field: str) -> tuple[str, int]:
    with pytest.raises(DescriptionError) as ei:
        thunk()
    err = ei.value
    assert re.search(field, err.field), (err.field, field)
    assert str(err).startswith(f"{err.field} = ") and err.reason  # names field, value, reason
    return _site(err)


_IDS = [c[0] for c in cases(Path("."))]


@pytest.mark.parametrize("case", _IDS)
def test_each_description_error(case: str, tmp_path: Path) -> None:
    _, thunk, field = next(c for c in cases(tmp_path) if c[0] == case)
    _run_case(thunk, field)


def _makes_error(call: ast.Call) -> bool:
    """``DescriptionError(...)``, ``sf.DescriptionError(...)`` or a factory ``t.error(...)``
    (describe/rule_text.py) that returns one."""
    f = call.func
    return (getattr(f, "id", None) == "DescriptionError"
            or isinstance(f, ast.Attribute) and f.attr in ("DescriptionError", "error"))


def raise_sites() -> dict[tuple[str, int], tuple[str, str, str]]:
    """(file, line) -> (file, enclosing function, first argument) of every raise of a
    DescriptionError (:func:`_makes_error`)."""
    out = {}
    for p in sorted(PKG.rglob("*.py")):
        rel = str(p.relative_to(PKG))

        def visit(node: ast.AST, fn: str, rel: str = rel) -> None:
            for ch in ast.iter_child_nodes(node):
                f = fn
                if isinstance(ch, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                    f = f"{fn}.{ch.name}" if fn else ch.name
                if isinstance(ch, ast.Raise) and isinstance(ch.exc, ast.Call) and _makes_error(ch.exc):
                    out[(rel, ch.lineno)] = (rel, f, ast.unparse(ch.exc.args[0]))
                visit(ch, f, rel)

        visit(ast.parse(p.read_text(encoding="utf-8")), "")
    return out


def test_every_raise_site_is_covered(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    sites = raise_sites()
    hit: dict[tuple[str, int], str] = {}
    for name, thunk, field in cases(tmp_path):
        hit.setdefault(_run_case(thunk, field), name)
    assert set(hit) <= set(sites), set(hit) - set(sites)
    missing = {s: sites[s] for s in sites if s not in hit}
    unexplained = {s: k for s, k in missing.items() if k not in UNREACHABLE and k not in ELSEWHERE}
    assert not unexplained, unexplained
    # every UNREACHABLE / ELSEWHERE entry names exactly one uncovered site
    assert sorted([*UNREACHABLE, *ELSEWHERE]) == sorted(missing.values())
    with capsys.disabled():
        sys.stderr.write(f"\nDescriptionError raise sites: {len(sites)}, covered here {len(hit)}, "
                         f"in C tests {len(ELSEWHERE)}, unreachable {len(UNREACHABLE)}\n")
