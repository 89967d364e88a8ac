"""The claims of the book's Examples 2.1-2.4, each on the co-simulated FMUs (controller FMU and
plant FMU in the closed-loop master, as ``smfc run`` does), one run of each example's
experiment per module (shared by the tests):

* Ex. 2.1 (examples/cartpole_smc.py): saturation cuts the chattering of sign by >= 10x while
  the error stays inside the boundary-layer bound;
* Ex. 2.2 (examples/flexible_joint.py): reaching time = |s(0)| / KK within 5 %, halved when KK
  doubles;
* Ex. 2.3 (examples/cartpole_smc.py): the adaptive K follows the disturbance step from 0.1 sin t
  to 0.9 sin t at 80 s (plain, sigma- and epsilon-modified laws);
* Ex. 2.4 (examples/duffing_identification.py): with identified parameters x tracks r and the
  estimates stay bounded.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, load_example

from smfc_fmi.sim.loop import Trajectory
from smfc_fmi.sim.metrics import chattering, reaching_time
from smfc_fmi.sim.run import cosimulate, sil

pytestmark = pytest.mark.c

CARTPOLE = load_example(ROOT / "examples" / "cartpole_smc.py")
FLEX = load_example(ROOT / "examples" / "flexible_joint.py")
DUFFING = load_example(ROOT / "examples" / "duffing_identification.py")


def _cosimulate(example, names: tuple[str, ...], out: Path) -> dict[str, Trajectory]:
    trajs = {}
    for name in names:
        run = example.EXPERIMENT.run(name)
        trajs[name] = cosimulate(run, run.controller.lower(), out, log=lambda *_: None)
    return trajs


@pytest.fixture(scope="module")
def ex21(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Trajectory]:
    return _cosimulate(CARTPOLE, ("sign", "sat"), tmp_path_factory.mktemp("ex21"))


@pytest.fixture(scope="module")
def ex23(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Trajectory]:
    return _cosimulate(CARTPOLE, ("adaptive", "adaptive_sigma", "adaptive_eps"),
                       tmp_path_factory.mktemp("ex23"))


def _window(tr: Trajectory, name: str, lo: float, hi: float) -> np.ndarray:
    t = tr.time
    return tr[name][(t >= lo) & (t <= hi)]


def _input_gain(theta: np.ndarray) -> np.ndarray:
    """b(x) = a cos x1 / (l (4/3 - m a cos^2 x1)) of the cart-pole (2.34), book values."""
    a = 1 / 1.1
    return a * np.cos(theta) / (4 / 3 - 0.1 * a * np.cos(theta) ** 2)


# -- Example 2.1 ---------------------------------------------------------------------------------
def test_ex21_saturation_cuts_chattering_tenfold(ex21) -> None:
    """Total variation of u per second: sign 5.6e3 /s, sat 4.5 /s measured (1230x)."""
    c_sign = chattering(ex21["sign"].time, ex21["sign"]["u"])
    c_sat = chattering(ex21["sat"].time, ex21["sat"]["u"])
    assert c_sign > 1000.0  # sign really chatters: about 2 K per sample while sliding
    assert c_sign >= 10.0 * c_sat, (c_sign, c_sat)


def test_ex21_error_stays_within_the_boundary_layer_bound(ex21) -> None:
    """Once |s| <= phi for good (at t1), e' = -lambda e + s gives
    |e(t)| <= |e(t1)| exp(-lambda (t - t1)) + (phi / lambda)(1 - exp(-lambda (t - t1))), and
    |e| ends below phi / lambda = 0.1 rad (5.6e-3 measured). Inside the layer
    s' = d - K b s / phi, so |s| settles below phi max|d| / (K min b) (7.9e-3)."""
    tr = ex21["sat"]
    t, s, e = tr.time, tr["s"], tr["e"]
    phi, lam, k = CARTPOLE.PHI, CARTPOLE.LAM, CARTPOLE.K
    t1 = reaching_time(t, s, phi)
    assert t1 is not None and t1 < 0.5
    after = t >= t1
    decay = np.exp(-lam * (t[after] - t1))
    e1 = abs(e[after][0])
    bound = e1 * decay + phi / lam * (1 - decay)
    assert np.all(np.abs(e[after]) <= bound + 1e-6)
    assert np.max(np.abs(e[t >= t1 + 5 / lam])) <= phi / lam
    settled = t >= 2.0
    layer = phi * CARTPOLE.D_21 / (k * np.min(_input_gain(tr["theta"][settled])))
    assert np.max(np.abs(s[settled])) <= 1.02 * layer, (np.max(np.abs(s[settled])), layer)
    assert np.max(np.abs(s[settled])) >= 0.5 * layer  # and the layer is used: s is not 0


# -- Example 2.2 ---------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def ex22(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Trajectory]:
    return _cosimulate(FLEX, tuple(FLEX.RUNS), tmp_path_factory.mktemp("ex22"))


def test_ex22_reaching_time_is_s0_over_kk_and_halves(ex22) -> None:
    """t_r = |s(0)| / KK: 39.02 s vs 39.07 (KK = 2.5) and 19.52 vs 19.54 (KK = 5) measured,
    within 5 % (asserted also within 1 %); the ratio is 2 within 5 %; s(t) = s(0) + KK t on
    the way (s' = -KK sign(s))."""
    times = {}
    for name, kk in FLEX.RUNS.items():
        tr = ex22[name]
        t, s = tr.time, tr["s"]
        s0 = s[0]
        assert s0 == pytest.approx(FLEX.AMP * (FLEX.OMEGA ** 3 - 38 * FLEX.OMEGA), rel=1e-12)
        t_r = reaching_time(t, s, FLEX.BOUNDARY)
        assert t_r is not None
        assert t_r == pytest.approx(abs(s0) / kk, rel=0.05)
        assert t_r == pytest.approx(abs(s0) / kk, rel=0.01)
        ramp = t < 0.95 * t_r
        assert np.max(np.abs(s[ramp] - (s0 + kk * t[ramp]))) <= 0.01 * abs(s0)
        times[name] = t_r
        assert np.max(np.abs(tr["e"][t >= t_r + 3.0])) <= 1e-3  # then e -> 0 on the surface
    assert times["KK"] / times["KK_doubled"] == pytest.approx(2.0, rel=0.05)


def test_ex22_and_ex24_claims_hold_in_fixed_point() -> None:
    """The same claims with the q16.16 controller (SIL against the plant FMU): reaching times
    within 1 % of |s(0)| / KK (39.016 s and 19.516 s, as in float64), and the identified
    Duffing loop within 1e-3 after 10 s with its estimates inside [-1, 1]."""
    for name, kk in FLEX.RUNS.items():
        run = FLEX.EXPERIMENT.run(name)
        tr, _ = sil(run, run.controller.lower(), "q16.16", log=lambda *_: None)
        t_r = reaching_time(tr.time, tr["s"], FLEX.BOUNDARY)
        assert t_r == pytest.approx(abs(tr["s"][0]) / kk, rel=0.01), name
    run = DUFFING.EXPERIMENT.run("identified")
    tr, _ = sil(run, run.controller.lower(), "q16.16", log=lambda *_: None)
    assert np.max(np.abs(tr["e"][tr.time >= 10.0])) <= 1e-3
    assert max(np.max(np.abs(tr[f"a{j}"])) for j in range(3)) <= 1.0


# -- Example 2.3 ---------------------------------------------------------------------------------
@pytest.mark.slow
def test_ex23_adaptive_gain_follows_the_disturbance_step(ex23) -> None:
    """Sliding needs K b(x) >= |d|: K must rise about 9x when d goes from 0.1 sin t to 0.9 sin t
    at 80 s. Mean K over [60, 80] -> [90, 100] measured: plain 0.37 -> 1.95 (5.3x), sigma
    0.144 -> 1.31 (9.1x: it tracks the needed level), epsilon 0.35 -> 1.44 (4.1x, K <= 1/eps).
    Before the step K is below what 0.9 sin t needs; after it sliding is recovered."""
    needed_after = CARTPOLE.D_AFTER / np.max(_input_gain(np.array([0.0])))  # 1.23
    ratios = {}
    for name, (lo_ratio, hi_ratio, s_max) in {"adaptive": (3.5, 12.0, 0.01),
                                              "adaptive_sigma": (6.0, 12.0, 0.1),
                                              "adaptive_eps": (3.5, 12.0, 0.01)}.items():
        tr = ex23[name]
        k = tr["K_out"]
        assert np.all(np.isfinite(k)) and np.all((k >= 0.0) & (k <= 20.0))
        before = _window(tr, "K_out", 60.0, 80.0 - 1e-9)
        after = _window(tr, "K_out", 90.0, 100.0)
        ratios[name] = after.mean() / before.mean()
        assert lo_ratio <= ratios[name] <= hi_ratio, (name, ratios[name])
        assert before.max() < needed_after, name
        assert np.max(np.abs(_window(tr, "s", 40.0, 80.0 - 1e-9))) <= s_max, name
        assert np.max(np.abs(_window(tr, "s", 90.0, 100.0))) <= s_max, name
        if name != "adaptive_sigma":
            assert np.all(np.diff(k) >= 0.0)  # gamma |s| (1 - eps K) >= 0 below 1/eps
            assert after.min() >= needed_after
    assert np.max(ex23["adaptive_eps"]["K_out"]) < 1.0 / CARTPOLE.EPS


# -- Example 2.4 ---------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def ex24(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Trajectory]:
    return _cosimulate(DUFFING, tuple(DUFFING.RUNS), tmp_path_factory.mktemp("ex24"))


def test_ex24_identified_duffing_tracks_with_bounded_estimates(ex24) -> None:
    """max |e| after 10 s: 5.5e-4 identified, 0.12 with the estimates frozen (asserted 1e-3
    and >= 20x). The estimates stay finite, well inside their box [-5, 5] (within [-1, 1]),
    and settle: they move by less than 0.02 over the last half (they do not converge to the
    true (-1, 1, 0.25), as the book's Fig. 2.8 shows of its own)."""
    ident, frozen = ex24["identified"], ex24["fixed_estimates"]
    late = ident.time >= 10.0
    err = np.max(np.abs(ident["e"][late]))
    err_frozen = np.max(np.abs(frozen["e"][late]))
    assert err <= 1e-3
    assert err_frozen >= 20.0 * err, (err, err_frozen)
    assert reaching_time(ident.time, ident["s"], 0.01) is not None
    half = ident.time >= DUFFING.STOP / 2
    for j in range(3):
        a = ident[f"a{j}"]
        assert np.all(np.isfinite(a)) and np.max(np.abs(a)) <= 1.0
        assert np.ptp(a[half]) <= 0.02, j
        assert a[0] == DUFFING.A_HAT0[j] and np.all(frozen[f"a{j}"] == DUFFING.A_HAT0[j])
    assert np.ptp(ident["a2"]) > 0.1  # they did adapt
