"""Interval type-2 centre-of-sets type reducers, float64 reference (book eq. 3.20-3.89).

Rule i has the consequent interval ``[c_lo[i], c_hi[i]]`` and the firing interval
``[f_lo[i], f_hi[i]]``; ``dw[i] = f_hi[i] - f_lo[i]``. The exact type-reduced set is
``[y_l, y_r]`` with (3.20)-(3.21)::

    y_l = min over f in [f_lo, f_hi] of sum(f c_lo) / sum(f),   y_r = max ... of sum(f c_hi) / sum(f)

Every reducer is written once, for y_l, as a function of ``(x, f_lo, f_hi)``; y_r is the same
function applied to ``x = -c_hi`` and negated (``y_r(c) = -y_l(-c)`` holds for every method
here, and negation is exact in floating point). Operation for operation the same as
``c_runtime/smfc_tr.c``, so the float64 C build equals this module bit for bit.

Iterative methods and the bound on their iteration counts (enforced; in exact arithmetic they
are never reached):

* ``km``  -- Karnik-Mendel (3.26-3.35): each step evaluates y(k) at a new switch point and y
  strictly decreases, so at most N+1 evaluations (Mendel & Liu 2007: usually 2-6).
* ``ekm`` -- enhanced KM (3.36-3.42), running sums a, b updated over the indices between the old
  and the new switch point; at convergence a and b are recomputed from scratch once and the
  switch point re-checked (the running sums cancel when f_lo << f_hi). At most 2N+4 steps.
* ``iasc`` / ``eiasc`` -- one pass over the sorted rules, at most N steps. IASC (Duran et al.
  2008) stops when a/b would increase; EIASC (Wu & Nie 2011, 3.3.3.11) stops as soon as
  a/b <= the next consequent.
* ``sortfree`` -- Khanesar et al. 2017 (3.51-3.60), no sorting: at most N+2 sweeps (after the
  first sweep a selector only ever flips from upper to lower firing, once).

Switch-point ties (a consequent equal to the current estimate) take f_lo for y_l: in exact
arithmetic ties do not change y, and with a rounded estimate this is the side that cannot hide
a rule of tiny firing below the tie.

Closed forms: ``nt`` (3.77), ``bmm`` (3.61), ``first_order`` (3.83, 3.89) and ``wm`` (Wu &
Mendel 2002 uncertainty bounds). Their degenerate cases are documented per function.

When every upper firing is 0 no rule fired and every method returns the ``no_fire`` option.
"""

from __future__ import annotations

import math
from bisect import bisect_left
from collections.abc import Callable, Sequence
from typing import Any

from .. import catalog

Pair = tuple[float, float]
Left = Callable[[list[float], list[float], list[float]], float]

#: every method name :func:`type_reduce` accepts
METHODS: tuple[str, ...] = tuple(catalog.REDUCERS)
#: the exact (iterative) methods; the others are closed-form approximations
ITERATIVE: tuple[str, ...] = ("km", "ekm", "iasc", "eiasc", "sortfree")

_LO, _HALF, _UP = 0, 1, 2  # sortfree selector codes: lambda = 0, 1/2, 1
#: running sums (EKM, sortfree) are recomputed once their denominator falls below this share
#: of its peak since the last fresh evaluation (bounds the cancellation error to ~1e3 ulp)
SHRINK = 2.0 ** -10


# --- validation ---------------------------------------------------------------------------------

def _floats(name: str, seq: Any) -> list[float]:
    try:
        return [float(v) for v in seq]
    except TypeError as exc:
        raise TypeError(f"{name} must be a sequence of numbers, got {type(seq).__name__}") from exc


def validate(c_lo: Any, c_hi: Any, f_lo: Any, f_hi: Any) -> tuple[list[float], ...]:
    """Copies of the four inputs as float lists; ValueError naming argument, index and value."""
    arrays = {n: _floats(n, s) for n, s in (("c_lo", c_lo), ("c_hi", c_hi), ("f_lo", f_lo), ("f_hi", f_hi))}
    n = len(arrays["c_lo"])
    if n == 0:
        raise ValueError("c_lo is empty: a rule base has at least one rule")
    for name, vals in arrays.items():
        if len(vals) != n:
            raise ValueError(f"{name} has {len(vals)} entries, c_lo has {n}")
        for i, v in enumerate(vals):
            if not math.isfinite(v):
                raise ValueError(f"{name}[{i}] = {v!r} is not finite")
    cl, ch, fl, fh = arrays.values()
    for i in range(n):
        if cl[i] > ch[i]:
            raise ValueError(f"c_lo[{i}] = {cl[i]!r} > c_hi[{i}] = {ch[i]!r}: need c_lo <= c_hi")
        if fl[i] < 0.0:
            raise ValueError(f"f_lo[{i}] = {fl[i]!r} is negative")
        if fh[i] < 0.0:
            raise ValueError(f"f_hi[{i}] = {fh[i]!r} is negative")
        if fl[i] > fh[i]:
            raise ValueError(f"f_lo[{i}] = {fl[i]!r} > f_hi[{i}] = {fh[i]!r}: need f_lo <= f_hi")
    return cl, ch, fl, fh


def no_fire_pair(no_fire: Any) -> Pair:
    """``no_fire`` option (a scalar or a pair) as ``(y_l, y_r)``."""
    if isinstance(no_fire, (int, float)):
        return float(no_fire), float(no_fire)
    try:
        lo, hi = no_fire
    except (TypeError, ValueError) as exc:
        raise ValueError(f"no_fire = {no_fire!r}: expected a number or a pair of numbers") from exc
    return float(lo), float(hi)


def check_q(q: Any) -> float:
    """BMM weight q in [0, 1]."""
    qf = float(q)
    if not 0.0 <= qf <= 1.0:
        raise ValueError(f"q = {q!r}: BMM needs 0 <= q <= 1")
    return qf


def parse_options(method: str, options: dict[str, Any]) -> tuple[Pair, float]:
    """``(no_fire pair, q)`` from the keyword options of ``method``."""
    if method not in METHODS:
        raise ValueError(f"unknown type reducer {method!r}; known: {', '.join(METHODS)}")
    allowed = {"no_fire", "q"} if method == "bmm" else {"no_fire"}
    extra = sorted(set(options) - allowed)
    if extra:
        raise TypeError(f"type reducer {method!r} takes no option(s) {', '.join(extra)}")
    return no_fire_pair(options.get("no_fire", 0.0)), check_q(options.get("q", 0.5))


# --- shared pieces ------------------------------------------------------------------------------

def _sorted3(x: list[float], fl: list[float], fh: list[float]) -> tuple[list[float], ...]:
    """x, f_lo, f_hi reordered by increasing x (stable: ties keep rule order)."""
    order = sorted(range(len(x)), key=x.__getitem__)
    return [x[i] for i in order], [fl[i] for i in order], [fh[i] for i in order]


def _sums_k(xs: list[float], fls: list[float], fhs: list[float], k: int) -> Pair:
    """Numerator and denominator of y(k) (3.24): f_hi for the k smallest x, f_lo for the rest."""
    a = b = 0.0
    for j in range(len(xs)):
        w = fhs[j] if j < k else fls[j]
        a += xs[j] * w
        b += w
    return a, b


# --- iterative (exact) methods, y_l form --------------------------------------------------------

def _dsum_k(xs: list[float], fls: list[float], fhs: list[float], k: int, xj: float) -> float:
    """sum_i w_i (xj - x_i) over the selection of y(k): the sign of xj - y(k) without forming y(k)."""
    d = 0.0
    for i in range(len(xs)):
        w = fhs[i] if i < k else fls[i]
        d += w * (xj - xs[i])
    return d


def _polish_k(xs: list[float], fls: list[float], fhs: list[float], k: int) -> float:
    """y(k) after moving k (one step at a time, at most N+1) until x_{k-1} < y(k) <= x_k holds
    with the comparisons in difference form (:func:`_dsum_k`).

    A rounded y(k) cannot tell x_j from y(k) when rule j's firing outweighs the rules that
    decide the comparison by more than 1/eps (y(k) then rounds onto x_j); the difference form
    drops rule j's own term and decides correctly. Needs sum of the selection's weights > 0.
    """
    n = len(xs)
    for _ in range(n + 1):
        if k < n and _dsum_k(xs, fls, fhs, k, xs[k]) < 0.0:
            k += 1
        elif k > 0 and _dsum_k(xs, fls, fhs, k, xs[k - 1]) >= 0.0 and _sums_k(xs, fls, fhs, k - 1)[1] > 0.0:
            k -= 1
        else:
            break
    a, b = _sums_k(xs, fls, fhs, k)
    return a / b


def _first_fired(fhs: list[float]) -> int:
    for j, v in enumerate(fhs):
        if v > 0.0:
            return j
    raise AssertionError("no rule fired")


def _km_left(x: list[float], fl: list[float], fh: list[float]) -> float:
    """KM (3.26-3.30), then :func:`_polish_k`. Starts from the mid firings (as
    sum(x (f_lo+f_hi)) / sum(f_lo+f_hi)); the switch point is the number of x strictly below y."""
    xs, fls, fhs = _sorted3(x, fl, fh)
    n = len(xs)
    a = b = 0.0
    for j in range(n):
        w = fls[j] + fhs[j]
        a += xs[j] * w
        b += w
    y = a / b  # b >= some f_hi > 0
    kp = ky = -1  # ky: the switch point whose y(k) is y (-1: the mid firings)
    for _ in range(n + 2):
        k = bisect_left(xs, y)  # x_k < y <= x_{k+1} (3.28; a tie takes f_lo)
        if k == kp:
            break
        kp = k
        a, b = _sums_k(xs, fls, fhs, k)
        if b == 0.0:  # every x < y unfired: y is already the smallest fired x
            break
        yn = a / b
        if not yn < y:  # y' = y (3.30 step V); a rounding increase keeps the smaller value
            if ky < 0:
                ky = k
            break
        y = yn
        ky = k
    if ky < 0:  # y0 rounded onto the smallest fired x: start from that rule alone at f_hi
        ky = _first_fired(fhs) + 1
    return _polish_k(xs, fls, fhs, ky)


def _ekm_left(x: list[float], fl: list[float], fh: list[float], k0: int) -> float:
    """EKM (3.36-3.42) from k0 upper-weighted rules.

    The switch point is the number of x strictly below y (a tie takes f_lo, the safe side when
    y is rounded). Guards against the cancellation in the running sums a, b (f_lo << f_hi): when
    b falls below :data:`SHRINK` times its peak since the last fresh evaluation, a and b are
    recomputed from scratch; a move that would empty the selection (b = 0) means y is already
    the smallest fired x, so y(k) is the minimum; at convergence y(k) is re-evaluated from
    scratch and the switch point re-checked. An empty start selection starts from all upper
    firings.
    """
    xs, fls, fhs = _sorted3(x, fl, fh)
    n = len(xs)
    k = k0
    a, b = _sums_k(xs, fls, fhs, k)
    if not b > 0.0:
        k = n
        a, b = _sums_k(xs, fls, fhs, k)
    fresh = True
    peak = b
    for _ in range(2 * n + 4):
        kn = bisect_left(xs, a / b)
        if kn == k:
            if fresh:
                break
            a, b = _sums_k(xs, fls, fhs, k)
            fresh = True
            peak = b
            continue
        lo, hi = (k, kn) if kn > k else (kn, k)
        da = db = 0.0
        for j in range(lo, hi):
            dw = fhs[j] - fls[j]
            da += xs[j] * dw
            db += dw
        if kn > k:  # (3.40)-(3.41)
            an, bn = a + da, b + db
        else:
            an, bn = a - da, b - db
        if bn > peak * SHRINK:
            k, a, b, fresh = kn, an, bn, False
            if b > peak:
                peak = b
            continue
        an, bn = _sums_k(xs, fls, fhs, kn)
        if not bn > 0.0:
            if not fresh:
                a, b = _sums_k(xs, fls, fhs, k)
                fresh = True
            break
        k, a, b, fresh, peak = kn, an, bn, True, bn
    return _polish_k(xs, fls, fhs, k)


def _ekm_k0_left(n: int) -> int:
    """round(N / 2.4) (3.36), half up, in integers."""
    return (5 * n + 6) // 12


def _ekm_k0_right(n: int) -> int:
    """The y_r start k = round(N / 1.7) on ascending c, as a y_l-form start on -c."""
    return n - (20 * n + 17) // 34


def _sorted_lower_sums(x: list[float], fl: list[float], fh: list[float]
                       ) -> tuple[list[float], list[float], list[float], float, float]:
    """x, f_lo, f_hi sorted on x, with a = sum(x f_lo) and b = sum(f_lo), summed from the
    smallest x up: the start of the IASC-type scans."""
    xs, fls, fhs = _sorted3(x, fl, fh)
    a = b = 0.0
    for j in range(len(xs)):
        a += xs[j] * fls[j]
        b += fls[j]
    return xs, fls, fhs, a, b

def _iasc_left(x: list[float], fl: list[float], fh: list[float]) -> float:
    """IASC (Duran et al. 2008): a = sum(x f_lo), b = sum(f_lo); add dw from the smallest x up
    and stop when a/b would increase.

    The stop test c_l > c_{l-1} is evaluated in the equivalent form dw_l > 0 and x_l > c_{l-1}
    (c_l - c_{l-1} = dw_l (x_l - c_{l-1}) / b_l): two rounded ratios compare wrongly when a
    rule's dw is below their rounding, which stops the scan early. The book's start y = x_N is
    an upper bound only; the first defined a/b is taken as is.
    """
    xs, fls, fhs, a, b = _sorted_lower_sums(x, fl, fh)
    n = len(xs)
    y = xs[n - 1]
    have = False
    for j in range(n):
        dw = fhs[j] - fls[j]
        if have and dw > 0.0 and xs[j] > y:
            break
        a += xs[j] * dw
        b += dw
        if b > 0.0:  # b = 0 only while nothing fired so far
            y = a / b
            have = True
    return y


def _eiasc_left(x: list[float], fl: list[float], fh: list[float]) -> float:
    """EIASC (Wu & Nie 2011; 3.3.3.11): as IASC, stopping once a/b <= the next x."""
    xs, fls, fhs, a, b = _sorted_lower_sums(x, fl, fh)
    n = len(xs)
    y = xs[n - 1]
    for j in range(n):
        dw = fhs[j] - fls[j]
        a += xs[j] * dw
        b += dw
        if b > 0.0:  # > 0 at j = N-1 since some f_hi > 0
            y = a / b
            if j + 1 == n or y <= xs[j + 1]:
                break
    return y


def _weight(code: int, fl: float, fh: float) -> float:
    return fh if code == _UP else (fl if code == _LO else (fl + fh) * 0.5)


def _sf_sums(x: list[float], fl: list[float], fh: list[float], lam: list[int]) -> Pair:
    num = den = 0.0
    for j in range(len(x)):
        w = _weight(lam[j], fl[j], fh[j])
        num += x[j] * w
        den += w
    return num, den


def _sf_dsum(x: list[float], fl: list[float], fh: list[float], lam: list[int], xj: float) -> float:
    d = 0.0
    for i in range(len(x)):
        d += _weight(lam[i], fl[i], fh[i]) * (xj - x[i])
    return d


def _sf_polish(x: list[float], fl: list[float], fh: list[float], lam: list[int]) -> None:
    """The sort-free counterpart of :func:`_polish_k`: while the smallest x not at f_hi lies
    below the estimate, or the largest x at f_hi lies at or above it (difference form), move
    that rule across (at most N+1 moves; a move that would leave no weight is refused)."""
    n = len(x)
    for _ in range(n + 1):
        ju = jl = -1
        for j in range(n):
            if fh[j] > fl[j]:
                if lam[j] == _UP:
                    if ju < 0 or x[j] > x[ju]:
                        ju = j
                elif jl < 0 or x[j] < x[jl]:
                    jl = j
        if jl >= 0 and _sf_dsum(x, fl, fh, lam, x[jl]) < 0.0:
            lam[jl] = _UP
        elif ju >= 0 and _sf_dsum(x, fl, fh, lam, x[ju]) >= 0.0:
            lam[ju] = _LO
            if not _sf_sums(x, fl, fh, lam)[1] > 0.0:
                lam[ju] = _UP
                break
        else:
            break


def _sortfree_left(x: list[float], fl: list[float], fh: list[float]) -> float:
    """Sorting-free COS (Khanesar et al. 2017, 3.51-3.58), rules in their given order.

    Selectors start at 1/2; each sweep first recomputes the sums (step III) -- the book's
    delta2 - delta3 and delta1 - delta4 as sum(w x) and sum(w) over the selected firings w,
    which is the same value without the cancellation -- then sets lambda_j = 1 when x_j < the
    current estimate (A_j < 0, 3.57) and 0 otherwise, updating the sums at each flip. When the
    denominator falls below :data:`SHRINK` times its peak since the last fresh sums they are
    recomputed; a flip that would leave no weight at all is refused (x_j is then the estimate
    itself, a rounding tie).
    Stops after a sweep without a flip, then :func:`_sf_polish`; the result is the fresh
    estimate of the final selectors (3.58).
    """
    n = len(x)
    lam = [_HALF] * n
    num = den = 0.0
    for _ in range(n + 2):
        num, den = _sf_sums(x, fl, fh, lam)
        peak = den
        valid = den > 0.0  # false only if every (f_lo+f_hi)/2 underflowed: y = +inf
        y = num / den if valid else 0.0
        flipped = False
        for j in range(n):
            new = _UP if (not valid or x[j] < y) else _LO
            old = lam[j]
            if new == old:
                continue
            dw = _weight(new, fl[j], fh[j]) - _weight(old, fl[j], fh[j])
            nn, dn = num + x[j] * dw, den + dw
            lam[j] = new
            if not dn > peak * SHRINK:
                nn, dn = _sf_sums(x, fl, fh, lam)
                if not dn > 0.0:
                    lam[j] = old
                    continue
                peak = dn
            flipped = True
            num, den = nn, dn
            if den > peak:
                peak = den
            valid = True
            y = num / den
        if not flipped:
            break
    _sf_polish(x, fl, fh, lam)
    num, den = _sf_sums(x, fl, fh, lam)
    if not den > 0.0:  # unreachable: the all-upper mean (feasible)
        num, den = _sf_sums(x, fl, fh, [_UP] * n)
    return num / den


# --- closed forms -------------------------------------------------------------------------------

def _first_order_left(x: list[float], fl: list[float], fh: list[float]) -> float:
    """First-order approximation of KM (3.83), term by term.

    m_i = x_i - sum(f_hi x)/sum(f_hi) (3.82); the weight (f_lo+f_hi) - sgn(m_i) dw_i of (3.83) is
    evaluated as 2 f_lo (m_i > 0), 2 f_hi (m_i < 0) or f_lo+f_hi (m_i = 0), which is the same
    number without cancellation. Degenerate case: a zero denominator (only when every fired x
    rounds above the upper-firing mean) returns that mean.
    """
    n = len(x)
    sa = sb = 0.0
    for j in range(n):
        sa += fh[j] * x[j]
        sb += fh[j]
    mean = sa / sb
    num = den = 0.0
    for j in range(n):
        m = x[j] - mean
        u = 2.0 * fl[j] if m > 0.0 else (2.0 * fh[j] if m < 0.0 else fl[j] + fh[j])
        num += u * x[j]
        den += u
    return num / den if den > 0.0 else mean


def _wm_left(x: list[float], fl: list[float], fh: list[float]) -> Pair:
    """Wu-Mendel (2002) bounds (lower, upper) on y_l.

    upper = min(y^(0), y^(N)) with y^(0) = sum(f_lo x)/sum(f_lo), y^(N) = sum(f_hi x)/sum(f_hi);
    lower = upper - [sum(dw) / (sum(f_hi) sum(f_lo))] P Q / (P + Q), P = sum(f_lo (x - x_1)),
    Q = sum(f_hi (x_N - x)), x_1 / x_N the smallest / largest x of a fired rule (f_hi > 0),
    evaluated as (sum(dw)/sum(f_hi)) (P/sum(f_lo)) (Q/(P+Q)) so tiny firings cannot underflow.
    Degenerate cases: every f_lo = 0 gives y_l = x_1 exactly, returned as both bounds; P + Q = 0
    (all fired x equal) gives a zero correction.
    """
    n = len(x)
    x1 = xm = 0.0
    first = True
    s_lo = s_hi = a0 = am = d = 0.0
    for j in range(n):
        if fh[j] > 0.0:
            if first or x[j] < x1:
                x1 = x[j]
            if first or x[j] > xm:
                xm = x[j]
            first = False
        s_lo += fl[j]
        s_hi += fh[j]
        a0 += fl[j] * x[j]
        am += fh[j] * x[j]
        d += fh[j] - fl[j]
    if s_lo == 0.0:
        return x1, x1
    y0 = a0 / s_lo
    yn = am / s_hi
    upper = y0 if y0 < yn else yn
    p = q = 0.0
    for j in range(n):
        p += fl[j] * (x[j] - x1)
        q += fh[j] * (xm - x[j])
    pq = p + q
    corr = (d / s_hi) * (p / s_lo) * (q / pq) if pq > 0.0 else 0.0
    return upper - corr, upper


def _both(left: Left, cl: list[float], ch: list[float], fl: list[float], fh: list[float]) -> Pair:
    """(y_l, y_r) = (left(c_lo), -left(-c_hi))."""
    return left(cl, fl, fh), -left([-v for v in ch], fl, fh)


def _mid(cl: list[float], ch: list[float]) -> list[float]:
    return [0.5 * (a + b) for a, b in zip(cl, ch)]


def _nt(cm: list[float], fl: list[float], fh: list[float]) -> float:
    """Nie-Tan (3.77): sum(c (f_lo + f_hi)) / sum(f_lo + f_hi)."""
    num = den = 0.0
    for j in range(len(cm)):
        w = fl[j] + fh[j]
        num += cm[j] * w
        den += w
    return num / den


def _bmm(cm: list[float], fl: list[float], fh: list[float], q: float) -> float:
    """BMM (3.61): q sum(f_lo c)/sum(f_lo) + (1-q) sum(f_hi c)/sum(f_hi).

    Degenerate case: when every f_lo is 0 the lower part is undefined and only the upper part
    sum(f_hi c)/sum(f_hi) is returned, whatever q.
    """
    nl = dl = nh = dh = 0.0
    for j in range(len(cm)):
        nl += cm[j] * fl[j]
        dl += fl[j]
        nh += cm[j] * fh[j]
        dh += fh[j]
    yh = nh / dh
    if dl > 0.0:
        return q * (nl / dl) + (1.0 - q) * yh
    return yh


# --- public API ---------------------------------------------------------------------------------

def _reduce(method: str, cl: list[float], ch: list[float], fl: list[float], fh: list[float],
            q: float) -> Pair:
    """Validated inputs, at least one f_hi > 0."""
    n = len(cl)
    if method == "km":
        return _both(_km_left, cl, ch, fl, fh)
    if method == "ekm":
        return (_ekm_left(cl, fl, fh, _ekm_k0_left(n)),
                -_ekm_left([-v for v in ch], fl, fh, _ekm_k0_right(n)))
    if method == "iasc":
        return _both(_iasc_left, cl, ch, fl, fh)
    if method == "eiasc":
        return _both(_eiasc_left, cl, ch, fl, fh)
    if method == "sortfree":
        return _both(_sortfree_left, cl, ch, fl, fh)
    if method == "first_order":
        return _both(_first_order_left, cl, ch, fl, fh)
    if method == "nt":
        y = _nt(_mid(cl, ch), fl, fh)
        return y, y
    if method == "bmm":
        y = _bmm(_mid(cl, ch), fl, fh, q)
        return y, y
    b = _wm_bounds(cl, ch, fl, fh)
    return 0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3])


def reduce_interval(method: str, cl: list[float], ch: list[float], fl: list[float],
                    fh: list[float], q: float) -> Pair:
    """(y_l, y_r) of already validated inputs with at least one f_hi > 0 (the reference model's
    entry: no copies, no checks)."""
    return _reduce(method, cl, ch, fl, fh, q)


def _wm_bounds(cl: list[float], ch: list[float], fl: list[float], fh: list[float]) -> tuple[float, ...]:
    l_lo, l_hi = _wm_left(cl, fl, fh)
    r_lo, r_hi = _wm_left([-v for v in ch], fl, fh)
    return l_lo, l_hi, -r_hi, -r_lo


def type_reduce(method: str, c_lo: Sequence[float], c_hi: Sequence[float], f_lo: Sequence[float],
                f_hi: Sequence[float], **options: Any) -> Pair:
    """Centre-of-sets type reduction ``(y_l, y_r)`` of one interval type-2 rule base.

    ``method`` is one of :data:`METHODS`. Options: ``no_fire`` (number or pair, default 0.0),
    returned when every f_hi is 0; ``q`` (bmm only, in [0, 1], default 0.5). ``nt`` and ``bmm``
    use the consequent midpoints and return ``(y, y)``; ``wm`` returns the midpoints of the
    Wu-Mendel bounds on y_l and on y_r (see :func:`wm_bounds`). The inputs are copied, never
    modified; invalid inputs raise ValueError naming the argument, the index and the value.
    """
    no_fire, q = parse_options(method, options)
    cl, ch, fl, fh = validate(c_lo, c_hi, f_lo, f_hi)
    if not any(v > 0.0 for v in fh):
        return no_fire
    return _reduce(method, cl, ch, fl, fh, q)


def wm_bounds(c_lo: Sequence[float], c_hi: Sequence[float], f_lo: Sequence[float],
              f_hi: Sequence[float], no_fire: Any = 0.0) -> tuple[float, float, float, float]:
    """Wu-Mendel uncertainty bounds ``(y_l_lower, y_l_upper, y_r_lower, y_r_upper)``.

    ``y_l_lower <= y_l <= y_l_upper`` and ``y_r_lower <= y_r <= y_r_upper``: the upper bound on
    y_l and the lower bound on y_r are the inner bounds, the others the outer ones. When no rule
    fired every bound is the ``no_fire`` value of its end.
    """
    nl, nr = no_fire_pair(no_fire)
    cl, ch, fl, fh = validate(c_lo, c_hi, f_lo, f_hi)
    if not any(v > 0.0 for v in fh):
        return nl, nl, nr, nr
    b = _wm_bounds(cl, ch, fl, fh)
    return b[0], b[1], b[2], b[3]
