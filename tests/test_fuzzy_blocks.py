"""The Chapter 4 fuzzy blocks (smfc_fmi/describe/fuzzy_blocks.py) on numbers: the two fuzzy
replacements of sign, the fuzzy boundary-layer law, the direct incremental fuzzy SMC and the
Table 4.4 system, each evaluated by the float64 reference (and, in a controller, stepped)."""

from __future__ import annotations

import numpy as np
import pytest

import smfc_fmi as sf
from smfc_fmi.describe import Controller, sat
from smfc_fmi.describe import fuzzy_blocks as fb
from smfc_fmi.errors import DescriptionError
from smfc_fmi.reference import ReferenceController

GRID = np.linspace(-1.0, 1.0, 61)
E, DE = np.meshgrid(GRID, GRID)


def test_two_mf_fuzzy_sign_is_the_saturation() -> None:
    """(4.1)-(4.3): sz(s) = (mu_P - mu_N)/(mu_P + mu_N) = sat(s) exactly, also beyond [-1, 1]
    (0 difference on 81 points of [-2, 2]); with phi it is sat(s / phi)."""
    s = np.linspace(-2.0, 2.0, 81)
    assert np.array_equal(fb.fuzzy_sign_system().evaluate(s), np.clip(s, -1.0, 1.0))
    c = Controller("fsign", 1e-3)
    x = c.input("x")
    c.output("y", c.signal("sz", fb.fuzzy_sign(x, 0.25)))
    c.output("z", sat(x / 0.25))
    ref = ReferenceController(c.lower())
    for v in (-0.3, -0.1, 0.0, 0.05, 0.2, 1.0):
        (y, z), _ = ref.step([v])
        assert y == pytest.approx(z, abs=1e-15)


def test_table_4_1_is_a_smooth_sign_of_e_plus_de() -> None:
    """Table 4.1 (columns read de = PB..NB): the output is odd, sign(e + de) wherever
    |e + de| > 1/3 (one MF spacing), -1..1, and 0 only around the origin's diagonal."""
    fs = fb.fuzzy_sign_ed_system()
    y = fs.evaluate(E, DE)
    far = np.abs(E + DE) > 1 / 3 + 1e-9
    assert np.array_equal(np.sign(y[far]), np.sign((E + DE)[far]))
    assert np.abs(y + fs.evaluate(-E, -DE)).max() < 1e-14
    assert y.min() == -1.0 and y.max() == 1.0
    # as printed (de = NB..PB) the switching line would be e = de: the reading matters
    assert fs.evaluate(0.5, -0.5) == pytest.approx(-fs.evaluate(-0.5, 0.5))
    assert fs.evaluate(1.0, 1.0) == 1.0 and fs.evaluate(-1.0, -1.0) == -1.0


def test_table_4_3_decreases_u_when_s_and_ds_are_positive() -> None:
    """Rule (4.20) through Table 4.3: du = -sign(s + ds) wherever |s + ds| > 1/2, odd,
    0 at the origin, and the printed corner cells: (s NB, ds PB) = ZO, (s PB, ds NB) = ZO,
    (s ZO, ds PB) = NB."""
    fs = fb.incremental_system()
    y = fs.evaluate(E, DE)
    far = np.abs(E + DE) > 0.5 + 1e-9
    assert np.array_equal(np.sign(y[far]), -np.sign((E + DE)[far]))
    assert np.abs(y + fs.evaluate(-E, -DE)).max() < 1e-15
    assert [fs.evaluate(-1.0, 1.0), fs.evaluate(1.0, -1.0), fs.evaluate(0.0, 1.0)] == [0.0, 0.0, -1.0]


def test_table_4_2_widens_on_chattering_near_the_surface() -> None:
    """Table 4.2 (read from the text): small |s| and big chattering -> PB (+1), big |s| ->
    NB / NS (-1, -0.25), both small -> keep (0); bilinear in between."""
    fs = fb.boundary_layer_system()
    assert [fs.evaluate(0.0, 1.0), fs.evaluate(1.0, 0.0), fs.evaluate(1.0, 1.0),
            fs.evaluate(0.0, 0.0)] == [1.0, -1.0, -0.25, 0.0]
    assert fs.evaluate(0.5, 0.5) == pytest.approx((1.0 - 1.0 - 0.25 + 0.0) / 4)


def _boundary_layer(c: Controller, s, hi: float, s_scale: float, chatter_scale: float,
                    u: str = "u", width: str = "phi") -> None:
    """u = -2 sat(s / phi), phi(0) = 0.1 in [0.02, hi] adapted at rate 0.01; outputs u, phi."""
    phi = c.state("phi", 0.1, (0.02, hi))
    uu = c.signal(u, -2.0 * sat(s / phi))
    fb.fuzzy_boundary_layer(c, phi, s, uu, s_scale=s_scale, chatter_scale=chatter_scale,
                            rate=0.01, u_bounds=(-10.0, 10.0))
    c.output(u, uu)
    c.output(width, phi)


def _boundary_controller() -> Controller:
    c = Controller("bl", 0.01)
    _boundary_layer(c, c.input("s"), 0.5, 1.0, 100.0)
    return c


def test_boundary_layer_law_steps_as_4_15() -> None:
    """phi_{k+1} = clip(phi_k + 0.01 F(|s_k|, |u_k - u_{k-1}| / (100 T)), [0.02, 0.5]) with
    u_{-1} = 0: a chattering s (+-0.01 at T = 0.01) widens phi step by step, a large s
    narrows it to its lower bound; every step checked against the law computed by hand."""
    ref = ReferenceController(_boundary_controller().lower())
    f = fb.boundary_layer_system()
    phi, u_prev = 0.1, 0.0
    for k in range(40):
        s = 0.01 * (-1) ** k if k < 20 else 0.9
        (u, phi_out), flags = ref.step([s])
        assert flags == 0 and phi_out == phi
        assert u == pytest.approx(-2.0 * max(-1.0, min(1.0, s / phi)), abs=1e-15)
        g = min(1.0, abs(u - u_prev) / 0.01 / 100.0)
        phi = min(0.5, max(0.02, phi + 0.01 * f.evaluate(min(1.0, abs(s)), g)))
        u_prev = u
        if k == 19:
            assert phi > 0.15  # widened while it chattered (less as u smooths)
    assert phi == 0.02


def test_incremental_smc_accumulates_table_4_3() -> None:
    """u_{k+1} = clip(u_k + du_max F(s / s_scale, ds / ds_scale), bounds) (4.21): u_0 = the
    initial value, the output is u_k (before the step's increment), and it stops at its bound."""
    c = Controller("inc", 1e-3)
    s, ds = c.input("s"), c.input("ds")
    u = fb.incremental_fuzzy_smc(c, "u", s, ds, du_max=0.5, bounds=(-1.2, 1.2), initial=0.3,
                                 s_scale=2.0, ds_scale=4.0)
    c.output("u", u)
    ref = ReferenceController(c.lower())
    f = fb.incremental_system()
    want = 0.3
    for s_k, ds_k in [(1.0, 0.0), (2.0, 4.0), (-0.4, 8.0), (-2.0, -4.0), (-2.0, -4.0),
                      (-9.0, 0.0), (-9.0, -9.0), (-9.0, -9.0), (-9.0, -9.0)]:
        (got,), _ = ref.step([s_k, ds_k])
        assert got == pytest.approx(want, abs=1e-15)
        du = 0.5 * f.evaluate(max(-1, min(1, s_k / 2.0)), max(-1, min(1, ds_k / 4.0)))
        want = max(-1.2, min(1.2, want + du))
    assert want == 1.2


def test_incremental_smc_scales_default_to_one() -> None:
    """Without s_scale / ds_scale the inputs reach F unscaled: the same plan as 1.0 given."""
    plans = []
    for kw in ({}, {"s_scale": 1.0, "ds_scale": 1.0}):
        c = Controller("inc", 1e-3)
        s, ds = c.input("s"), c.input("ds")
        c.output("u", fb.incremental_fuzzy_smc(c, "u", s, ds, du_max=0.5, bounds=(-1.0, 1.0),
                                               **kw))
        plans.append(c.lower().digest)
    assert plans[0] == plans[1]


def test_table_4_4_system_and_backward_difference() -> None:
    """The Table 4.4 IT2 system is the example's (sorting-free, 25 rules) and its output has
    the sign the table prints (row s = PB negative, row s = NB positive); Delta s per sample."""
    fs = fb.table_4_4_system()
    assert fs.reducer == "sortfree" and len(fs.rules) == 25
    assert fs.evaluate(1.0, 0.0) < -0.4 and fs.evaluate(-1.0, 0.0) > 0.2
    c = Controller("d", 0.5)
    x = c.input("x")
    c.output("dx", fb.backward_difference(c, "dx", x, (-10.0, 10.0), per_second=False))
    c.output("rate", fb.backward_difference(c, "rate", x, (-10.0, 10.0)))
    ref = ReferenceController(c.lower())
    assert [ref.step([v])[0] for v in (1.0, 4.0, 2.0)] == [(1.0, 2.0), (3.0, 6.0), (-2.0, -4.0)]


@pytest.mark.parametrize("call, field", [
    (lambda: fb.fuzzy_sign(1.0, -0.1), "fuzzy_sign.phi"),
    (lambda: fb.fuzzy_sign_ed(1.0, 1.0, e_scale=0.0), "fuzzy_sign_ed.e_scale"),
    (lambda: fb.partition(["A"]), "partition.labels"),
    (lambda: fb.incremental_system(values=(1.0, 2.0)), "incremental_system.values"),
    (lambda: fb.fuzzy_boundary_layer(Controller("x", 1.0), sf.describe.expr.Ref("in", "s"), 0.0,
                                     0.0, s_scale=1.0, chatter_scale=1.0, rate=1.0,
                                     u_bounds=(-1.0, 1.0)), "fuzzy_boundary_layer.phi"),
])
def test_bad_arguments_name_the_field(call, field: str) -> None:
    with pytest.raises(DescriptionError) as exc:
        call()
    assert exc.value.field == field


def _all_blocks() -> Controller:
    """Every block in one controller on inputs s, de."""
    c = Controller("blocks", 1e-3)
    s, de = c.input("s", range=(-4.0, 4.0)), c.input("de", range=(-4.0, 4.0))
    c.output("sz", c.signal("sz", fb.fuzzy_sign(s, 0.5)))
    c.output("sz_ed", c.signal("sz_ed", fb.fuzzy_sign_ed(s, de, 2.0, 2.0)))
    _boundary_layer(c, s, 1.0, 2.0, 500.0, u="u_bl", width="width")
    ds = fb.backward_difference(c, "ds", s, (-4.0, 4.0), per_second=False)
    c.output("u_inc", fb.incremental_fuzzy_smc(c, "u_inc", s, ds, du_max=0.05, bounds=(-5.0, 5.0),
                                               s_scale=2.0, ds_scale=0.5))
    c.output("fz", c.signal("fz", fb.table_4_4_system()(sf.clip(s / 2.0, -1.0, 1.0),
                                                        sf.clip(ds / 0.5, -1.0, 1.0))))
    return c


@pytest.mark.c
def test_blocks_in_c_agree_with_the_reference() -> None:
    """SIL of every block (4000 steps of a slow sine with noise bursts, one batch call per
    numeric): float64 C equals the reference bit for bit, float32 within 1e-5 (measured
    2.9e-6, the incremental u accumulating), q16.16 within 1e-6 (measured 3.8e-7); no flags."""
    plan = _all_blocks().lower()
    rng = np.random.default_rng(7)
    k = np.arange(4000)
    x = np.stack([2.5 * np.sin(k * 0.004) + 0.3 * rng.standard_normal(4000) * (k % 500 < 100),
                  2.0 * np.cos(k * 0.003) + 0.1 * rng.standard_normal(4000)], axis=1)
    for numeric, bound in (("float64", 0.0), ("float32", 1e-5), ("q16.16", 1e-6)):
        b = sf.sil.batch(plan, x, numeric=numeric, compare=True)
        assert np.abs(b.outputs - b.reference).max() <= bound, numeric
        assert not b.flags.any() and not b.reference_flags.any()
    width = b.reference[:, plan.names("outputs").index("width")]
    assert width.min() == 0.02 and width.max() > 0.1  # the law moved both ways
