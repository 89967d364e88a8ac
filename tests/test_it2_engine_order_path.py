"""The run-time engine path of an IT2 system with constant consequents and a sorting reducer
(templates/controller/fuzzy_step.c.j2: smfc_it2o_eval_* with the consequent order decided at
generation), against the straight-line path the same system normally gets (grades and firings
inline, then smfc_it2_reduce_*): bit-identical outputs and flags in float64 and q16.16, and
float64 equal to the reference. The describe API never sends such a system down the engine
path; a plan whose IT2 system carries ``"order": 1`` (a field only type-1 systems use: the plan
accepts and ignores it) does, since the straight-line form is made for order 0 only."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import smfc_fmi as sf
from smfc_fmi.build.cffi_build import build_controller
from smfc_fmi.plan import Plan
from smfc_fmi.reference import ReferenceController

pytestmark = pytest.mark.c


def _plan() -> Plan:
    c = sf.Controller("it2o", 1e-3)
    s, ds = c.input("s", range=(-2, 2)), c.input("ds", range=(-2, 2))
    terms = {"L": sf.IT2GaussianMean(-1.1, -0.7, 1.0), "Z": sf.IT2GaussianMean(-0.2, 0.2, 0.8),
             "H": sf.Gaussian(1.0, 1.0)}
    x, y = sf.Variable("x", (-2, 2), terms), sf.Variable("y", (-2, 2), terms)
    st = sf.IT2FuzzySystem("st", [x, y], [
        sf.Rule(("L", "L"), (-1.5, -0.5)), sf.Rule(("Z", None), (-0.3, 0.4)),
        sf.Rule(("H", "Z"), (0.2, 1.1)), sf.Rule(("L", "H"), (0.5, 0.6))], reducer="km")
    c.output("u", c.signal("u", st(s, ds)))
    c.output("u_l", c.signal("u_l", st.interval_left(s, ds)))
    return c.lower()


PLAN = _plan()
ENGINE = Plan.from_json(PLAN.to_json().replace('"order": 0', '"order": 1'))
POINTS = np.random.default_rng(11).uniform(-2.3, 2.3, size=(200, 2)).tolist()


@pytest.mark.parametrize("numeric", ["float64", "q16.16"])
def test_engine_path_equals_the_straight_line_path(numeric: str, tmp_path: Path) -> None:
    assert ENGINE.fuzzy_systems[0].order == 1 and PLAN.fuzzy_systems[0].order == 0
    straight = build_controller(PLAN, numeric, build_root=tmp_path)
    engine = build_controller(ENGINE, numeric, build_root=tmp_path)
    assert "smfc_it2o_eval" in (engine.source_dir / "it2o.c").read_text()  # the path under test
    ref = ReferenceController(PLAN)
    for p in POINTS:
        want = straight.step(p)
        assert engine.step(p) == want, p
        if numeric == "float64":
            assert want == ref.step(p), p
