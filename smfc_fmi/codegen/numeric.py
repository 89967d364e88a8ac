"""The numeric-format pass of the fixed-point backend (numeric ``"q16.16"``).

From the plan alone (declared ranges of inputs, parameters and states; MF breakpoints and
consequents of the fuzzy systems) it derives, by interval arithmetic in plan order, the format
of every value the step computes, and lowers every expression tree to C calls of
``c_runtime/smfc_fix.h`` with the shift amounts as constants. Nothing is retyped: the
formats are a function of the plan and are written next to the C as ``numeric.json``.

Format rules:

* a value is an ``int32_t`` raw r with ``f`` fraction bits, value = r / 2^f, ``Q(32-f).f``;
* ``frac_for(lo, hi)``: f = 30 - ceil(log2(max(|lo|, |hi|))) clamped to [16, 30] -- one bit of
  headroom over the declared (or derived) range, and never coarser than Q16.16; unbounded
  ranges (``"inf"`` in the plan) and ranges wider than +-32768 get Q16.16 and saturate there;
* every value is clamped to its format, so the interval used downstream is the declared or
  derived interval intersected with the format's representable range;
* literals take the most fraction bits that fit (up to 30; up to 62 - f_other + f_result as a
  factor of a product, so T = 1e-3 keeps 31 significant bits);
* grades, firings, sin, cos, tanh, sign and sat are Q2.30;
* a fuzzy system's input format covers its variable's range and every MF breakpoint; its
  output format is the finest one with n_rules * 2^30 * max|c| < 2^63 (exact 64-bit sums);
  for a first-order TSK system max|c| bounds every rule output c0 + sum a_j x_j over the
  input formats; for an interval type-2 system it is the finest with n_rules * max|c| <
  2^31 (every type-reducer sum exact, c_runtime/smfc_tr_q.h);
* pow-based MFs: the Bell keeps its centre on the input's grid and log2(1/a) - fx as an exact
  Q32.32 offset, 2b with 31 significant bits; the elliptic IT2 MF keeps c and d on the input's
  grid and a1, a2 with 31 significant bits (c_runtime/smfc_fuzzy_q.h, smfc_fzx_q.h);
* extra outputs: y_l, y_r in the system's output format, normalised firings h_i, h_lo_i,
  h_hi_i in Q2.30.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..errors import DescriptionError
from ..plan import Plan
from .cexpr import STEP_ACCESS

FIXED_NUMERICS: tuple[str, ...] = ("q16.16",)
DEFAULT_FRAC = 16
MAX_FRAC = 30
Q_MAX = 2**31 - 1
#: fraction bits of grades, firings, sin, cos, tanh, sign and sat results
UNIT_FRAC = 30
LOG2E = 1.0 / math.log(2.0)


def is_fixed(numeric: str) -> bool:
    return numeric in FIXED_NUMERICS


def q_name(frac: int) -> str:
    """``Q16.16`` style name (integer bits include the sign bit)."""
    return f"Q{32 - frac}.{frac}"


def limit(frac: int) -> float:
    """Largest representable magnitude of a format."""
    return Q_MAX / 2.0**frac


def frac_for(lo: float, hi: float, floor: int = DEFAULT_FRAC) -> int:
    """Fraction bits for values in [lo, hi] (see the module docstring)."""
    r = max(abs(lo), abs(hi))
    if not math.isfinite(r):
        return DEFAULT_FRAC
    if r == 0.0:
        return MAX_FRAC
    m = math.ceil(math.log2(r))
    if 2.0 ** (m - 1) >= r:  # guard log2 rounding at powers of two
        m -= 1
    return max(floor, min(MAX_FRAC, 30 - m))


def max_frac(v: float, cap: int = MAX_FRAC) -> int:
    """Most fraction bits with |v| 2^f <= 2^31 - 1 (at most ``cap``)."""
    if v == 0.0:
        return min(cap, MAX_FRAC)
    f = cap
    while f > -64 and abs(v) * 2.0**f > Q_MAX:
        f -= 1
    return f


def q_raw(v: float, frac: int) -> int:
    """round(v 2^frac), ties up, saturated -- exactly smfc_from_double_q of smfc_fix_host.h."""
    if math.isnan(v):
        return 0
    y = v * 2.0**frac
    if y >= Q_MAX:
        return Q_MAX
    if y <= -Q_MAX:
        return -Q_MAX
    return math.floor(y + 0.5)


def _mul(a: float, b: float) -> float:
    return 0.0 if a == 0.0 or b == 0.0 else a * b


@dataclass(frozen=True)
class QVal:
    """A lowered expression: C code, fraction bits and the value interval."""

    code: str
    frac: int
    lo: float
    hi: float
    literal: float | None = None

    @property
    def fmt(self) -> dict[str, Any]:
        return {"frac": self.frac, "q": q_name(self.frac), "range": [_js(self.lo), _js(self.hi)]}


def _js(v: float) -> float | str:
    return v if math.isfinite(v) else ("inf" if v > 0 else "-inf")


def _clamp_iv(lo: float, hi: float, frac: int) -> tuple[float, float]:
    m = limit(frac)
    return max(-m, min(lo, m)), max(-m, min(hi, m))


def _fmt_literal(v: float) -> str:
    return f"{v!r}"


class Lowerer:
    """Lowers the plan's expression trees; holds the formats of every named value."""

    def __init__(self, plan: Plan) -> None:
        self.plan = plan
        self.refs: dict[str, dict[str, QVal]] = {"in": {}, "param": {}, "state": {}, "sig": {}}
        self.warnings: list[str] = []
        for kind, section in (("in", "inputs"), ("param", "parameters"), ("state", "states")):
            for q in plan[section]:
                lo, hi = float(q["min"]), float(q["max"])
                f = frac_for(lo, hi)
                if max(abs(lo), abs(hi)) > limit(f) and math.isfinite(max(abs(lo), abs(hi))):
                    self.warnings.append(f"{section[:-1]} {q['name']}: declared range [{lo!r}, "
                                         f"{hi!r}] exceeds {q_name(f)}; saturates at "
                                         f"+-{limit(f):.6g}")
                clo, chi = _clamp_iv(lo, hi, f)
                self.refs[kind][q["name"]] = QVal(STEP_ACCESS[kind].format(q["name"]), f, clo, chi)

    # -- helpers ----------------------------------------------------------------------------
    def literal(self, v: float, frac: int | None = None) -> QVal:
        f = max_frac(v) if frac is None else frac
        if f < 0:
            raise DescriptionError("literal", v, "does not fit a 32-bit fixed-point format")
        raw = q_raw(v, f)
        real = raw / 2.0**f
        code = f"{raw}" if raw >= 0 else f"({raw})"
        return QVal(f"{code} /* {_fmt_literal(v)} */", f, real, real, literal=v)

    @staticmethod
    def cvt(x: QVal, frac: int) -> str:
        """C of x in another format (saturating, rounded)."""
        return x.code if x.frac == frac else f"smfc_cvt_q({x.code}, {x.frac - frac})"

    def _node(self, code: str, frac: int, lo: float, hi: float) -> QVal:
        clo, chi = _clamp_iv(lo, hi, frac)
        return QVal(code, frac, clo, chi)

    # -- the lowering -----------------------------------------------------------------------
    def expr(self, t: list) -> QVal:
        k = t[0]
        if k == "num":
            return self.literal(float(t[1]))
        if k in self.refs:
            try:
                return self.refs[k][t[1]]
            except KeyError:
                raise DescriptionError(f"expression.{k}", t[1], "unknown name") from None
        if k == "mul":
            return self._mul(t[1], t[2])
        args = [self.expr(a) for a in t[1:]]
        if k in ("add", "sub") and len(args) == 2:
            a, b = args
            if k == "add":
                lo, hi = a.lo + b.lo, a.hi + b.hi
            else:
                lo, hi = a.lo - b.hi, a.hi - b.lo
            fr = frac_for(lo, hi)
            m = max(a.frac, b.frac)
            return self._node(f"smfc_{k}_q({a.code}, {m - a.frac}, {b.code}, {m - b.frac}, "
                              f"{m - fr})", fr, lo, hi)
        if k == "div" and len(args) == 2:
            a, b = args
            if b.lo <= 0.0 <= b.hi:
                lo, hi = -math.inf, math.inf
            else:
                qs = [a.lo / b.lo, a.lo / b.hi, a.hi / b.lo, a.hi / b.hi]
                lo, hi = min(qs), max(qs)
            fr = frac_for(lo, hi)
            return self._node(f"smfc_div_q({a.code}, {b.code}, {fr + b.frac - a.frac})", fr,
                              lo, hi)
        if k == "neg" and len(args) == 1:
            a = args[0]
            if a.literal is not None:
                return self.literal(-a.literal, a.frac)
            return QVal(f"smfc_neg_q({a.code})", a.frac, -a.hi, -a.lo)
        if k == "abs" and len(args) == 1:
            a = args[0]
            lo = 0.0 if a.lo <= 0.0 <= a.hi else min(abs(a.lo), abs(a.hi))
            return QVal(f"smfc_abs_q({a.code})", a.frac, lo, max(abs(a.lo), abs(a.hi)))
        if k == "sign" and len(args) == 1:
            a = args[0]
            return QVal(f"smfc_sign_q({a.code}, {1 << UNIT_FRAC})", UNIT_FRAC,
                        -1.0 if a.lo < 0 else (0.0 if a.hi >= 0 else -1.0),
                        1.0 if a.hi > 0 else 0.0)
        if k == "sat" and len(args) == 1:
            a = args[0]
            return QVal(f"smfc_sat_q({a.code}, {1 << a.frac}, {a.frac - UNIT_FRAC})", UNIT_FRAC,
                        max(-1.0, min(a.lo, 1.0)), max(-1.0, min(a.hi, 1.0)))
        if k in ("sin", "cos") and len(args) == 1:
            a = args[0]
            return QVal(f"smfc_{k}_q({a.code}, {a.frac}u)", UNIT_FRAC, -1.0, 1.0)
        if k == "tanh" and len(args) == 1:
            a = args[0]
            return QVal(f"smfc_tanh_q({a.code}, {a.frac}u)", UNIT_FRAC, math.tanh(a.lo),
                        math.tanh(a.hi))
        if k == "exp" and len(args) == 1:
            a = args[0]
            lo = math.exp(a.lo) if a.lo < 700 else math.inf
            hi = math.exp(a.hi) if a.hi < 700 else math.inf
            fr = frac_for(lo, hi)
            return self._node(f"smfc_exp_q({a.code}, {a.frac}u, {fr}u)", fr, lo, hi)
        if k == "sqrt" and len(args) == 1:
            a = args[0]
            lo, hi = math.sqrt(max(a.lo, 0.0)), math.sqrt(max(a.hi, 0.0))
            fr = frac_for(lo, hi)
            return self._node(f"smfc_sqrt_q({a.code}, {a.frac}u, {fr}u)", fr, lo, hi)
        if k in ("min", "max") and len(args) == 2:
            a, b = args
            f = min if k == "min" else max
            lo, hi = f(a.lo, b.lo), f(a.hi, b.hi)
            fr = frac_for(lo, hi)
            m = max(a.frac, b.frac)
            return self._node(f"smfc_{k}_q({a.code}, {m - a.frac}, {b.code}, {m - b.frac}, "
                              f"{m - fr})", fr, lo, hi)
        if k == "clip" and len(args) == 3:
            return self.clip(*args)
        raise DescriptionError("expression.op", k, "unknown operator or wrong arity for the "
                               "fixed-point backend")

    def clip(self, x: QVal, lo: QVal, hi: QVal, frac: int | None = None) -> QVal:
        rlo = min(max(x.lo, lo.lo), hi.lo)
        rhi = min(max(x.hi, lo.hi), hi.hi)
        fr = frac_for(rlo, rhi) if frac is None else frac
        m = max(x.frac, lo.frac, hi.frac)
        return self._node(f"smfc_clip_q({x.code}, {m - x.frac}, {lo.code}, {m - lo.frac}, "
                          f"{hi.code}, {m - hi.frac}, {m - fr})", fr, rlo, rhi)

    def _mul(self, ta: list, tb: list) -> QVal:
        # a literal factor is given its format last, as fine as the shift range allows
        lit_a, lit_b = ta[0] == "num", tb[0] == "num"
        if lit_a and lit_b:
            return self.literal(float(ta[1]) * float(tb[1]))
        if lit_a or lit_b:
            other = self.expr(tb if lit_a else ta)
            v = float((ta if lit_a else tb)[1])
            lo, hi = sorted((_mul(v, other.lo), _mul(v, other.hi)))
            fr = frac_for(lo, hi)
            fl = max_frac(v, cap=min(62 - other.frac + fr, 60))
            c = self.literal(v, fl)
            a, b = (c, other) if lit_a else (other, c)
        else:
            a, b = self.expr(ta), self.expr(tb)
            ps = [_mul(a.lo, b.lo), _mul(a.lo, b.hi), _mul(a.hi, b.lo), _mul(a.hi, b.hi)]
            lo, hi = min(ps), max(ps)
            fr = frac_for(lo, hi)
        sh = a.frac + b.frac - fr
        if not -31 <= sh <= 62:
            raise DescriptionError("expression.mul", sh, "shift out of range (internal)")
        return self._node(f"smfc_mul_q({a.code}, {b.code}, {sh})", fr, lo, hi)

    def define(self, name: str, v: QVal) -> QVal:
        """Name a value (a step target): later references read ``sig_<name>``."""
        ref = QVal(STEP_ACCESS["sig"].format(name), v.frac, v.lo, v.hi)
        self.refs["sig"][name] = ref
        return ref


# -- fuzzy systems ------------------------------------------------------------------------------
_QMF = {"trap": "SMFC_MF_TRAP", "lshoulder": "SMFC_MF_LSHOULDER",
        "rshoulder": "SMFC_MF_RSHOULDER", "gauss": "SMFC_MF_GAUSS",
        "bell": "SMFC_MF_BELL", "sigmoid": "SMFC_MF_SIGMOID"}
#: interval type-2 MF kinds of the fixed-point engine (c_runtime/smfc_fzx_q.h)
_QMF_IT2 = {"it2_gmean": "SMFC_MF_IT2_GMEAN", "it2_gsigma": "SMFC_MF_IT2_GSIGMA",
            "it2_twidth": "SMFC_MF_IT2_TWIDTH", "it2_tcentre": "SMFC_MF_IT2_TCENTRE",
            "it2_ellip": "SMFC_MF_IT2_ELLIP"}
#: MF kinds the fixed-point backend refuses, and why (none today: kept for new kinds)
_REFUSED: dict[str, str] = {}
#: fraction bits of a pow exponent (2b, a1, a2) at most: smfc_mul_log2_q takes fp <= 62
POW_FRAC_MAX = 62
#: t-norms and reducers of the fixed-point engine
QTNORMS = {"prod": "SMFC_TNORM_PROD", "min": "SMFC_TNORM_MIN"}
QREDUCERS = {"km": "SMFC_TR_KM", "ekm": "SMFC_TR_EKM", "iasc": "SMFC_TR_IASC",
             "eiasc": "SMFC_TR_EIASC", "sortfree": "SMFC_TR_SORTFREE", "nt": "SMFC_TR_NT",
             "bmm": "SMFC_TR_BMM", "first_order": "SMFC_TR_FIRST_ORDER", "wm": "SMFC_TR_WM"}
#: guard bits of the first-order TSK rule outputs (SMFC_TSK_GUARD_Q of smfc_fuzzy_q.h)
TSK_GUARD = 8
#: the IT2 reducers keep max|c| n below this (exact int64 sums, smfc_tr_q.h)
IT2_SUM_LIMIT = 2**31


def _points(kind: str, c: list[float]) -> list[float]:
    """The MF's breakpoints / centres (what the input format must represent)."""
    if kind == "trap":
        return [c[0], c[1]]
    if kind == "lshoulder":
        return [c[0], c[0] - 1.0 / c[1]]
    if kind == "rshoulder":
        return [c[0], c[0] + 1.0 / c[1]]
    if kind in ("gauss", "it2_gsigma"):
        return [c[0]]
    if kind == "sigmoid":
        return [c[1]]
    if kind == "bell":
        return [c[0]]
    if kind == "it2_ellip":
        return [c[0] - 1.0 / c[1], c[0] + 1.0 / c[1]]
    if kind == "it2_gmean":
        return [c[0], c[1]]
    if kind == "it2_twidth":
        return [c[0] - 1.0 / c[2], c[0] + 1.0 / c[2]]
    if kind == "it2_tcentre":
        return [c[0] - 1.0 / c[3], c[1] + 1.0 / c[3]]
    return []


def _coef(k: float, fx: int, target: int, where: str, spare: int = 0) -> tuple[int, int]:
    """(raw, shift) so that (d_raw * raw) >> shift has ``target`` fraction bits for a
    difference d with fx fraction bits; as many significant bits as fit (``spare`` bits
    fewer: |raw| < 2^(31 - spare))."""
    fk = max_frac(k, cap=62 - fx + target) - spare
    if fx + fk - target < 0:
        fk = target - fx
        if abs(k) * 2.0**fk > Q_MAX:
            raise DescriptionError(where, k, f"too steep for the input format {q_name(fx)}")
    sh = fx + fk - target
    if sh > 62:
        raise DescriptionError(where, k, "coefficient too small for fixed point")
    return q_raw(k, fk), sh


def _gauss_coef(k: float, fx: int, w: str) -> tuple[int, int]:
    """s = sqrt(k log2 e) so that z = |x - m| s (Q3.29) gives exp(-(x-m)^2 k) = 2^-(z^2)."""
    return _coef(math.sqrt(k * LOG2E), fx, 29, w, spare=1)


def _pow_exp(v: float, w: str) -> tuple[int, int]:
    """(raw, fraction bits) of a pow exponent v > 0 (31 significant bits)."""
    if not (v > 0.0 and math.isfinite(v)):
        raise DescriptionError(w, v, "a pow exponent must be finite and > 0")
    f = max_frac(v, cap=POW_FRAC_MAX)
    if f < 0:
        raise DescriptionError(w, v, "pow exponent too large for fixed point")
    raw = q_raw(v, f)
    if raw < 1:
        raise DescriptionError(w, v, "pow exponent too small for fixed point")
    return raw, f


def _i32(v: int) -> int:
    """The int32 with the bit pattern of the low 32 bits of v."""
    v &= 0xFFFFFFFF
    return v - 2**32 if v >= 2**31 else v


def _lower_mf(kind: str, c: list[float], fx: int, w: str) -> tuple[list[int], list[int]]:
    """(p[4], sh[2]) of one MF in the input format fx (layout: c_runtime/smfc_fuzzy_q.h and
    smfc_fzx_q.h)."""
    if kind == "trap":
        ka, sa = _coef(c[2], fx, UNIT_FRAC, w)
        kd, sd = _coef(c[3], fx, UNIT_FRAC, w)
        return [q_raw(c[0], fx), q_raw(c[1], fx), ka, kd], [sa, sd]
    if kind in ("lshoulder", "rshoulder"):
        k, s = _coef(c[1], fx, UNIT_FRAC, w)
        return [q_raw(c[0], fx), k, 0, 0], [s, 0]
    if kind == "gauss":
        k, s = _gauss_coef(c[1], fx, w)
        return [q_raw(c[0], fx), k, 0, 0], [s, 0]
    if kind == "bell":  # 1 / (1 + |(x - c) ia|^(2b)), coeffs c, ia, 2b
        p2b, fp = _pow_exp(c[2], w)
        if not c[1] > 0.0:
            raise DescriptionError(w, c[1], "bell: 1/a must be > 0")
        off = round((math.log2(c[1]) - fx) * 2.0**32)  # log2(1/a) - fx, Q32.32
        return [q_raw(c[0], fx), off >> 32, _i32(off), p2b], [fp, 0]
    if kind == "it2_ellip":  # c, 1/d, a1, 1/a1, a2, 1/a2: c and d on the input's grid
        d = q_raw(1.0 / c[1], fx)
        if d < 1:
            raise DescriptionError(w, 1.0 / c[1], f"elliptic half-width below the input "
                                   f"resolution of {q_name(fx)}")
        a1, f1 = _pow_exp(c[2], w)
        a2, f2 = _pow_exp(c[4], w)
        return [q_raw(c[0], fx), d, a1, a2], [f1, f2]
    if kind == "sigmoid":  # 1 / (1 + exp(-a (x - m))), coeffs a, m
        k, s = _coef(c[0] * LOG2E, fx, 32, w, spare=1)
        return [q_raw(c[1], fx), k, 0, 0], [s, 0]
    if kind == "it2_gmean":  # m1, m2, mid, k
        k, s = _gauss_coef(c[3], fx, w)
        return [q_raw(c[0], fx), q_raw(c[1], fx), q_raw(c[2], fx), k], [s, 0]
    if kind == "it2_gsigma":  # m, k_lo, k_hi
        k1, s1 = _gauss_coef(c[1], fx, w)
        k2, s2 = _gauss_coef(c[2], fx, w)
        return [q_raw(c[0], fx), k1, k2, 0], [s1, s2]
    if kind == "it2_twidth":  # c, 1/d1, 1/d2
        k1, s1 = _coef(c[1], fx, UNIT_FRAC, w)
        k2, s2 = _coef(c[2], fx, UNIT_FRAC, w)
        return [q_raw(c[0], fx), k1, k2, 0], [s1, s2]
    if kind == "it2_tcentre":  # c1, c2, mid, 1/d
        k, s = _coef(c[3], fx, UNIT_FRAC, w)
        return [q_raw(c[0], fx), q_raw(c[1], fx), q_raw(c[2], fx), k], [s, 0]
    raise DescriptionError(w, kind, "internal: unknown MF kind")


def _inputs(fs: dict, where: str, kinds: dict[str, str]) -> list[dict[str, Any]]:
    """Input formats (covering the range and every breakpoint) and MF tables."""
    inputs = []
    for inp in fs["inputs"]:
        pts = [float(v) for v in inp["range"]]
        for label, mf in zip(inp["labels"], inp["mfs"]):
            w = f"{where}.inputs[{inp['name']}].mfs[{label}].kind"
            if mf["kind"] in _REFUSED:
                raise DescriptionError(w, mf["kind"], "not in the fixed-point backend: "
                                       + _REFUSED[mf["kind"]])
            if mf["kind"] not in kinds:
                raise DescriptionError(w, mf["kind"], f"fixed point supports {tuple(kinds)}")
            pts += _points(mf["kind"], [float(c) for c in mf["coeffs"]])
        r = max(abs(p) for p in pts)
        fx = frac_for(-r, r)
        if r > limit(fx):
            raise DescriptionError(f"{where}.inputs[{inp['name']}]", r,
                                   "MF breakpoints exceed the fixed-point range")
        mfs = []
        for label, mf in zip(inp["labels"], inp["mfs"]):
            c = [float(v) for v in mf["coeffs"]]
            w = f"{where}.inputs[{inp['name']}].mfs[{label}]"
            p, sh = _lower_mf(mf["kind"], c, fx, w)
            mfs.append({"label": label, "kind": kinds[mf["kind"]], "p": p, "sh": sh,
                        "text": f"{mf['kind']}{tuple(c)!r}"})
        inputs.append({"name": inp["name"], "range": inp["range"], "frac": fx, "mfs": mfs})
    return inputs


def _wavg_frac(lo: float, hi: float, n: int) -> int:
    """The finest format of a weighted average of values in [lo, hi] with n Q2.30 firings
    whose sums stay exact: n 2^30 (max|v| 2^f + 1) < 2^63."""
    fy = frac_for(lo, hi)
    rmax = max(abs(lo), abs(hi))
    while fy > 0 and n * 2.0**30 * (rmax * 2.0**fy + 1.0) >= 2.0**63:
        fy -= 1
    return fy


def fuzzy_system(fs: dict, arg_ranges: list[tuple[float, float]] | None = None) -> dict[str, Any]:
    """Formats and integer tables of one type-1 weighted-average system (zero-order or
    first-order TSK). A first-order row y_i = c0 + sum a_j x_j is bounded with x_j over
    ``arg_ranges`` (default: the whole input format)."""
    where = f"fuzzy_system[{fs['name']}]"
    if fs.get("type") != "t1_wavg":
        raise DescriptionError(f"{where}.type", fs.get("type"), "not a type-1 system")
    order = int(fs.get("order", 0))
    inputs = _inputs(fs, where, _QMF)
    n = len(fs["antecedents"])
    nf = float(fs["no_fire"])
    if not order:
        cons = [float(c) for c in fs["consequents"]]
        lo, hi = min(cons + [nf]), max(cons + [nf])
        fy = _wavg_frac(lo, hi, n)
        return {"inputs": inputs, "frac": fy, "lo": lo, "hi": hi, "order": 0,
                "cons": [q_raw(c, fy) for c in cons], "no_fire": q_raw(nf, fy)}
    rows = [[float(v) for v in r] for r in fs["consequents"]]
    xr = []
    for j, inp in enumerate(inputs):
        m = limit(inp["frac"])
        a, b = arg_ranges[j] if arg_ranges else (-m, m)
        xr.append((max(-m, a), min(m, b)))
    bounds = []
    for r in rows:
        blo = bhi = r[0]
        for a, (xl, xh) in zip(r[1:], xr):
            blo += min(_mul(a, xl), _mul(a, xh))
            bhi += max(_mul(a, xl), _mul(a, xh))
        bounds.append((blo, bhi))
    lo = min([b[0] for b in bounds] + [nf])
    hi = max([b[1] for b in bounds] + [nf])
    fy = _wavg_frac(lo, hi, n)
    if max(abs(lo), abs(hi)) > limit(fy):
        raise DescriptionError(f"{where}.consequents", [lo, hi], "first-order rule outputs "
                               "exceed the fixed-point range")
    facc = fy + TSK_GUARD
    shifts, cols = [], []
    for j, inp in enumerate(inputs):
        amax = max(abs(r[1 + j]) for r in rows)
        fa = max_frac(amax, cap=62 - inp["frac"] + facc)
        sh = fa + inp["frac"] - facc
        if sh < 0:
            raise DescriptionError(f"{where}.consequents", amax, "first-order coefficient too "
                                   "large for fixed point")
        shifts.append(sh)
        cols.append(fa)
    raw_rows = [[q_raw(r[0], fy)] + [q_raw(a, fa) for a, fa in zip(r[1:], cols)] for r in rows]
    lim = min(Q_MAX, q_raw(max(abs(lo), abs(hi)), fy) + 1)
    return {"inputs": inputs, "frac": fy, "lo": lo, "hi": hi, "order": 1,
            "cons": [row[0] for row in raw_rows], "rows": raw_rows, "tsk_sh": shifts,
            "tsk_frac": cols, "tsk_lim": lim, "no_fire": q_raw(nf, fy)}


def it2_system(fs: dict) -> dict[str, Any]:
    """Formats and integer tables of one interval type-2 system: Q2.30 grades and firings,
    consequents in the finest format with max|c| n < 2^31 (exact reducer sums)."""
    where = f"fuzzy_system[{fs['name']}]"
    if fs.get("type") != "it2":
        raise DescriptionError(f"{where}.type", fs.get("type"), "not an IT2 system")
    if fs["reducer"] not in QREDUCERS:
        raise DescriptionError(f"{where}.reducer", fs["reducer"], f"must be one of "
                               f"{tuple(QREDUCERS)}")
    inputs = _inputs(fs, where, {**_QMF, **_QMF_IT2})
    c_lo = [float(c) for c in fs["c_lo"]]
    c_hi = [float(c) for c in fs["c_hi"]]
    nf = float(fs["no_fire"])
    n = len(c_lo)
    lo, hi = min(c_lo + c_hi + [nf]), max(c_lo + c_hi + [nf])
    rmax = max(abs(lo), abs(hi))
    fy = frac_for(lo, hi)
    while fy > 0 and n * (rmax * 2.0**fy + 1.0) >= IT2_SUM_LIMIT:
        fy -= 1
    if n * (rmax * 2.0**fy + 1.0) >= IT2_SUM_LIMIT:
        raise DescriptionError(f"{where}.consequents", rmax, f"{n} rules with consequents up to "
                               "this magnitude do not fit the fixed-point reducers")
    return {"inputs": inputs, "frac": fy, "lo": lo, "hi": hi,
            "c_lo": [q_raw(c, fy) for c in c_lo], "c_hi": [q_raw(c, fy) for c in c_hi],
            "no_fire": q_raw(nf, fy), "q": q_raw(float(fs["q"]), UNIT_FRAC),
            "reducer": QREDUCERS[fs["reducer"]], "reducer_name": fs["reducer"]}


def formats(plan: Plan) -> dict[str, Any]:
    """The per-value formats of ``plan`` (what ``numeric.json`` holds)."""
    from .render_q import lower_plan

    return lower_plan(plan)["report"]
