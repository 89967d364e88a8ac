"""Invalid descriptions are rejected when described, with the field and the value named."""

from __future__ import annotations

import math

import pytest

import smfc_fmi as sf
from smfc_fmi import DescriptionError


def _raises(field: str, fn, *args, **kw) -> DescriptionError:
    with pytest.raises(DescriptionError) as info:
        fn(*args, **kw)
    assert field in info.value.field, (info.value.field, field)
    assert field in str(info.value)
    return info.value


def _var(name="x", **terms):
    return sf.Variable(name, (-1.0, 1.0), terms or {"N": sf.Triangle(-2, -1, 0), "P": sf.Triangle(0, 1, 2)})


@pytest.mark.parametrize("make, field", [
    (lambda: sf.Gaussian(0.0, 0.0), "gaussian.sigma"),
    (lambda: sf.Gaussian(0.0, -1.0), "gaussian.sigma"),
    (lambda: sf.Gaussian(math.nan, 1.0), "gaussian.mean"),
    (lambda: sf.Gaussian(0.0, 1.0, scale="sigma"), "gaussian.scale"),
    (lambda: sf.Triangle(0.0, -1.0, 1.0), "triangle.b"),
    (lambda: sf.Triangle(0.0, 0.0, 1.0), "triangle.b"),
    (lambda: sf.Triangle(0.0, 1.0, 1.0), "triangle.c"),
    (lambda: sf.Triangle(0.0, 0.5, math.inf), "triangle.c"),
    (lambda: sf.Trapezoid(0.0, 1.0, 0.5, 2.0), "trapezoid.c"),
    (lambda: sf.Trapezoid(0.0, 0.0, 0.5, 2.0), "trapezoid.b"),
    (lambda: sf.Bell(0.0, 1.0, 0.0), "bell.a"),
    (lambda: sf.Bell(1.0, -2.0, 0.0), "bell.b"),
    (lambda: sf.Sigmoid(0.0, 1.0), "sigmoid.a"),
    (lambda: sf.LeftShoulder(1.0, 1.0), "left_shoulder.b"),
    (lambda: sf.RightShoulder(2.0, 1.0), "right_shoulder.b"),
])
def test_bad_membership_functions(make, field):
    _raises(field, make)


def test_error_carries_the_value():
    err = _raises("gaussian.sigma", sf.Gaussian, 0.0, -0.5)
    assert err.value == -0.5 and "-0.5" in str(err)


def test_bad_fuzzy_systems():
    x = _var()
    _raises("fuzzy_system[f].rules", sf.FuzzySystem, "f", [x], [], {"Z": 0.0})
    _raises("fuzzy_system[f].rules[0].when", sf.FuzzySystem, "f", [x], [sf.Rule(("Q",), 1.0)])
    _raises("fuzzy_system[f].rules[1].then", sf.FuzzySystem, "f", [x],
            [sf.Rule(("N",), "A"), sf.Rule(("P",), "B")], {"A": 1.0})
    _raises("fuzzy_system[f].rules[0].when", sf.FuzzySystem, "f", [x], [sf.Rule(("N", "P"), 1.0)])
    _raises("fuzzy_system[f].outputs[A]", sf.FuzzySystem, "f", [x], [sf.Rule(("N",), "A")],
            {"A": math.nan})
    _raises("fuzzy_system[f].tnorm", sf.FuzzySystem, "f", [x], [sf.Rule(("N",), 1.0)], tnorm="max")
    _raises("fuzzy_system[f].no_fire", sf.FuzzySystem, "f", [x], [sf.Rule(("N",), 1.0)],
            no_fire=math.inf)
    _raises("variable[x].terms", sf.Variable, "x", (0, 1), {})
    _raises("variable[x].range", sf.Variable, "x", (1, 0), {"A": sf.Triangle(0, 1, 2)})
    _raises("variable[x].terms[A]", sf.Variable, "x", (0, 1), {"A": 3.0})


def test_grid_table_size_is_checked():
    x, y = _var("x"), _var("y")
    table = [["A", "B"], ["B"]]
    _raises("fuzzy_system[g].rules.table", sf.FuzzySystem, "g", [x, y], sf.grid_rules(table),
            {"A": 1.0, "B": 2.0})
    x3 = _var("x3", N=sf.Triangle(-2, -1, 0), Z=sf.Triangle(-1, 0, 1), P=sf.Triangle(0, 1, 2))
    err = _raises("fuzzy_system[g].rules.table", sf.FuzzySystem, "g", [x3, y],
                  sf.grid_rules([["A", "B"], ["B", "A"]]), {"A": 1.0, "B": 2.0})
    assert "must be 3 x 2 (terms of x3 x y)" in str(err)  # rows: the first input's terms
    _raises("fuzzy_system[g].rules", sf.FuzzySystem, "g", [x], sf.grid_rules([["A"]]), {"A": 1.0})
    ok = sf.FuzzySystem("g", [x, y], sf.grid_rules([["A", "B"], ["B", "A"]]), {"A": 1.0, "B": 2.0})
    assert ok.lower().antecedents == ((0, 0), (0, 1), (1, 0), (1, 1))
    assert ok.lower().consequents == (1.0, 2.0, 2.0, 1.0)


def test_bad_controllers():
    _raises("controller.sample_time", sf.Controller, "c", 0.0)
    _raises("controller.sample_time", sf.Controller, "c", math.nan)
    _raises("controller.name", sf.Controller, "2c", 0.01)
    c = sf.Controller("c", 0.01)
    x = c.input("x", range=(-1, 1))
    _raises("input.name", c.input, "x")
    _raises("input[y].start", c.input, "y", start=5.0, range=(-1, 1))
    _raises("parameter[k].value", c.parameter, "k", math.nan)
    _raises("parameter[k2].value", c.parameter, "k2", 5.0, range=(0, 1))
    _raises("state[K].bounds", c.state, "K", 0.0, (1.0, 0.0))
    _raises("state[K2].bounds", c.state, "K2", 0.0, (0.0, math.inf))
    _raises("state[K3].initial", c.state, "K3", 2.0, (0.0, 1.0))
    _raises("update.state", c.update, "x", 1.0)
    other = sf.Controller("d", 0.01).input("z")
    _raises("signal[s]", c.signal, "s", x + other)
    _raises("expression", lambda: x + math.nan)
    s = c.signal("s", x * 2.0)
    _raises("output.name", c.output, "x", s)
    c.output("s", s)
    _raises("output.name", c.output, "s", s)
    with pytest.raises(DescriptionError, match="truth value"):
        bool(sf.sign(s) > 0)


def test_controller_without_outputs_is_rejected_at_lowering():
    c = sf.Controller("c", 0.01)
    c.input("x")
    _raises("controller[c].outputs", c.lower)


def test_example_lowers_to_a_deterministic_plan(pendulum):
    a = pendulum.controller("fuzzy_gain").lower()
    b = pendulum.controller("fuzzy_gain").lower()
    assert a.json == b.json and a.digest == b.digest
    vrs = [q.vr for sec in ("inputs", "outputs", "parameters", "states") for q in getattr(a, sec)]
    assert len(vrs) == len(set(vrs))
    assert [s.target for s in a.steps] == ["e", "de", "s", "K", "u"]
    assert a.steps[3].kind == "fuzzy"


def test_plan_with_other_parameters(pendulum_plans):
    plan = pendulum_plans["conventional"]
    tuned = plan.with_parameters(K0=1.2)
    assert [p.value for p in tuned.parameters if p.name == "K0"] == [1.2]
    assert tuned.digest != plan.digest and plan.parameters[-1].value == 0.8
    _raises("parameter", plan.with_parameters, K9=1.0)
    _raises("parameter[K0]", plan.with_parameters, K0=math.nan)


def test_sinusoid_reference_and_its_derivatives() -> None:
    """r = 0.1 + 0.5 sin(t/10) (the double pendulum's r2 shape): each entry is the derivative
    of the previous one (central differences agree to 1e-9) and the names carry one d per order."""
    refs = sf.sinusoid("r", amplitude=0.5, omega=0.1, offset=0.1, order=3)
    assert list(refs) == ["r", "dr", "ddr", "dddr"]
    h = 1e-4
    for t in (0.0, 1.3, 17.0, 40.0):
        assert refs["r"](t) == 0.1 + 0.5 * math.sin(0.1 * t)
        for lo, hi in (("r", "dr"), ("dr", "ddr"), ("ddr", "dddr")):
            fd = (refs[lo](t + h) - refs[lo](t - h)) / (2 * h)
            assert abs(fd - refs[hi](t)) < 1e-9
    assert refs["dddr"](0.0) == -0.5 * 0.1**3
    with pytest.raises(sf.DescriptionError, match=r"sinusoid\[r\]\.omega"):
        sf.sinusoid("r", 1.0, omega=math.nan)
