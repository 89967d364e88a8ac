"""The float32 soft math of c_runtime/smfc_math.h over the whole float range: ULP bounds
against float64 math (the errors of smfc_math.h's header, measured), and the special values
of C99 Annex F (0, -0, negative, +-inf, NaN, subnormal, the overflow and underflow edges).

Error unit: the spacing of the float32 nearest to the float64 value, 2^-149 at 0 (so a
subnormal result is held to the subnormal spacing). Measured on x86-64 (gcc 12): exp 1.16,
sin/cos 1.62 for |x| <= 200 and 1.97 above, tanh 1.89, log 1.88, log2 2.89, atan2 2.68 ulp; sqrt and floor
exact; pow 1.7e-6 of 2^-17 relative."""

from __future__ import annotations

import hashlib
import math
from collections.abc import Callable, Iterable

import mpmath
import numpy as np
import pytest

from smfc_fmi.build.cffi_build import build_runtime_module, prototypes

pytestmark = pytest.mark.c

FUNCTIONS = ("exp", "sin", "cos", "tanh", "sqrt", "log", "log2", "atan2", "floor", "pow")
INF, NAN = math.inf, math.nan
TINY = 2.0**-149  # the smallest subnormal
FMAX = float(np.finfo(np.float32).max)
RNG = np.random.default_rng(16)


@pytest.fixture(scope="module")
def m(tmp_path_factory: pytest.TempPathFactory):
    cdef = prototypes("smfc_math.h", [f"smfc_{n}_f32" for n in FUNCTIONS])
    return build_runtime_module("f32math", "float32", ("smfc_math.h",), cdef, ["smfc_math.h"],
                                build_root=tmp_path_factory.mktemp("f32math")).lib


def f32(x: float) -> float:
    return float(np.float32(x))


def bits(u: int) -> float:
    return float(np.array([u], dtype=np.uint32).view(np.float32)[0])


def ulps(got: float, want: float) -> float:
    """|got - want| in spacings of the float32 nearest to ``want``."""
    w = np.float32(abs(want)) if abs(want) <= FMAX else np.float32(FMAX)
    return abs(got - want) / (float(np.spacing(w)) if w != 0 else TINY)


def worst(fn: Callable[..., float], ref: Callable[..., float], args: Iterable) -> tuple[float, object]:
    """The largest error of ``fn`` against ``ref`` over ``args`` (tuples), and where."""
    out: tuple[float, object] = (0.0, None)
    for a in args:
        e = ulps(fn(*a), ref(*a))
        if e > out[0]:
            out = (e, a)
    return out


def sample(lo: float, hi: float, n: int) -> list[tuple[float]]:
    return [(float(x),) for x in RNG.uniform(lo, hi, n).astype(np.float32)]


def log_sample(lo: float, hi: float, n: int, signs: bool = True) -> list[tuple[float]]:
    a = np.exp(RNG.uniform(math.log(lo), math.log(hi), n)).astype(np.float32)
    return [(float(x),) for x in (np.concatenate([a, -a]) if signs else a)]


def finite_bits(n: int) -> list[float]:
    """Uniform over the bit patterns of the positive finite floats (subnormals included)."""
    return [float(x) for x in RNG.integers(1, 0x7F800000, n, dtype=np.uint32).view(np.float32)]


def same(got: float, want: float) -> bool:
    """Equal as IEEE values including the sign of a zero; NaN equals NaN."""
    if math.isnan(want):
        return math.isnan(got)
    return got == want and math.copysign(1.0, got) == math.copysign(1.0, want)


def test_exp_ulp_over_the_full_range_and_its_edges(m) -> None:
    args = (sample(-103.97, 88.72, 30000) + log_sample(1e-30, 1.0, 5000)
            + sample(-103.97, -87.3, 5000))  # subnormal results
    e, at = worst(m.smfc_exp_f32, math.exp, args)
    assert e <= 1.5, (e, at)
    top = bits(0x42B17217)  # 88.7228317, the largest x with e^x below FLT_MAX
    assert m.smfc_exp_f32(top) < INF and ulps(m.smfc_exp_f32(top), math.exp(top)) <= 1.5
    assert m.smfc_exp_f32(bits(0x42B17218)) == INF  # e^x rounds to inf (the k = 128 path)
    assert m.smfc_exp_f32(bits(0x42B17219)) == INF  # the early return
    low = bits(0xC2CFF1B5)  # -103.972084: the last x before the early return, e^x ~ 2^-150
    assert ulps(m.smfc_exp_f32(low), math.exp(low)) <= 1.0
    assert m.smfc_exp_f32(bits(0xC2CFF1B6)) == 0.0
    for x, y in ((0.0, 1.0), (-0.0, 1.0), (TINY, 1.0), (-TINY, 1.0), (INF, INF), (-INF, 0.0),
                 (FMAX, INF), (-FMAX, 0.0), (1.0, f32(math.e))):
        assert same(m.smfc_exp_f32(x), y), (x, m.smfc_exp_f32(x))
    assert math.isnan(m.smfc_exp_f32(NAN)) and math.isnan(m.smfc_exp_f32(-NAN))


@pytest.mark.parametrize("name", ["sin", "cos"])
def test_sin_cos_ulp_and_reduction(m, name: str) -> None:
    fn, ref = getattr(m, f"smfc_{name}_f32"), getattr(math, name)
    e, at = worst(fn, ref, sample(-200.0, 200.0, 30000) + log_sample(TINY, 1.0, 4000))
    assert e <= 2.5, (e, at)
    # above 200 the exact (Payne-Hanek) reduction: every exponent up to FLT_MAX, both signs,
    # and the floats nearest k pi/2 (r tiny, where an inexact reduction loses every bit),
    # against mpmath at 300 bits
    mpmath.mp.prec = 300
    rng = np.random.default_rng(17)
    big = [float(v) for v in rng.integers(0x43480000, 0x7F800000, 3000,
                                          dtype=np.uint32).view(np.float32)]
    big += [-x for x in big[:1000]] + [FMAX, -FMAX, f32(200.0001), f32(1e9), f32(1e12)]
    for _ in range(600):
        k = int(mpmath.floor(mpmath.mpf(float(rng.random())) * 2 ** int(rng.integers(8, 127))))
        big.append(f32(float(mpmath.mpf(k) * mpmath.pi / 2)))
    mref = getattr(mpmath, name)
    e, at = worst(fn, lambda x: float(mref(mpmath.mpf(x))), [(x,) for x in big])
    assert e <= 2.5, (e, at)
    # every quadrant, both signs: x = k pi/2 + r with the sign and the swap of sin/cos
    for k in range(-9, 10):
        for r in (-0.7, -0.2, 0.1, 0.6):
            x = f32(k * math.pi / 2 + r)
            assert ulps(fn(x), ref(x)) <= 2.5, (k, r)
    for x in (INF, -INF, NAN):
        assert math.isnan(fn(x)), x
    assert fn(0.0) == ref(0.0) and fn(-0.0) == ref(-0.0) and fn(TINY) == ref(TINY)


def test_tanh_ulp_odd_and_saturated(m) -> None:
    args = sample(-12.0, 12.0, 20000) + log_sample(TINY, 0.25, 4000) + sample(0.2, 0.3, 4000)
    e, at = worst(m.smfc_tanh_f32, math.tanh, args)
    assert e <= 3.0, (e, at)
    for (x,) in args[:2000]:
        assert m.smfc_tanh_f32(-x) == -m.smfc_tanh_f32(x), x
    for x, y in ((9.0, 1.0), (-9.0, -1.0), (8.9, f32(math.tanh(8.9))), (FMAX, 1.0),
                 (INF, 1.0), (-INF, -1.0), (TINY, TINY), (-TINY, -TINY), (0.0, 0.0)):
        assert ulps(m.smfc_tanh_f32(x), y) <= 1.0, (x, m.smfc_tanh_f32(x))
    assert math.isnan(m.smfc_tanh_f32(NAN))


def test_sqrt_correctly_rounded_and_specials(m) -> None:
    for x in finite_bits(20000):
        assert m.smfc_sqrt_f32(x) == float(np.sqrt(np.float32(x))), x
    for x, y in ((0.0, 0.0), (-0.0, -0.0), (INF, INF), (TINY, f32(math.sqrt(TINY))),
                 (4.0, 2.0), (FMAX, f32(math.sqrt(FMAX)))):
        assert same(m.smfc_sqrt_f32(x), y), x
    for x in (-TINY, -1.0, -INF, NAN):
        assert math.isnan(m.smfc_sqrt_f32(x)), x


@pytest.mark.parametrize("name,bound", [("log", 2.0), ("log2", 3.0)])
def test_log_ulp_over_every_exponent(m, name: str, bound: float) -> None:
    fn, ref = getattr(m, f"smfc_{name}_f32"), getattr(math, name)
    args = [(x,) for x in finite_bits(20000)] + sample(0.5, 2.0, 10000)
    args += [(f32(math.sqrt(2.0)),), (float(np.nextafter(np.float32(math.sqrt(2.0)), 2)),)]
    e, at = worst(fn, ref, args)
    assert e <= bound, (e, at)
    assert fn(1.0) == 0.0 and fn(TINY) == f32(ref(TINY)) and fn(FMAX) == f32(ref(FMAX))


def test_log_specials(m) -> None:
    assert m.smfc_log_f32(0.0) == -INF and m.smfc_log_f32(-0.0) == -INF
    assert m.smfc_log_f32(INF) == INF
    for x in (-TINY, -1.0, -FMAX, -INF, NAN):
        assert math.isnan(m.smfc_log_f32(x)), x
    assert m.smfc_log_f32(f32(math.e)) == pytest.approx(1.0, abs=1.2e-7)


def test_atan2_ulp_over_every_octant(m) -> None:
    def both(n: int) -> list[float]:
        a = finite_bits(n)
        return [x if i % 2 else -x for i, x in enumerate(a)]
    ys, xs = both(20000), both(20000)
    args = list(zip(ys, xs))
    grid = np.concatenate([RNG.uniform(-5.0, 5.0, (20000, 2)), RNG.uniform(-1, 1, (5000, 2)) * 1e-3])
    args += [(float(np.float32(y)), float(np.float32(x))) for y, x in grid]
    # each side of the octant split t = tan(pi/8) and of the swap t = 1
    for t in (0.41, 0.4142, 0.4143, 0.42, 0.99, 1.0, 1.01, 2.41, 2.42):
        args += [(f32(t), 1.0), (1.0, f32(t)), (-f32(t), -1.0), (-1.0, f32(t))]
    e, at = worst(m.smfc_atan2_f32, math.atan2, args)
    assert e <= 3.0, (e, at)


def test_atan2_signed_zeros_and_infinities(m) -> None:
    pi, h, q = f32(math.pi), f32(math.pi / 2), f32(math.pi / 4)
    cases = [((0.0, 0.0), 0.0), ((-0.0, 0.0), -0.0), ((0.0, -0.0), pi), ((-0.0, -0.0), -pi),
             ((0.0, -3.0), pi), ((-0.0, -3.0), -pi), ((0.0, 3.0), 0.0), ((-0.0, 3.0), -0.0),
             ((2.0, 0.0), h), ((2.0, -0.0), h), ((-2.0, 0.0), -h), ((INF, INF), q),
             ((-INF, INF), -q), ((INF, -INF), f32(3 * math.pi / 4)),
             ((-INF, -INF), -f32(3 * math.pi / 4)), ((INF, 5.0), h), ((-INF, -5.0), -h),
             ((5.0, INF), 0.0), ((-5.0, INF), -0.0), ((5.0, -INF), pi), ((-5.0, -INF), -pi),
             ((1.0, 1.0), q), ((TINY, FMAX), 0.0), ((FMAX, TINY), h)]
    for (y, x), want in cases:
        got = m.smfc_atan2_f32(y, x)
        assert ulps(got, want) <= 1.0 and math.copysign(1, got) == math.copysign(1, want), (y, x, got)
    for y, x in ((NAN, 1.0), (1.0, NAN), (NAN, NAN), (INF, NAN), (0.0, NAN), (-0.0, NAN),
                 (NAN, 0.0), (NAN, -INF)):
        assert math.isnan(m.smfc_atan2_f32(y, x)), (y, x)


def test_floor_exact(m) -> None:
    xs = finite_bits(20000)
    xs += [-x for x in xs] + [0.5, -0.5, 1.0, -1.0, 2.5, -2.5, 8388607.5, -8388607.5,
                              8388608.0, -8388608.0, f32(1e30), f32(-1e30), TINY, -TINY, FMAX, -FMAX]
    for x in xs:
        assert m.smfc_floor_f32(x) == math.floor(x), x
    assert m.smfc_floor_f32(INF) == INF and m.smfc_floor_f32(-INF) == -INF
    assert math.isnan(m.smfc_floor_f32(NAN))


def test_pow_relative_bound_and_specials(m) -> None:
    xs = [float(v) for v in np.exp(RNG.uniform(-80.0, 80.0, 6000)).astype(np.float32)]
    ys = [float(v) for v in RNG.uniform(-3.0, 3.0, 6000).astype(np.float32)]
    xs += [float(v) for v in RNG.uniform(0.0, 5.0, 4000).astype(np.float32)]
    ys += [float(v) for v in RNG.uniform(0.1, 8.0, 4000).astype(np.float32)]
    sub = [(f32(x * 1e-38), y) for x, y in zip(xs[6000:6500], ys[6000:6500])]  # subnormal bases
    xs += [x for x, _ in sub]
    ys += [y for _, y in sub]
    for x, y in zip(xs, ys):
        want = x**y
        if 1e-30 < want < 1e38:
            assert abs(m.smfc_pow_f32(x, y) - want) <= 2.0**-17 * want, (x, y)
    for (x, y), want in {(2.0, 10.0): 1024.0, (2.0, 127.0): 2.0**127, (2.0, -149.0): TINY,
                         (2.0, 128.0): INF, (2.0, -151.0): 0.0, (4.0, 0.5): 2.0,
                         (0.0, 2.0): 0.0, (0.0, -2.0): INF, (INF, 2.0): INF, (INF, -2.0): 0.0,
                         (7.0, 0.0): 1.0, (-7.0, 0.0): 1.0, (NAN, 0.0): 1.0, (0.0, 0.0): 1.0,
                         (1.0, 3.0): 1.0}.items():
        assert m.smfc_pow_f32(x, y) == want, (x, y, m.smfc_pow_f32(x, y))
    for x, y in ((-2.0, 2.0), (-TINY, 0.5), (NAN, 1.0), (NAN, -1.0), (NAN, -2.5), (2.0, NAN),
                 (0.0, NAN), (-INF, 2.0)):
        assert math.isnan(m.smfc_pow_f32(x, y)), (x, y)


#: sha256 (first 16 hex digits) of the output bits of each function on DIGEST_INPUTS: the bits
#: are the same on every compiler and target (test_runtime_api), so any change of a value
#: shows here. A deliberate change of the math re-records them (the failure prints the new one).
DIGESTS = {
    "exp": "0355cca409d28887", "sin": "5f309ffa4418f69d", "cos": "df86ca108fcc51ac",
    "tanh": "1369d140667df7bd", "sqrt": "abf6d71343d33fde", "log": "3ed9f6d44408cfa7",
    "log2": "97018c21851580a1", "atan2": "4f0ee5e392eabacf", "floor": "a2b8b053f44f6f7c",
    "pow": "173d495d6f78718d",
}


def _digest_inputs(name: str) -> list[tuple[float, ...]]:
    """Deterministic arguments: random bit patterns of both signs (every exponent), the
    function's main range, and the specials."""
    rng = np.random.default_rng(int.from_bytes(name.encode(), "little") % 2**32)
    pos = rng.integers(0, 0x7F800001, 3000, dtype=np.uint32)
    pats = np.concatenate([pos, pos[:1500] | np.uint32(0x80000000)]).view(np.float32)
    main = rng.uniform(-100.0, 100.0, 3000).astype(np.float32)
    xs = [float(v) for v in np.concatenate([pats, main])] + [0.0, -0.0, NAN, INF, -INF, TINY]
    if name in ("atan2", "pow"):
        ys = [float(v) for v in np.abs(rng.uniform(-8.0, 8.0, len(xs))).astype(np.float32)]
        return list(zip(xs, ys)) if name == "atan2" else [(abs(x), y - 4.0) for x, y in zip(xs, ys)]
    return [(x,) for x in xs]


@pytest.mark.parametrize("name", FUNCTIONS)
def test_output_bits_are_recorded(m, name: str) -> None:
    fn = getattr(m, f"smfc_{name}_f32")
    out = np.array([fn(*a) for a in _digest_inputs(name)], dtype=np.float32)
    out[np.isnan(out)] = np.float32(NAN)  # one NaN: the payload is not specified
    got = hashlib.sha256(out.tobytes()).hexdigest()[:16]
    assert got == DIGESTS.get(name), f"{name}: {got}"
