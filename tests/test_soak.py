"""The soak: 10^6 faulty steps on every example controller with states, in C; and the soak fails
when a controller breaks its promise (a state escaping its bounds, a fault without a flag)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import smfc_fmi as sf
from smfc_fmi.build.cffi_build import build_controller
from smfc_fmi.cli import main
from smfc_fmi.errors import DescriptionError
from smfc_fmi.plan import Plan
from smfc_fmi.reference import ReferenceController
from smfc_fmi.sim.soak import FaultModel, generate, soak, soak_spec, soaked_plans

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _adaptive_plans() -> dict[str, Plan]:
    """Every example plan with states (update laws), once per distinct plan."""
    seen: dict[str, Plan] = {}
    for path in sorted(EXAMPLES.glob("*.py")):
        for plan in soaked_plans(sf.load_spec(path).plans).values():
            seen.setdefault(plan.digest, plan)
    return {p.name + "/" + p.digest[:6]: p for p in seen.values()}


PLANS = _adaptive_plans()


def test_every_adaptive_example_is_soaked() -> None:
    names = {k.partition("/")[0] for k in PLANS}
    assert {"pendulum_adaptive_gain", "it2_pendulum", "cartpole_adaptive", "duffing_identified",
            "maglev_fuzzy", "pendulum_incremental", "adaptive_vector"} <= names


def test_generator_is_seeded_and_faulty() -> None:
    plan = PLANS[next(k for k in PLANS if k.startswith("cartpole_adaptive/"))]
    a, b = generate(plan, 100_000, seed=3), generate(plan, 100_000, seed=3)
    assert np.array_equal(a.inputs, b.inputs, equal_nan=True)
    x = a.inputs
    assert np.isnan(x).any() and np.isposinf(x).any() and np.isneginf(x).any()
    lo = np.array([q.min for q in plan.inputs])
    hi = np.array([q.max for q in plan.inputs])
    finite = np.isfinite(x)
    spikes = finite & ((x < lo) | (x > hi))
    assert spikes.any()
    # nominal values stay in the declared ranges: every out-of-range or non-finite value is a fault
    assert not (spikes | ~finite)[~a.faulted].any()
    assert 0.02 < a.faulted.mean() < 0.2
    assert a.nonfinite.sum() == (~finite).any(axis=1).sum()


@pytest.mark.c
@pytest.mark.slow
@pytest.mark.parametrize("key", sorted(PLANS))
def test_soak_a_million_steps(key: str) -> None:
    plan = PLANS[key]
    faults = generate(plan, 1_000_000, seed=1)
    for numeric in ("float64", "q16.16"):
        rep = soak(plan, numeric=numeric, faults=faults)
        assert rep.ok, rep.summary()
        assert rep.checkpoints == 100 and rep.nonfinite_input_steps > 10_000
        if numeric == "float64":  # q16.16 reads them as saturated Q values, unflagged
            assert rep.flagged_steps >= rep.nonfinite_input_steps
        for mn, mx, lo, hi in rep.states.values():
            assert lo - 1e-4 <= mn <= mx <= hi + 1e-4


@pytest.mark.c
@pytest.mark.parametrize("numeric", ["float64", "float32", "q16.16"])
def test_non_finite_input_in_c_and_reference(numeric: str) -> None:
    """What the soak checks: in float a NaN or inf input reaching the law keeps the state and
    flags the step, in C as in the reference; q16.16 reads it as its Q value (NaN as 0) and
    flags the step at the double boundary."""
    plan = PLANS[next(k for k in PLANS if k.startswith("pendulum_adaptive_gain/"))]
    c, ref = build_controller(plan, numeric), ReferenceController(plan)
    good = [0.3, -1.0, 0.0, 0.0, 0.0]
    for stepper in ((c,) if numeric == "q16.16" else (c, ref)):
        stepper.reset()
        stepper.step(good)
        before = list(stepper.states)
        assert before[0] > 0
        for bad in (math.nan, math.inf, -math.inf):
            stepper.reset()
            stepper.step(good)
            y, f = stepper.step([good[0], bad, *good[2:]])
            if numeric == "q16.16":
                assert all(math.isfinite(v) for v in y)
                assert 0 <= stepper.states[0] <= 5
            else:  # NaN law: the state is kept; inf law: K_hat + inf clipped to its bound 5
                assert f & sf.FLAG_NONFINITE and not math.isfinite(y[0])
                assert list(stepper.states) == (before if math.isnan(bad) else [5.0])
    if numeric == "q16.16":
        c.reset()
        as_zero = c.step([good[0], 0.0, *good[2:]])
        c.reset()
        y, f = c.step([good[0], math.nan, *good[2:]])
        assert y == as_zero[0] and f == as_zero[1] | sf.FLAG_NONFINITE  # NaN enters as 0, flagged


def _nan_law_plan() -> Plan:
    """pendulum_adaptive_gain with a law that is NaN for a large finite input (inf * 0)."""
    plan = PLANS[next(k for k in PLANS if k.startswith("pendulum_adaptive_gain/"))]
    d = plan.to_dict()
    d["states"][0].update(value=1.0)
    d["updates"][0]["rate"] = ["mul", ["mul", ["in", "ddtheta_d"], ["num", 1e30]], ["num", 0.0]]
    return Plan.from_dict(d)


@pytest.mark.c
@pytest.mark.parametrize("numeric", ["float64", "float32"])
def test_nan_law_keeps_the_state_and_flags(numeric: str) -> None:
    plan = _nan_law_plan()
    c, ref = build_controller(plan, numeric), ReferenceController(plan)
    for stepper in (c, ref):
        stepper.reset()
        assert stepper.step([0.1, 0.0, 0.0, 0.0, 1e300])[1] & sf.FLAG_NONFINITE
        assert list(stepper.states) == [1.0]
        assert stepper.step([0.1, 0.0, 0.0, 0.0, 0.0])[1] & sf.FLAG_NONFINITE == 0


@pytest.mark.c
@pytest.mark.parametrize("numeric", ["float64", "q16.16"])
def test_a_state_without_bounds_is_a_violation(numeric: str) -> None:
    """A growing law built with infinite bounds, checked against the declared [0, 5]."""
    plan = PLANS[next(k for k in PLANS if k.startswith("pendulum_adaptive_gain/"))]
    d = plan.to_dict()
    d["states"][0].update(value=1.0, max=math.inf)
    d["updates"][0]["rate"] = ["mul", ["num", 10.0], ["state", "K_hat"]]
    broken = build_controller(Plan.from_dict(d), numeric)
    rep = soak(plan, 100_000, numeric=numeric, ctrl=broken)
    assert not rep.ok
    assert "K_hat = " in rep.violations[0] and "outside [0.0, 5.0]" in rep.violations[0]
    if numeric == "float64":  # 1.01^k overflows: inf is reported as not finite
        assert any("not finite" in v for v in rep.violations)
    else:  # q16.16 saturates at the largest Q value
        assert rep.states["K_hat"][1] == pytest.approx(32768, abs=1e-3)


class _Silent:
    """A fake controller that swallows faults: finite or NaN outputs with flags 0."""

    fixed, numeric, states = False, "float64", [0.0]

    def __init__(self, outputs: float) -> None:
        self.outputs = outputs

    def reset(self) -> None:
        pass

    def step_batch(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        y = np.where(np.isfinite(x[:, :1]), 0.0, self.outputs)
        return y, np.zeros(len(x), dtype=np.uint32)


@pytest.mark.parametrize("outputs, what", [(0.0, "non-finite input without FLAG_NONFINITE"),
                                           (math.nan, "non-finite output without FLAG_NONFINITE")])
def test_unflagged_faults_are_violations(outputs: float, what: str) -> None:
    plan = PLANS[next(k for k in PLANS if k.startswith("pendulum_adaptive_gain/"))]
    rep = soak(plan, 50_000, ctrl=_Silent(outputs), model=FaultModel(fault_rate=1e-3))  # type: ignore[arg-type]
    assert not rep.ok
    assert any(what in v for v in rep.violations), rep.violations


def test_nan_state_is_a_violation() -> None:
    plan = PLANS[next(k for k in PLANS if k.startswith("pendulum_adaptive_gain/"))]
    fake = _Silent(math.nan)
    fake.states = [math.nan]
    rep = soak(plan, 1000, ctrl=fake)  # type: ignore[arg-type]
    assert rep.violations[0] == "step 0: state K_hat = nan is not finite"


def test_unknown_run_is_a_description_error() -> None:
    with pytest.raises(DescriptionError, match="--run"):
        soak_spec(sf.load_spec(EXAMPLES / "cartpole_smc.py"), "nope")


@pytest.mark.c
def test_cli_summary_and_exit_code(tmp_path: Path) -> None:
    runner = CliRunner()
    res = runner.invoke(main, ["soak", str(EXAMPLES / "pendulum_fuzzy_gain.py"), "--run",
                               "adaptive_gain", "--steps", "20000", "--numeric", "q16.16"])
    assert res.exit_code == 0, res.output
    assert "pendulum_adaptive_gain (q16.16): 20000 steps" in res.output and ": OK" in res.output
    assert "K_hat: [" in res.output
    plan = sf.load_spec(EXAMPLES / "pendulum_fuzzy_gain.py").plan("adaptive_gain")
    d = plan.to_dict()
    d["updates"][0]["rate"] = ["mul", ["num", 10.0], ["state", "K_hat"]]
    d["states"][0].update(value=1.0, max=math.inf)
    broken = tmp_path / "broken.json"
    broken.write_text(Plan.from_dict(d).to_json())
    res = runner.invoke(main, ["soak", str(broken), "--steps", "100000", "--numeric", "float64"])
    assert res.exit_code == 1  # 1.01^k passes its (infinite) bound only by overflowing to inf
    assert "3 VIOLATIONS" in res.output and "step 80000: state K_hat = inf is not finite" in res.output
