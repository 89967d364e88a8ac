"""Small matrices (issue 9 part 1): the description API (sf.Mat, @, .T, outer, trace, indexing,
broadcasting), the element names P[i,j] of the plan, the C members P[n][m], every numeric per
step and the FMU's structured element variables.

Stated bounds (the reference is run on the same inputs; the C controller keeps its own state P,
so the errors include what P accumulates over STEPS steps):

* float64: bit-identical outputs and flags;
* float32: |C - reference| <= F32_REL * max(1, |reference|);
* q16.16: |C - reference| <= Q_ABS on every output (measured 1.1e-6: the products of P's
  update round once each and P keeps them).
"""

from __future__ import annotations

import random

import numpy as np
import pytest
from conftest import float32_worst_relative, lockstep

import smfc_fmi as sf
from smfc_fmi import DescriptionError
from smfc_fmi.backends.fixed import formats, q_raw
from smfc_fmi.build import cffi_build
from smfc_fmi.build.fmu import build_controller_fmu
from smfc_fmi.codegen import render_controller
from smfc_fmi.elements import caccess, cident, shapes
from smfc_fmi.reference import ReferenceController

A = [[1.0, 2.0], [3.0, 4.0]]
STEPS = 300
F32_REL = 4e-6
Q_ABS = 8e-6


def _controller() -> sf.Controller:
    c = sf.Controller("mat", 0.01)
    x = c.input("x", shape=(2,), range=(-1.0, 1.0))
    a = c.parameter("A", A, range=(-5.0, 5.0))
    p = c.state("P", [[1.0, 0.0], [0.0, 1.0]], (-10.0, 10.0))
    s = c.signal("S", p @ a.T + sf.outer(x, x) * 0.5)
    c.update(p, -(p @ sf.outer(x, x) @ p))
    c.output("tr", sf.trace(s))
    c.output("S", s)
    c.output("col", a[:, 0] * x)
    c.output("vm", x @ a)
    c.output("row", sf.sum_((a * x)[1]))  # a row vector broadcast over the rows
    c.output("P_out", p)
    return c


PLAN = _controller().lower()


def _inputs(n: int, seed: int = 3) -> list[list[float]]:
    rng = random.Random(seed)
    return [[rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)] for _ in range(n)]


# -- description ---------------------------------------------------------------------------------
def test_matrix_operations_are_scalar_trees() -> None:
    c = sf.Controller("t", 0.01)
    m = c.parameter("M", [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]])
    v = c.input("v", shape=3)
    assert isinstance(m, sf.Mat) and m.shape == (2, 3) and m.name == "M"
    assert m[1, 2].tree() == ("param", "M[1,2]") and m[-1, 0].tree() == ("param", "M[1,0]")
    assert [x.tree() for x in m[:, 1]] == [("param", "M[0,1]"), ("param", "M[1,1]")]
    assert [x.tree() for x in m[0]] == [("param", f"M[0,{j}]") for j in range(3)]
    assert m[:, 1:].shape == (2, 2) and m.T.shape == (3, 2) and m.T[2, 1] is m[1, 2]
    mv = m @ v
    assert isinstance(mv, sf.Vec) and mv[1].tree() == sf.dot(m[1], v).tree()
    assert isinstance(m.T @ m, sf.Mat) and (m.T @ m).shape == (3, 3)
    assert (v @ m.T)[0].tree() == sf.dot(v, m[0]).tree()
    assert sf.outer(v, v)[0, 2].tree() == ("mul", ("in", "v[0]"), ("in", "v[2]"))
    assert sf.trace(m @ m.T).tree()[0] == "add"
    assert (m * v)[1, 2].tree() == ("mul", ("param", "M[1,2]"), ("in", "v[2]"))  # row-wise
    assert (2.0 - m)[0, 0].tree() == ("sub", ("num", 2.0), ("param", "M[0,0]"))
    assert sf.exp(m).shape == (2, 3) and sf.maximum(m).tree()[0] == "max"
    assert [x.tree()[0] for x in sf.where(m > 0, m, -m)[1]] == ["where"] * 3


def test_matrix_misuse_names_field_and_shapes() -> None:
    c = sf.Controller("m", 0.01)
    m = c.parameter("M", [[1.0, 2.0], [3.0, 4.0]])
    v = c.input("v", shape=(3,))
    cases = ((lambda: m + v, "operand of +", "(2, 2) and (3,)"),
             (lambda: m @ v, "operand of @", "(2, 2) and (3,)"),
             (lambda: m @ sf.matrix([[1.0, 2.0, 3.0]]), "operand of @", "(2, 2) and (1, 3)"),
             (lambda: m[2, 0], "M[2]", "row index out of range"),
             (lambda: m[0, v[0]], "M[...]", "constant integer"),
             (lambda: m[0, 1, 1], "M[...]", "one or two indices"),
             (lambda: m[0:0], "M[0:0]", "no row"),
             (lambda: sf.trace(sf.matrix([[1.0, 2.0]])), "trace()", "square"),
             (lambda: sf.outer(m, v), "outer() operands", "vectors"),
             (lambda: sf.transpose(v), "transpose()", "a matrix"),
             (lambda: sf.matrix([[1.0], [2.0, 3.0]]), "matrix()", "equal length"),
             (lambda: bool(m), "matrix M", "truth value"),
             (lambda: c.state("P", [[0.0, 0.0]], ([[-1.0, -1.0, -1.0]], 1.0)), "state[P]",
              "shape (1, 2)"),
             (lambda: c.parameter("R", [[1.0], [2.0, 3.0]]), "parameter[R].shape", "(n, m)"),
             (lambda: c.update(c.state("Q", 0.0, (-1, 1), shape=(2, 2)), v), "update[Q].rate",
              "(2, 2) and (3,)"))
    for thunk, field, text in cases:
        with pytest.raises(DescriptionError) as err:
            thunk()
        assert err.value.field == field and text in str(err.value), (field, str(err.value))


def test_plan_element_names_and_c_layout() -> None:
    assert PLAN.names("parameters") == ["A[0,0]", "A[0,1]", "A[1,0]", "A[1,1]"]
    assert PLAN.names("outputs")[1:5] == ["S[0,0]", "S[0,1]", "S[1,0]", "S[1,1]"]
    assert shapes("o", PLAN.names("outputs")) == [("tr", ()), ("S", (2, 2)), ("col", (2,)),
                                                   ("vm", (2,)), ("row", ()), ("P_out", (2, 2))]
    assert cident("P[1,0]") == "P_1_0" and caccess("P[1,0]") == "P[1][0]" and caccess("w[2]") == "w[2]"
    with pytest.raises(DescriptionError, match="row-major"):
        shapes("s", ["P[0,0]", "P[1,1]"])
    h, c = (render_controller(PLAN, "float64")[k] for k in ("mat.h", "mat.c"))
    assert "    smfc_real A[2][2];" in h and "    smfc_real P[2][2];" in h
    assert "    smfc_real S[2][2];" in h
    assert "self->p.A[1][0] = 3.0;" in c and "out->P_out[0][1] = self->x.P[0][1];" in c
    assert "self->x.P[1][1] = smfc_commit_f(n_P_1_1, self->x.P[1][1], (-10.0), 10.0, &flags);" in c


def test_reference_against_numpy() -> None:
    ref = ReferenceController(PLAN)
    p = np.eye(2)
    a = np.array(A)
    for u in _inputs(40):
        x = np.array(u)
        y = dict(zip(PLAN.names("outputs"), ref.step(u)[0]))
        s = p @ a.T + 0.5 * np.outer(x, x)
        assert y["tr"] == pytest.approx(np.trace(s), abs=1e-13)
        assert [y[f"S[{i},{j}]"] for i in range(2) for j in range(2)] == pytest.approx(
            list(s.ravel()), abs=1e-13)
        assert [y["vm[0]"], y["vm[1]"], y["row"]] == pytest.approx(
            [*(x @ a), float(a[1] @ x)], abs=1e-14)
        p = np.clip(p - 0.01 * (p @ np.outer(x, x) @ p), -10.0, 10.0)
        assert ref.states == pytest.approx(list(p.ravel()), abs=1e-13)


# -- C, per numeric ------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def builds(tmp_path_factory: pytest.TempPathFactory) -> dict:
    root = tmp_path_factory.mktemp("mat_builds")
    return {n: cffi_build.build_controller(PLAN, n, build_root=root)
            for n in ("float64", "float32", "q16.16")}


@pytest.mark.c
def test_float64_bit_identical(builds) -> None:
    for (y, f), (yr, fr) in lockstep(builds["float64"], PLAN, _inputs(STEPS)):
        assert f == fr and y == yr


@pytest.mark.c
def test_float32_within_stated_bound(builds) -> None:
    worst = float32_worst_relative(builds["float32"], PLAN, _inputs(STEPS))
    assert 0.0 < worst <= F32_REL, worst


@pytest.mark.c
def test_fixed_point_within_stated_bound(builds) -> None:
    rep = formats(PLAN)
    fin = [rep["inputs"][n]["frac"] for n in PLAN.names("inputs")]
    ins = [[q_raw(v, f) / 2.0**f for v, f in zip(u, fin)] for u in _inputs(STEPS)]
    worst = 0.0
    for (y, f), (yr, fr) in lockstep(builds["q16.16"], PLAN, ins):
        assert f == fr
        worst = max(worst, *(abs(a - b) for a, b in zip(y, yr)))
    assert 0.0 < worst <= Q_ABS, worst


# -- FMU -----------------------------------------------------------------------------------------
@pytest.mark.c
@pytest.mark.parametrize("version", [2, 3])
def test_fmu_matrix_elements_match_reference(version: int, tmp_path) -> None:
    """FMI 2: one scalar per element (A[1,0]); FMI 3: native arrays (A with two Dimensions)."""
    import fmpy
    from fmpy.validation import validate_fmu

    path = build_controller_fmu(PLAN, tmp_path / f"mat{version}.fmu", fmi_version=version)
    assert validate_fmu(str(path)) == []
    md = fmpy.read_model_description(str(path))
    assert md.variableNamingConvention == "structured"
    var = {v.name: v for v in md.modelVariables}
    names = PLAN.names("outputs")
    a = [[1.0, 1.5], [3.0, 4.0]]
    if version == 2:
        assert "A[1,0]" in var and "A" not in var
        start: dict = {"x[0]": 0.5, "x[1]": -0.5, "A[0,1]": 1.5}
        outs = names
    else:
        assert [d.start for d in var["A"].dimensions] == [2, 2] and "A[1,0]" not in var
        assert var["P"].start == "1.0 0.0 0.0 1.0" and var["A"].min == "-5.0"
        start = {"x": [0.5, -0.5], "A": [x for r in a for x in r]}  # row-major
        outs = ["tr", "S", "col", "vm", "row", "P_out"]
    res = fmpy.simulate_fmu(str(path), stop_time=0.2, output_interval=0.01, start_values=start,
                            output=outs)
    ref = ReferenceController(PLAN.with_parameters(**{"A[0,1]": 1.5}))
    want = np.array([ref.step([0.5, -0.5])[0] for _ in range(len(res))])
    got = np.array([np.concatenate([np.ravel(row[f]) for f in outs]) for row in res])
    np.testing.assert_array_equal(got, want)


@pytest.mark.c
def test_fmi3_array_access_by_nvalues(tmp_path) -> None:
    """fmi3Get/SetFloat64 of an array take its size in nValues; an element's own value
    reference, a wrong nValues or one element out of bounds are errors that change nothing."""
    import fmpy
    from fmpy.fmi3 import FMU3Slave

    path = build_controller_fmu(PLAN, tmp_path / "arr.fmu", fmi_version=3)
    md = fmpy.read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU3Slave(guid=md.guid, unzipDirectory=fmpy.extract(str(path)),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="a")
    fmu.instantiate()
    try:
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        assert fmu.getFloat64([vr["A"]], nValues=4) == [1.0, 2.0, 3.0, 4.0]
        assert fmu.getFloat64([vr["tr"], vr["P"]], nValues=5) == [5.0, 1.0, 0.0, 0.0, 1.0]
        fmu.setFloat64([vr["A"]], [0.5, 1.0, 1.5, 2.0])
        for bad in (lambda: fmu.getFloat64([vr["A"] + 1], nValues=1),
                    lambda: fmu.getFloat64([vr["A"]], nValues=1),
                    lambda: fmu.setFloat64([vr["A"]], [1.0, 1.0, 1.0, 99.0])):
            with pytest.raises(Exception, match="status 3"):
                bad()
        assert fmu.getFloat64([vr["A"]], nValues=4) == [0.5, 1.0, 1.5, 2.0]
        fmu.terminate()
    finally:
        fmu.freeInstance()


@pytest.mark.c
def test_python_master_reads_fmi3_arrays_by_element_names() -> None:
    """FmuComponent on the FMI 3 FMU (arrays) and on the FMI 2 FMU (scalars), the same inputs
    and a start value of one element: the same outputs bit for bit."""
    from smfc_fmi.build.fmu import controller_fmu
    from smfc_fmi.sim.fmu_component import FmuComponent

    comps = [FmuComponent(controller_fmu(PLAN, "float64", v), f"m{v}",
                          start_values={"A[1,0]": -1.0}) for v in (2, 3)]
    try:
        assert comps[1].inputs == ["x[0]", "x[1]"] and comps[1].outputs[1] == "S[0,0]"
        names = PLAN.names("outputs")
        for k, u in enumerate(_inputs(50)):
            ys = []
            for c in comps:
                c.set({"x[0]": u[0], "x[1]": u[1]})
                ys.append(c.get(names))
                c.do_step(k * 0.01, 0.01)
            assert ys[0] == ys[1]
        assert comps[1].get(["A[1,0]", "A[0,0]"]) == [-1.0, 1.0]
    finally:
        for c in comps:
            c.close()
