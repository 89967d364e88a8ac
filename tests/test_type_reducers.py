"""Interval type-2 type reducers (smfc_fmi.fuzzy, c_runtime/smfc_tr.c) against an exact oracle.

The oracle lives here, not in the library: y_l / y_r in rational arithmetic (fractions.Fraction)
by brute force over the 2^N endpoint choices (N <= 14, Gray-code order, one update per choice)
and by an exact scan of every switch point of the sorted consequents (exact for any N because
the optimum uses endpoint firings with one switch point, eq. 3.24-3.25). Errors are measured
relative to the consequent scale max_i max(|c_lo_i|, |c_hi_i|): a relative error of y itself is
meaningless where y crosses 0.
"""

from __future__ import annotations

import itertools
import math
import random
import subprocess
import warnings
from fractions import Fraction

import numpy as np
import pytest
from conftest import require_tool
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from smfc_fmi.fuzzy import ITERATIVE, METHODS, type_reduce, wm_bounds

F = Fraction
CLOSED = ("nt", "bmm", "first_order", "wm")
TOL64 = 1e-12
TOL32 = 1e-5


# --- the exact oracle --------------------------------------------------------------------------

def _sel(xs, ws):
    num = sum((x * w for x, w in zip(xs, ws)), F(0))
    den = sum(ws, F(0))
    return num, den


def brute_force(c, fl, fh, side):
    """min (side 'l') or max ('r') of sum(f c)/sum(f) over every f_i in {f_lo_i, f_hi_i}."""
    c, fl, fh = [F(v) for v in c], [F(v) for v in fl], [F(v) for v in fh]
    n = len(c)
    up = [False] * n
    num, den = _sel(c, fl)
    best = num / den if den > 0 else None
    better = (lambda a, b: a < b) if side == "l" else (lambda a, b: a > b)
    for g in range(1, 1 << n):
        i = (g & -g).bit_length() - 1
        d = fh[i] - fl[i]
        if up[i]:
            num, den = num - c[i] * d, den - d
        else:
            num, den = num + c[i] * d, den + d
        up[i] = not up[i]
        if den > 0:
            v = num / den
            if best is None or better(v, best):
                best = v
    return best


def switch_scan(c, fl, fh, side):
    """The same optimum from the N+1 switch points of the sorted consequents."""
    c, fl, fh = [F(v) for v in c], [F(v) for v in fl], [F(v) for v in fh]
    order = sorted(range(len(c)), key=c.__getitem__)
    first, rest = (fh, fl) if side == "l" else (fl, fh)  # weights below / above the switch
    num, den = _sel([c[i] for i in order], [rest[i] for i in order])
    cands = [num / den] if den > 0 else []
    for i in order:
        num += c[i] * (first[i] - rest[i])
        den += first[i] - rest[i]
        if den > 0:
            cands.append(num / den)
    return min(cands) if side == "l" else max(cands)


def exact(cl, ch, fl, fh):
    """(y_l, y_r) exactly, or None when no rule fired."""
    if not any(v > 0 for v in fh):
        return None
    if len(cl) <= 10:
        return brute_force(cl, fl, fh, "l"), brute_force(ch, fl, fh, "r")
    return switch_scan(cl, fl, fh, "l"), switch_scan(ch, fl, fh, "r")


def scale(cl, ch):
    s = max(max(abs(v) for v in cl), max(abs(v) for v in ch))
    return s if s > 0 else 1.0


def err(y, y_exact, s):
    return float(abs(F(y) - y_exact)) / s


# --- closed forms, independently, in Fractions -------------------------------------------------

def mid(cl, ch):
    return [(F(a) + F(b)) / 2 for a, b in zip(cl, ch)]


def nt_exact(cl, ch, fl, fh):
    w = [F(a) + F(b) for a, b in zip(fl, fh)]
    num, den = _sel(mid(cl, ch), w)
    return num / den


def bmm_exact(cl, ch, fl, fh, q):
    cm = mid(cl, ch)
    nh, dh = _sel(cm, [F(v) for v in fh])
    nl, dl = _sel(cm, [F(v) for v in fl])
    return F(q) * nl / dl + (1 - F(q)) * nh / dh if dl > 0 else nh / dh


def sgn(v):
    return (v > 0) - (v < 0)


def first_order_exact(cl, ch, fl, fh, signs=None):
    """(3.83) and (3.89) literally; ``signs`` optionally overrides sgn(m_i) per end."""
    fl, fh = [F(v) for v in fl], [F(v) for v in fh]
    out = []
    for end, (c, s) in enumerate(((cl, -1), (ch, 1))):
        c = [F(v) for v in c]
        nm, dn = _sel(c, fh)
        sg = signs[end] if signs else [sgn(ci - nm / dn) for ci in c]
        num = sum(((a + b) * ci for a, b, ci in zip(fl, fh, c)), F(0)) + s * sum(
            (g * (b - a) * ci for g, a, b, ci in zip(sg, fl, fh, c)), F(0))
        den = sum((a + b for a, b in zip(fl, fh)), F(0)) + s * sum(
            (g * (b - a) for g, a, b in zip(sg, fl, fh)), F(0))
        out.append(num / den)
    return tuple(out)


def first_order_matches(y, cl, ch, fl, fh, tol):
    """y equals (3.83)/(3.89) for some choice of sgn(m_i) at the m_i within rounding of 0 (the
    formula is discontinuous there: a consequent equal to the mean may round to either side)."""
    s = scale(cl, ch)
    fh_f = [F(v) for v in fh]
    for end, c in enumerate((cl, ch)):
        c = [F(v) for v in c]
        nm, dn = _sel(c, fh_f)
        m = [ci - nm / dn for ci in c]
        near = [i for i, mi in enumerate(m) if abs(mi) <= 1e-9 * s][:6]
        found = False
        for combo in itertools.product((-1, 0, 1), repeat=len(near)):
            sg = [sgn(mi) for mi in m]
            for i, g in zip(near, combo):
                sg[i] = g
            signs = [sg, sg]
            try:
                target = first_order_exact(cl, ch, fl, fh, signs)[end]
            except ZeroDivisionError:  # the documented degenerate case: the upper-firing mean
                target = nm / dn
            if err(y[end], target, s) <= tol:
                found = True
                break
        if not found:
            return False
    return True


def wm_exact(cl, ch, fl, fh):
    """Wu-Mendel 2002 bounds (y_l lower, y_l upper, y_r lower, y_r upper), product form."""
    fl, fh = [F(v) for v in fl], [F(v) for v in fh]
    fired = [i for i in range(len(fh)) if fh[i] > 0]
    sl, sh = sum(fl, F(0)), sum(fh, F(0))
    yl_c, yr_c = [F(v) for v in cl], [F(v) for v in ch]
    if sl == 0:
        a, b = min(yl_c[i] for i in fired), max(yr_c[i] for i in fired)
        return a, a, b, b
    g = (sh - sl) / (sh * sl)
    y = yl_c
    y1, ym = min(y[i] for i in fired), max(y[i] for i in fired)
    hi_l = min(_sel(y, fl)[0] / sl, _sel(y, fh)[0] / sh)
    p = sum((a * (v - y1) for a, v in zip(fl, y)), F(0))
    q = sum((b * (ym - v) for b, v in zip(fh, y)), F(0))
    lo_l = hi_l - (g * p * q / (p + q) if p + q > 0 else 0)
    y = yr_c
    y1, ym = min(y[i] for i in fired), max(y[i] for i in fired)
    lo_r = max(_sel(y, fh)[0] / sh, _sel(y, fl)[0] / sl)
    p = sum((b * (v - y1) for b, v in zip(fh, y)), F(0))
    q = sum((a * (ym - v) for a, v in zip(fl, y)), F(0))
    hi_r = lo_r + (g * p * q / (p + q) if p + q > 0 else 0)
    return lo_l, hi_l, lo_r, hi_r


# --- cases -------------------------------------------------------------------------------------

def rand_case(rng, n, *, c_range=1.0, f_scale=1.0, zero_lo=0.0, zero_hi=0.0, crisp=False, levels=None):
    def val(lo, hi):
        return rng.choice(levels) if levels else rng.uniform(lo, hi)
    cl = [val(-c_range, c_range) for _ in range(n)]
    ch = list(cl) if crisp else [c + abs(val(0, c_range / 2)) for c in cl]
    fh = [0.0 if rng.random() < zero_hi else f_scale * abs(val(0.0, 1.0)) for _ in range(n)]
    fl = [0.0 if rng.random() < zero_lo else f * rng.choice([rng.random(), 1.0, 0.5]) for f in fh]
    return cl, ch, fl, fh


def sort_path_cases():
    """Cases for each path of the C sorts (smfc_tr.c): insertion sort (N <= 32), bucket sort,
    its merge-sort fallback (all consequents equal, a bucket scale that overflows), the y_r end from
    the y_l order (crisp, narrow intervals) and its fallback (wide intervals), ties and signed
    zeros (float64 values: the float32 runs get the same paths from the every-size test)."""
    rng = random.Random(977)
    out = []
    for n in (31, 32, 33, 40, 64, 65, 100):
        out.append((f"sort crisp {n}", *rand_case(rng, n, zero_lo=0.2, crisp=True)))
        out.append((f"sort wide intervals {n}", *rand_case(rng, n, c_range=2.0, zero_lo=0.2)))
        out.append((f"sort ties {n}", *rand_case(rng, n, levels=[-1.0, -0.0, 0.0, 0.5], zero_lo=0.3)))
    for n in (33, 70):
        fl = [rng.random() * 0.5 for _ in range(n)]
        out.append((f"sort all equal {n}", [0.25] * n, [0.25] * n, fl, [f + 0.5 for f in fl]))
        out.append((f"sort equal intervals {n}", [-0.5] * n, [0.75] * n, fl, [f + 0.5 for f in fl]))
        tiny = [rng.randint(-40, 40) * 1e-309 for _ in range(n)]  # (n-1)/(max-min) overflows
        out.append((f"sort subnormal range {n}", tiny, [c + 1e-309 * rng.randint(0, 3) for c in tiny],
                    fl, [f + 0.5 for f in fl]))
    cl = [rng.uniform(-1.0, 1.0) for _ in range(60)]
    cl[7] = 1e-300  # one outlier bucket range: everything else in one bucket
    out.append(("sort clustered 60", cl, [c + rng.uniform(0.0, 0.3) for c in cl],
                [0.1] * 60, [rng.uniform(0.1, 1.0) for _ in range(60)]))
    return out


def adversarial(numeric="float64"):
    """Named hand-made and random cases (inputs representable in ``numeric``)."""
    rng = random.Random(20240613)
    tiny = 1e-300 if numeric == "float64" else 2e-38
    cases = [
        ("N=1", [0.3], [0.7], [0.2], [0.9]),
        ("N=1 f_lo=0", [-2.0], [-1.0], [0.0], [0.5]),
        ("N=1 crisp", [1.5], [1.5], [0.25], [0.25]),
        ("ties", [0.0, 0.5, 0.5, 0.5, 1.0], [0.5, 0.5, 1.0, 1.0, 1.0], [0.1, 0.2, 0.2, 0.0, 0.1],
         [0.5, 0.2, 0.6, 0.6, 0.5]),
        ("equal consequents", [0.3] * 6, [0.3] * 6, [0.1, 0.0, 0.3, 0.2, 0.0, 0.4], [0.4] * 6),
        ("equal intervals", [-0.5] * 4, [0.25] * 4, [0.0, 0.1, 0.2, 0.3], [0.9, 0.1, 0.8, 0.3]),
        ("zero lower", [-1.0, -0.3, 0.2, 0.9], [-0.5, 0.0, 0.4, 1.0], [0.0] * 4, [0.2, 0.9, 0.4, 0.7]),
        ("negative", [-9.0, -7.5, -3.0, -8.25], [-8.0, -7.0, -1.0, -8.0], [0.3, 0.1, 0.4, 0.2],
         [0.5, 0.6, 0.4, 0.9]),
        ("one fired", [0.0, 1.0, 2.0, 3.0], [0.5, 1.5, 2.5, 3.5], [0.0] * 4, [0.0, 0.0, 0.7, 0.0]),
        ("mixed scale", [10.0, 0.0, 5.0], [10.0, 0.0, 5.0], [0.0, 0.0, 0.0], [1.0, 1e-10, 0.5]),
        ("mixed scale 2", [0.606, -0.2787, 0.1], [0.61, -0.2786, 0.2], [0.0, 0.0, 0.0],
         [0.42253345854703944, 0.009101931009735664, 1e-9]),
        ("type-1", [0.1, 0.4, -0.2], [0.1, 0.4, -0.2], [0.3, 0.6, 0.2], [0.3, 0.6, 0.2]),
        ("big consequents", [1e6, 1e6 + 1, 1e6 + 3], [1e6 + 2, 1e6 + 1.5, 1e6 + 4], [0.1, 0.5, 0.2],
         [0.7, 0.5, 0.9]),
        ("regression sortfree", [-0.9269182312315463, -0.10913848926288017],
         [-0.6061287484863734, 0.2786810868443904], [0.0, 0.0], [0.42253345854703944, 0.009101931009735664]),
    ]
    for k in range(12):
        cases.append((f"tiny {k}", *rand_case(rng, rng.randint(1, 9), f_scale=tiny, zero_lo=0.3)))
    for k in range(8):
        cases.append((f"tiny mixed {k}", *rand_case(rng, 8, zero_lo=0.5)))
        cases[-1][4][:4] = [v * tiny for v in cases[-1][4][:4]]
        cases[-1][3][:4] = [v * tiny for v in cases[-1][3][:4]]
    for k in range(10):  # firings spanning more than 1/eps: rounded estimates land on consequents
        cl, ch, fl, fh = rand_case(rng, rng.choice([3, 5, 9, 12]), zero_lo=rng.choice([0.3, 1.0]))
        for i in range(len(cl)):
            if rng.random() < 0.5:
                e = 10.0 ** -rng.randint(3, 30)
                fl[i], fh[i] = fl[i] * e, fh[i] * e
        cases.append((f"dynamic range {k}", cl, ch, fl, fh))
    for k in range(6):
        cases.append((f"ties levels {k}", *rand_case(rng, 9, levels=[0.0, 0.25, 0.5, 1.0], zero_lo=0.3)))
    for k in range(4):
        cases.append((f"100 rules many zeros {k}", *rand_case(rng, 100, zero_hi=0.8, zero_lo=0.5)))
    for k in range(4):
        cases.append((f"N=14 {k}", *rand_case(rng, 14, zero_lo=0.3, crisp=k % 2 == 0)))
    for k in range(40):
        n = rng.choice([1, 2, 3, 5, 8, 9, 25, 49])
        cases.append((f"random {k}", *rand_case(rng, n, c_range=rng.choice([1.0, 50.0]), zero_lo=0.2,
                                                crisp=k % 5 == 0)))
    cases += sort_path_cases() if numeric == "float64" else []
    shuffled = []
    for name, cl, ch, fl, fh in cases[:20]:  # the same rules in another order
        p = list(range(len(cl)))
        rng.shuffle(p)
        shuffled.append((name + " shuffled", *([v[i] for i in p] for v in (cl, ch, fl, fh))))
    out = cases + shuffled
    if numeric == "float32":
        out = [(nm, *([float(np.float32(x)) for x in v] for v in arrs)) for nm, *arrs in out]
    return out


CASES64 = adversarial("float64")
CASES32 = adversarial("float32")
EXACT64 = [exact(*c[1:]) for c in CASES64]
EXACT32 = [exact(*c[1:]) for c in CASES32]


def max_errors(reducer, cases, exacts, tol):
    """Largest error over the cases (each asserted <= tol)."""
    worst = 0.0
    for (name, cl, ch, fl, fh), ex in zip(cases, exacts):
        y = reducer(cl, ch, fl, fh)
        s = scale(cl, ch)
        e = max(err(y[0], ex[0], s), err(y[1], ex[1], s))
        worst = max(worst, e)
        assert e <= tol, (name, y, ex)
    return worst


# --- the oracle itself --------------------------------------------------------------------------

def test_oracle_scan_equals_brute_force():
    rng = random.Random(7)
    for n in (1, 2, 3, 6, 14):
        for _ in range(4 if n < 14 else 2):
            cl, ch, fl, fh = rand_case(rng, n, zero_lo=0.3, levels=[0.0, 0.5, 1.0] if n == 6 else None)
            assert brute_force(cl, fl, fh, "l") == switch_scan(cl, fl, fh, "l")
            assert brute_force(ch, fl, fh, "r") == switch_scan(ch, fl, fh, "r")


# --- Python float64 ------------------------------------------------------------------------------

@pytest.mark.parametrize("method", ITERATIVE)
def test_iterative_python_exact(method):
    worst = max_errors(lambda *a: type_reduce(method, *a), CASES64, EXACT64, TOL64)
    assert worst <= TOL64


@pytest.mark.parametrize("method", ITERATIVE)
def test_optimum_on_a_consequent_is_exact(method):
    """y_l = (0.3 * 0.3 + 0.2 * 0.7 + 1.0 * 0.1) / 1.1 = 0.3 = c_0: rule 0 at either firing
    gives the same centroid (a tie in exact arithmetic, one rounding apart in floats). Every
    iterative method returns the correctly rounded optimum on both sides, not one ulp off."""
    c, fl, fh = [0.3, 0.2, 1.0], [0.3, 0.5, 0.1], [0.5, 0.7, 0.3]
    ex = (float(switch_scan(c, fl, fh, "l")), float(switch_scan(c, fl, fh, "r")))
    assert ex == (0.3, 0.44545454545454544)
    assert type_reduce(method, c, c, fl, fh) == ex


def test_closed_forms_match_their_formulas_python():
    for q in (0.0, 0.3, 0.5, 1.0):
        for name, cl, ch, fl, fh in CASES64:
            s = scale(cl, ch)
            y = type_reduce("bmm", cl, ch, fl, fh, q=q)
            assert y[0] == y[1] and err(y[0], bmm_exact(cl, ch, fl, fh, q), s) <= TOL64, name
    for name, cl, ch, fl, fh in CASES64:
        s = scale(cl, ch)
        y = type_reduce("nt", cl, ch, fl, fh)
        assert y[0] == y[1] and err(y[0], nt_exact(cl, ch, fl, fh), s) <= TOL64, name
        assert first_order_matches(type_reduce("first_order", cl, ch, fl, fh), cl, ch, fl, fh, TOL64), name
        b = wm_bounds(cl, ch, fl, fh)
        exb = wm_exact(cl, ch, fl, fh)
        assert max(err(u, v, s) for u, v in zip(b, exb)) <= TOL64, name
        y = type_reduce("wm", cl, ch, fl, fh)
        assert y == (0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]))


def test_closed_forms_against_the_optimum():
    """NT and BMM lie in [y_l, y_r]; first order gives y_l <= fo_l <= fo_r <= y_r (a feasible
    selection); Wu-Mendel bounds enclose y_l and y_r."""
    slack = 1e-12
    for (name, cl, ch, fl, fh), ex in zip(CASES64, EXACT64):
        s = scale(cl, ch)
        lo, hi = float(ex[0]) - slack * s, float(ex[1]) + slack * s
        for q in (0.0, 0.5, 1.0):
            y = type_reduce("bmm", cl, ch, fl, fh, q=q)[0]
            assert lo <= y <= hi, (name, q)
        assert lo <= type_reduce("nt", cl, ch, fl, fh)[0] <= hi, name
        fo = type_reduce("first_order", cl, ch, fl, fh)
        assert lo <= fo[0] <= fo[1] + slack * s and fo[1] <= hi, name
        b = wm_bounds(cl, ch, fl, fh)
        assert b[0] - slack * s <= float(ex[0]) <= b[1] + slack * s, name
        assert b[2] - slack * s <= float(ex[1]) <= b[3] + slack * s, name
        w = type_reduce("wm", cl, ch, fl, fh)
        assert w[0] <= w[1] + slack * s


def test_no_fire():
    args = ([0.0, 1.0], [0.5, 2.0], [0.0, 0.0], [0.0, 0.0])
    for m in METHODS:
        assert type_reduce(m, *args) == (0.0, 0.0)
        assert type_reduce(m, *args, no_fire=-3.0) == (-3.0, -3.0)
        assert type_reduce(m, *args, no_fire=(1.0, 2.0)) == (1.0, 2.0)
    assert wm_bounds(*args, no_fire=(1.0, 2.0)) == (1.0, 1.0, 2.0, 2.0)


def test_degenerate_closed_forms():
    cl, ch, fl, fh = [0.0, 1.0, 4.0], [0.0, 2.0, 4.0], [0.0, 0.0, 0.0], [0.5, 0.25, 0.25]
    # BMM with every f_lo = 0: the upper part only, whatever q
    for q in (0.0, 0.5, 1.0):
        assert type_reduce("bmm", cl, ch, fl, fh, q=q)[0] == pytest.approx((0 + 0.25 * 1.5 + 1.0) / 1.0)
    # Wu-Mendel with every f_lo = 0: the exact y_l, y_r as both bounds
    assert wm_bounds(cl, ch, fl, fh) == (0.0, 0.0, 4.0, 4.0)
    assert type_reduce("km", cl, ch, fl, fh) == (0.0, 4.0)
    # all fired consequents equal: every method returns that value
    for m in METHODS:
        y = type_reduce(m, [0.3] * 5, [0.3] * 5, [0.0, 0.1, 0.0, 0.2, 0.0], [0.5, 0.1, 0.3, 0.2, 0.0])
        assert y == pytest.approx((0.3, 0.3), abs=1e-15), m


@pytest.mark.parametrize("bad, msg", [
    (([0.0, 2.0], [1.0, 1.0], [0.1, 0.1], [0.2, 0.2]), r"c_lo\[1\] = 2\.0 > c_hi\[1\] = 1\.0"),
    (([0.0], [1.0], [0.3], [0.2]), r"f_lo\[0\] = 0\.3 > f_hi\[0\] = 0\.2"),
    (([0.0, 0.0], [1.0, 1.0], [0.0, -0.1], [0.2, 0.2]), r"f_lo\[1\] = -0\.1 is negative"),
    (([0.0], [1.0], [0.0], [-1.0]), r"f_hi\[0\] = -1\.0 is negative"),
    (([0.0, float("nan")], [1.0, 1.0], [0.0, 0.0], [0.2, 0.2]), r"c_lo\[1\] = nan is not finite"),
    (([0.0], [float("inf")], [0.0], [0.2]), r"c_hi\[0\] = inf is not finite"),
    (([0.0, 1.0], [1.0], [0.0, 0.0], [0.2, 0.2]), r"c_hi has 1 entries, c_lo has 2"),
    (([], [], [], []), r"c_lo is empty"),
])
def test_validation(bad, msg):
    for m in METHODS:
        with pytest.raises(ValueError, match=msg):
            type_reduce(m, *bad)


def test_options():
    args = ([0.0], [1.0], [0.1], [0.2])
    with pytest.raises(ValueError, match="unknown type reducer"):
        type_reduce("median", *args)
    with pytest.raises(ValueError, match="q = 1.5"):
        type_reduce("bmm", *args, q=1.5)
    with pytest.raises(TypeError, match="takes no option"):
        type_reduce("km", *args, q=0.5)
    with pytest.raises(ValueError, match="no_fire"):
        type_reduce("km", *args, no_fire=(1, 2, 3))


def test_inputs_not_modified_python():
    rng = random.Random(3)
    cl, ch, fl, fh = rand_case(rng, 12, zero_lo=0.3)
    lists = [list(v) for v in (cl, ch, fl, fh)]
    arrays = [np.array(v) for v in (cl, ch, fl, fh)]
    for m in METHODS:
        type_reduce(m, *lists)
        type_reduce(m, *arrays)
    assert lists == [cl, ch, fl, fh]
    assert all(np.array_equal(a, v) for a, v in zip(arrays, (cl, ch, fl, fh)))


def test_extreme_magnitudes_are_finite():
    """Subnormal and huge firings: no exception, finite outputs (accuracy is not claimed for
    firings whose products underflow)."""
    cases = [([0.25, 0.75], [0.5, 1.0], [0.0, 5e-324], [5e-324, 1e-323]),
             ([0.25, 0.75, -1.0], [0.5, 1.0, 0.0], [1e300, 0.0, 1e299], [1e300, 1e300, 1e300])]
    for m in METHODS:
        for c in cases:
            assert all(math.isfinite(v) for v in type_reduce(m, *c)), m


# --- properties (hypothesis) ------------------------------------------------------------------

LEVELS = st.sampled_from([-1.0, -0.5, 0.0, 0.25, 0.5, 1.0, 2.0])


@st.composite
def rule_bases(draw, max_n=10):
    n = draw(st.integers(1, max_n))
    nums = st.one_of(LEVELS, st.floats(-5, 5, allow_nan=False, width=32))
    cl = [draw(nums) for _ in range(n)]
    ch = [c + abs(draw(st.one_of(st.just(0.0), st.floats(0, 2, width=32)))) for c in cl]
    fh = [draw(st.one_of(st.sampled_from([0.0, 0.5, 1.0]), st.floats(0, 1, width=32))) for _ in range(n)]
    fl = [f * draw(st.sampled_from([0.0, 0.3, 1.0])) for f in fh]
    if not any(v > 0 for v in fh):
        fh[0] = 1.0
    return cl, ch, fl, fh


PROP = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def close(a, b, s, tol=1e-12):
    return abs(a - b) <= tol * s


@PROP
@given(rule_bases())
def test_prop_exact_and_ordered(rb):
    ex = exact(*rb)
    s = scale(rb[0], rb[1])
    for m in METHODS:
        y = type_reduce(m, *rb)
        assert y[0] <= y[1] + 1e-12 * s, m
        if m in ITERATIVE:
            assert err(y[0], ex[0], s) <= TOL64 and err(y[1], ex[1], s) <= TOL64, m


@PROP
@given(rule_bases(), st.randoms(use_true_random=False))
def test_prop_permutation_invariance(rb, rnd):
    p = list(range(len(rb[0])))
    rnd.shuffle(p)
    rbp = [[v[i] for i in p] for v in rb]
    s = scale(rb[0], rb[1])
    for m in METHODS:
        a, b = type_reduce(m, *rb), type_reduce(m, *rbp)
        assert close(a[0], b[0], s) and close(a[1], b[1], s), m


@PROP
@given(rule_bases(), st.floats(1e-3, 1e3))
def test_prop_firing_scale_invariance(rb, k):
    cl, ch, fl, fh = rb
    s = scale(cl, ch)
    for m in METHODS:
        a = type_reduce(m, cl, ch, fl, fh)
        b = type_reduce(m, cl, ch, [k * v for v in fl], [k * v for v in fh])
        if m == "first_order":  # selection by sign(m_i) is discontinuous at m_i = 0
            continue
        assert close(a[0], b[0], s, 1e-11) and close(a[1], b[1], s, 1e-11), m


@PROP
@given(rule_bases(), st.sampled_from([-100.0, -1.5, 0.125, 3.0, 1000.0]))
def test_prop_shift(rb, d):
    cl, ch, fl, fh = rb
    s = scale([v + d for v in cl], [v + d for v in ch]) + scale(cl, ch)
    for m in METHODS:
        if m == "first_order":
            continue
        a = type_reduce(m, cl, ch, fl, fh)
        b = type_reduce(m, [v + d for v in cl], [v + d for v in ch], fl, fh)
        assert close(a[0] + d, b[0], s, 1e-11) and close(a[1] + d, b[1], s, 1e-11), m


@PROP
@given(rule_bases(), st.floats(-3, 3, width=32), st.floats(0, 1, width=32))
def test_prop_inactive_rule(rb, c, w):
    cl, ch, fl, fh = rb
    s = scale(cl + [c], ch + [c + w])
    for m in METHODS:
        a = type_reduce(m, cl, ch, fl, fh)
        b = type_reduce(m, cl + [c], ch + [c + w], fl + [0.0], fh + [0.0])
        assert close(a[0], b[0], s) and close(a[1], b[1], s), m


# --- C (cffi) ----------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def c_reducers():
    require_tool("gcc")
    from smfc_fmi.sim.sil_tr import c_type_reducer, c_wm_bounds

    return {(m, nm): c_type_reducer(m, nm) for m in METHODS for nm in ("float64", "float32")} | {
        ("wm_bounds", nm): c_wm_bounds(nm) for nm in ("float64", "float32")}


def test_c_float64_equals_python(c_reducers):
    for name, cl, ch, fl, fh in CASES64:
        for m in METHODS:
            assert c_reducers[m, "float64"](cl, ch, fl, fh) == type_reduce(m, cl, ch, fl, fh), (m, name)
        y = c_reducers["bmm", "float64"](cl, ch, fl, fh, q=0.3)
        assert y == type_reduce("bmm", cl, ch, fl, fh, q=0.3)
        assert c_reducers["wm_bounds", "float64"](cl, ch, fl, fh) == wm_bounds(cl, ch, fl, fh)


def test_c_float64_equals_python_every_size(c_reducers):
    """Bit for bit over N = 1..120 (every sort path and threshold), interval, crisp and tied
    consequents, the rules in rule order and reversed."""
    rng = random.Random(5)
    for n in range(1, 121):
        for kind in ("interval", "wide", "crisp", "ties"):
            case = rand_case(rng, n, c_range=2.0 if kind == "wide" else 1.0, zero_lo=0.2,
                             zero_hi=0.1, crisp=kind == "crisp",
                             levels=[-0.5, 0.0, 0.25, 1.0] if kind == "ties" else None)
            if not any(v > 0 for v in case[3]):
                case[3][0] = 1.0
            for args in (case, [v[::-1] for v in case]):
                for m in METHODS:
                    assert c_reducers[m, "float64"](*args) == type_reduce(m, *args), (m, n, kind)


@pytest.mark.parametrize("method", ITERATIVE)
def test_c_iterative_exact(c_reducers, method):
    max_errors(c_reducers[method, "float64"], CASES64, EXACT64, TOL64)
    max_errors(c_reducers[method, "float32"], CASES32, EXACT32, TOL32)


def test_c_float32_closed_forms(c_reducers):
    for name, cl, ch, fl, fh in CASES32:
        s = scale(cl, ch)
        y = c_reducers["nt", "float32"](cl, ch, fl, fh)
        assert err(y[0], nt_exact(cl, ch, fl, fh), s) <= TOL32, name
        y = c_reducers["bmm", "float32"](cl, ch, fl, fh)
        assert err(y[0], bmm_exact(cl, ch, fl, fh, 0.5), s) <= TOL32, name
        b = c_reducers["wm_bounds", "float32"](cl, ch, fl, fh)
        assert max(err(u, v, s) for u, v in zip(b, wm_exact(cl, ch, fl, fh))) <= TOL32, name
        # first order: a sign flip of m_i ~ 0 in float32 changes the formula's selection, so
        # check the property it guarantees rather than the formula value
        ex = exact(cl, ch, fl, fh)
        fo = c_reducers["first_order", "float32"](cl, ch, fl, fh)
        assert float(ex[0]) - TOL32 * s <= fo[0] <= fo[1] + TOL32 * s and fo[1] <= float(ex[1]) + TOL32 * s


def test_c_no_fire_and_validation(c_reducers):
    for m in METHODS:
        f = c_reducers[m, "float32"]
        assert f([0.0, 1.0], [0.5, 2.0], [0.0, 0.0], [0.0, 0.0], no_fire=(1.5, 2.5)) == (1.5, 2.5)
        with pytest.raises(ValueError, match=r"c_lo\[1\]"):
            f([0.0, 2.0], [1.0, 1.0], [0.1, 0.1], [0.2, 0.2])
        with pytest.raises(ValueError, match="rejected"):  # overflows float32
            f([0.0], [1e39], [0.0], [0.5])


def test_c_return_codes_and_inputs_untouched():
    from smfc_fmi.sim.sil_tr import C_METHODS, load_module

    rng = random.Random(11)
    for numeric in ("float64", "float32"):
        mod = load_module(numeric)
        ffi, lib = mod.ffi, mod.lib
        red = lib.smfc_tr_reduce_f
        assert (lib.SMFC_TR_OK, lib.SMFC_TR_NO_FIRE, lib.SMFC_TR_INVALID) == (0, 1, -1)
        for n in (1, 9, 49):
            data = rand_case(rng, n, zero_lo=0.4)
            bufs = [ffi.new("smfc_real[]", v) for v in data]
            before = [list(b) for b in bufs]
            work = ffi.new("smfc_tr_slot_f[]", 2 * n)
            yl, yr = ffi.new("smfc_real *"), ffi.new("smfc_real *")
            for m, enum in C_METHODS.items():
                e = getattr(lib, enum)
                assert red(e, *bufs, n, 0.5, 0.0, 0.0, work, yl, yr) == 0
                assert [list(b) for b in bufs] == before, m
                if m not in ITERATIVE:  # closed forms take work = NULL
                    assert red(e, *bufs, n, 0.5, 0.0, 0.0, ffi.NULL, yl, yr) == 0
            assert red(lib.SMFC_TR_KM, *bufs, 0, 0.5, 7.0, 8.0, work, yl, yr) == -1
            assert (yl[0], yr[0]) == (7.0, 8.0)
            assert red(lib.SMFC_TR_EIASC, *bufs, n, 0.5, 0.0, 0.0, ffi.NULL, yl, yr) == -1
            assert red(lib.SMFC_TR_BMM, *bufs, n, 1.5, 0.0, 0.0, work, yl, yr) == -1
            assert red(lib.SMFC_TR_NT, *bufs, n, 1.5, 0.0, 0.0, work, yl, yr) == 0  # q: BMM only
            assert red(lib.SMFC_TR_WM + 1, *bufs, n, 0.5, 5.0, 6.0, work, yl, yr) == -1
            assert (yl[0], yr[0]) == (5.0, 6.0)  # an unknown method
            nan = ffi.new("smfc_real[]", [float("nan")] * n)
            assert red(lib.SMFC_TR_SORTFREE, nan, *bufs[1:], n, 0.5, 0.0, 0.0, work, yl, yr) == -1
            zero = ffi.new("smfc_real[]", [0.0] * n)
            assert red(lib.SMFC_TR_NT, *bufs[:2], zero, zero, n, 0.5, 3.0, 4.0, work, yl, yr) == 1
            assert (yl[0], yr[0]) == (3.0, 4.0)


# --- C under the sanitizers, gcc and clang -------------------------------------------------------

DRIVER = r"""
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "smfc_tr.h"

int main(int argc, char **argv)
{
    static const smfc_tr_method methods[9] = {SMFC_TR_KM, SMFC_TR_EKM, SMFC_TR_IASC,
                                              SMFC_TR_EIASC, SMFC_TR_SORTFREE, SMFC_TR_NT,
                                              SMFC_TR_BMM, SMFC_TR_FIRST_ORDER, SMFC_TR_WM};
    FILE *f;
    size_t ncase, c, i, k;
    if (argc != 2 || (f = fopen(argv[1], "r")) == NULL || fscanf(f, "%zu", &ncase) != 1) {
        return 2;
    }
    for (c = 0; c < ncase; c++) {
        size_t n;
        smfc_real *v[4], *copy[4], yl, yr;
        smfc_tr_slot_f *work;
        if (fscanf(f, "%zu", &n) != 1) {
            return 2;
        }
        for (k = 0; k < 4; k++) {
            v[k] = malloc(n * sizeof(smfc_real));
            copy[k] = malloc(n * sizeof(smfc_real));
            for (i = 0; i < n; i++) {
                double d;
                if (fscanf(f, "%lf", &d) != 1) {
                    return 2;
                }
                v[k][i] = (smfc_real)d;
            }
            memcpy(copy[k], v[k], n * sizeof(smfc_real));
        }
        work = malloc(SMFC_TR_WORK(n) * sizeof(smfc_tr_slot_f));
        for (k = 0; k < 9; k++) {
            int rc = smfc_tr_reduce_f(methods[k], v[0], v[1], v[2], v[3], n, SMFC_R(0.5),
                                      SMFC_R(0.0), SMFC_R(0.0), work, &yl, &yr);
            printf("%d %.17g %.17g\n", rc, (double)yl, (double)yr);
        }
        for (k = 0; k < 4; k++) {
            if (memcmp(copy[k], v[k], n * sizeof(smfc_real)) != 0) {
                fprintf(stderr, "input %zu modified\n", k);
                return 3;
            }
            free(v[k]);
            free(copy[k]);
        }
        free(work);
    }
    fclose(f);
    return 0;
}
"""


@pytest.mark.parametrize("cc", ["gcc", "clang"])
def test_c_sanitized_strict(cc, tmp_path):
    cc = require_tool(cc)
    from smfc_fmi.build.cc import FP_FLAGS, SANITIZE_FLAGS, STRICT_FLAGS
    from smfc_fmi.sim.sil_tr import write_sources

    for numeric, cases in (("float64", CASES64), ("float32", CASES32)):
        d = write_sources(tmp_path / numeric, numeric)
        (d / "driver.c").write_text(DRIVER)
        exe = d / "driver"
        cmd = [cc, *STRICT_FLAGS, *FP_FLAGS, "-O1", f"-I{d}", str(d / "smfc_tr.c"), str(d / "driver.c"),
               "-lm", "-o", str(exe)]
        proc = subprocess.run([*cmd, *SANITIZE_FLAGS], capture_output=True, text=True)
        if proc.returncode != 0 and "libclang_rt" in proc.stderr:
            # Debian's clang ships its sanitizer runtimes in libclang-rt-NN-dev; without it use
            # UBSan in trap mode (no runtime needed) and leave ASan to gcc
            warnings.warn(f"{cc}: no sanitizer runtime (install libclang-rt-*-dev); UBSan trap mode only",
                          stacklevel=1)
            proc = subprocess.run([*cmd, "-fsanitize=undefined", "-fsanitize-trap=undefined"],
                                  capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr
        lines = [str(len(cases))]
        for _, *arrs in cases:
            lines.append(str(len(arrs[0])))
            lines += [" ".join(repr(x) for x in a) for a in arrs]
        (d / "cases.txt").write_text("\n".join(lines) + "\n")
        proc = subprocess.run([str(exe), str(d / "cases.txt")], capture_output=True, text=True,
                              env={"ASAN_OPTIONS": "detect_leaks=1", "UBSAN_OPTIONS": "halt_on_error=1"})
        assert proc.returncode == 0, proc.stderr
        rows = iter(proc.stdout.split("\n"))
        for name, cl, ch, fl, fh in cases:
            for m in METHODS:
                rc, yl, yr = next(rows).split()
                assert rc == "0", (name, m)
                if numeric == "float64":
                    assert (float(yl), float(yr)) == type_reduce(m, cl, ch, fl, fh), (name, m)
