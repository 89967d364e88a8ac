"""examples/helicopter_fel.py, the main job: the two-loop IT2 feedback-error-learning controller
on the 2-DOF helicopter at T = 15 ms over the book's 120 s test (pitch 36.5 deg and yaw 40 deg
to 0, load steps at 40 s and 80 s), in float64, float32 and q16.16 (the code that flies), with
sensor faults, processor in the loop and on the emulated LPC1768 (issue 11, "Done means")."""

from __future__ import annotations

import dataclasses
import json
import math
from typing import Any

import numpy as np
import pytest
from conftest import ROOT, load_example, require_tool

import smfc_fmi as sf
from smfc_fmi.sim.loop import closed_loop
from smfc_fmi.sim.metrics import summarize
from smfc_fmi.sim.pil import pil_run
from smfc_fmi.sim.plant import plant_component
from smfc_fmi.sim.run import sil
from smfc_fmi.sim.sil import sil_controller
from smfc_fmi.sim.system_master import ChannelComponent
from smfc_fmi.target.build import actuated, render_skeleton

pytestmark = pytest.mark.c

Q = 2 * math.pi / 4096  # one encoder count [rad]
DEG = math.radians(1.0)
NUMERICS = ("float64", "float32", "q16.16")


@pytest.fixture(scope="module")
def ex() -> Any:
    return load_example(ROOT / "examples" / "helicopter_fel.py")


@pytest.fixture(scope="module")
def runs(ex: Any) -> dict[str, tuple[Any, dict, dict]]:
    """numeric -> (trajectory, SIL lockstep report, metrics) of the 120 s run."""
    run = ex.EXPERIMENT.runs[0]
    plan = run.controller.lower()
    out = {}
    for numeric in NUMERICS:
        traj, rep = sil(run, plan, numeric, log=lambda m: None)
        out[numeric] = (traj, rep, summarize(run, traj))
    return out


@pytest.mark.parametrize("numeric", NUMERICS)
def test_both_angles_end_within_one_degree_after_the_load_steps(ex: Any, runs: dict,
                                                                 numeric: str) -> None:
    """From 5 s after the second load step to the end both encoder readings are within 1 deg
    of 0 (in fact within one count); each load step first moves the pitch by more than half a
    degree (the disturbance is felt) and the network removes it: the PD baseline's steady
    offset after 0.2 kg is -2.7 deg (tests/test_helicopter_pd.py), here 0."""
    traj, _, m = runs[numeric]
    t = traj.time
    after = t >= ex.EVENTS[1] + 5.0
    for y in ("theta", "psi"):
        assert np.max(np.abs(traj[y][after])) < DEG, (numeric, y)
        assert np.max(np.abs(traj[y][after])) <= Q, (numeric, y)
    assert m["final_abs_error_pitch"] < DEG and m["final_abs_error_yaw"] < DEG
    for k in (1, 2):
        assert 0.5 * DEG < m[f"peak_error_pitch_{k}"] < 1.2 * DEG, (numeric, k)
        assert m[f"recovery_time_pitch_{k}"] < 2.0 and m[f"recovery_time_yaw_{k}"] < 3.0
    assert m["settling_time_pitch"] < 8.0 and m["settling_time_yaw"] < 10.0
    # the start is the book's, and the plant falls and swings before the network has learned
    assert traj["theta"][0] == pytest.approx(math.radians(36.5), abs=Q)
    assert traj["psi"][0] == pytest.approx(math.radians(40.0), abs=Q)
    # the learned trim: the pitch network carries the gravity voltage (12.5 V at 0 deg, see
    # plants.md s13) plus the two loads: u_c = -u_n is 14.0..15.0 V at the end
    assert 14.0 < -float(np.mean(traj["u_n_p"][after])) < 15.0


@pytest.mark.parametrize("numeric, pwm_tol", [("float32", 2e-5), ("q16.16", 2e-4)])
def test_fixed_and_float_agree(ex: Any, runs: dict, numeric: str, pwm_tol: float) -> None:
    """Per step, with the same measurements (the SIL lockstep), the duties of the float32
    and q16.16 builds are within ``pwm_tol`` of the float64 reference over all 8001 steps
    (q16.16: 2e-4 of full duty = 4.8 mV of drive, measured 5.9e-5; float32: 2e-5, measured
    5.2e-6) and no flag differs. As closed loops (which part at the first differing encoder
    count) they learn the same trims, within 0.05 V (measured 0.002 V), and their figures of
    merit agree with float64's: IAE within 5 %, peak errors after the load steps within two
    counts, recovery times within 0.6 s (the 1.5-count band: one more two-count excursion of
    the hover's limit cycle moves it by up to half a second)."""
    traj, rep, m = runs[numeric]
    traj64, _, m64 = runs["float64"]
    assert rep["steps"] == 8001 and rep["flag_mismatches"] == 0
    assert 0.0 < rep["max_abs_diff_pwm_p"] <= pwm_tol and 0.0 < rep["max_abs_diff_pwm_y"] <= pwm_tol
    after = traj.time >= ex.EVENTS[1] + 5.0
    for u in ("u_n_p", "u_n_y"):
        assert abs(np.mean(traj[u][after]) - np.mean(traj64[u][after])) <= 0.05, u
    for y in ("pitch", "yaw"):
        assert m[f"iae_{y}"] == pytest.approx(m64[f"iae_{y}"], rel=0.05)
        for k in (1, 2):
            assert abs(m[f"recovery_time_{y}_{k}"] - m64[f"recovery_time_{y}_{k}"]) <= 0.6
            assert abs(m[f"peak_error_{y}_{k}"] - m64[f"peak_error_{y}_{k}"]) <= 2 * Q + 1e-12


def test_float64_sil_is_the_reference_exactly(runs: dict) -> None:
    _, rep, _ = runs["float64"]
    assert rep["max_rel_diff"] == 0.0


class Sensed:
    """The plant seen through :class:`sf.Channel` s on some of its outputs (noise, faults),
    each on its own clock as in a system (smfc_fmi/sim/system_master.py). The helicopter
    cannot be a System: its drive outputs V_p, V_y make the plant direct feedthrough, and
    the component-level exchange order would see the loop as algebraic."""

    def __init__(self, plant: Any, channels: dict[str, Any], h: float) -> None:
        self.plant = plant
        self.channels = {k: ChannelComponent(c, h) for k, c in channels.items()}

    def get(self, names: list[str]) -> list[float]:
        y = self.plant.get(names)
        for i, n in enumerate(names):
            if n in self.channels:
                self.channels[n].set({"in": y[i]})
                y[i] = self.channels[n].get(["out"])[0]
        return y

    def set(self, values: dict[str, float]) -> None:
        self.plant.set(values)

    def do_step(self, t: float, h: float) -> None:
        self.plant.do_step(t, h)
        for c in self.channels.values():
            c.do_step(t, h)

    def close(self) -> None:
        self.plant.close()


@pytest.fixture(scope="module")
def faulted(ex: Any) -> Any:
    """The q16.16 controller 36 s against the plant with one count of seeded encoder noise on
    both angles and the pitch encoder stuck at its last reading for 1 s from 15 s; the
    unquantised angles are recorded too (theta_exact, psi_exact)."""
    run = dataclasses.replace(ex.EXPERIMENT.runs[0], stop_time=36.0, labels={},
                              track={"theta": "theta_d", "psi": "psi_d",
                                     "theta_exact": "theta_d", "psi_exact": "psi_d"})

    def counts(seed: int) -> Any:
        noise = sf.Noise(1.0, seed, ex.T)
        return lambda t: Q * round(noise(t))

    plan = run.controller.lower()
    plant = Sensed(plant_component(run.plant),
                   {"theta": sf.Channel(add=counts(1), fault=sf.Fault(15.0, duration=1.0)),
                    "psi": sf.Channel(add=counts(2))}, plan.sample_time)
    ctrl = sil_controller(plan, "q16.16")
    try:
        return closed_loop(run, ctrl, plant, plan.sample_time), ctrl
    finally:
        plant.close()


def test_adaptive_parameters_stay_in_their_bounds_with_noise_and_a_stuck_sensor(
        ex: Any, faulted: Any) -> None:
    """Through one count of encoder noise and the pitch sensor stuck for 1 s, at every step
    of the q16.16 run every adaptive parameter is in its box of 6.207 (the Euler steps are
    clipped there: the law stops on the bound, describe/fel.py interpretation 5): the
    consequents in +-24 V, the learning rates in [0, beta_max] (and away from both ends), the
    mid centres in their universes and the spreads in [sigma0 / 2, 2 sigma0]; the centres and
    spreads do move. The loop holds both angles within 1 deg from 4 s after the fault and no
    step flags. The fault is real: while stuck the reading is frozen and the pitch moves away;
    the noise is on. (With the noise a pitch consequent drifts towards its bound: -23.5 V at
    36 s; the projection stops it there.)"""
    tr, ctrl = faulted
    t = tr.time
    assert t[-1] == pytest.approx(36.0)
    net = ex.NETWORK
    boxes = {"consequents": [(-ex.THETA_MAX, ex.THETA_MAX)] * 2,
             "centres": [net["e_range"], net["de_range"]],
             "spreads": [(0.5 * s0, 2.0 * s0) for s0 in net["sigma"]]}
    sizes = {"e": net["terms"][0], "de": net["terms"][1]}
    for loop in ("p", "y"):
        theta = np.array([tr[f"consequents_{loop}[{i}]"] for i in range(6)])
        assert np.all(np.abs(theta) <= ex.THETA_MAX), loop
        beta = tr[f"beta_{loop}_out"]
        assert 0.0 < np.min(beta) and np.max(beta) < ex.LEARNING[loop][3], loop
        for (x, n), c_box, s_box in zip(sizes.items(), boxes["centres"], boxes["spreads"]):
            cs = np.array([tr[f"centres_{x}_{loop}[{i}]"] for i in range(n)])
            sg = np.array([tr[f"spreads_{x}_{loop}[{i}]"] for i in range(n)])
            assert np.all((cs >= c_box[0]) & (cs <= c_box[1])), (loop, x)
            assert np.all((sg >= s_box[0]) & (sg <= s_box[1])), (loop, x)
            assert np.max(np.abs(cs[:, -1] - cs[:, 0])) > 1e-3, (loop, x)  # they adapt
            assert np.max(np.abs(sg[:, -1] - sg[:, 0])) > 1e-3, (loop, x)
    stuck = (t >= 15.0) & (t < 16.0 - 1e-9)
    reading = tr["theta"][stuck]
    assert np.all(reading == reading[0]) and np.count_nonzero(stuck) == 67
    assert np.max(np.abs(tr["theta_exact"][stuck] - reading[0])) > 2 * Q
    noisy = (t >= 10.0) & (t < 15.0)
    assert np.max(np.abs(tr["psi"][noisy] - tr["psi_exact"][noisy])) > 1.5 * Q  # noise is on
    late = t >= 20.0
    assert np.max(np.abs(tr["theta_exact"][late])) < DEG and np.max(np.abs(tr["psi_exact"][late])) < DEG
    assert ctrl.flags_seen == 0 and ctrl.lockstep.report()["flag_mismatches"] == 0


@pytest.fixture(scope="module")
def short_run(ex: Any) -> Any:
    """The first 3 s (201 steps: the swing from the start, every term of both networks)."""
    return dataclasses.replace(ex.EXPERIMENT.runs[0], stop_time=3.0)


@pytest.mark.slow
def test_pil_equals_sil_bit_for_bit(short_run: Any) -> None:
    """The q16.16 image on the emulated Cortex-M3 in the closed loop, no computation delay:
    every output at every step and the whole trajectory equal the host build's."""
    require_tool("arm-none-eabi-gcc")
    pytest.importorskip("unicorn")
    plan = short_run.controller.lower()
    traj, rep = pil_run(short_run, plan, "q16.16")
    s_traj, _ = sil(short_run, plan, "q16.16", log=lambda m: None)
    assert rep["vs_sil"]["steps"] == 201 and rep["vs_sil"]["max_rel_diff"] == 0.0
    assert rep["vs_sil"]["flag_mismatches"] == 0
    for k in s_traj.columns:
        assert np.array_equal(traj[k], s_traj[k]), k


def test_q16_build_is_bit_exact_and_fits_on_the_lpc1768() -> None:
    """The ``smfc target`` report of the Q16.16 build (tests/golden/digests.json, recomputed
    by tests/test_golden.py::test_target_report_is_not_worse, which fails when the build
    stops being bit-exact or any cost grows): bit-exact host vs core over the whole 120 s
    closed loop (8001 steps), cycles counted on the first 1500 (22.5 s: the swing, where the
    worst step is, and the hover); the worst step takes at most 1.5 % of 15 ms nominal
    (22,500 cycles at 100 MHz) and 3 % with the pessimistic model (45,000). The full count over
    all 8001 steps (``smfc target examples/helicopter_fel.py``): 18,730 and 23,231."""
    rep = json.loads((ROOT / "tests" / "golden" / "digests.json").read_text())["target"][
        "helicopter_fel/fel/q16.16"]
    assert rep["bit_exact"] is True and rep["mismatched_steps"] == 0 and rep["steps"] == 8001
    assert rep["period_s"] == 0.015 and rep["clock_hz"] == 100e6 and rep["profiled_steps"] == 1500
    budget = rep["clock_hz"] * rep["period_s"]
    assert 10000 < rep["cycles_per_step"] <= 0.015 * budget
    assert rep["cycles_per_step_pessimistic"] <= 0.03 * budget


def test_skeleton_drives_both_motors(ex: Any) -> None:
    """The firmware skeleton drives the two actuated outputs, pitch on PWM1.1 and yaw on
    PWM1.2, latched together, from the two AS5045 encoders (tests/test_firmware.py runs such
    a two-channel skeleton under emulation)."""
    run = ex.EXPERIMENT.runs[0]
    assert actuated(run) == ["pwm_p", "pwm_y"]
    src = render_skeleton(run.controller.lower(), "q16.16", pwm=actuated(run))
    assert "#define PWM_LATCH ((1u << 1) | (1u << 2))" in src
    assert "duty[0] = duty_of(out.pwm_p" in src and "duty[1] = duty_of(out.pwm_y" in src
    assert src.count("LPC_PWM1_LER = PWM_LATCH;") == 1
