"""MATLAB .fis import and export: MATLAB's documented tipper and its evalfis outputs, Sugeno and
type-2 files with hand-computed outputs, round trips, and an error for every unsupported
feature naming it."""

from __future__ import annotations

import math

import pytest
from click.testing import CliRunner
from conftest import EXAMPLE, ROOT, load_example

import smfc_fmi as sf
from smfc_fmi import catalog
from smfc_fmi.cli import main
from smfc_fmi.describe.fis import fis_text, parse_fis, system_from_plan

# tipper.fis as shipped with the Fuzzy Logic Toolbox (the "tipping problem" of its
# documentation: service gaussmf, food trapmf, tip trimf; rules 1 and 3 are OR rules)
TIPPER = """[System]
Name='tipper'
Type='mamdani'
Version=2.0
NumInputs=2
NumOutputs=1
NumRules=3
AndMethod='min'
OrMethod='max'
ImpMethod='min'
AggMethod='max'
DefuzzMethod='centroid'

[Input1]
Name='service'
Range=[0 10]
NumMFs=3
MF1='poor':'gaussmf',[1.5 0]
MF2='good':'gaussmf',[1.5 5]
MF3='excellent':'gaussmf',[1.5 10]

[Input2]
Name='food'
Range=[0 10]
NumMFs=2
MF1='rancid':'trapmf',[0 0 1 3]
MF2='delicious':'trapmf',[7 9 10 10]

[Output1]
Name='tip'
Range=[0 30]
NumMFs=3
MF1='cheap':'trimf',[0 5 10]
MF2='average':'trimf',[10 15 20]
MF3='generous':'trimf',[20 25 30]

[Rules]
1 1, 1 (1) : 2
2 0, 2 (1) : 1
3 2, 3 (1) : 2
"""

#: evalfis(readfis("tipper"), [2 1; 4 5; 7 8]) = [7.0169; 14.4585; 20.3414], printed to 4
#: decimals in https://www.mathworks.com/help/fuzzy/mamfis.evalfis.html (Examples)
TIPPER_DOCUMENTED = [((2.0, 1.0), 7.0169), ((4.0, 5.0), 14.4585), ((7.0, 8.0), 20.3414)]

SUGENO = """[System]
Name='sg'
Type='sugeno'
NumInputs=2
NumOutputs=1
NumRules=4
AndMethod='prod'
OrMethod='probor'

[Input1]
Name='e'
Range=[-1 1]
NumMFs=2
MF1='N':'trimf',[-2 -1 1]
MF2='P':'gbellmf',[0.5 2 1]

[Input2]
Name='de'
Range=[-2 2]
NumMFs=2
MF1='L':'sigmf',[-3 0]
MF2='H':'linsmf',[-1 1]

[Output1]
Name='u'
Range=[-4 2]
NumMFs=2
MF1='A':'constant',[-3]
MF2='B':'linear',[2 -1 0.5]

[Rules]
1 1, 1 (1) : 1
2 -1, 2 (0.5) : 2
0 2, 1 (1) : 1
-2 0, 2 (0.25) : 1
"""


def _sugeno_by_hand(e: float, de: float) -> float:
    """The MATLAB Sugeno output of SUGENO, written out: weighted average of the rule outputs
    with firings w_i (prod AND, probor OR, NOT = 1 - mu, times the rule weight)."""
    n = max(0.0, min((e + 2) / 1, (1 - e) / 2))          # trimf [-2 -1 1]
    p = 1 / (1 + abs((e - 1) / 0.5) ** 4)                 # gbellmf [0.5 2 1]
    lo = 1 / (1 + math.exp(3 * de))                       # sigmf [-3 0]
    hi = min(1.0, max(0.0, (de + 1) / 2))                 # linsmf [-1 1]
    a, b = -3.0, 2 * e - de + 0.5
    w = [n * lo, 0.5 * (p + (1 - lo) - p * (1 - lo)), hi, 0.25 * (1 - p)]
    z = [a, b, a, b]
    return sum(wi * zi for wi, zi in zip(w, z)) / sum(w)


TYPE2 = """[System]
Name='t2'
Type='sugeno'
NumInputs=1
NumOutputs=1
NumRules=3
AndMethod='prod'
TypeReductionMethod='karnikmendel'

[Input1]
Name='x'
Range=[-1 1]
NumMFs=3
MF1='N':'trimf',[-2 -1 0],[1 0.25]
MF2='Z':'trimf',[-1 0 1],[1 0.5 0.5]
MF3='P':'gaussmf',[0.4 1],1,0

[Output1]
Name='u'
Range=[-2 2]
NumMFs=3
MF1='a':'constant',[-1]
MF2='b':'constant',[0]
MF3='c':'constant',[1.5]

[Rules]
1, 1 (1) : 1
2, 2 (1) : 1
3, 3 (1) : 1
"""


def _same(a: sf.FuzzySystem, b: sf.FuzzySystem) -> None:
    """Two descriptions are the same system: equal plan entries, inputs, rules and outputs."""
    assert type(a) is type(b)
    assert a.lower() == b.lower()
    assert a.inputs == b.inputs and a.rules == b.rules and a.outputs == b.outputs


# -- the documented tipper ---------------------------------------------------------------------
def test_tipper_imports_as_matlab_describes_it():
    f = parse_fis(TIPPER)
    s = f.system
    assert isinstance(s, sf.MamdaniSystem) and (f.output_name, f.output_range) == ("tip", (0.0, 30.0))
    assert s.inputs[0].terms["good"] == sf.Gaussian(5.0, 1.5)
    assert s.inputs[1].terms == {"rancid": sf.LeftShoulder(1.0, 3.0),
                                 "delicious": sf.RightShoulder(7.0, 9.0)}
    assert s.outputs["average"] == sf.Triangle(10.0, 15.0, 20.0)
    assert [r.op for r in s.rules] == ["or", "and", "or"]
    assert s.rules[1].when == ("good", None)  # index 0 = the input is not used
    assert (s.tnorm, s.snorm, s.implication, s.aggregation, s.defuzz, s.resolution) == (
        "min", "max", "min", "max", "centroid", 101)
    assert s.no_fire == 15.0  # MATLAB: no rule fires -> the middle of the output range


@pytest.mark.parametrize("point, documented", TIPPER_DOCUMENTED)
def test_tipper_outputs_match_matlab_documentation(point, documented):
    y = parse_fis(TIPPER).system.evaluate(*point)
    assert abs(y - documented) <= 5e-5, (point, y, documented)


def test_tipper_round_trip_is_byte_identical(tmp_path):
    s = sf.read_fis(_write(tmp_path / "tipper.fis", TIPPER))
    out = sf.write_fis(s, tmp_path / "again.fis")
    assert out.read_text() == TIPPER
    _same(sf.read_fis(out), s)


def _write(path, text):
    path.write_text(text)
    return path


# -- Sugeno, weights, NOT, OR ------------------------------------------------------------------
def test_sugeno_semantics_weights_not_or_any():
    f = parse_fis(SUGENO)
    s = f.system
    assert type(s) is sf.FuzzySystem and s.tnorm == "prod" and s.snorm == "probor"
    assert s.inputs[0].terms == {"N": sf.Triangle(-2.0, -1.0, 1.0), "P": sf.Bell(0.5, 2.0, 1.0)}
    assert s.inputs[1].terms == {"L": sf.Sigmoid(-3.0, 0.0), "H": sf.RightShoulder(-1.0, 1.0)}
    assert s.outputs == {"A": -3.0, "B": sf.Linear(0.5, 2.0, -1.0)}
    assert s.rules[1] == sf.Rule(("P", sf.Not("L")), "B", weight=0.5, op="or")
    assert s.rules[2].when == (None, "H") and s.rules[3].when == (sf.Not("P"), None)
    assert s.no_fire == -1.0
    for e, de in [(-0.7, 0.3), (0.2, -1.5), (0.9, 1.9), (0.0, 0.0)]:
        assert s.evaluate(e, de) == pytest.approx(_sugeno_by_hand(e, de), rel=1e-13, abs=1e-13)


def test_sugeno_round_trip(tmp_path):
    f = parse_fis(SUGENO)
    text = fis_text(f.system, f.output_name, f.output_range)
    assert "2 -1, 2 (0.5) : 2" in text and "-2 0, 2 (0.25) : 1" in text
    g = parse_fis(text)
    _same(g.system, f.system)
    assert fis_text(g.system, g.output_name, g.output_range) == text


def test_defaults_are_matlabs():
    """Missing [System] keys take sugfis' defaults: prod AND, probor OR, wtaver."""
    s = parse_fis(SUGENO.replace("AndMethod='prod'\nOrMethod='probor'\n", "")).system
    assert (s.tnorm, s.snorm) == ("prod", "probor")
    m = parse_fis("\n".join(line for line in TIPPER.splitlines()
                            if not line.endswith("Method='min'") and "Method='max'" not in line
                            and "Defuzz" not in line)).system
    assert (m.tnorm, m.snorm, m.implication, m.aggregation, m.defuzz) == (
        "min", "max", "min", "max", "centroid")


# -- type-2 ------------------------------------------------------------------------------------
def test_type2_lower_mfs_exactly():
    s = parse_fis(TYPE2).system
    assert isinstance(s, sf.IT2FuzzySystem) and s.reducer == "km"
    assert s.inputs[0].terms == {"N": sf.IT2TriangleWidth(-1.0, 0.75, 1.0),
                                 "Z": sf.IT2TriangleWidth(0.0, 0.5, 1.0),
                                 "P": sf.Gaussian(1.0, 0.4)}  # LowerScale 1, LowerLag 0
    # lower MF of trimf [-1 0 1] with lag 0.5: 0 where the upper MF is <= 0.5, 1 at the peak
    g = sf.IT2TriangleWidth(0.0, 0.5, 1.0).lower()

    assert catalog.it2_grade(g.kind, g.coeffs, 0.5) == (0.0, 0.5)
    assert catalog.it2_grade(g.kind, g.coeffs, 0.25) == (0.5, 0.75)
    by_hand = sf.IT2FuzzySystem("t2", [sf.Variable("x", (-1, 1), s.inputs[0].terms)],
                                ["IF x IS N THEN u IS a", "IF x IS Z THEN b", "IF x IS P THEN c"],
                                outputs={"a": -1.0, "b": 0.0, "c": 1.5}, reducer="km",
                                snorm="probor")
    assert s.lower() == by_hand.lower()
    assert s.evaluate(0.3) == by_hand.evaluate(0.3)


def test_type2_round_trip():
    f = parse_fis(TYPE2)
    text = fis_text(f.system, f.output_name, f.output_range)
    assert "MF1='N':'trimf',[-2 -1 0],1,[0.25 0.25]" in text and "TypeReductionMethod='karnikmendel'" in text
    _same(parse_fis(text).system, f.system)


def test_type2_mamdani_imports():
    text = TIPPER.replace("[0 5 10]", "[0 5 10],[1 0.2]").replace("Version=2.0", "Version=3.0\n"
                                                                   "TypeReductionMethod='ekm'")
    s = parse_fis(text).system
    assert isinstance(s, sf.IT2MamdaniSystem) and s.reducer == "ekm"
    assert s.outputs["cheap"] == sf.IT2TriangleWidth(5.0, 4.0, 5.0)
    _same(parse_fis(fis_text(s)).system, s)


# -- our examples ------------------------------------------------------------------------------
def test_example_exports_and_imports_identical(tmp_path):
    gain = sf.load_spec(EXAMPLE).system("gain")
    back = sf.read_fis(sf.write_fis(gain, tmp_path / "gain.fis"))
    _same(back, gain)
    plan_entry = gain.lower()
    assert system_from_plan(plan_entry).lower() == plan_entry  # labels of numbers: c<k>


def test_mamdani_example_round_trip(tmp_path):
    spec = sf.load_spec(ROOT / "examples" / "mamdani_pendulum.py")
    for fs in spec.systems.values():
        back = sf.read_fis(sf.write_fis(fs, tmp_path / "m.fis", any_resolution=True),
                           resolution=fs.resolution)
        _same(back, fs)


def test_example_it2_export_refuses_uncertain_mean():
    fz = load_example(ROOT / "examples" / "it2_pendulum.py").switching_system("km")
    with pytest.raises(sf.DescriptionError, match="IT2GaussianMean.*no MATLAB .fis equivalent"):
        fis_text(fz)


# -- every unsupported feature -----------------------------------------------------------------
@pytest.mark.parametrize("old, new, field, value", [
    ("'trapmf',[0 0 1 3]", "'pimf',[0 1 2 3]", "fis[Input2].MF1", "pimf"),
    ("'gaussmf',[1.5 5]", "'gauss2mf',[1 4 1 6]", "fis[Input1].MF2", "gauss2mf"),
    ("'trimf',[0 5 10]", "'zmf',[0 5]", "fis[Output1].MF1", "zmf"),
    ("'trapmf',[0 0 1 3]", "'trapmf',[2 2 4 6]", "fis[Input2].MF1", "trapmf [2.0, 2.0, 4.0, 6.0]"),
    ("'trapmf',[0 0 1 3]", "'trapmf',[0 1 3]", "fis[Input2].MF1.params", [0.0, 1.0, 3.0]),
    ("AndMethod='min'", "AndMethod='myand'", "fis[System].AndMethod", "myand"),
    ("OrMethod='max'", "OrMethod='sum'", "fis[System].OrMethod", "sum"),
    ("ImpMethod='min'", "ImpMethod='probor'", "fis[System].ImpMethod", "probor"),
    ("AggMethod='max'", "AggMethod='min'", "fis[System].AggMethod", "min"),
    ("DefuzzMethod='centroid'", "DefuzzMethod='wtaver'", "fis[System].DefuzzMethod", "wtaver"),
    ("Type='mamdani'", "Type='tsk'", "fis[System].Type", "tsk"),
    ("NumOutputs=1", "NumOutputs=2", "fis[System].NumOutputs", 2),
    ("2 0, 2 (1) : 1", "2 0, 0 (1) : 1", "fis[Rules][1]", "2 0, 0 (1) : 1"),
    ("2 0, 2 (1) : 1", "2 0, -2 (1) : 1", "fis[Rules][1]", "2 0, -2 (1) : 1"),
    ("2 0, 2 (1) : 1", "2 0, 2 (1) : 3", "fis[Rules][1]", "3"),
    ("2 0, 2 (1) : 1", "2 0, 2 (1.5) : 1", "fis[Rules][1]", "1.5"),
    ("2 0, 2 (1) : 1", "2 4, 2 (1) : 1", "fis[Rules][1]", 4),
    ("2 0, 2 (1) : 1", "2, 2 (1) : 1", "fis[Rules][1]", "2, 2 (1) : 1"),
    ("Range=[0 30]", "Range=[30 0]", "fis[Output1].Range", "[30 0]"),
    ("NumRules=3", "NumRules=4", "fis[System].NumRules", "4"),
])
def test_unsupported_mamdani_features_are_named(old, new, field, value):
    assert old in TIPPER
    with pytest.raises(sf.DescriptionError) as info:
        parse_fis(TIPPER.replace(old, new, 1))
    assert (info.value.field, info.value.value) == (field, value)


@pytest.mark.parametrize("old, new, field, value", [
    ("[1 0.25]", "[0.8 0.25]", "fis[Input1].MF1", "trimf LowerScale=0.8 LowerLag=[0.25]"),
    ("[1 0.5 0.5]", "[1 0.5 0.3]", "fis[Input1].MF2", "trimf LowerScale=1.0 LowerLag=[0.5, 0.3]"),
    ("[0.4 1],1,0", "[0.4 1],1,0.1", "fis[Input1].MF3", "gaussmf LowerScale=1.0 LowerLag=[0.1]"),
    ("[-2 -1 0],[1 0.25]", "[-2 -1 0.5],[1 0.25]", "fis[Input1].MF1",
     "trimf LowerScale=1.0 LowerLag=[0.25]"),
    ("[1 0.25]", "[1 1.0]", "fis[Input1].MF1.LowerLag", [1.0]),
    ("[1 0.25]", "[0 0.25]", "fis[Input1].MF1.LowerScale", 0.0),
    ("'karnikmendel'", "'wm'", "fis[System].TypeReductionMethod", "wm"),
])
def test_unsupported_type2_features_are_named(old, new, field, value):
    with pytest.raises(sf.DescriptionError) as info:
        parse_fis(TYPE2.replace(old, new, 1))
    assert (info.value.field, info.value.value) == (field, value)


@pytest.mark.parametrize("old, new, field", [
    ("'constant',[-3]", "'trimf',[-3 -2 -1]", "fis[Output1].MF1"),
    ("'linear',[2 -1 0.5]", "'linear',[2 0.5]", "fis[Output1].MF2.params"),
    ("NumMFs=2\nMF1='A'", "DefuzzMethod='wtsum'\nNumMFs=2\nMF1='A'", "fis[System].DefuzzMethod"),
])
def test_unsupported_sugeno_features_are_named(old, new, field):
    text = SUGENO.replace(old, new, 1)
    if "wtsum" in new:
        text = SUGENO.replace("OrMethod='probor'", "OrMethod='probor'\nDefuzzMethod='wtsum'")
    with pytest.raises(sf.DescriptionError) as info:
        parse_fis(text)
    assert info.value.field == field


def test_export_refusals_name_the_feature():
    t2 = parse_fis(TYPE2).system
    v = t2.inputs
    with pytest.raises(sf.DescriptionError, match="reducer.*MATLAB has"):
        fis_text(sf.IT2FuzzySystem("s", v, t2.rules, outputs=t2.outputs, reducer="sortfree"))
    with pytest.raises(sf.DescriptionError, match="interval consequent"):
        fis_text(sf.IT2FuzzySystem("s", v, ["IF x IS N THEN u IS a"], outputs={"a": (0.0, 1.0)}))
    tipper = parse_fis(TIPPER).system
    m201 = sf.MamdaniSystem("m", tipper.inputs, tipper.rules, tipper.outputs,
                            output_range=(0.0, 30.0), resolution=201)
    with pytest.raises(sf.DescriptionError, match="on 101 points.*NumSamplePoints=201"):
        fis_text(m201)
    assert parse_fis(fis_text(m201, any_resolution=True), resolution=201).system.lower() == \
        m201.lower()
    with pytest.raises(sf.DescriptionError, match="IT2Elliptic"):
        fis_text(sf.IT2FuzzySystem("s", [sf.Variable("x", (-1, 1), {"E": sf.IT2Elliptic(0, 1, 2, 0.5)})],
                                   ["IF x IS E THEN 1.0"]))


# -- the command line --------------------------------------------------------------------------
def test_cli_import_export_and_controller(tmp_path):
    src = _write(tmp_path / "sg.fis", SUGENO)
    run = CliRunner().invoke
    for out in ("sg.py", "sg.json"):
        r = run(main, ["fis", "import", str(src), "--out", str(tmp_path / out),
                       "--sample-time", "0.005"])
        assert r.exit_code == 0, r.output
    spec_py, spec_json = sf.load_spec(tmp_path / "sg.py"), sf.load_spec(tmp_path / "sg.json")
    plan = spec_py.plan()
    assert plan.json == spec_json.plan().json
    assert [q.name for q in plan.inputs] == ["e", "de"] and [o.name for o in plan.outputs] == ["u"]
    assert (plan.inputs[1].min, plan.inputs[1].max, plan.sample_time) == (-2.0, 2.0, 0.005)
    _same(spec_py.system("sg"), parse_fis(SUGENO).system)
    ctrl = sf.reference_controller(plan)
    ctrl.set({"e": 0.2, "de": -1.5})
    assert ctrl.get(["u"]) == [parse_fis(SUGENO).system.evaluate(0.2, -1.5)]
    r = run(main, ["fis", "export", str(tmp_path / "sg.py"), "--out", str(tmp_path / "back.fis"),
                   "--output-name", "u"])
    assert r.exit_code == 0, r.output
    f = sf.load_fis(tmp_path / "back.fis")
    _same(f.system, parse_fis(SUGENO).system)
    assert f.output_name == "u"
    r = run(main, ["fis", "import", str(src), "--out", str(tmp_path / "x.txt")])
    assert r.exit_code == 2 and "x.txt': must end in .py or .json" in r.output
    r = run(main, ["fis", "export", str(EXAMPLE), "--system", "nope", "--out", "x.fis"])
    assert r.exit_code == 2 and "--system = 'nope'" in r.output


@pytest.mark.c
@pytest.mark.slow
def test_imported_controller_through_sil_fmu_and_target(tmp_path):
    """A controller around an imported .fis: SIL (C float64, lockstep with the reference), an
    FMU, and the LPC1768 q16.16 build emulated bit-exact against the host build (rule weights,
    NOT, OR and "any" in C)."""
    f = parse_fis(SUGENO)
    plan = sf.fis_controller(f.system, 0.01, output=f.output_name).lower()
    ctrl = sf.sil(plan, "float64")
    for k, (e, de) in enumerate([(-0.7, 0.3), (0.2, -1.5), (0.9, 1.9)]):
        ctrl.set({"e": e, "de": de})
        assert ctrl.get(["u"]) == [f.system.evaluate(e, de)]
        ctrl.do_step(0.01 * k, 0.01)
    assert ctrl.lockstep.report()["max_rel_diff"] == 0.0
    fmu = sf.build_fmu(plan, tmp_path / "sg.fmu")
    assert fmu.stat().st_size > 10_000
    rep = sf.target_report(plan, "q16.16", tmp_path / "target", steps=20)
    assert rep["bit_exact"] is True and rep["steps"] == 20


@pytest.mark.c
def test_imported_tipper_in_c_matches_matlab_documentation():
    """The documented tipper (Mamdani, OR rules) as generated C (float64 SIL)."""
    f = parse_fis(TIPPER)
    ctrl = sf.sil(sf.fis_controller(f.system, 0.01, output=f.output_name).lower(), "float64")
    for k, ((service, food), documented) in enumerate(TIPPER_DOCUMENTED):
        ctrl.set({"service": service, "food": food})
        (tip,) = ctrl.get(["tip"])
        assert abs(tip - documented) <= 5e-5 and tip == f.system.evaluate(service, food)
        ctrl.do_step(0.01 * k, 0.01)
