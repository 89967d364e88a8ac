"""Mamdani controllers in C: every numeric per step against the float64 reference (float64
bit-identical; float32 and q16.16 within the stated bounds), the defuzzification methods on a
hand-computed case in C, strict builds with gcc, clang and arm-none-eabi-gcc, an FMU in fmpy
and the LPC1768 build bit-exact against the host."""

from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

import numpy as np
import pytest
from conftest import compile_q16_with_gcc_and_clang, require_tool
from test_mamdani import CLIPPED, OUT, RULES, SCALED, one_rule, two_inputs

import smfc_fmi as sf
from smfc_fmi.backends.fixed import formats
from smfc_fmi.build.cc import compile_objects
from smfc_fmi.build.cffi_build import build_controller
from smfc_fmi.codegen import write_controller
from smfc_fmi.reference.model import ReferenceController

#: stated bounds vs the float64 reference, per step: float32 absolute (outputs in [-2, 2]);
#: q16.16 in LSB of the system's output format (type-1: Q3.29; IT2: Q9.23, the reducer's
#: format for 101 samples). Measured: float32 3.3e-6; q16.16 type-1 16 LSB (the centroid
#: sums the Q2.30 grade errors of 101 samples; the position num / den is rounded once), IT2
#: 1.0 LSB. The sum aggregation scales its terms by 2^-s with 2^s >= n_rules (here s = 3: the
#: grades keep 27 bits): type-1 measured 34 LSB, IT2 1.8 LSB.
F32_BOUND = 1e-5
Q_LSB_BOUND = {"mamdani": 32, "it2_mamdani": 2, "t1_wavg": 8, "it2": 8,
               "mamdani_sum": 64, "it2_mamdani_sum": 4}


def it2_system(**kw) -> sf.IT2MamdaniSystem:
    return sf.IT2MamdaniSystem("it2", two_inputs().inputs, RULES,
                               dict(OUT, Z=sf.IT2TriangleWidth(0, 0.6, 1.0)),
                               output_range=(-2, 2), reducer="eiasc", **kw)


def tsk_systems() -> dict[str, sf.FuzzySystem]:
    """TSK systems with weights, NOT and OR rules: type-1 zero- and first-order, IT2."""
    ins = [sf.Variable("s", (-2, 2), {"L": sf.Gaussian(-1, 0.6, "2sigma2"), "H": sf.Triangle(-1, 1, 3)}),
           sf.Variable("ds", (-2, 2), {"L": sf.LeftShoulder(-1, 1), "H": sf.RightShoulder(-1, 1)})]
    rules = [sf.Rule(("L", sf.Not("H")), 1.0, weight=0.5), sf.Rule(("H", "H"), -2.0, op="or"),
             sf.Rule((sf.Not("L"), None), 0.5, weight=0.25)]
    it2_ins = [ins[0], sf.Variable("ds", (-2, 2), {"L": sf.LeftShoulder(-1, 1),
                                                   "H": sf.IT2TriangleWidth(1, 1.5, 2.0)})]
    return {
        "t1": sf.FuzzySystem("t1", ins, rules, snorm="probor"),
        "lin": sf.FuzzySystem("lin", ins, [sf.Rule(r.when, sf.Linear(float(r.then), 0.5, -0.25),
                                                   weight=r.weight, op=r.op) for r in rules]),
        "tsk2": sf.IT2FuzzySystem("tsk2", it2_ins, [
            sf.Rule(r.when, (float(r.then) - 0.2, float(r.then) + 0.3), weight=r.weight, op=r.op)
            for r in rules], reducer="km"),
    }


def controller() -> sf.Controller:
    """Every kind of system with the rule semantics in one controller (one build per numeric):
    output -> the system that computes it."""
    c = sf.Controller("rules", sample_time=1e-3)
    s = c.input("s", start=0.3, range=(-2, 2))
    ds = c.input("ds", start=-0.4, range=(-2, 2))
    mam = two_inputs()
    prod = two_inputs(implication="prod", tnorm="prod", aggregation="probor", snorm="probor")
    prod = dataclasses.replace(prod, name="prod")
    it2 = it2_system()
    summed = dataclasses.replace(two_inputs(aggregation="sum", implication="prod"), name="summed")
    it2_sum = dataclasses.replace(it2_system(aggregation="sum"), name="it2_sum")
    tsk = tsk_systems()
    for name, expr in (("u_mam", mam(s, ds)), ("u_prod", prod(s, ds)), ("u_it2", it2(s, ds)),
                       ("u_sum", summed(s, ds)), ("u_it2_sum", it2_sum(s, ds)),
                       ("u_it2_l", it2.interval_left(s, ds)), ("u_t1", tsk["t1"](s, ds)),
                       ("h1", tsk["t1"].firing(1, s, ds)), ("u_lin", tsk["lin"](s, ds)),
                       ("u_tsk2", tsk["tsk2"](s, ds))):
        c.output(name, c.signal(f"sig_{name}", expr))
    return c


PLAN = controller().lower()
#: output -> (system, bound in LSB of its output format)
SYSTEM_OF = {"u_mam": "sw", "u_prod": "prod", "u_it2": "it2", "u_it2_l": "it2", "u_t1": "t1",
             "u_sum": "summed", "u_it2_sum": "it2_sum",
             "u_lin": "lin", "u_tsk2": "tsk2"}
POINTS = np.random.default_rng(7).uniform(-2.3, 2.3, size=(300, 2))


@pytest.fixture(scope="module")
def builds():
    return {n: build_controller(PLAN, n) for n in ("float64", "float32", "q16.16")}


def test_sil_every_numeric_against_the_reference(builds) -> None:
    fmts = formats(PLAN)["fuzzy_systems"]
    names = PLAN.names("outputs")
    ref = ReferenceController(PLAN)
    worst = {n: np.zeros(len(names)) for n in builds}
    for x in POINTS:
        want, flags = ref.step(list(x))
        for n, c in builds.items():
            got, f = c.step(list(x))
            assert f == flags, (n, x)
            worst[n] = np.maximum(worst[n], np.abs(np.subtract(got, want)))
    assert worst["float64"].tolist() == [0.0] * len(names)
    assert worst["float32"].max() <= F32_BOUND
    for i, o in enumerate(names):
        if o in SYSTEM_OF:
            fs = PLAN.system(SYSTEM_OF[o])
            lsb = 2.0 ** -fmts[fs.name]["output"]["frac"]
            key = fs.type + ("_sum" if fs.aggregation == "sum" else "")
            assert 0.0 < worst["q16.16"][i] <= Q_LSB_BOUND[key] * lsb, (o, worst["q16.16"][i] / lsb)
        else:  # the normalised firing, Q2.30
            assert worst["q16.16"][i] <= 8 * 2.0**-30


def _defuzz_controller() -> sf.Controller:
    c = sf.Controller("defuzz", sample_time=1e-3)
    x = c.input("x", start=0.5, range=(0, 1))
    for d in sorted(CLIPPED):
        for imp in ("min", "prod"):
            c.output(f"{d}_{imp}", c.signal(f"y_{d}_{imp}", one_rule(d, imp)(x)))
    return c


@pytest.mark.parametrize("numeric", ["float64", "q16.16"])
def test_defuzzification_methods_in_c(numeric: str) -> None:
    plan = _defuzz_controller().lower()
    c = build_controller(plan, numeric)
    got, flags = c.step([0.5])
    want = [(CLIPPED if imp == "min" else SCALED)[d] for d in sorted(CLIPPED)
            for imp in ("min", "prod")]
    assert flags == 0
    if numeric == "float64":
        assert list(got) == want
    else:  # discrete methods exact; the centroid within 1 LSB of Q5.27 (range [0, 10])
        np.testing.assert_allclose(got, want, rtol=0, atol=2.0**-27)
    got, flags = c.step([0.0])  # nothing fires: no_fire = 5 and flag 1
    assert flags == sf.FLAG_NO_FIRE and list(got) == [5.0] * len(want)


def test_strict_builds_gcc_and_clang(tmp_path: Path) -> None:
    compile_q16_with_gcc_and_clang(PLAN, tmp_path / "q")
    if shutil.which("clang") is None:
        pytest.fail("clang not found")
    d = tmp_path / "f32"
    write_controller(PLAN, "float32", d)
    compile_objects(sorted(d.glob("*.c")), d / "obj", include=[d], cc="clang")


def test_lpc1768_build_is_bit_exact_with_the_host(tmp_path: Path) -> None:
    require_tool("arm-none-eabi-gcc")
    pytest.importorskip("unicorn")
    rep = sf.target_report(PLAN, "q16.16", tmp_path, steps=20)
    assert rep["bit_exact"] is True, rep


def test_fmu_from_a_mamdani_controller_runs_in_fmpy(tmp_path: Path) -> None:
    import fmpy

    fmu = sf.build_fmu(PLAN, tmp_path / "rules.fmu", fmi=2)
    names = PLAN.names("outputs")
    res = fmpy.simulate_fmu(str(fmu), stop_time=0.01, output_interval=1e-3,
                            start_values={"s": 0.7, "ds": -1.1}, output=names)
    want = ReferenceController(PLAN).step([0.7, -1.1])[0]
    assert len(res) == 11
    for row in res:
        assert [row[n] for n in names] == pytest.approx(want, abs=1e-12)
