"""The fixed-point backend (numeric ``"q16.16"``): formats, tables and C of every IR operation.

From the plan alone (declared ranges of inputs, parameters and states; MF breakpoints and
consequents of the fuzzy systems) it derives, by the catalogue's interval rules in step order,
the format of every value of the step IR, and prints every operation as one call of
``c_runtime/smfc_fix.h`` with the shift amounts as constants. Nothing is retyped: the formats
are a function of the plan and are written next to the C as ``numeric.json``.

Format rules:

* a value is an ``smfc_q`` (``int32_t``) raw r with ``f`` fraction bits, value = r / 2^f, ``Q(32-f).f``;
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

from .. import catalog
from ..errors import DescriptionError
from ..ir import Alias, Commit, FuzzyEval, Let, OutputIR, StepIR, Val
from ..plan import FuzzySystem, Plan, Quantity
from .base import (
    COMMON_RUNTIME,
    Backend,
    Line,
    Printer,
    c_name,
    comment,
    consequent_order,
    domain_check,
    mamdani_tables,
    uses_rules,
)

DEFAULT_FRAC = 16
MAX_FRAC = 30
Q_MAX = 2**31 - 1
#: fraction bits of grades, firings, sin, cos, tanh, sign and sat results
UNIT_FRAC = 30
LOG2E = 1.0 / math.log(2.0)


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
    f, e = math.frexp(r)  # r = f 2^e, 1/2 <= f < 1: ceil(log2 r) exactly (log2 rounds);
    m = e - 1 if f == 0.5 else e  # r = 0: f = e = 0, hence MAX_FRAC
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
    """round(v 2^frac), ties up, saturated -- exactly smfc_q_from_double of smfc_fix_host.h."""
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


# -- fuzzy systems ------------------------------------------------------------------------------
#: fraction bits of a pow exponent (2b, a1, a2) at most: smfc_q_mul_log2 takes fp <= 62
POW_FRAC_MAX = 62
#: guard bits of the first-order TSK rule outputs (SMFC_QTSK_GUARD of smfc_fzx_q.h)
TSK_GUARD = 8
#: the IT2 reducers keep max|c| n below this (exact int64 sums, smfc_tr_q.h)
IT2_SUM_LIMIT = 2**31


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


def _inputs(fs: FuzzySystem, where: str) -> list[dict[str, Any]]:
    """Input formats (covering the range and every breakpoint) and MF tables."""
    inputs = []
    for inp in fs.inputs:
        pts = [float(v) for v in inp.range]
        for mf in inp.mfs:
            pts += catalog.MF_KINDS[mf.kind].points(mf.coeffs)
        r = max(abs(p) for p in pts)
        fx = frac_for(-r, r)
        if r > limit(fx):
            raise DescriptionError(f"{where}.inputs[{inp.name}]", r,
                                   "MF breakpoints exceed the fixed-point range")
        mfs = []
        for label, mf in zip(inp.labels, inp.mfs):
            w = f"{where}.inputs[{inp.name}].mfs[{label}]"
            p, sh = _lower_mf(mf.kind, list(mf.coeffs), fx, w)
            mfs.append({"label": label, "kind": catalog.MF_KINDS[mf.kind].enum, "p": p, "sh": sh,
                        "written": mf.written})
        inputs.append({"name": inp.name, "range": inp.range, "frac": fx, "mfs": mfs})
    return inputs


def _sum_frac(lo: float, hi: float, n: int, limit: float, where: str, what: str) -> int:
    """The finest format f (at most frac_for(lo, hi), at least 0) of values in [lo, hi] with
    n (max|v| 2^f + 1) < ``limit``; a DescriptionError naming ``where`` when even f = 0 fails."""
    rmax = max(abs(lo), abs(hi))
    fy = frac_for(lo, hi)
    while fy > 0 and n * (rmax * 2.0**fy + 1.0) >= limit:
        fy -= 1
    if n * (rmax * 2.0**fy + 1.0) >= limit:
        raise DescriptionError(f"{where}.consequents", rmax, f"{n} rules with consequents up to "
                               f"this magnitude do not fit {what}")
    return fy


def _wavg_frac(lo: float, hi: float, n: int, where: str = "fuzzy_system") -> int:
    """The finest format of a weighted average of values in [lo, hi] with n Q2.30 firings
    whose sums stay exact: n 2^30 (max|v| 2^f + 1) < 2^63."""
    return _sum_frac(lo, hi, n, 2.0**(63 - 30), where, "the fixed-point weighted average")


def fuzzy_system(fs: FuzzySystem, arg_ranges: list[tuple[float, float]] | None = None) -> dict[str, Any]:
    """Formats and integer tables of one type-1 weighted-average system (zero-order or
    first-order TSK). A first-order row y_i = c0 + sum a_j x_j is bounded with x_j over
    ``arg_ranges`` (default: the whole input format)."""
    where = f"fuzzy_system[{fs.name}]"
    if fs.it2:
        raise DescriptionError(f"{where}.type", fs.type, "not a type-1 system")
    order = fs.order
    inputs = _inputs(fs, where)
    n = fs.n_rules
    nf = fs.no_fire
    if not order:
        cons = [float(c) for c in fs.consequents]
        lo, hi = min(cons + [nf]), max(cons + [nf])
        fy = _wavg_frac(lo, hi, n, where)
        return {"inputs": inputs, "frac": fy, "lo": lo, "hi": hi, "order": 0,
                "cons": [q_raw(c, fy) for c in cons], "no_fire": q_raw(nf, fy)}
    rows = [[float(v) for v in r] for r in fs.consequents]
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
    fy = _wavg_frac(lo, hi, n, where)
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


def it2_system(fs: FuzzySystem, runtime: tuple[float, float] | None = None) -> dict[str, Any]:
    """Formats and integer tables of one interval type-2 system: Q2.30 grades and firings,
    consequents in the finest format with max|c| n < 2^31 (exact reducer sums). ``runtime``:
    the hull of the consequents its evaluations read at run time (from the step IR's
    intervals: the states' bounds), which the format covers too."""
    where = f"fuzzy_system[{fs.name}]"
    if not fs.it2:
        raise DescriptionError(f"{where}.type", fs.type, "not an IT2 system")
    inputs = _inputs(fs, where)
    c_lo = list(fs.c_lo)
    c_hi = list(fs.c_hi)
    nf = fs.no_fire
    lo, hi = min(c_lo + c_hi + [nf, *(runtime or ())]), max(c_lo + c_hi + [nf, *(runtime or ())])
    fy = _reducer_frac(lo, hi, len(c_lo), where)
    return {"inputs": inputs, "frac": fy, "lo": lo, "hi": hi,
            "c_lo": [q_raw(c, fy) for c in c_lo], "c_hi": [q_raw(c, fy) for c in c_hi],
            "no_fire": q_raw(nf, fy), "q": q_raw(fs.q, UNIT_FRAC)}


def _reducer_frac(lo: float, hi: float, n: int, where: str) -> int:
    """The finest output format with n max|c| < 2^31 (exact fixed-point reducer sums)."""
    return _sum_frac(lo, hi, n, IT2_SUM_LIMIT, where, "the fixed-point reducers")


def mamdani_system(fs: FuzzySystem) -> dict[str, Any]:
    """Formats and integer tables of one Mamdani system (c_runtime/smfc_mam_q.h): Q2.30 output
    grades at the samples, the output format (IT2: the samples are the reducer's consequents),
    lo in it and dx with 31 significant bits; for the sum aggregation the shift s with
    2^s >= n_rules that keeps the summed grades within Q2.30."""
    where = f"fuzzy_system[{fs.name}]"
    out = fs.output
    assert out is not None
    nf = fs.no_fire
    lo, hi = min(out.range[0], nf), max(out.range[1], nf)
    fy = _reducer_frac(lo, hi, fs.resolution, where) if fs.it2 else frac_for(lo, hi)
    fdx = max_frac(fs.step, cap=fy + 31)
    if fdx < fy:
        raise DescriptionError(f"{where}.output.range", list(out.range),
                               "sample spacing too large for fixed point")
    return {"inputs": _inputs(fs, where), "frac": fy, "lo": lo, "hi": hi,
            "lo_raw": q_raw(out.range[0], fy),
            "dx": q_raw(fs.step, fdx), "dx_frac": fdx, "dx_sh": fdx - fy,
            "no_fire": q_raw(nf, fy), "q": q_raw(fs.q, UNIT_FRAC),
            "agg_shift": (fs.n_rules - 1).bit_length() if fs.aggregation == "sum" else 0}


def system_tables(fs: FuzzySystem, runtime: tuple[float, float] | None = None) -> dict[str, Any]:
    """Formats and integer tables of one fuzzy system of the plan (``runtime``: it2_system)."""
    if fs.mamdani:
        return mamdani_system(fs)
    return it2_system(fs, runtime) if fs.it2 else fuzzy_system(fs)


def runtime_hulls(ir: StepIR) -> dict[str, tuple[float, float]]:
    """Per system, the hull of the intervals of the evaluations with run-time consequents."""
    out: dict[str, tuple[float, float]] = {}
    for st in ir.statements():
        if isinstance(st, FuzzyEval) and st.cons:
            lo, hi = out.get(st.system.name, st.result.interval)
            out[st.system.name] = (min(lo, st.result.interval[0]), max(hi, st.result.interval[1]))
    return out


#: the C function of every fixed-point operation (c_runtime/smfc_fix.h)
def qfn(op: str) -> str:
    return f"smfc_{op}_q"


class FixedPrinter(Printer):
    """Formats of every value of one step IR and the C of its operations."""

    backend: FixedBackend

    def __init__(self, backend: FixedBackend, ir: StepIR) -> None:
        super().__init__(backend, ir)
        plan = ir.plan
        self._args: dict[int, list[str]] = {}
        self.warnings: list[str] = []
        self.vals: dict[tuple[str, str], QVal] = {}
        self.members: dict[str, dict[str, QVal]] = {"in": {}, "param": {}, "state": {}, "out": {}}
        for kind, qs in (("in", plan.inputs), ("param", plan.parameters), ("state", plan.states)):
            for q in qs:
                f = frac_for(q.min, q.max)
                r = max(abs(q.min), abs(q.max))
                if r > limit(f) and math.isfinite(r):
                    section = {"in": "input", "param": "parameter", "state": "state"}[kind]
                    self.warnings.append(f"{section} {q.name}: declared range [{q.min!r}, "
                                         f"{q.max!r}] exceeds {q_name(f)}; saturates at "
                                         f"+-{limit(f):.6g}")
                clo, chi = _clamp_iv(q.min, q.max, f)
                v = QVal(c_name(Val(kind, q.name, (q.min, q.max))), f, clo, chi)
                self.vals[(kind, q.name)] = v
                self.members[kind][q.name] = v
        hulls = runtime_hulls(ir)
        self.systems = {fs.name: system_tables(fs, hulls.get(fs.name)) for fs in plan.fuzzy_systems}
        self._cons: dict[int, list[tuple[str, str]]] = {}
        self.lines: dict[int, list[Line]] = {}
        self.signal_formats: dict[str, dict[str, Any]] = {}
        self.out_code: dict[str, tuple[list[Line], str, str]] = {}
        for sig in ir.signals:
            for st in sig.stmts:
                self.lines[id(st)] = self._fuzzy(st) if isinstance(st, FuzzyEval) else self._stmt(st)
        for o in ir.outputs:
            lines = [ln for st in o.stmts for ln in self._stmt(st)]
            v = self.get(o.value)
            self.members["out"][o.name] = v
            self.out_code[o.name] = (lines, v.code, q_name(v.frac))
        for st in ir.updates:
            self.lines[id(st)] = self._stmt(st)

    # -- values ---------------------------------------------------------------------------------
    def get(self, v: Val) -> QVal:
        if v.value is not None:
            return self.literal(v.value)
        return self.vals[(v.kind, v.name)]

    @staticmethod
    def literal(v: float, frac: int | None = None) -> QVal:
        f = max_frac(v) if frac is None else frac
        if f < 0:
            raise DescriptionError("literal", v, "does not fit a 32-bit fixed-point format")
        raw = q_raw(v, f)
        real = raw / 2.0**f
        code = f"{raw}" if raw >= 0 else f"({raw})"
        return QVal(f"{code} /* {v!r} */", f, real, real, literal=v)

    @staticmethod
    def cvt(x: QVal, frac: int) -> str:
        """C of x in another format (saturating, rounded)."""
        return x.code if x.frac == frac else f"{qfn('cvt')}({x.code}, {x.frac - frac})"

    @staticmethod
    def _node(code: str, frac: int, lo: float, hi: float) -> QVal:
        clo, chi = _clamp_iv(lo, hi, frac)
        return QVal(code, frac, clo, chi)

    def _define(self, v: Val, q: QVal) -> QVal:
        """Name value ``v`` (later statements read its C name) with the format of ``q``."""
        ref = QVal(c_name(v), q.frac, q.lo, q.hi)
        self.vals[(v.kind, v.name)] = ref
        if v.kind == "sig":
            self.signal_formats[v.name] = ref.fmt
        return ref

    def _emit(self, v: Val, q: QVal, note: str = "") -> list[Line]:
        """The declaration of ``v`` computed as ``q``; a folded literal temporary needs none."""
        if v.kind == "tmp" and q.literal is not None:
            self.vals[(v.kind, v.name)] = q
            return []
        ref = self._define(v, q)
        fmt = f"{q_name(q.frac)} in [{q.lo:.9g}, {q.hi:.9g}]"
        return [Line(f"const smfc_q {ref.code} = {q.code};", f"{note}; {fmt}" if note else fmt)]

    # -- operations -----------------------------------------------------------------------------
    def _stmt(self, st: Let | Alias) -> list[Line]:
        if isinstance(st, Alias):
            return self._emit(st.result, self.get(st.source), st.comment)
        op = catalog.OPS[st.op]
        check = [domain_check(op, self.get(st.args[0]).code, "_q")] if op.domain else []
        return check + self._emit(st.result, self.op(st), st.comment)

    def op(self, st: Let) -> QVal:
        """Format and C of one operation (the catalogue's interval rule on the operands'
        representable intervals)."""
        k = st.op
        if k == "mul":
            return self._mul(st.args[0], st.args[1])
        args = [self.get(a) for a in st.args]
        rule = catalog.OPS[k].interval
        if k in ("add", "sub", "min", "max"):
            a, b = args
            lo, hi = rule((a.lo, a.hi), (b.lo, b.hi))
            fr = frac_for(lo, hi)
            m = max(a.frac, b.frac)
            return self._node(f"{qfn(k)}({a.code}, {m - a.frac}, {b.code}, {m - b.frac}, "
                              f"{m - fr})", fr, lo, hi)
        if k == "div":
            a, b = args
            lo, hi = rule((a.lo, a.hi), (b.lo, b.hi))
            fr = frac_for(lo, hi)
            return self._node(f"{qfn('div')}({a.code}, {b.code}, {fr + b.frac - a.frac})", fr, lo, hi)
        if k == "clip":
            return self.clip(args[0], args[1], args[2])
        if k in catalog.COMPARISONS:
            a, b = args
            m = max(a.frac, b.frac)
            return QVal(f"{qfn(k)}({a.code}, {m - a.frac}, {b.code}, {m - b.frac}, SMFC_Q30_ONE)",
                        UNIT_FRAC, 0.0, 1.0)
        if k == "where":
            c, a, b = args
            lo, hi = rule((c.lo, c.hi), (a.lo, a.hi), (b.lo, b.hi))
            fr = frac_for(lo, hi)
            m = max(a.frac, b.frac)
            return self._node(f"{qfn(k)}({c.code}, {a.code}, {m - a.frac}, {b.code}, "
                              f"{m - b.frac}, {m - fr})", fr, lo, hi)
        if k in ("pow", "spow", "powi", "atan2", "quantise"):
            return self._binary_fn(st)
        a = args[0]
        lo, hi = rule((a.lo, a.hi))
        if k == "neg":
            if a.literal is not None:
                return self.literal(-a.literal, a.frac)
            return QVal(f"{qfn('neg')}({a.code})", a.frac, lo, hi)
        if k == "abs":
            return QVal(f"{qfn('abs')}({a.code})", a.frac, lo, hi)
        if k == "sign":
            return QVal(f"{qfn('sign')}({a.code}, SMFC_Q30_ONE)", UNIT_FRAC, lo, hi)
        if k == "sat":
            return QVal(f"{qfn('sat')}({a.code}, {1 << a.frac}, {a.frac - UNIT_FRAC})", UNIT_FRAC,
                        lo, hi)
        if k in ("sin", "cos", "tanh"):
            return QVal(f"{qfn(k)}({a.code}, {a.frac}u)", UNIT_FRAC, lo, hi)
        if k in ("exp", "sqrt", "log", "floor", "round"):
            fr = frac_for(lo, hi)
            return self._node(f"{qfn(k)}({a.code}, {a.frac}u, {fr}u)", fr, lo, hi)
        raise DescriptionError("expression.op", k, "not supported by the fixed-point backend")

    def _binary_fn(self, st: Let) -> QVal:
        """pow, spow (the exponent with up to 31 significant bits when a literal), powi (n - 1
        products, each in the format of its own interval), atan2, quantise."""
        k = st.op
        rule = catalog.OPS[k].interval
        a = self.get(st.args[0])
        if k == "powi":
            n = int(st.args[1].value or 0)
            if n == 0:
                return self.literal(1.0)
            r = a
            for j in range(2, n + 1):
                lo, hi = rule((a.lo, a.hi), (float(j), float(j)))
                fr = frac_for(lo, hi)
                r = self._node(f"{qfn('mul')}({r.code}, {a.code}, {r.frac + a.frac - fr})",
                               fr, lo, hi)
            return r
        vb = st.args[1]
        if k in ("pow", "spow") and vb.value is not None:  # the exponent: 31 significant bits
            fp = max_frac(vb.value, cap=POW_FRAC_MAX)
            b = QVal(f"{q_raw(vb.value, fp)} /* {vb.value!r} */", fp, vb.value, vb.value, vb.value)
        else:
            b = self.get(vb)
        lo, hi = rule((a.lo, a.hi), (b.lo, b.hi))
        fr = frac_for(lo, hi)
        if k == "atan2":
            m = max(a.frac, b.frac)
            return self._node(f"{qfn(k)}({a.code}, {m - a.frac}, {b.code}, {m - b.frac}, {fr}u)",
                              fr, lo, hi)
        if k == "quantise":
            return self._node(f"{qfn(k)}({a.code}, {b.code}, {b.frac - a.frac}, {b.frac - fr})",
                              fr, lo, hi)
        fn = qfn("pow" if k == "pow" else "spow")
        return self._node(f"{fn}({a.code}, {a.frac}u, {b.code}, {b.frac}u, {fr}u)", fr, lo, hi)

    def clip(self, x: QVal, lo: QVal, hi: QVal, frac: int | None = None) -> QVal:
        rlo, rhi = catalog.OPS["clip"].interval((x.lo, x.hi), (lo.lo, lo.hi), (hi.lo, hi.hi))
        fr = frac_for(rlo, rhi) if frac is None else frac
        m = max(x.frac, lo.frac, hi.frac)
        return self._node(f"{qfn('clip')}({x.code}, {m - x.frac}, {lo.code}, {m - lo.frac}, "
                          f"{hi.code}, {m - hi.frac}, {m - fr})", fr, rlo, rhi)

    def _mul(self, va: Val, vb: Val) -> QVal:
        # a literal factor is given its format last, as fine as the shift range allows
        rule = catalog.OPS["mul"].interval
        if va.is_literal and vb.is_literal:
            return self.literal(float(va.value) * float(vb.value))  # type: ignore[arg-type]
        if va.is_literal or vb.is_literal:
            other = self.get(vb if va.is_literal else va)
            v = float((va if va.is_literal else vb).value)  # type: ignore[arg-type]
            lo, hi = rule((v, v), (other.lo, other.hi))
            fr = frac_for(lo, hi)
            fl = max_frac(v, cap=min(62 - other.frac + fr, 60))
            c = self.literal(v, fl)
            a, b = (c, other) if va.is_literal else (other, c)
        else:
            a, b = self.get(va), self.get(vb)
            lo, hi = rule((a.lo, a.hi), (b.lo, b.hi))
            fr = frac_for(lo, hi)
        sh = a.frac + b.frac - fr
        if not -31 <= sh <= 62:
            raise DescriptionError("expression.mul", sh, "shift out of range (internal)")
        return self._node(f"{qfn('mul')}({a.code}, {b.code}, {sh})", fr, lo, hi)

    # -- fuzzy evaluations ------------------------------------------------------------------------
    def _fuzzy(self, st: FuzzyEval) -> list[Line]:
        sq = self.systems[st.system.name]
        lines: list[Line] = []
        codes: list[str] = []
        for j, (a, inp) in enumerate(zip(st.args, sq["inputs"])):
            for let in st.arg_stmts[j]:  # argument j, then its conversion (each in turn)
                lines += self._stmt(let)
            codes.append(self._in_format(a, inp["frac"], f"t_{st.result.name}_in{j}",
                                         f"argument {j} in the input format of {st.system.name}",
                                         lines))
        self._args[id(st)] = codes
        for let in st.cons_stmts:
            lines += self._stmt(let)
        self._cons[id(st)] = [  # each consequent in the system's output format
            (self._in_format(lo, sq["frac"], f"t_{st.result.name}_c{i}l",
                             f"consequent c_lo[{i}] in the output format of {st.system.name}",
                             lines),
             self._in_format(hi, sq["frac"], f"t_{st.result.name}_c{i}h",
                             f"consequent c_hi[{i}] in the output format of {st.system.name}",
                             lines))
            for i, (lo, hi) in enumerate(st.cons)]
        out = QVal("", sq["frac"], sq["lo"], sq["hi"])
        self._define(st.result, out)
        for e in st.extras:
            if e.kind in ("y_l", "y_r"):
                self._define(e.result, out)
            else:
                self._define(e.result, QVal("", UNIT_FRAC, 0.0, 1.0))
        return lines

    def _in_format(self, v: Val, frac: int, tmp: str, note: str, lines: list[Line]) -> str:
        """C of ``v`` in format ``frac``: its own name, or a temporary ``tmp`` converting it
        (its declaration appended to ``lines``)."""
        x = self.get(v)
        if x.frac == frac:
            return x.code
        t = Val("tmp", tmp, v.interval)
        lines += self._emit(t, QVal(self.cvt(x, frac), frac, *_clamp_iv(x.lo, x.hi, frac)), note)
        return c_name(t)

    # -- Printer ---------------------------------------------------------------------------------
    def let(self, st: Let) -> list[Line]:
        return self.lines[id(st)]

    def alias(self, st: Alias) -> list[Line]:
        return self.lines[id(st)]

    def fuzzy_args(self, st: FuzzyEval) -> tuple[list[Line], list[str]]:
        return self.lines[id(st)], self._args[id(st)]

    def consequents(self, st: FuzzyEval) -> list[tuple[str, str]]:
        return self._cons[id(st)]

    def extra_note(self, st: FuzzyEval, kind: str) -> str:
        sq = self.systems[st.system.name]
        return q_name(sq["frac"] if kind in ("y_l", "y_r") else UNIT_FRAC)

    def output(self, o: OutputIR) -> tuple[list[Line], str, str]:
        return self.out_code[o.name]

    def commit(self, c: Commit) -> Line:
        sv = self.vals[("state", c.state.name)]
        n = self.vals[("next", c.next.name)]
        lim = limit(sv.frac)
        lo_v = self.literal(max(c.lo, -lim), sv.frac) if c.lo > -lim else \
            QVal("(-SMFC_Q_MAX)", sv.frac, -lim, -lim)
        hi_v = self.literal(min(c.hi, lim), sv.frac) if c.hi < lim else \
            QVal("SMFC_Q_MAX", sv.frac, lim, lim)
        code = self.clip(n, lo_v, hi_v, sv.frac).code
        return Line(f"{c_name(c.state)} = {code};",
                    f"clipped to [{c.lo!r}, {c.hi!r}] in {q_name(sv.frac)}")

    def nonfinite(self, outputs: list[str]) -> tuple[list[Line], str]:
        return [], "\n        || ".join(f"{qfn('saturated')}(out->{o})" for o in outputs)

    def member(self, q: Quantity, kind: str) -> dict[str, Any]:
        v = self.members[kind][q.name]
        notes = " ".join(n for n in (q.description, f"[{q.unit}]" if q.unit else "") if n)
        return {"name": q.name, "comment": comment(f"{q_name(v.frac)}{', ' + notes if notes else ''}"),
                "init": str(q_raw(q.value, v.frac)), "init_note": repr(q.value), "frac": v.frac,
                "q": q_name(v.frac), "range": f"[{v.lo:.9g}, {v.hi:.9g}]"}

    def output_member(self, name: str) -> dict[str, Any]:
        o = next(o for o in self.ir.plan.outputs if o.name == name)
        v = self.members["out"][name]
        notes = " ".join(n for n in (o.description, f"[{o.unit}]" if o.unit else "") if n)
        return {"name": name, "comment": comment(f"{q_name(v.frac)}{', ' + notes if notes else ''}"),
                "frac": v.frac, "q": q_name(v.frac), "range": f"[{v.lo:.9g}, {v.hi:.9g}]"}

    def system(self, fs: FuzzySystem) -> dict[str, Any]:
        sq = self.systems[fs.name]
        out = q_name(sq["frac"])
        inputs = []
        for inp in sq["inputs"]:
            mfs = [{"label": m["label"], "written": m["written"],
                    "init": f"{{ {m['kind']}, {{ {', '.join(str(p) for p in m['p'])} }}, "
                            f"{{ {', '.join(f'{s}u' for s in m['sh'])} }} }}"} for m in inp["mfs"]]
            inputs.append({"name": inp["name"], "range": inp["range"], "mfs": mfs,
                           "note": f", {q_name(inp['frac'])}; grades Q2.30"})
        wide = fs.it2 or fs.mamdani
        kinds = ("smfc_it2_mf_q", "smfc_it2_input_q") if wide else ("smfc_mf_q", "smfc_t1_input_q")
        ctx: dict[str, Any] = {"inputs": inputs, "mf_type": kinds[0], "input_type": kinds[1],
                               "no_fire": f"{sq['no_fire']} /* no_fire = {fs.no_fire!r} */",
                               "note": f", output {out}", "cons_type": "smfc_q", "tsk": None,
                               "grade_type": "smfc_q",
                               "weights": [str(q_raw(w, UNIT_FRAC)) for w in fs.weights] or None}
        if fs.mamdani:
            fy = sq["frac"]
            mam = mamdani_tables(fs, lambda g: str(q_raw(g, UNIT_FRAC)), lambda x: str(q_raw(x, fy)),
                                 "smfc_q")
            mam.update(lo=f"{sq['lo_raw']} /* {fs.output.range[0]!r} */",  # type: ignore[union-attr]
                       dx=f"{sq['dx']} /* {fs.step!r} in {q_name(sq['dx_frac'])} */, "
                          f"{sq['dx_sh']}u /* dx_sh */",
                       extra=f"{sq['agg_shift']}u /* agg_shift: sum terms scaled by "
                             f"2^-{sq['agg_shift']} */")
            ctx.update(mam=mam, q=f"{sq['q']} /* q = {fs.q!r} */")
        elif fs.it2:
            ctx.update(c_lo=[str(c) for c in sq["c_lo"]], c_hi=[str(c) for c in sq["c_hi"]],
                       q=f"{sq['q']} /* q = {fs.q!r} */",
                       cons_order=consequent_order(fs, sq["c_lo"], sq["c_hi"], IT2_SUM_LIMIT,
                                                   catalog.FIXED_EXACT_REDUCERS))
        else:
            if not sq["order"]:
                ctx["cons"] = [str(c) for c in sq["cons"]]
            else:
                guard = sq["frac"] + TSK_GUARD
                ctx["tsk"] = {"rows": [", ".join(str(v) for v in r) for r in sq["rows"]],
                              "row_type": "smfc_q",
                              "note": f"c0 ({out}), a_j with {', '.join(map(str, sq['tsk_frac']))} "
                                      "fraction bits",
                              "extra": [f"{', '.join(f'{s}u' for s in sq['tsk_sh'])}",
                                        str(sq["tsk_lim"])],
                              "shift_note": f"(a_j x_j) >> sh_j lands in {q_name(guard)} "
                                            f"(SMFC_TSK_GUARD_Q = {TSK_GUARD}); rule outputs "
                                            f"clamped to +-{sq['tsk_lim']}"}
        return ctx

    def report(self) -> dict[str, Any]:
        plan = self.ir.plan

        def row(kind: str, name: str) -> dict[str, Any]:
            v = self.members[kind][name]
            return {"frac": v.frac, "q": q_name(v.frac), "range": f"[{v.lo:.9g}, {v.hi:.9g}]"}

        systems = {}
        for fs in plan.fuzzy_systems:
            sq = self.systems[fs.name]
            entry: dict[str, Any] = {
                "inputs": {i["name"]: {"frac": i["frac"], "q": q_name(i["frac"])} for i in sq["inputs"]},
                "output": {"frac": sq["frac"], "q": q_name(sq["frac"])},
                "type": fs.type}
            if fs.it2:
                entry["reducer"] = fs.reducer
            if sq.get("order"):
                entry["tsk_frac"] = sq["tsk_frac"]
            systems[fs.name] = entry
        return {
            "numeric": self.backend.name, "plan": plan.digest,
            "rules": "value = raw / 2^frac, int32 raw, symmetric saturation at +-(2^31-1), "
                     "round half up (division: half away from zero); frac_for(range) = "
                     "clamp(30 - ceil(log2 max|range|), 16, 30)",
            "inputs": {q.name: row("in", q.name) for q in plan.inputs},
            "parameters": {q.name: row("param", q.name) for q in plan.parameters},
            "states": {q.name: row("state", q.name) for q in plan.states},
            "signals": self.signal_formats,
            "outputs": {o.name: row("out", o.name) for o in plan.outputs},
            "fuzzy_systems": systems,
            "warnings": self.warnings,
        }


class FixedBackend(Backend):
    """Q formats per value from the declared ranges; int32 raw values (``smfc_q``)."""

    fixed = True
    base_runtime = COMMON_RUNTIME + ("smfc_fix.h", "smfc_fix.c", "smfc_fix_host.h")
    #: inlined integer operations around a few calls: the heavier operand first keeps fewer
    #: values live across the calls (measured on the LPC1768 build: fewer cycles)
    ir_order = "heavy_first"
    ordered_reducers = catalog.FIXED_EXACT_REDUCERS

    def __init__(self, name: str = "q16.16") -> None:
        self.name = name
        self.ctype = "smfc_q"
        self.value_type = "int32_t"
        self.sfx = "_q"
        self.config_macro = "SMFC_NUMERIC_FIXED"
        self.value_note = "fixed point: smfc_q = int32_t raw Q values, formats in the header"
        self.host_note = ("Converts with smfc_fix_host.h: raw = floor(x 2^F + 1/2) saturated, "
                          "value = raw / 2^F. Not for the target.")

    def printer(self, ir: StepIR) -> FixedPrinter:
        return FixedPrinter(self, ir)

    def literal(self, v: float) -> str:
        return "0" if v == 0.0 else FixedPrinter.literal(v).code

    def step_headers(self, plan: Plan, extended: bool) -> tuple[str, ...]:
        if not plan.fuzzy_systems:
            return ()
        rules = ("smfc_mam_q.h",) if uses_rules(plan) else ()
        return (("smfc_fzx_q.h",) if extended else ("smfc_fuzzy_q.h",)) + rules

    def runtime_files(self, plan: Plan, extended: bool) -> tuple[str, ...]:
        names = self.base_runtime
        if plan.fuzzy_systems:
            names += ("smfc_fuzzy_q.h", "smfc_fuzzy_q.c")
        if extended:
            names += ("smfc_tr_q.h", "smfc_tr_shared.h", "smfc_tr_q.c", "smfc_fzx_q.h", "smfc_fzx_q.c")
        if uses_rules(plan):
            names += ("smfc_mam_q.h", "smfc_mam_shared.h", "smfc_mam_q.c")
        return names


def formats(plan: Plan) -> dict[str, Any]:
    """The per-value formats of ``plan`` (what ``numeric.json`` holds)."""
    b = FixedBackend()
    return b.printer(b.lower(plan)).report()
