"""MATLAB Fuzzy Logic Toolbox ``.fis`` files: import (:func:`read_fis`) and export
(:func:`write_fis`) of the project's fuzzy systems.

Semantics are MATLAB's documented ones (mamfis, sugfis, mamfistype2, sugfistype2, evalfis):

- ``[System]``: ``Type`` ``'mamdani'`` | ``'sugeno'``; ``AndMethod`` min | prod, ``OrMethod``
  max | probor; Mamdani ``ImpMethod`` min | prod, ``AggMethod`` max | sum | probor,
  ``DefuzzMethod`` centroid | bisector | mom | som | lom; Sugeno ``DefuzzMethod`` wtaver (the
  weighted average; implication and aggregation do not change it); a type-2 system has
  ``TypeReductionMethod`` karnikmendel | ekm | iasc | eiasc. Missing keys take MATLAB's
  defaults: mamfis min, max, min, max, centroid; sugfis prod, probor, prod, sum, wtaver;
  type-2 karnikmendel.
- ``[InputN]`` / ``[OutputN]``: ``Name``, ``Range``, ``MFk='label':'type',[params]``. Input
  MFs: trimf, trapmf, gaussmf, gbellmf, sigmf, linzmf, linsmf (see :data:`MF_TYPES`); Sugeno
  outputs: constant ``[c]`` and linear ``[a_1 ... a_n c]``; Mamdani outputs: input MF types.
  When no rule fires, MATLAB's output is the middle of the output ``Range``: that is the
  imported ``no_fire``.
- ``[Rules]``: ``i_1 ... i_n, o (w) : c`` — MF index per input (0 = any, -k = NOT MF k),
  output MF index, weight w, connective c (1 = AND, 2 = OR).

Type-2 MFs (mamfistype2 / sugfistype2, R2019b+) are an upper MF and its lower MF, defined by
``LowerScale`` (the lower MF's maximum, in (0, 1]) and ``LowerLag`` (in [0, 1), one value or
one per side: the value of the upper MF at which the lower MF starts rising from 0; fismftype2,
https://www.mathworks.com/help/fuzzy/fismftype2.html, and "Type-2 Fuzzy Inference Systems",
https://www.mathworks.com/help/fuzzy/type-2-fuzzy-inference-systems.html). A ``.fis`` type-2
MF line carries them after the upper parameters, as the properties are ordered:
``MF1='A':'trimf',[0 1 2],scale,[lag_left lag_right]`` (written with both lags, as MATLAB
stores LowerLag; a single lag and the bracketed ``[scale lag ...]`` are read too — the layout
is taken from the properties' documentation, no MATLAB-written type-2 file was available to
check it against). Only the cases
the project represents exactly are imported: LowerScale = 1 with LowerLag = 0 (a type-1 MF),
and a symmetric trimf ``[c-d c c+d]`` with LowerScale = 1 and one lag L, whose lower MF is the
triangle from the points where the upper MF equals L up to 1 at c, i.e. of half-width
(1 - L) d (:class:`IT2TriangleWidth`); every other type-2 MF (LowerScale < 1, a lagged
Gaussian, bell, sigmoid or trapezoid, unequal lags) raises a DescriptionError rather than
being approximated.

Shoulders: ``trapmf [a a c d]`` with a at or left of the input range is imported as
``LeftShoulder(c, d)`` and ``trimf [a a c]`` as ``LeftShoulder(a, c)`` (mirrored for
``RightShoulder``): equal on the variable's range (MATLAB's shape is 0 left of a, the
shoulder stays 1); a degenerate side inside the range raises a DescriptionError. Export writes
shoulders as such trapmf, Gaussians with ``scale="sigma2"`` (exp(-d^2/s^2)) as gaussmf of
sigma s/sqrt(2).
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .. import plan
from ..errors import DescriptionError
from . import mf as mf_module
from .controller import Controller
from .fuzzy import (
    AGGREGATIONS,
    DEFUZZ,
    IMPLICATIONS,
    SNORMS,
    TNORMS,
    FuzzySystem,
    IT2FuzzySystem,
    IT2MamdaniSystem,
    Linear,
    MamdaniSystem,
    Not,
    Rule,
    Variable,
    rule_of,
)
from .mf import (
    Bell,
    Gaussian,
    IT2MembershipFunction,
    IT2TriangleWidth,
    LeftShoulder,
    MembershipFunction,
    RightShoulder,
    Sigmoid,
    Trapezoid,
    Triangle,
)
from .rule_text import Clause, parsed

AnyMF = MembershipFunction | IT2MembershipFunction

#: MATLAB's defaults per system type (mamfis, sugfis) when a key is missing
DEFAULTS: Mapping[str, Mapping[str, str]] = {
    "mamdani": {"AndMethod": "min", "OrMethod": "max", "ImpMethod": "min", "AggMethod": "max",
                "DefuzzMethod": "centroid"},
    "sugeno": {"AndMethod": "prod", "OrMethod": "probor", "ImpMethod": "prod", "AggMethod": "sum",
               "DefuzzMethod": "wtaver"},
}
# AndMethod, OrMethod, ImpMethod, AggMethod and DefuzzMethod values are MATLAB's names, which
# are the catalogue's names (smfc_fmi.catalog TNORMS, SNORMS, IMPLICATIONS, AGGREGATIONS, DEFUZZ)
#: output samples of MATLAB's evalfis (evalfisOptions NumSamplePoints default)
MATLAB_POINTS = 101
#: MATLAB TypeReductionMethod -> the project's type reducer
TYPE_REDUCTION = {"karnikmendel": "km", "ekm": "ekm", "iasc": "iasc", "eiasc": "eiasc"}


# -- membership functions ---------------------------------------------------------------------
Range = tuple[float, float]


def _tri(p: Sequence[float], rng: Range) -> MembershipFunction:
    a, b, c = p
    if a == b and a <= rng[0] and b < c:
        return LeftShoulder(a, c)
    if b == c and c >= rng[1] and a < b:
        return RightShoulder(a, c)
    return Triangle(a, b, c)


def _trap(p: Sequence[float], rng: Range) -> MembershipFunction:
    a, b, c, d = p
    left, right = a == b and a <= rng[0], c == d and d >= rng[1]
    if left and not right and c < d:
        return LeftShoulder(c, d)
    if right and not left and a < b:
        return RightShoulder(a, b)
    return Trapezoid(a, b, c, d)


#: MATLAB MF type -> (number of parameters, constructor from (params, input range))
MF_TYPES: Mapping[str, tuple[int, Callable[[Sequence[float], Range], MembershipFunction]]] = {
    "trimf": (3, _tri),
    "trapmf": (4, _trap),
    "gaussmf": (2, lambda p, r: Gaussian(p[1], p[0])),
    "gbellmf": (3, lambda p, r: Bell(p[0], p[1], p[2])),
    "sigmf": (2, lambda p, r: Sigmoid(p[0], p[1])),
    "linzmf": (2, lambda p, r: LeftShoulder(p[0], p[1])),
    "linsmf": (2, lambda p, r: RightShoulder(p[0], p[1])),
}


def mf_line(mf: AnyMF, rng: Range, field: str) -> tuple[str, list[float]]:
    """(MATLAB type, parameters) of a type-1 MF (the upper MF of a type-2 one)."""
    if isinstance(mf, Triangle):
        return "trimf", [mf.a, mf.b, mf.c]
    if isinstance(mf, Trapezoid):
        return "trapmf", [mf.a, mf.b, mf.c, mf.d]
    if isinstance(mf, LeftShoulder):
        e = min(rng[0], mf.a)
        return "trapmf", [e, e, mf.a, mf.b]
    if isinstance(mf, RightShoulder):
        e = max(rng[1], mf.b)
        return "trapmf", [mf.a, mf.b, e, e]
    if isinstance(mf, Gaussian):
        sigma = mf.sigma if mf.scale == "2sigma2" else mf.sigma / math.sqrt(2.0)
        return "gaussmf", [sigma, mf.mean]
    if isinstance(mf, Bell):
        return "gbellmf", [mf.a, mf.b, mf.c]
    if isinstance(mf, Sigmoid):
        return "sigmf", [mf.a, mf.m]
    if isinstance(mf, IT2TriangleWidth):
        return "trimf", [mf.c - mf.d2, mf.c, mf.c + mf.d2]
    raise DescriptionError(field, type(mf).__name__,
                           "has no MATLAB .fis equivalent; exported: Triangle, Trapezoid, "
                           "LeftShoulder, RightShoulder, Gaussian, Bell, Sigmoid, "
                           "IT2TriangleWidth (and type-1 MFs in type-2 systems)")


def _lower_of(mf: AnyMF) -> tuple[float, list[float]]:
    """(LowerScale, LowerLag) of an MF of a type-2 system (a type-1 MF: 1, [0])."""
    if isinstance(mf, IT2TriangleWidth):
        return 1.0, [_lag(mf.d1, mf.d2)]
    return 1.0, [0.0]


def _lag(d1: float, d2: float) -> float:
    """The LowerLag L of half-widths d1 <= d2, written with the fewest digits for which
    (1 - L) d2 == d1 again (so an exported file imports to the same MF)."""
    lag = 1.0 - d1 / d2
    for digits in range(1, 18):
        cand = float(f"{lag:.{digits}g}")
        if (1.0 - cand) * d2 == d1:
            return cand
    return lag


def _it2_mf(field: str, kind: str, p: Sequence[float], scale: float, lags: Sequence[float],
            rng: Range) -> AnyMF:
    """The project MF of a MATLAB type-2 MF, exactly, or a DescriptionError."""
    if not 0.0 < scale <= 1.0:
        raise DescriptionError(f"{field}.LowerScale", scale, "must be in (0, 1]")
    if len(lags) not in (1, 2) or not all(0.0 <= v < 1.0 for v in lags):
        raise DescriptionError(f"{field}.LowerLag", list(lags), "one or two values in [0, 1)")
    t1 = _t1_mf(field, kind, p, rng)
    if scale == 1.0 and all(v == 0.0 for v in lags):
        return t1
    a, b, c = p if kind == "trimf" else (0.0, 0.0, 0.0)
    if kind == "trimf" and scale == 1.0 and lags[0] == lags[-1] and b - a == c - b > 0.0:
        d = c - b
        return IT2TriangleWidth(b, (1.0 - lags[0]) * d, d)
    raise DescriptionError(field, f"{kind} LowerScale={scale!r} LowerLag={list(lags)!r}",
                           "no IT2 MF of this project is exactly this lower MF; exact: "
                           "LowerScale=1 with LowerLag=0 (any type), or a symmetric trimf "
                           "with LowerScale=1 and one lag (IT2TriangleWidth)")


def _t1_mf(field: str, kind: str, p: Sequence[float], rng: Range) -> MembershipFunction:
    if kind not in MF_TYPES:
        raise DescriptionError(field, kind, f"unsupported; supported: {', '.join(MF_TYPES)}")
    n, make = MF_TYPES[kind]
    if len(p) != n:
        raise DescriptionError(f"{field}.params", list(p), f"{kind} takes {n} parameters")
    try:
        return make(p, rng)
    except DescriptionError as exc:
        raise DescriptionError(field, f"{kind} {list(p)}", str(exc)) from None


# -- reading ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class FisFile:
    """What a .fis file holds for this project: the system, its output's name and range."""

    system: FuzzySystem
    output_name: str
    output_range: Range


_MF_RE = re.compile(r"^'([^']*)'\s*:\s*'([^']*)'\s*,\s*(\[[^\]]*\])\s*(.*)$")


def _numbers(field: str, text: str) -> list[float]:
    body = text.strip()
    if body.startswith("[") and body.endswith("]"):
        body = body[1:-1]
    try:
        vals = [float(v) for v in body.replace(",", " ").replace(";", " ").split()]
    except ValueError:
        raise DescriptionError(field, text, "expected numbers") from None
    if not all(math.isfinite(v) for v in vals):
        raise DescriptionError(field, text, "must be finite")
    return vals


def _count(field: str, text: str) -> int:
    vals = _numbers(field, text)
    if len(vals) != 1 or not vals[0] >= 0 or vals[0] != int(vals[0]):
        raise DescriptionError(field, text, "expected one non-negative integer")
    return int(vals[0])


def _string(field: str, text: str) -> str:
    t = text.strip()
    if len(t) >= 2 and t[0] == t[-1] == "'":
        return t[1:-1]
    raise DescriptionError(field, text, "expected a quoted string")


def _sections(text: str) -> dict[str, dict[str, str] | list[str]]:
    out: dict[str, dict[str, str] | list[str]] = {}
    current: dict[str, str] | list[str] | None = None
    for raw in text.splitlines():
        line = raw.strip()
        if not line or line.startswith(("%", "#")):
            continue
        if line.startswith("[") and line.endswith("]") and "=" not in line:
            name = line[1:-1]
            current = [] if name == "Rules" else {}
            out[name] = current
        elif isinstance(current, list):
            current.append(line)
        elif isinstance(current, dict) and "=" in line:
            k, v = line.split("=", 1)
            current[k.strip()] = v.strip()
        else:
            raise DescriptionError("fis", line, "expected [Section] or Key=Value")
    return out


def _section(secs: Mapping[str, object], name: str) -> dict[str, str]:
    s = secs.get(name)
    if not isinstance(s, dict):
        raise DescriptionError("fis", f"[{name}]", "missing section")
    return s


def _choice(field: str, value: str, allowed: Sequence[str]) -> str:
    if value not in allowed:
        raise DescriptionError(field, value, f"unsupported; supported: {', '.join(allowed)}")
    return value


@dataclass(frozen=True)
class _MFDef:
    label: str
    kind: str
    params: list[float]
    lower: tuple[float, list[float]] | None  # (LowerScale, LowerLag) of a type-2 MF


def _mf_def(field: str, text: str) -> _MFDef:
    m = _MF_RE.match(text)
    if m is None:
        raise DescriptionError(field, text, "expected 'label':'type',[params]")
    label, kind, params, rest = m.groups()
    rest = rest.strip()
    lower = None
    if rest:
        if not rest.startswith(","):
            raise DescriptionError(field, text, "unexpected text after the parameters")
        extra = _numbers(f"{field}.lower", re.sub(r"[\[\],]", " ", rest))
        if len(extra) not in (2, 3):
            raise DescriptionError(f"{field}.lower", rest,
                                   "expected LowerScale and one or two LowerLag values")
        lower = (extra[0], extra[1:])
    return _MFDef(label, kind, _numbers(f"{field}.params", params), lower)


def _variable(secs: Mapping[str, object], name: str) -> tuple[str, Range, list[_MFDef]]:
    s = _section(secs, name)
    field = f"fis[{name}]"
    vname = _string(f"{field}.Name", s.get("Name", "''"))
    rng_vals = _numbers(f"{field}.Range", s.get("Range", "[0 1]"))
    if len(rng_vals) != 2 or not rng_vals[0] < rng_vals[1]:
        raise DescriptionError(f"{field}.Range", s.get("Range"), "expected [lo hi], lo < hi")
    n = _count(f"{field}.NumMFs", s["NumMFs"]) if "NumMFs" in s else None
    mfs = [_mf_def(f"{field}.MF{k}", s[f"MF{k}"]) for k in range(1, 1000) if f"MF{k}" in s]
    if n is not None and n != len(mfs):
        raise DescriptionError(f"{field}.NumMFs", n, f"but {len(mfs)} MF lines")
    return vname, (rng_vals[0], rng_vals[1]), mfs


def _terms(secs: Mapping[str, object], section: str,
           it2: bool) -> tuple[str, Range, dict[str, AnyMF]]:
    """Name, range and MFs of an input (or Mamdani output) section."""
    name, rng, defs = _variable(secs, section)
    terms: dict[str, AnyMF] = {}
    for j, d in enumerate(defs, 1):
        field = f"fis[{section}].MF{j}"
        if it2:
            scale, lags = d.lower if d.lower is not None else (1.0, [0.0])
            terms[d.label] = _it2_mf(field, d.kind, d.params, scale, lags, rng)
        else:  # lower MF parameters make the whole file type-2 (parse_fis): none here
            terms[d.label] = _t1_mf(field, d.kind, d.params, rng)
    return name, rng, terms


def _rule_line(line: str, k: int, inputs: Sequence[Variable], out_labels: Sequence[str]):
    field = f"fis[Rules][{k}]"
    m = re.match(r"^([-\d\s.]+),([-\d\s.]+)\(([^)]*)\)\s*:\s*(\d+)\s*$", line)
    if m is None:
        raise DescriptionError(field, line, "expected 'i_1 ... i_n, o (w) : c'")
    ante = _numbers(field, m.group(1))
    outs = _numbers(field, m.group(2))
    weight = _numbers(field, m.group(3))
    if len(ante) != len(inputs) or not all(v == int(v) for v in ante + outs):
        raise DescriptionError(field, line, f"needs {len(inputs)} integer MF indices")
    if len(outs) != 1 or not 1 <= outs[0] <= len(out_labels):
        raise DescriptionError(field, line, f"one output MF index in 1..{len(out_labels)} "
                               "(0 and NOT consequents are not supported)")
    if len(weight) != 1 or not 0.0 <= weight[0] <= 1.0:
        raise DescriptionError(field, m.group(3), "a rule weight is a number in [0, 1]")
    conn = {"1": "and", "2": "or"}.get(m.group(4))
    if conn is None:
        raise DescriptionError(field, m.group(4), "connective must be 1 (AND) or 2 (OR)")
    clauses = []
    for v, idx in zip(inputs, ante):
        i = int(idx)
        if abs(i) > len(v.labels):
            raise DescriptionError(field, i, f"MF index of {v.name} out of range")
        if i:
            clauses.append(Clause(v.name, v.labels[abs(i) - 1], i < 0))
    return parsed(field, [v.name for v in inputs], clauses, conn, out_labels[int(outs[0]) - 1],
                  weight[0], line)


def _sugeno_output(secs: Mapping[str, object], n_in: int) -> tuple[str, Range, dict[str, object]]:
    name, rng, defs = _variable(secs, "Output1")
    outs: dict[str, object] = {}
    for j, d in enumerate(defs, 1):
        field = f"fis[Output1].MF{j}"
        if d.kind == "constant" and len(d.params) == 1:
            outs[d.label] = d.params[0]
        elif d.kind == "linear" and len(d.params) == n_in + 1:
            outs[d.label] = Linear(d.params[-1], *d.params[:-1])
        elif d.kind in ("constant", "linear"):
            raise DescriptionError(f"{field}.params", d.params,
                                   f"{d.kind} takes {1 if d.kind == 'constant' else n_in + 1}")
        else:
            raise DescriptionError(field, d.kind, "unsupported for a Sugeno output; "
                                   "supported: constant, linear")
    return name, rng, outs


def parse_fis(text: str, resolution: int = MATLAB_POINTS) -> FisFile:
    """The system a .fis text describes (see the module docstring); a Mamdani system gets
    ``resolution`` output samples (MATLAB's evalfis default: 101)."""
    secs = _sections(text)
    sys_ = _section(secs, "System")
    name = _string("fis[System].Name", sys_.get("Name", "'fis'"))
    kind = _choice("fis[System].Type", _string("fis[System].Type", sys_.get("Type", "'mamdani'")),
                   ("mamdani", "sugeno"))
    meth = {k: _string(f"fis[System].{k}", sys_[k]) if k in sys_ else v
            for k, v in DEFAULTS[kind].items()}
    n_in = _count("fis[System].NumInputs", sys_.get("NumInputs", "0"))
    n_out = _count("fis[System].NumOutputs", sys_.get("NumOutputs", "1"))
    if n_out != 1:
        raise DescriptionError("fis[System].NumOutputs", n_out, "one output per system")
    it2 = "TypeReductionMethod" in sys_ or any(
        "," in v.split("]", 1)[-1] for s in secs.values() if isinstance(s, dict)
        for k, v in s.items() if k.startswith("MF"))
    tnorm = _choice("fis[System].AndMethod", meth["AndMethod"], TNORMS)
    snorm = _choice("fis[System].OrMethod", meth["OrMethod"], SNORMS)
    reducer = TYPE_REDUCTION[_choice(
        "fis[System].TypeReductionMethod",
        _string("fis[System].TypeReductionMethod", sys_.get("TypeReductionMethod", "'karnikmendel'")),
        tuple(TYPE_REDUCTION))]
    inputs = [Variable(*_terms(secs, f"Input{k}", it2))  # type: ignore[arg-type]
              for k in range(1, n_in + 1)]
    rules_text = secs.get("Rules", [])
    n_rules = sys_.get("NumRules")
    if not isinstance(rules_text, list) or (
            n_rules is not None and _numbers("fis[System].NumRules", n_rules) != [len(rules_text)]):
        raise DescriptionError("fis[System].NumRules", n_rules,
                               f"but [Rules] has {len(rules_text)} lines")
    if kind == "mamdani":
        out_name, rng, out_mfs = _terms(secs, "Output1", it2)
        return FisFile(_mamdani(name, inputs, _rules(rules_text, inputs, out_mfs), out_mfs, rng,
                                out_name, meth, tnorm, snorm, it2, reducer, resolution),
                       out_name, rng)
    _choice("fis[System].DefuzzMethod", meth["DefuzzMethod"], ("wtaver",))
    out_name, rng, outs = _sugeno_output(secs, n_in)
    common = dict(name=name, inputs=inputs, rules=_rules(rules_text, inputs, outs),
                  outputs=outs, tnorm=tnorm, snorm=snorm, no_fire=0.5 * (rng[0] + rng[1]))
    system = (IT2FuzzySystem(**common, reducer=reducer)  # type: ignore[arg-type]
              if it2 else FuzzySystem(**common))  # type: ignore[arg-type]
    return FisFile(system, out_name, rng)


def _rules(lines: Sequence[str], inputs: Sequence[Variable],
           outputs: Mapping[str, object]) -> list[Rule]:
    return [rule_of(_rule_line(line, k, inputs, list(outputs))) for k, line in enumerate(lines)]


def _mamdani(name: str, inputs: list[Variable], rules: list[Rule], outputs: dict[str, AnyMF],
             rng: Range, out_name: str, meth: Mapping[str, str], tnorm: str, snorm: str,
             it2: bool, reducer: str, resolution: int) -> MamdaniSystem:
    """The Mamdani system (type-1, or type-2 with the centroid type reduction ``reducer``)."""
    common = dict(name=name, inputs=inputs, rules=rules, outputs=outputs, output_range=rng,
                  output_name=out_name, tnorm=tnorm, snorm=snorm, resolution=resolution,
                  implication=_choice("fis[System].ImpMethod", meth["ImpMethod"], IMPLICATIONS),
                  aggregation=_choice("fis[System].AggMethod", meth["AggMethod"], AGGREGATIONS))
    if it2:
        return IT2MamdaniSystem(**common, reducer=reducer)  # type: ignore[arg-type]
    return MamdaniSystem(**common,  # type: ignore[arg-type]
                         defuzz=_choice("fis[System].DefuzzMethod", meth["DefuzzMethod"], DEFUZZ))


def read_fis(path: str | Path, resolution: int = MATLAB_POINTS) -> FuzzySystem:
    """The fuzzy system of the MATLAB .fis file ``path`` (see :mod:`smfc_fmi.describe.fis`)."""
    return load_fis(path, resolution).system


def load_fis(path: str | Path, resolution: int = MATLAB_POINTS) -> FisFile:
    """The system of a .fis file with its output's name and range."""
    p = Path(path)
    if not p.is_file():
        raise DescriptionError("fis", str(path), "no such file")
    return parse_fis(p.read_text(), resolution)


# -- writing ------------------------------------------------------------------------------------
def _num(v: float) -> str:
    s = repr(float(v))
    return s[:-2] if s.endswith(".0") else s


def _vec(vals: Sequence[float]) -> str:
    return "[" + " ".join(_num(v) for v in vals) + "]"


def _consequents(system: FuzzySystem) -> tuple[dict[str, object], list[str]]:
    """Output MFs (label -> number, Linear or MF) and each rule's output label; numbers written
    directly in TSK rules get labels c<k> (one per distinct value)."""
    outs: dict[str, object] = dict(system.outputs)
    labels = []
    for r in system.rules:
        then = r.then
        if isinstance(then, str):
            labels.append(then)
            continue
        key = next((k for k, v in outs.items() if v == then), None)
        if key is None:
            key = f"c{len(outs)}"
            while key in outs:
                key += "_"
            outs[key] = then
        labels.append(key)
    return outs, labels


def _output_range(system: FuzzySystem, outs: Mapping[str, object]) -> Range:
    """A TSK output Range whose middle is ``no_fire`` (MATLAB's no-fire output) and which holds
    every constant consequent."""
    nf = float(system.no_fire)
    consts = [v.c0 if isinstance(v, Linear) else float(v[0] if isinstance(v, tuple) else v)  # type: ignore[arg-type]
              for v in outs.values()]
    r = max((abs(c - nf) for c in consts), default=0.0) or 1.0
    return nf - r, nf + r


def _mf_lines(where: str, terms: Mapping[str, object], rng: Range, it2: bool) -> list[str]:
    lines = []
    for j, (label, mf) in enumerate(terms.items(), 1):
        kind, params = mf_line(mf, rng, f"{where}[{label}]")  # type: ignore[arg-type]
        line = f"MF{j}='{label}':'{kind}',{_vec(params)}"
        if it2:
            scale, lags = _lower_of(mf)  # type: ignore[arg-type]
            both = lags if len(lags) == 2 else [lags[0], lags[0]]  # LowerLag as [left right]
            line += f",{_num(scale)},{_vec(both)}"
        lines.append(line)
    return lines


def _tsk_output_lines(where: str, outs: Mapping[str, object]) -> list[str]:
    lines = []
    for j, (label, val) in enumerate(outs.items(), 1):
        if isinstance(val, Linear):
            lines.append(f"MF{j}='{label}':'linear',{_vec([*val.a, val.c0])}")
            continue
        if isinstance(val, (tuple, list)):
            if val[0] != val[1]:
                raise DescriptionError(f"{where}[{label}]", val,
                                       "an interval consequent has no MATLAB equivalent")
            val = val[0]
        lines.append(f"MF{j}='{label}':'constant',{_vec([val])}")  # type: ignore[list-item]
    return lines


def _rule_lines(system: FuzzySystem, outs: Mapping[str, object], labels: Sequence[str]) -> list[str]:
    index = {label: j for j, label in enumerate(outs, 1)}
    lines = []
    for r, ante, label in zip(system.rules, system._antecedents(), labels):
        # plan indices: -1 = any, -(i + 2) = NOT MF i; MATLAB: 0 = any, -(i + 1) = NOT MF i
        idx = " ".join(str(i + 1 if i >= 0 else (0 if i == -1 else i + 1)) for i in ante)
        weight, op = (r.weight, r.op) if isinstance(r, Rule) else (1.0, "and")
        lines.append(f"{idx}, {index[label]} ({_num(weight)}) : {1 if op == 'and' else 2}")
    return lines


def fis_text(system: FuzzySystem, output_name: str = "y", output_range: Range | None = None,
             any_resolution: bool = False) -> str:
    """The .fis text of any system kind (see the module docstring). A Mamdani system carries
    its output's name and range; a TSK one takes them as arguments (default: ``y`` and a range
    whose middle is ``no_fire``). A .fis has no sample count: a Mamdani system of another
    ``resolution`` than MATLAB's 101 is refused unless ``any_resolution``."""
    name = system.name
    where = f"fuzzy_system[{name}]"
    it2 = isinstance(system, (IT2FuzzySystem, IT2MamdaniSystem))
    mamdani = isinstance(system, MamdaniSystem)
    reducer = getattr(system, "reducer", "km")
    if it2 and reducer not in TYPE_REDUCTION.values():
        raise DescriptionError(f"{where}.reducer", reducer,
                               f"MATLAB has {sorted(TYPE_REDUCTION.values())}")
    outs, then_labels = _consequents(system)
    if mamdani:
        output_name = system.output_name  # type: ignore[attr-defined]
        rng = system.output_range  # type: ignore[attr-defined]
        methods = [system.implication, system.aggregation,  # type: ignore[attr-defined]
                   "centroid" if it2 else system.defuzz]  # type: ignore[attr-defined]
        n = system.resolution  # type: ignore[attr-defined]
        if n != MATLAB_POINTS and not any_resolution:
            raise DescriptionError(f"{where}.resolution", n, f"MATLAB evaluates a .fis on "
                                   f"{MATLAB_POINTS} points unless told otherwise; export with "
                                   f"any_resolution=True (--any-resolution) and evaluate it with "
                                   f"evalfisOptions(NumSamplePoints={n})")
    else:
        rng = output_range or _output_range(system, outs)
        methods = ["prod", "sum", "wtaver"]
    lines = ["[System]", f"Name='{name}'", f"Type='{'mamdani' if mamdani else 'sugeno'}'",
             f"Version={'3.0' if it2 else '2.0'}", f"NumInputs={len(system.inputs)}",
             "NumOutputs=1", f"NumRules={len(system.rules)}", f"AndMethod='{system.tnorm}'",
             f"OrMethod='{system.snorm}'", f"ImpMethod='{methods[0]}'",
             f"AggMethod='{methods[1]}'", f"DefuzzMethod='{methods[2]}'"]
    if it2:
        inv = {v: k for k, v in TYPE_REDUCTION.items()}
        lines.append(f"TypeReductionMethod='{inv[reducer]}'")
    for k, v in enumerate(system.inputs, 1):
        lines += ["", f"[Input{k}]", f"Name='{v.name}'", f"Range={_vec(v.range)}",
                  f"NumMFs={len(v.terms)}"]
        lines += _mf_lines(f"{where}.inputs[{v.name}].terms", v.terms, v.range, it2)
    lines += ["", "[Output1]", f"Name='{output_name}'", f"Range={_vec(rng)}",
              f"NumMFs={len(outs)}"]
    lines += (_mf_lines(f"{where}.outputs", outs, rng, it2) if mamdani
              else _tsk_output_lines(f"{where}.outputs", outs))
    lines += ["", "[Rules]", *_rule_lines(system, outs, then_labels)]
    return "\n".join(lines) + "\n"


def write_fis(system: FuzzySystem, path: str | Path, output_name: str = "y",
              output_range: Range | None = None, any_resolution: bool = False) -> Path:
    """Write ``system`` as a MATLAB .fis file (:func:`fis_text`); return the path."""
    p = Path(path)
    p.write_text(fis_text(system, output_name, output_range, any_resolution))
    return p


# -- a plan's system as a description ------------------------------------------------------
def _mf_of(mf: plan.MF) -> Any:
    """The description MF of a plan MF (the class of its shape, its arguments as written)."""
    return getattr(mf_module, mf.shape)(**dict(mf.args))


def _variable_of(inp: plan.FuzzyInput) -> Variable:
    return Variable(inp.name, inp.range, {lab: _mf_of(m) for lab, m in zip(inp.labels, inp.mfs)})


def system_from_plan(spec: plan.FuzzySystem) -> FuzzySystem:
    """The description of a plan's fuzzy system (MFs as written, rules with their weights,
    connectives and NOT terms; TSK consequents as numbers, rows or intervals): what
    ``smfc fis export`` uses for a plan.json."""
    inputs = [_variable_of(i) for i in spec.inputs]
    cons: list[object]
    if spec.mamdani:
        cons = [spec.output.labels[c] for c in spec.consequents]  # type: ignore[union-attr]
    elif spec.it2:
        cons = [lo if lo == hi else (lo, hi) for lo, hi in zip(spec.c_lo, spec.c_hi)]
    else:
        cons = [c if not spec.order else Linear(*c) if any(c[1:]) else c[0]
                for c in spec.consequents]
    rules = []
    for ante, then, w, op in zip(spec.antecedents, cons, spec.rule_weights, spec.rule_ops):
        when = tuple(None if i == -1 else Not(v.labels[-2 - i]) if i < -1 else v.labels[i]
                     for v, i in zip(inputs, ante))
        rules.append(Rule(when, then, weight=w, op=op))  # type: ignore[arg-type]
    common = dict(name=spec.name, inputs=inputs, rules=rules, tnorm=spec.tnorm,
                  snorm=spec.snorm, no_fire=spec.no_fire)
    if spec.mamdani:
        out = spec.output
        common.update(outputs={lab: _mf_of(m) for lab, m in zip(out.labels, out.mfs)},  # type: ignore[union-attr]
                      output_range=out.range, output_name=out.name,  # type: ignore[union-attr]
                      implication=spec.implication, aggregation=spec.aggregation,
                      resolution=spec.resolution)
        if spec.it2:
            return IT2MamdaniSystem(**common, reducer=spec.reducer, q=spec.q)  # type: ignore[arg-type]
        return MamdaniSystem(**common, defuzz=spec.defuzz)  # type: ignore[arg-type]
    if spec.it2:
        return IT2FuzzySystem(**common, reducer=spec.reducer, q=spec.q)  # type: ignore[arg-type]
    return FuzzySystem(**common)  # type: ignore[arg-type]


# -- a controller around a system -----------------------------------------------------------
def fis_controller(system: FuzzySystem, sample_time: float, output: str = "y",
                   name: str | None = None) -> Controller:
    """A controller whose inputs are the system's input variables (start: the middle of each
    range; the declared range is the variable's) and whose one output ``output`` is the
    system's output: what ``smfc fis import`` writes."""
    names = {v.name for v in system.inputs} | {output}
    cname = name or (system.name if system.name not in names else f"{system.name}_fis")
    c = Controller(cname, sample_time=sample_time, description=f"fuzzy system {system.name}")
    args = [c.input(v.name, start=0.5 * (v.range[0] + v.range[1]), range=v.range)
            for v in system.inputs]
    c.output(output, c.signal(output, system(*args)))
    return c


# -- a SPEC file -------------------------------------------------------------------------------
def _rule_string(r: Rule, inputs: Sequence[str], output: str) -> str:
    """A rule as text (:mod:`smfc_fmi.describe.rule_text`), MATLAB's verbose form."""
    terms = [f"{name} IS " + (f"NOT {lab.label}" if isinstance(lab, Not) else str(lab))
             for name, lab in zip(inputs, r.when) if lab is not None]
    text = f"IF {f' {r.op.upper()} '.join(terms)} THEN {output} IS {r.then}"
    return text + (f" ({_num(r.weight)})" if r.weight != 1.0 else "")


def _source(x: object, indent: int = 0, names: tuple[Sequence[str], str] = ((), "y")) -> str:
    """Python source that rebuilds ``x`` (a description object, container or number) with
    ``import smfc_fmi as sf``; lists and dicts of several items one item a line; rules as
    text over the input names and output name ``names``."""
    pad = " " * (indent + 4)
    if isinstance(x, FuzzySystem):
        names = ([v.name for v in x.inputs], getattr(x, "output_name", "y"))
    if isinstance(x, Linear):
        return f"sf.Linear({', '.join(repr(v) for v in (x.c0, *x.a))})"
    if isinstance(x, Rule) and isinstance(x.then, (str, float, int)):
        return repr(_rule_string(x, *names))
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        args = [f"{f.name}={_source(getattr(x, f.name), indent, names)}"
                for f in dataclasses.fields(x) if f.init]
        return f"sf.{type(x).__name__}(" + ", ".join(args) + ")"
    if isinstance(x, Mapping):
        items = [f"{k!r}: {_source(v, indent + 4, names)}" for k, v in x.items()]
        if len(items) <= 1:
            return "{" + "".join(items) + "}"
        return "{\n" + "".join(f"{pad}{it},\n" for it in items) + " " * indent + "}"
    if isinstance(x, list):
        items = [_source(v, indent + 4, names) for v in x]
        return "[\n" + "".join(f"{pad}{it},\n" for it in items) + " " * indent + "]"
    if isinstance(x, tuple):
        return "(" + ", ".join(_source(v, indent, names) for v in x) + ("," if len(x) == 1 else "") + ")"
    return repr(x)


def spec_source(fis: FisFile, source: str, sample_time: float) -> str:
    """A SPEC file (Python) declaring the system of ``fis`` and ``CONTROLLER`` around it
    (:func:`fis_controller`): what ``smfc fis import --out SPEC.py`` writes."""
    return (f'"""{fis.system.name}: imported from {source} (MATLAB Fuzzy Logic Toolbox) by '
            f'`smfc fis import`."""\n\nimport smfc_fmi as sf\n\n'
            f"SYSTEM = {_source(fis.system)}\n\n"
            f"CONTROLLER = sf.fis_controller(SYSTEM, sample_time={sample_time!r}, "
            f"output={fis.output_name!r})\n")
