"""The interval ends y_l, y_r of IT2 systems as controller outputs, through each evaluation the
step template emits for them (templates/controller/fuzzy_step.c.j2): an IT2 Mamdani system
(smfc_it2_mam_eval_*) and a straight-line IT2 system with a reducer that keeps no consequent
order (wm: smfc_it2_reduce_f, in fixed point smfc_it2_reduce_q), both with q = 0.3 so that
the combined output weighs the ends unequally. Every numeric against the float64 reference per
step: float64 bit-identical, float32 and q16.16 within the stated bounds."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import numeric_builds
from test_mamdani import OUT, RULES, two_inputs
from test_mamdani_c import F32_BOUND, Q_LSB_BOUND

import smfc_fmi as sf
from smfc_fmi.backends.fixed import formats
from smfc_fmi.codegen.render import render_controller
from smfc_fmi.reference.model import ReferenceController

pytestmark = pytest.mark.c

#: wm in q16.16, in LSB of its output format (Q3.28): the bounds' two rounded ratios (2 LSB,
#: test_fixed_point_it2.TR_LSB) plus the Q2.30 firing errors; measured 1.58. The MFs are wide
#: enough that no firing in the universe falls below 2^-31 (where wm's bounds jump: see
#: test_fixed_point_it2.SYS_LSB)
WM_Q_LSB = 3.0
SYSTEMS = {"wm": "st", "mam": "mam"}  # output prefix -> system


def _plan() -> sf.plan.Plan:
    c = sf.Controller("ends", 1e-3)
    s, ds = c.input("s", range=(-2, 2)), c.input("ds", range=(-2, 2))
    mam = sf.IT2MamdaniSystem("mam", two_inputs().inputs, RULES,
                              dict(OUT, Z=sf.IT2TriangleWidth(0, 0.6, 1.0)),
                              output_range=(-2, 2), reducer="eiasc", q=0.3)
    terms = {"L": sf.IT2GaussianMean(-1.1, -0.7, 1.0), "Z": sf.IT2GaussianMean(-0.2, 0.2, 0.8),
             "H": sf.Gaussian(1.0, 1.0)}
    x, y = sf.Variable("x", (-2, 2), terms), sf.Variable("y", (-2, 2), terms)
    st = sf.IT2FuzzySystem("st", [x, y], [
        sf.Rule(("L", "L"), (-1.5, -0.5)), sf.Rule(("Z", None), (-0.3, 0.4)),
        sf.Rule(("H", "Z"), (0.2, 1.1)), sf.Rule(("L", "H"), (0.5, 0.6))], reducer="wm", q=0.3)
    for key, fs in (("wm", st), ("mam", mam)):
        c.output(key, c.signal(f"y_{key}", fs(s, ds)))
        c.output(f"{key}_l", c.signal(f"l_{key}", fs.interval_left(s, ds)))
        c.output(f"{key}_r", c.signal(f"r_{key}", fs.interval_right(s, ds)))
    return c.lower()


PLAN = _plan()
POINTS = np.random.default_rng(3).uniform(-2.3, 2.3, size=(300, 2))


@pytest.fixture(scope="module")
def worst(tmp_path_factory: pytest.TempPathFactory) -> dict[str, np.ndarray]:
    """numeric -> the worst |C - reference| per output over POINTS (flags equal every step),
    and "ends" -> the reference's y_r - y_l per point and system."""
    builds = numeric_builds(PLAN, tmp_path_factory.mktemp("ends"))
    names = PLAN.names("outputs")
    ref = ReferenceController(PLAN)
    out = {n: np.zeros(len(names)) for n in builds}
    ends = []
    for x in POINTS:
        want, flags = ref.step(list(x))
        ends.append([want[names.index(f"{k}_r")] - want[names.index(f"{k}_l")] for k in SYSTEMS])
        for n, c in builds.items():
            got, f = c.step(list(x))
            assert f == flags, (n, x)
            out[n] = np.maximum(out[n], np.abs(np.subtract(got, want)))
    return {**out, "ends": np.array(ends)}


def test_the_plan_takes_the_paths_named() -> None:
    """What the bounds below cover (not the text of the calls: their values are tested)."""
    for numeric, sfx in (("float64", "f"), ("q16.16", "q")):
        text = render_controller(PLAN, numeric)["ends.c"]
        assert f"smfc_it2_mam_eval_{sfx}(&ends_mam_sys" in text
        assert "ends_st_order" not in text  # wm keeps no consequent order
    assert "smfc_it2_reduce_q(&ends_st_sys, NULL" in render_controller(PLAN, "q16.16")["ends.c"]


def test_the_ends_differ(worst) -> None:
    """Not vacuous: y_r - y_l reaches 0.28 (Mamdani) and 1.3 (wm) and never goes negative."""
    ends = worst["ends"]
    assert ends.min() >= 0.0
    assert ends[:, 0].max() > 1.0 and ends[:, 1].max() > 0.2


def test_float64_bit_identical(worst) -> None:
    assert worst["float64"].tolist() == [0.0] * len(PLAN.names("outputs"))


def test_float32_within_stated_bound(worst) -> None:
    assert 0.0 < worst["float32"].max() <= F32_BOUND


def test_fixed_point_within_stated_lsb(worst) -> None:
    fmts = formats(PLAN)["fuzzy_systems"]
    for i, o in enumerate(PLAN.names("outputs")):
        key = o.split("_")[0]
        lsb = 2.0 ** -fmts[SYSTEMS[key]]["output"]["frac"]
        bound = WM_Q_LSB if key == "wm" else Q_LSB_BOUND["it2_mamdani"]
        assert 0.0 < worst["q16.16"][i] <= bound * lsb, (o, worst["q16.16"][i] / lsb)
