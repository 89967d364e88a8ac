"""``system_from_plan`` (what ``smfc fis export`` and ``smfc spec`` use for a plan.json) gives
back a description of the same class for every kind of fuzzy system -- type-1 TSK (zero and
first order), interval type-2 TSK, Mamdani, interval type-2 Mamdani -- that lowers to the same
plan entry and evaluates to the same numbers, with the type reducer, q, defuzzifier and rule
weights, connectives and NOT terms kept."""

from __future__ import annotations

import pytest

import smfc_fmi as sf
from smfc_fmi.describe.fis import system_from_plan

pytestmark = pytest.mark.unit

X = sf.Variable("x", (-1.0, 1.0), {"N": sf.LeftShoulder(-1.0, 0.0), "Z": sf.Triangle(-1.0, 0.0, 1.0),
                                   "P": sf.RightShoulder(0.0, 1.0)})
D = sf.Variable("d", (-2.0, 2.0), {"L": sf.Gaussian(-1.0, 0.7), "H": sf.Gaussian(1.0, 0.7)})
X2 = sf.Variable("x", (-1.0, 1.0), {"N": sf.IT2TriangleWidth(-1.0, 0.6, 1.0),
                                    "P": sf.IT2TriangleWidth(1.0, 0.6, 1.0)})
OUT = {"NB": sf.Triangle(-2.0, -1.0, 0.0), "Z": sf.Triangle(-1.0, 0.0, 1.0),
       "PB": sf.Triangle(0.0, 1.0, 2.0)}
OUT2 = {"NB": sf.IT2TriangleWidth(-1.0, 0.5, 1.0), "PB": sf.IT2TriangleWidth(1.0, 0.5, 1.0)}


def _systems() -> list[sf.FuzzySystem]:
    rules = [sf.Rule(("N", "L"), -1.0), sf.Rule(("Z", sf.Not("H")), 0.5, weight=0.7),
             sf.Rule(("P", "H"), 2.0, op="or")]
    lin = [sf.Rule(("N", None), sf.Linear(0.5, -1.0, 0.25)), sf.Rule(("P", "H"), 1.0)]
    mam = [sf.Rule(("N", "L"), "PB"), sf.Rule(("Z", sf.Not("L")), "Z", weight=0.6),
           sf.Rule(("P", None), "NB")]
    return [
        sf.FuzzySystem("t1", [X, D], rules, tnorm="prod"),
        sf.FuzzySystem("lin", [X, D], lin),
        sf.IT2FuzzySystem("t2", [X2], [sf.Rule(("N",), (-1.0, -0.5)), sf.Rule(("P",), 1.0)],
                          reducer="bmm", q=0.3),
        sf.MamdaniSystem("m1", [X, D], mam, OUT, output_range=(-2.0, 2.0), defuzz="bisector",
                         resolution=41),
        sf.IT2MamdaniSystem("m2", [X2], [sf.Rule(("N",), "PB"), sf.Rule(("P",), "NB", weight=0.5)],
                            OUT2, output_range=(-2.0, 2.0), reducer="eiasc", resolution=41),
    ]


@pytest.mark.parametrize("fs", _systems(), ids=lambda fs: fs.name)
def test_plan_entry_back_to_the_same_system(fs: sf.FuzzySystem) -> None:
    entry = fs.lower()
    back = system_from_plan(entry)
    assert type(back) is type(fs)
    assert back.lower() == entry
    for name in ("reducer", "q", "defuzz", "tnorm"):
        assert getattr(back, name, None) == getattr(fs, name, None), name
    pts = [(-0.8, 1.5), (-0.1, -0.3), (0.45, 0.9)]
    for p in pts:
        args = p[:len(fs.inputs)]
        assert back.evaluate(*args) == fs.evaluate(*args), p
        if entry.it2:
            for what in ("y_l", "y_r"):
                assert back.evaluate(*args, what=what) == fs.evaluate(*args, what=what)
