"""The automaton rules of Section 4.3 (smfc_fmi/describe/automaton.py): the step semantics on
numbers in the float64 reference, the block in C in every numeric against the reference, the
bad arguments, and the claims of examples/pendulum_automaton.py on the co-simulated FMUs."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, load_example

import smfc_fmi as sf
from smfc_fmi.describe import Controller
from smfc_fmi.errors import DescriptionError
from smfc_fmi.reference import ReferenceController
from smfc_fmi.sim.metrics import chattering, reaching_time

EX = load_example(ROOT / "examples" / "pendulum_automaton.py")


def _block(shrink: float = 0.5, gain: float = 4.0, gain_min: float = 1.0) -> Controller:
    c = Controller("automaton", 1e-3)
    s, e = c.input("s", range=(-8.0, 8.0)), c.input("e", range=(-8.0, 8.0))
    c.output("u", sf.automaton_smc(c, "u", s, e, gain=gain, gain_min=gain_min, shrink=shrink,
                                   s_bounds=(-8.0, 8.0), e_bounds=(-8.0, 8.0)))
    return c


def _model(seq, shrink: float = 0.5, gain: float = 4.0, gain_min: float = 1.0,
           direction: float = 1.0) -> list[float]:
    """The rules written out: u_k for inputs (s_k, e_k)."""
    d, mag, s_prev, e_prev, out = direction, gain, 0.0, 0.0, []
    for s, e in seq:
        sigma = math.copysign(1.0, s * (s - s_prev)) if s * (s - s_prev) != 0 else 0.0
        d = -d if sigma > 0 else d
        mag = max(shrink * mag, gain_min) if e * e_prev < 0 else mag
        out.append(d * mag)
        s_prev, e_prev = s, e
    return out


SEQ = [(1.0, 0.5), (0.8, 0.4), (0.9, 0.3), (0.5, -0.1), (-0.2, -0.2), (-0.1, 0.1), (0.0, 0.2),
       (0.3, -0.3), (0.3, 0.1), (-0.5, -0.4), (-0.7, 0.2), (-0.6, -0.1)]


def test_rules_step_by_step() -> None:
    """Reverse the action when s ds > 0, keep it when s ds < 0 or 0; |u| * shrink (not below
    gain_min) when e(k) e(k-1) < 0: the reference equals the rules written out, step by step,
    over a sequence with every case (the first action is -direction: s_{-1} = 0)."""
    ref = ReferenceController(_block().lower())
    got = [ref.step([s, e])[0][0] for s, e in SEQ]
    want = _model(SEQ)
    assert got == want
    assert want[0] == -4.0  # s0 ds0 = s0^2 > 0: reversed
    assert want[1] == -4.0 and want[2] == 4.0  # approaching: kept; moving away: reversed
    assert min(abs(v) for v in want) == 1.0  # shrunk 4 -> 2 -> 1 and held at gain_min
    assert sorted({abs(v) for v in want}) == [1.0, 2.0, 4.0]


def test_bad_arguments_name_the_field() -> None:
    c = Controller("bad", 1e-3)
    s = c.input("s")
    kw = {"s_bounds": (-1.0, 1.0), "e_bounds": (-1.0, 1.0)}
    for args, field in (({"gain": -1.0, "gain_min": 0.0}, "automaton_smc.gain"),
                        ({"gain": 1.0, "gain_min": 2.0}, "automaton_smc.gain_min"),
                        ({"gain": 1.0, "gain_min": 0.5, "direction": 0.5},
                         "automaton_smc.direction")):
        with pytest.raises(DescriptionError) as exc:
            sf.automaton_smc(c, "u", s, s, **args, **kw)
        assert exc.value.field == field


@pytest.mark.c
def test_block_in_c_agrees_with_the_reference_in_every_numeric() -> None:
    """4000 steps of a noisy oscillation (one batch call per numeric): float64 C equals the
    reference bit for bit; float32 and q16.16 take the same decisions at every step (u equal
    to the reference exactly: the magnitudes 4, 2, 1 are exact in every format); no flags."""
    plan = _block().lower()
    rng = np.random.default_rng(3)
    k = np.arange(4000)
    x = np.stack([2.0 * np.sin(k * 0.01) + 0.2 * rng.standard_normal(4000),
                  1.5 * np.cos(k * 0.007) + 0.1 * rng.standard_normal(4000)], axis=1)
    for numeric in ("float64", "float32", "q16.16"):
        b = sf.sil.batch(plan, x, numeric=numeric, compare=True)
        assert np.array_equal(b.outputs[:, 0], b.reference[:, 0]), numeric
        assert not b.flags.any() and not b.reference_flags.any()
    u = b.reference[:, 0]
    assert set(np.abs(u)) == {1.0, 2.0, 4.0} and (u > 0).any() and (u < 0).any()


# -- the example on the co-simulated FMUs ---------------------------------------------------------
@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict:
    from smfc_fmi.sim.run import cosimulate

    out: Path = tmp_path_factory.mktemp("automaton")
    return {name: cosimulate(EX.EXPERIMENT.run(name), EX.EXPERIMENT.run(name).controller.lower(),
                             out, log=lambda *_: None) for name in EX.RUNS}


@pytest.mark.c
def test_example_tracks_without_a_model(runs) -> None:
    """Both runs reach |s| < 0.1 within 0.05 s and track theta_d = 0.15 + 0.35 sin t:
    |e| < 2e-3 rad after 5 s (7.7e-4 with the shrinking rule, 9.3e-4 without, measured)."""
    for name, tr in runs.items():
        t = tr.time
        assert reaching_time(t, tr["s"], 0.1) <= 0.05, name
        e = tr["theta"] - tr["theta_d"]
        assert np.max(np.abs(e[t >= 5.0])) < 2e-3, name


@pytest.mark.c
def test_example_error_crossing_rule_cuts_chattering(runs) -> None:
    """The e(k) e(k-1) rule ("to make sure that no chattering is visited"): total variation of
    u 2.9e4 vs 9.4e4 N.m/s (3.2x, asserted >= 2.5x), the band of s after 5 s 0.020 vs 0.055
    (asserted >= 2x); |u| ends at U_min = 15 and stays at 50 without the rule."""
    a, n = runs["automaton"], runs["no_shrink"]
    tv_a, tv_n = chattering(a.time, a["u"]), chattering(n.time, n["u"])
    assert tv_n >= 2.5 * tv_a, (tv_a, tv_n)
    band_a = np.max(np.abs(a["s"][a.time >= 5.0]))
    band_n = np.max(np.abs(n["s"][n.time >= 5.0]))
    assert band_n >= 2.0 * band_a, (band_a, band_n)
    assert set(np.abs(a["u"][a.time >= 5.0])) == {EX.GAIN_MIN}
    assert set(np.abs(n["u"])) == {EX.GAIN}
