"""Vectors (issue 9 part 1): the description API, the element names of the plan, the reference
semantics, the C layout, every numeric per step, the FMU's element variables and the example
examples/adaptive_vector.py.

Stated bounds (the reference is run on the same inputs; the C controller keeps its own states,
so the errors include what the states accumulate over the STEPS steps):

* float64: bit-identical outputs and flags;
* float32: |C - reference| <= F32_REL * max(1, |reference|) on every output;
* q16.16: |C - reference| in LSB of each output's own format (numeric.json), the reference
  evaluated on the inputs quantised to their formats, at most Q_LSB[output]: min, max, |.|
  and the delay are exact (0); sums, products and matvec round once per operation (2); the
  2-norm adds the square root's rounding, amplified by 1/(2 sqrt) near 0 (8); the law of w
  rounds its increment every step and the states keep it (a random walk over STEPS steps,
  measured 32 LSB of Q2.30 = 3e-8), and u reads w (48).
"""

from __future__ import annotations

import math
import random

import numpy as np
import pytest
from conftest import ROOT, fixed_worst_lsb, float32_worst_relative, load_example, lockstep

import smfc_fmi as sf
from smfc_fmi import DescriptionError
from smfc_fmi.backends.fixed import formats
from smfc_fmi.build import cffi_build
from smfc_fmi.build.fmu import build_controller_fmu, controller_variables
from smfc_fmi.codegen import render_controller
from smfc_fmi.elements import cident, layout
from smfc_fmi.plan import Plan
from smfc_fmi.reference import ReferenceController

N = 4
STEPS = 400
F32_REL = 2e-6
Q_LSB = {"ninf": 0.0, "lo": 0.0, "n1": 2.0, "hi": 2.0, "part": 2.0, "mv[0]": 2.0, "mv[1]": 2.0,
         "n2": 8.0, **{f"d_out[{i}]": 0.0 for i in range(N)},
         **{f"w_out[{i}]": 48.0 for i in range(N)}, "u": 48.0}
THETA = [0.5, -0.25, 1.0, 0.0]
W_LO = [-1.0, -1.0, -0.5, -0.05]
W_HI = 1.0
GAMMA = 3.0
ROWS = [[1.0, 2.0, 0.0, 0.0], [0.0, 0.5, -1.0, 0.25]]


def _controller() -> sf.Controller:
    c = sf.Controller("vec", 0.01, description="vector operations")
    e = c.input("e", range=(-1.0, 1.0))
    x = c.input("x", shape=(N,), range=(-2.0, 2.0))
    theta = c.parameter("theta", THETA, range=([-2.0] * N, 2.0))
    gamma = c.parameter("gamma", GAMMA, range=(0.0, 10.0))
    w = c.state("w", [0.0, 0.1, -0.1, 0.0], (W_LO, W_HI), shape=(N,))
    d = c.state("d", 0.0, (-2.0, 2.0), shape=(N,), description="x delayed by one sample")
    xi = c.signal("xi", sf.exp(-(x - theta) ** 2), "basis xi_i = exp(-(x_i - theta_i)^2)")
    s = c.signal("s", e + sf.dot(w, xi))
    c.update(w, -gamma * s * xi, description="w_i' = -gamma s xi_i")
    c.update(d, x, method="assign")
    c.output("u", s)
    c.output("n1", sf.norm(x, 1))
    c.output("n2", sf.norm(x - d, 2))
    c.output("ninf", sf.norm(x, math.inf))
    c.output("lo", sf.minimum(x))
    c.output("hi", sf.maximum(x * theta))
    c.output("part", sf.sum_(x[1:3]) + x[-1] - 2 * x[0])
    c.output("mv", sf.matvec(ROWS, x))
    c.output("w_out", w)
    c.output("d_out", d)
    return c


PLAN = _controller().lower()


def _inputs(n: int, seed: int = 5) -> list[list[float]]:
    rng = random.Random(seed)
    return [[rng.uniform(-1.0, 1.0)] + [rng.uniform(-2.0, 2.0) for _ in range(N)] for _ in range(n)]


# -- description ---------------------------------------------------------------------------------
def test_element_wise_broadcasting_and_reductions_are_scalar_trees() -> None:
    c = sf.Controller("t", 0.01)
    x = c.input("x", shape=3)
    k = c.input("k")
    assert isinstance(x, sf.Vec) and len(x) == 3 and x.name == "x"
    assert [t.tree() for t in 2 * x - k] == [
        ("sub", ("mul", ("num", 2.0), ("in", f"x[{i}]")), ("in", "k")) for i in range(3)]
    assert sf.sum_(x).tree() == ("add", ("add", ("in", "x[0]"), ("in", "x[1]")), ("in", "x[2]"))
    assert (x @ x).tree() == sf.dot(x, x).tree() == sf.sum_(x * x).tree()
    assert sf.norm(x, 2).tree() == ("sqrt", sf.sum_(x ** 2).tree())
    assert sf.norm(x, 1).tree() == sf.sum_(abs(x)).tree()
    assert sf.norm(x, math.inf).tree()[0] == "max"
    assert sf.minimum(x).tree() == ("min", ("min", ("in", "x[0]"), ("in", "x[1]")), ("in", "x[2]"))
    assert [t.tree()[0] for t in sf.minimum(x, 0.0)] == ["min"] * 3  # element-wise with a scalar
    assert [t.tree() for t in x[1:]] == [("in", "x[1]"), ("in", "x[2]")]
    assert x[-1].tree() == ("in", "x[2]")
    assert [t.tree()[0] for t in sf.where(x > k, x, -x)] == ["where"] * 3
    assert [t.tree()[0] for t in x ** 2] == ["powi"] * 3  # an int exponent stays exact
    assert [t.tree()[0] for t in (k < x)] == ["gt"] * 3  # reflected comparison, element-wise


def test_plan_names_value_references_and_json() -> None:
    names = PLAN.names("inputs")
    assert names == ["e", "x[0]", "x[1]", "x[2]", "x[3]"]
    assert PLAN.names("states") == [f"w[{i}]" for i in range(N)] + [f"d[{i}]" for i in range(N)]
    vrs = [q.vr for q in PLAN.states]
    assert vrs == list(range(vrs[0], vrs[0] + 2 * N))  # consecutive per vector
    assert [(q.min, q.max) for q in PLAN.states[:N]] == [(lo, W_HI) for lo in W_LO]
    assert [q.value for q in PLAN.parameters[:N]] == THETA
    assert PLAN.names("outputs")[-2 * N:] == [f"{v}_out[{i}]" for v in "wd" for i in range(N)]
    assert Plan.from_json(PLAN.json).digest == PLAN.digest
    assert layout("s", PLAN.names("parameters")) == [("theta", N), ("gamma", 0)]
    assert cident("w[12]") == "w_12" and cident("w") == "w"


def test_reference_semantics_per_element() -> None:
    """One step against numpy: the Euler law of w with its per-element bounds, the delay d."""
    ref = ReferenceController(PLAN)
    w = np.array([0.0, 0.1, -0.1, 0.0])
    d = np.zeros(N)
    for u in _inputs(50):
        e, x = u[0], np.array(u[1:])
        xi = np.exp(-((x - THETA) ** 2))
        s = e + float(np.sum(w * xi))
        out, flags = ref.step(u)
        assert flags == 0
        y = dict(zip(PLAN.names("outputs"), out))
        assert y["u"] == pytest.approx(s, abs=1e-15)
        assert y["n2"] == pytest.approx(float(np.linalg.norm(x - d)), abs=1e-14)
        assert (y["n1"], y["ninf"], y["lo"]) == pytest.approx(
            (float(np.abs(x).sum()), float(np.abs(x).max()), float(x.min())), abs=1e-14)
        assert y["hi"] == float(np.max(x * THETA))
        assert y["part"] == pytest.approx(x[1] + x[2] + x[3] - 2 * x[0], abs=1e-14)
        assert [y["mv[0]"], y["mv[1]"]] == pytest.approx(list(np.array(ROWS) @ x), abs=1e-14)
        w = np.clip(w + 0.01 * (-GAMMA * s * xi), W_LO, W_HI)
        d = x
        assert ref.states[:N] == pytest.approx(list(w), abs=1e-14)
        assert ref.states[N:] == list(d)
    # w[3] is pushed to its own lower bound -0.05 and held there (projection per element)
    ref.reset()
    for _ in range(300):
        ref.step([1.0, 0.0, 0.0, 0.0, 0.0])
    assert ref.states[3] == -0.05 and ref.states[2] > -0.5  # w[2] settles inside its bounds


def test_vector_misuse_raises_description_errors() -> None:
    c = sf.Controller("m", 0.01)
    x = c.input("x", shape=(3,), range=(-1.0, 1.0))
    y = c.input("y", shape=(2,))
    for thunk, field in ((lambda: x + y, "operand of +"), (lambda: x[3], "x[3]"),
                         (lambda: x[c.input("i")], "x[...]"), (lambda: sf.sum_(x[0]), "sum_()"),
                         (lambda: sf.dot(x, y), "dot() operands"), (lambda: bool(x), "vector x"),
                         (lambda: sf.exp(x) * y, "operand of *"), (lambda: x // 2, "vector x"),
                         (lambda: c.input("z", [0.0, 0.5], range=([-1.0] * 3, 1.0)), "input[z]")):
        with pytest.raises(DescriptionError) as err:
            thunk()
        assert err.value.field == field
    with pytest.raises(DescriptionError, match=r"state\[w\[1\]\]\.initial"):
        c.state("w", [0.0, 2.0], (-1.0, 1.0))
    assert "w" not in c._names  # nothing kept of a failed declaration
    c.input("x_3")  # x has no element 3: the name is free
    with pytest.raises(DescriptionError, match="C name of the vector element x\\[1\\]"):
        c.state("x_1", 0.0, (-1.0, 1.0))


# -- generated C ---------------------------------------------------------------------------------
def test_c_layout_arrays_in_the_structs() -> None:
    f64 = render_controller(PLAN, "float64")
    h, c = f64["vec.h"], f64["vec.c"]
    assert "    smfc_real x[4];" in h and "    smfc_real theta[4];" in h
    assert "    smfc_real w[4];" in h and "    smfc_real mv[2];" in h
    assert "self->p.theta[2] = 1.0;" in c and "self->x.w[1] = 0.1;" in c
    assert "const smfc_real sig_xi_3 = smfc_exp_f(" in c
    assert "self->x.d[3] = smfc_commit_f(n_d_3, self->x.d[3], (-2.0), 2.0, &flags);" in c
    assert "self->x.w[3] = smfc_commit_f(n_w_3, self->x.w[3], (-0.05), 1.0, &flags);" in c
    q = render_controller(PLAN, "q16.16")["vec.h"]
    assert "#define vec_FRAC_STATE_w_3 " in q and "#define vec_FRAC_IN_x_0 29 " in q
    assert "    smfc_q w[4]; /* per element: Q2.30; Q1.31 */" in q or "smfc_q w[4];" in q


@pytest.fixture(scope="module")
def builds(tmp_path_factory: pytest.TempPathFactory) -> dict:
    root = tmp_path_factory.mktemp("vec_builds")
    return {n: cffi_build.build_controller(PLAN, n, build_root=root)
            for n in ("float64", "float32", "q16.16")}


def _lockstep(c, ins):
    return lockstep(c, PLAN, ins)


@pytest.mark.c
def test_float64_bit_identical(builds) -> None:
    rows = _lockstep(builds["float64"], _inputs(STEPS))
    for (y, f), (yr, fr) in rows:
        assert f == fr and y == yr
    # the states too, element by element through the host boundary
    c = builds["float64"]
    ref = ReferenceController(PLAN)
    c.reset()
    for u in _inputs(20, seed=9):
        c.step(u)
        ref.step(u)
    assert c.states == ref.states


@pytest.mark.c
def test_float32_within_stated_bound(builds) -> None:
    worst = float32_worst_relative(builds["float32"], PLAN, _inputs(STEPS))
    assert 0.0 < worst <= F32_REL, worst


@pytest.mark.c
def test_fixed_point_within_stated_lsb(builds) -> None:
    rep = formats(PLAN)
    assert rep["states"]["w[2]"]["frac"] == 30 and rep["inputs"]["x[1]"]["frac"] == 29
    worst = fixed_worst_lsb(builds["q16.16"], PLAN, _inputs(STEPS))
    bad = {n: (w, Q_LSB[n]) for n, w in worst.items() if w > Q_LSB[n]}
    assert not bad, bad
    assert worst["w_out[2]"] > 4.0  # the states do accumulate: the bound is not vacuous


# -- FMU -----------------------------------------------------------------------------------------
def test_fmu_variables_per_element() -> None:
    for version in (2, 3):
        names = [v["name"] for v in controller_variables(PLAN, "float64", version)]
        assert names[:5] == ["e", "x[0]", "x[1]", "x[2]", "x[3]"]
        assert "theta[3]" in names and "w[0]" in names and "mv[1]" in names


@pytest.mark.c
@pytest.mark.parametrize("version", [2, 3])
def test_fmu_with_element_variables_matches_reference(version: int, tmp_path) -> None:
    import fmpy
    from fmpy.validation import validate_fmu

    path = build_controller_fmu(PLAN, tmp_path / f"vec{version}.fmu", fmi_version=version)
    assert validate_fmu(str(path)) == []
    md = fmpy.read_model_description(str(path))
    assert md.variableNamingConvention == "structured"
    const = {"e": 0.3, "x[0]": 0.5, "x[1]": -1.5, "x[2]": 1.0, "x[3]": 0.25, "theta[1]": 0.75}
    names = PLAN.names("outputs")
    start: dict = const
    if version == 3:  # native arrays: x, theta, w_out ... are one variable each
        start = {"e": 0.3, "x": [0.5, -1.5, 1.0, 0.25], "theta": [THETA[0], 0.75, *THETA[2:]]}
        assert [(v.name, [d.start for d in v.dimensions]) for v in md.modelVariables
                if v.name in ("x", "mv", "w")] == [("x", [4]), ("mv", [2]), ("w", [4])]
    res = fmpy.simulate_fmu(str(path), stop_time=0.5, output_interval=0.01, start_values=start,
                            output=list(dict.fromkeys(n.split("[")[0] for n in names))
                            if version == 3 else names)
    ref = ReferenceController(PLAN.with_parameters(**{"theta[1]": 0.75}))
    u = [const[n] for n in PLAN.names("inputs")]
    want = np.array([ref.step(u)[0] for _ in range(len(res))])
    got = np.array([[row[n] for n in names] for row in res]) if version == 2 else np.array(
        [np.concatenate([np.ravel(row[f]) for f in res.dtype.names[1:]]) for row in res])
    assert len(res) == 51
    np.testing.assert_array_equal(got, want)


# -- the example ---------------------------------------------------------------------------------
EX = load_example(ROOT / "examples" / "adaptive_vector.py")


@pytest.mark.c
def test_adaptive_vector_example_learns_within_bounds() -> None:
    from smfc_fmi.sim.run import sil

    run = EX.EXPERIMENT.runs[0]
    traj, rep = sil(run, run.controller.lower(), "float64", log=lambda *_: None)
    assert rep["max_rel_diff"] == 0.0
    period = 2.0 * math.pi
    t, e = traj.time, np.abs(traj["e"])
    first = float(e[t < period].sum()) * EX.T
    last = float(e[t >= t[-1] - period].sum()) * EX.T
    assert last <= 0.5 * first, (first, last)  # the claim; measured 0.256
    ws = np.array([traj[f"weights[{i}]"] for i in range(EX.N)])
    assert np.all(np.abs(ws) <= EX.W_MAX)
    assert float(np.abs(ws).max()) > 5.0  # the weights did learn something
