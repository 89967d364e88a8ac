"""The plan: a controller lowered to frozen, typed, JSON-serialisable data.

The plan is the only input of every backend (reference model, step IR, C backends, FMU
packager). It holds the interface with FMI value references, the constant tables of each fuzzy
system (membership functions as the user wrote them), the ordered step operations and the state
layout. ``to_json``/``from_json`` round-trip it exactly; ``validate()`` runs on load and after
lowering; its SHA-256 ``digest`` keys every build cache.

Expression trees are nested tuples: ``("num", v)``, ``("in" | "param" | "state" | "sig",
name)`` and ``(op, arg, ...)`` for the operators of :data:`smfc_fmi.catalog.OPS`.

A vector is its elements, scalar quantities (signals, outputs) named ``w[0]``, ``w[1]``, ...
(:mod:`smfc_fmi.elements`).

This module imports only the catalogue, the element names and the errors: the description
layer lowers into it, never the reverse.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Literal, Union

from . import catalog, elements
from .errors import DescriptionError

SCHEMA = 3
#: older schemas that still load (their missing fields take the defaults)
READABLE_SCHEMAS = (2, 3)
#: status flags returned by every step implementation (the catalogue defines them)
FLAG_NO_FIRE = catalog.FLAG_NO_FIRE  # a fuzzy system had no firing rule: its no_fire value
FLAG_NONFINITE = catalog.FLAG_NONFINITE  # an output was NaN or infinite
FLAG_DOMAIN = catalog.FLAG_DOMAIN  # an operation's argument was outside its domain (log(0), ...)

#: an expression tree (see the module docstring)
Tree = tuple[Any, ...]
REF_KINDS = ("in", "param", "state", "sig")


def num(v: float) -> float | str:
    """JSON has no infinities: store them as strings."""
    return v if math.isfinite(v) else ("inf" if v > 0 else "-inf")


def tree_refs(t: Tree, kind: str) -> set[str]:
    """Names of the ``kind`` references inside an expression tree."""
    out: set[str] = set()
    for node in walk_tree(t):
        if node[0] == kind:
            out.add(node[1])
    return out


def walk_tree(t: Tree) -> Iterator[Tree]:
    """Every node of a tree, parents before children."""
    yield t
    if t[0] != "num" and t[0] not in REF_KINDS:
        for a in t[1:]:
            yield from walk_tree(a)


def _tuples(x: Any) -> Any:
    return tuple(_tuples(v) for v in x) if isinstance(x, list) else x


# -- interface ------------------------------------------------------------------------------
@dataclass(frozen=True)
class Quantity:
    """An input, parameter or state: start/initial value and declared range or bounds."""

    name: str
    vr: int
    value: float
    min: float
    max: float
    unit: str = ""
    description: str = ""
    tunable: bool = True


@dataclass(frozen=True)
class Output:
    name: str
    vr: int
    expr: Tree
    unit: str = ""
    description: str = ""


# -- fuzzy systems ----------------------------------------------------------------------------
@dataclass(frozen=True)
class MF:
    """A membership function as the user wrote it: the class and its arguments in order."""

    shape: str
    args: tuple[tuple[str, float | str], ...]

    @property
    def kind(self) -> str:
        """The catalogue's evaluation kind (e.g. ``trap`` for a Triangle)."""
        return catalog.MF_SHAPES[self.shape].kind

    @cached_property
    def coeffs(self) -> tuple[float, ...]:
        """The evaluation coefficients every backend uses (derived, never stored)."""
        return catalog.MF_SHAPES[self.shape].coeffs(dict(self.args))

    @property
    def written(self) -> str:
        """``Triangle(-0.4, 0.0, 0.4)``: for comments in generated code."""
        parts = [repr(v) if not isinstance(v, str) else f"{k}={v!r}" for k, v in self.args]
        return f"{self.shape}({', '.join(parts)})"


@dataclass(frozen=True)
class FuzzyInput:
    name: str
    range: tuple[float, float]
    labels: tuple[str, ...]
    mfs: tuple[MF, ...]


@dataclass(frozen=True)
class FuzzySystem:
    """A fuzzy system of the plan, by ``type``:

    * ``t1_wavg``: type-1 weighted average, zero-order ``consequents`` or first-order rows
      [c0, a_1, ..., a_p] (``order``);
    * ``it2``: interval type-2 TSK, ``c_lo``/``c_hi``, ``reducer``, ``q``;
    * ``mamdani``: type-1 Mamdani, ``output`` (the output variable and its MFs),
      ``consequents`` = output MF index per rule, ``implication``, ``aggregation``,
      ``defuzz``, ``resolution`` sample points of the output range;
    * ``it2_mamdani``: the same with type-1 or IT2 MFs and ``reducer``/``q`` instead of
      ``defuzz``.

    Antecedents: MF index per input, -1 = any, -(i + 2) = NOT MF i. Rule semantics (every
    type): ``weights`` (empty = all 1), ``connectives`` "and"/"or" (empty = all "and"; AND =
    ``tnorm``, OR = ``snorm``)."""

    name: str
    type: Literal["t1_wavg", "it2", "mamdani", "it2_mamdani"]
    tnorm: str
    no_fire: float
    inputs: tuple[FuzzyInput, ...]
    antecedents: tuple[tuple[int, ...], ...]
    order: int = 0
    consequents: tuple[Any, ...] = ()
    c_lo: tuple[float, ...] = ()
    c_hi: tuple[float, ...] = ()
    reducer: str = ""
    q: float = 0.5
    weights: tuple[float, ...] = ()
    connectives: tuple[str, ...] = ()
    snorm: str = "max"
    output: FuzzyInput | None = None
    implication: str = ""
    aggregation: str = ""
    defuzz: str = ""
    resolution: int = 0

    @property
    def it2(self) -> bool:
        """Interval type-2 (TSK or Mamdani): IT2 MFs allowed, firing intervals."""
        return self.type in ("it2", "it2_mamdani")

    @property
    def mamdani(self) -> bool:
        return self.type in ("mamdani", "it2_mamdani")

    @property
    def kind(self) -> str:
        """The system type (catalog.SYSTEM_TYPES)."""
        return self.type

    @property
    def n_rules(self) -> int:
        return len(self.antecedents)

    @property
    def extended_rules(self) -> bool:
        """A rule with a weight other than 1, a NOT antecedent or an OR connective."""
        return bool(self.weights or self.connectives) or any(
            i < -1 for ante in self.antecedents for i in ante)

    @property
    def rule_weights(self) -> tuple[float, ...]:
        return self.weights or (1.0,) * self.n_rules

    @property
    def rule_ops(self) -> tuple[str, ...]:
        return self.connectives or ("and",) * self.n_rules

    @cached_property
    def samples(self) -> tuple[float, ...]:
        """Mamdani: the output sample points x_k = lo + k dx, dx = (hi - lo) / (N - 1)."""
        lo, _ = self.output.range  # type: ignore[union-attr]
        return tuple(lo + float(k) * self.step for k in range(self.resolution))

    @property
    def step(self) -> float:
        """Mamdani: the sample spacing dx."""
        lo, hi = self.output.range  # type: ignore[union-attr]
        return (hi - lo) / float(self.resolution - 1)

    @cached_property
    def out_grades(self) -> tuple[tuple[tuple[float, ...], tuple[float, ...]], ...]:
        """Mamdani: (lower, upper) grades of every output MF at the sample points (equal for a
        type-1 MF): constants derived from the MFs by the catalogue, never stored."""
        out = []
        for mf in self.output.mfs:  # type: ignore[union-attr]
            g = [catalog.it2_grade(mf.kind, mf.coeffs, x) for x in self.samples]
            out.append((tuple(a for a, _ in g), tuple(b for _, b in g)))
        return tuple(out)


# -- step ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class ExprStep:
    """``target = expr``."""

    target: str
    expr: Tree
    description: str = ""
    kind: Literal["expr"] = "expr"


@dataclass(frozen=True)
class FuzzyStep:
    """One evaluation of fuzzy system ``system`` on ``args``: its crisp output goes to
    ``target``, the other outputs asked for (y_l, y_r, h<i>, h_lo<i>, h_hi<i>) to the signals
    named in ``extra`` (what, signal), sorted by what.

    ``consequents`` (IT2 only; empty: the system's constant table): one pair of trees
    (c_lo, c_hi) per rule, evaluated every step before the type reduction -- consequents
    that are controller states or expressions of them (first-order rules), read at run time
    (describe/fuzzy_adaptive.py). Omitted from the JSON when empty."""

    target: str
    system: str
    args: tuple[Tree, ...]
    extra: tuple[tuple[str, str], ...] = ()
    description: str = ""
    hidden: bool = False
    kind: Literal["fuzzy"] = "fuzzy"
    consequents: tuple[tuple[Tree, Tree], ...] = field(default=(), metadata={"omit_empty": True})


Step = Union[ExprStep, FuzzyStep]  # noqa: UP007


@dataclass(frozen=True)
class Update:
    """x_{k+1} = clip(x_k + T rate_k, min, max) (method ``euler``) or clip(rate_k, min, max)
    (method ``assign``: ``rate`` is the next value)."""

    state: str
    rate: Tree
    method: str = "euler"
    description: str = ""


_SECTIONS = ("inputs", "outputs", "parameters", "states")


@dataclass(frozen=True, eq=False)
class Plan:
    name: str
    sample_time: float
    inputs: tuple[Quantity, ...]
    outputs: tuple[Output, ...]
    parameters: tuple[Quantity, ...]
    states: tuple[Quantity, ...]
    fuzzy_systems: tuple[FuzzySystem, ...]
    steps: tuple[Step, ...]
    updates: tuple[Update, ...]
    description: str = ""
    schema: int = SCHEMA

    # -- serialisation ------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {}
        for f in dataclasses.fields(self):
            d[f.name] = _plain(getattr(self, f.name))
        return d

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), sort_keys=True, indent=1)

    @cached_property
    def json(self) -> str:
        return self.to_json()

    @cached_property
    def digest(self) -> str:
        return hashlib.sha256(self.json.encode()).hexdigest()

    @classmethod
    def from_json(cls, text: str) -> Plan:
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise DescriptionError("plan", text[:40], f"not JSON: {exc}") from None
        return cls.from_dict(data)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Plan:
        if not isinstance(data, Mapping) or data.get("schema") not in READABLE_SCHEMAS:
            got = data.get("schema") if isinstance(data, Mapping) else data
            raise DescriptionError("plan.schema", got, f"expected one of {READABLE_SCHEMAS}")
        try:
            plan = cls(
                name=data["name"], sample_time=float(data["sample_time"]),
                description=data.get("description", ""),
                inputs=tuple(_quantity(q) for q in data["inputs"]),
                outputs=tuple(Output(o["name"], o["vr"], _tuples(o["expr"]),
                                     o.get("unit", ""), o.get("description", ""))
                              for o in data["outputs"]),
                parameters=tuple(_quantity(q) for q in data["parameters"]),
                states=tuple(_quantity(q) for q in data["states"]),
                fuzzy_systems=tuple(_system(fs) for fs in data["fuzzy_systems"]),
                steps=tuple(_step(s) for s in data["steps"]),
                updates=tuple(Update(u["state"], _tuples(u["rate"]), u.get("method", "euler"),
                                     u.get("description", "")) for u in data["updates"]))
            return plan.validate()  # a value of the wrong JSON type fails here too
        except (LookupError, AttributeError, TypeError, ValueError) as exc:
            if isinstance(exc, DescriptionError):
                raise
            raise DescriptionError("plan", type(exc).__name__, f"malformed: {exc}") from None

    # -- accessors ---------------------------------------------------------------------------
    def names(self, section: str) -> list[str]:
        return [q.name for q in getattr(self, section)]

    def system(self, name: str) -> FuzzySystem:
        for fs in self.fuzzy_systems:
            if fs.name == name:
                return fs
        raise DescriptionError("fuzzy_system", name, "unknown")

    def trees(self) -> list[Tree]:
        """Every expression tree the step evaluates, in step order."""
        out: list[Tree] = []
        for s in self.steps:
            out += [*s.args, *(t for pair in s.consequents for t in pair)] \
                if isinstance(s, FuzzyStep) else [s.expr]
        return out + [o.expr for o in self.outputs] + [u.rate for u in self.updates]

    def uses(self, kind: str) -> set[str]:
        """Names of the ``kind`` references (in, param, state, sig) the step reads."""
        return set().union(*(tree_refs(t, kind) for t in self.trees()))

    def with_parameters(self, **values: float) -> Plan:
        """A copy with other parameter values (for tuning); names and values are checked."""
        known = {p.name for p in self.parameters}
        for k, v in values.items():
            if k not in known:
                raise DescriptionError("parameter", k, f"unknown; known: {sorted(known)}")
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise DescriptionError(f"parameter[{k}]", v, "must be a finite number")
        params = tuple(dataclasses.replace(p, value=float(values[p.name]))
                       if p.name in values else p for p in self.parameters)
        return dataclasses.replace(self, parameters=params).validate()

    # -- validation ----------------------------------------------------------------------------
    def validate(self) -> Plan:
        """Check the plan as a whole (names, references, operators, tables, value references);
        raises :class:`DescriptionError` naming the field and the value. Returns ``self``."""
        _validate(self)
        return self


def _plain(x: Any) -> Any:
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return {f.name: _plain(getattr(x, f.name)) for f in dataclasses.fields(x)
                if not (f.metadata.get("omit_empty") and not getattr(x, f.name))}
    if isinstance(x, (tuple, list)):
        return [_plain(v) for v in x]
    if isinstance(x, float):
        return num(x)
    return x


def _quantity(q: Mapping[str, Any]) -> Quantity:
    return Quantity(q["name"], q["vr"], float(q["value"]), float(q["min"]), float(q["max"]),
                    q.get("unit", ""), q.get("description", ""), bool(q.get("tunable", True)))


def _variable(i: Mapping[str, Any]) -> FuzzyInput:
    return FuzzyInput(i["name"], (float(i["range"][0]), float(i["range"][1])), tuple(i["labels"]),
                      tuple(MF(m["shape"], tuple((k, v) for k, v in m["args"])) for m in i["mfs"]))


def _system(fs: Mapping[str, Any]) -> FuzzySystem:
    out = fs.get("output")
    return FuzzySystem(
        name=fs["name"], type=fs["type"], tnorm=fs["tnorm"], no_fire=float(fs["no_fire"]),
        inputs=tuple(_variable(i) for i in fs["inputs"]), antecedents=_tuples(fs["antecedents"]),
        order=fs.get("order", 0),  # checked as 0 or 1 by _validate_system
        consequents=_tuples(fs.get("consequents", [])), c_lo=_tuples(fs.get("c_lo", [])),
        c_hi=_tuples(fs.get("c_hi", [])), reducer=fs.get("reducer", ""), q=float(fs.get("q", 0.5)),
        weights=tuple(float(w) for w in fs.get("weights", [])),
        connectives=tuple(fs.get("connectives", [])), snorm=fs.get("snorm", "max"),
        output=None if out is None else _variable(out), implication=fs.get("implication", ""),
        aggregation=fs.get("aggregation", ""), defuzz=fs.get("defuzz", ""),
        resolution=fs.get("resolution", 0))  # checked as an integer by _validate_mamdani


def _step(s: Mapping[str, Any]) -> Step:
    if s["kind"] == "expr":
        return ExprStep(s["target"], _tuples(s["expr"]), s.get("description", ""))
    if s["kind"] == "fuzzy":
        return FuzzyStep(s["target"], s["system"], _tuples(s["args"]), _tuples(s.get("extra", [])),
                         s.get("description", ""), bool(s.get("hidden", False)),
                         consequents=_tuples(s.get("consequents", [])))
    raise DescriptionError(f"step[{s.get('target')}].kind", s["kind"], "must be expr or fuzzy")


def _check_tree(t: Tree, where: str, known: Mapping[str, set[str]]) -> None:
    for node in walk_tree(t):
        k = node[0]
        if k == "num":
            if len(node) != 2 or isinstance(node[1], bool) or not isinstance(node[1], (int, float)) \
                    or not math.isfinite(node[1]):
                raise DescriptionError(where, node, "a constant must be a finite number")
        elif k in REF_KINDS:
            if node[1] not in known[k]:
                raise DescriptionError(where, node[1], f"refers to an unknown or later {k}")
        elif k not in catalog.OPS:
            raise DescriptionError(f"{where}.op", k, f"unknown operator; known: {sorted(catalog.OPS)}")
        elif catalog.OPS[k].arity != len(node) - 1:
            raise DescriptionError(f"{where}.op", k, f"takes {catalog.OPS[k].arity} arguments, "
                                   f"got {len(node) - 1}")
        else:
            for i in catalog.OPS[k].int_args:
                a = node[1 + i]
                if a[0] != "num" or not (float(a[1]).is_integer() and
                                         0 <= a[1] <= catalog.POWI_MAX):
                    raise DescriptionError(f"{where}.{k}", a, "the exponent must be an integer "
                                           f"literal in [0, {catalog.POWI_MAX}]")


def _check_consequents(s: FuzzyStep, fs: FuzzySystem, where: str,
                       known: Mapping[str, set[str]]) -> None:
    """Run-time consequents of an IT2 evaluation: one pair of trees per rule."""
    if not s.consequents:
        return
    if fs.type != "it2":
        raise DescriptionError(f"{where}.consequents", fs.type,
                               "run-time consequents need an interval type-2 TSK system")
    if len(s.consequents) != fs.n_rules or any(len(p) != 2 for p in s.consequents):
        raise DescriptionError(f"{where}.consequents", len(s.consequents),
                               f"one pair (c_lo, c_hi) per rule ({fs.n_rules})")
    for pair in s.consequents:
        for t in pair:
            _check_tree(t, f"{where}.consequents", known)


def _validate_variable(fs: FuzzySystem, inp: FuzzyInput, w0: str) -> None:
    catalog.check_identifier(f"{w0}.name", inp.name)
    if len(inp.labels) != len(inp.mfs) or not inp.mfs:
        raise DescriptionError(f"{w0}[{inp.name}].mfs", len(inp.mfs),
                               f"needs one MF per label ({len(inp.labels)})")
    for label, mf in zip(inp.labels, inp.mfs):
        catalog.check_identifier(f"{w0}[{inp.name}].labels", label)
        shape = catalog.MF_SHAPES.get(mf.shape)
        w = f"{w0}[{inp.name}].mfs[{label}]"
        if shape is None:
            raise DescriptionError(f"{w}.shape", mf.shape, f"must be one of {sorted(catalog.MF_SHAPES)}")
        if tuple(k for k, _ in mf.args) != shape.params:
            raise DescriptionError(f"{w}.args", [k for k, _ in mf.args], f"expected {shape.params}")
        if catalog.MF_KINDS[shape.kind].it2 and not fs.it2:
            raise DescriptionError(w, mf.shape, "a type-1 system needs type-1 MFs")
        try:
            ok = all(math.isfinite(c) for c in shape.coeffs(dict(mf.args)))
        except (ArithmeticError, LookupError, TypeError, ValueError):
            ok = False
        if not ok:
            raise DescriptionError(f"{w}.args", dict(mf.args), "not the arguments of a "
                                   f"{mf.shape} (its coefficients are not finite numbers)")


def _one_of(where: str, value: object, known: Any) -> None:
    if value not in known:
        raise DescriptionError(where, value, f"must be one of {tuple(known)}")


def _validate_rules(fs: FuzzySystem, where: str) -> None:
    n = len(fs.antecedents)
    if n == 0:
        raise DescriptionError(f"{where}.antecedents", [], "the rule base is empty")
    for r, ante in enumerate(fs.antecedents):
        if len(ante) != len(fs.inputs) or not all(
                isinstance(i, int) and -1 - len(fs.inputs[j].mfs) <= i < len(fs.inputs[j].mfs)
                for j, i in enumerate(ante)):
            raise DescriptionError(f"{where}.antecedents[{r}]", list(ante), "MF index out of range")
        if all(i == -1 for i in ante):
            raise DescriptionError(f"{where}.antecedents[{r}]", list(ante), "names no input term")
    _one_of(f"{where}.snorm", fs.snorm, catalog.SNORMS)
    if fs.weights and (len(fs.weights) != n or not all(
            math.isfinite(w) and 0.0 <= w <= 1.0 for w in fs.weights)):
        raise DescriptionError(f"{where}.weights", list(fs.weights), f"one weight in [0, 1] per rule ({n})")
    if fs.connectives and (len(fs.connectives) != n or not all(
            c in catalog.CONNECTIVES for c in fs.connectives)):
        raise DescriptionError(f"{where}.connectives", list(fs.connectives),
                               f"one of {catalog.CONNECTIVES} per rule ({n})")


def _validate_mamdani(fs: FuzzySystem, where: str) -> None:
    if fs.output is None:
        raise DescriptionError(f"{where}.output", None, "a Mamdani system needs its output variable")
    lo, hi = fs.output.range
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise DescriptionError(f"{where}.output.range", list(fs.output.range), "needs finite lo < hi")
    _validate_variable(fs, fs.output, f"{where}.output")
    _one_of(f"{where}.implication", fs.implication, catalog.IMPLICATIONS)
    _one_of(f"{where}.aggregation", fs.aggregation, catalog.AGGREGATIONS)
    if fs.type == "mamdani":
        _one_of(f"{where}.defuzz", fs.defuzz, catalog.DEFUZZ)
    if isinstance(fs.resolution, bool) or not isinstance(fs.resolution, int) \
            or not 2 <= fs.resolution <= catalog.MAX_RESOLUTION:
        raise DescriptionError(f"{where}.resolution", fs.resolution,
                               f"must be an integer in [2, {catalog.MAX_RESOLUTION}]")
    m = len(fs.output.mfs)
    if len(fs.consequents) != fs.n_rules or not all(
            isinstance(c, int) and not isinstance(c, bool) and 0 <= c < m for c in fs.consequents):
        raise DescriptionError(f"{where}.consequents", list(fs.consequents),
                               f"one output MF index in [0, {m - 1}] per rule")


def _validate_system(fs: FuzzySystem) -> None:
    where = f"fuzzy_system[{fs.name}]"
    _one_of(f"{where}.type", fs.type, catalog.SYSTEM_TYPES)
    _one_of(f"{where}.tnorm", fs.tnorm, catalog.TNORMS)
    if not fs.inputs:
        raise DescriptionError(f"{where}.inputs", [], "needs at least one input")
    for inp in fs.inputs:
        _validate_variable(fs, inp, f"{where}.inputs")
    _validate_rules(fs, where)
    n = fs.n_rules
    if fs.mamdani:
        _validate_mamdani(fs, where)
    if fs.it2:
        _one_of(f"{where}.reducer", fs.reducer, catalog.REDUCERS)
        if not 0.0 <= fs.q <= 1.0:
            raise DescriptionError(f"{where}.q", fs.q, "must be in [0, 1]")
    cons = [*fs.c_lo, *fs.c_hi] if fs.type == "it2" else [
        v for c in fs.consequents for v in (c if fs.order and isinstance(c, tuple) else (c,))]
    if not fs.mamdani and not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                  and math.isfinite(v) for v in cons):
        raise DescriptionError(f"{where}.consequents", list(cons), "must be finite numbers")
    if fs.type == "it2":
        if len(fs.c_lo) != n or len(fs.c_hi) != n:
            raise DescriptionError(f"{where}.consequents", [len(fs.c_lo), len(fs.c_hi)],
                                   f"one per rule ({n})")
        if any(lo > hi for lo, hi in zip(fs.c_lo, fs.c_hi)):
            raise DescriptionError(f"{where}.consequents", "c_lo > c_hi", "needs lo <= hi")
    elif fs.type == "t1_wavg":
        if len(fs.consequents) != n:
            raise DescriptionError(f"{where}.consequents", len(fs.consequents), f"one per rule ({n})")
        if type(fs.order) is not int or fs.order not in (0, 1):
            raise DescriptionError(f"{where}.order", fs.order, "must be the integer 0 or 1")
        width = len(fs.inputs) + 1
        if fs.order and any(not isinstance(c, tuple) or len(c) != width for c in fs.consequents):
            raise DescriptionError(f"{where}.consequents", "rows",
                                   f"first-order rows have {width} entries")


def _validate_layout(p: Plan) -> None:
    """Vectors are consecutive elements; C names (``w[3]`` -> ``w_3``) are unique."""
    for section in _SECTIONS:
        elements.layout(f"{section}.names", p.names(section))
    signals = [t for s in p.steps for t in (s.target, *(
        (sig for _, sig in s.extra) if isinstance(s, FuzzyStep) else ()))]
    for names in ([*p.names("inputs"), *p.names("parameters"), *p.names("states"), *signals],
                  p.names("outputs")):  # the outputs have a struct of their own
        cnames: dict[str, str] = {}
        for name in names:
            elements.check_name("signal.name", name)
            c = elements.cident(name)
            if cnames.get(c, name) != name:
                raise DescriptionError("name", name, f"its C name {c} is also that of {cnames[c]}")
            cnames[c] = name


def _validate(p: Plan) -> None:
    if p.schema not in READABLE_SCHEMAS:
        raise DescriptionError("plan.schema", p.schema, f"expected one of {READABLE_SCHEMAS}")
    catalog.check_identifier("controller.name", p.name)
    if not (math.isfinite(p.sample_time) and p.sample_time > 0.0):
        raise DescriptionError("controller.sample_time", p.sample_time, "must be finite and > 0")
    if not p.outputs:
        raise DescriptionError(f"controller[{p.name}].outputs", [], "declares no output")
    if not p.inputs:
        raise DescriptionError(f"controller[{p.name}].inputs", [], "declares no input")
    seen: dict[str, str] = {}
    vrs: set[int] = set()
    for section in _SECTIONS:
        for q in getattr(p, section):
            elements.check_name(f"{section[:-1]}.name", q.name)
            key = f"out:{q.name}" if section == "outputs" else q.name
            if key in seen:
                raise DescriptionError(f"{section[:-1]}.name", q.name, f"already used by a {seen[key]}")
            seen[key] = section[:-1]
            if type(q.vr) is not int or q.vr < 0:
                raise DescriptionError(f"{section[:-1]}[{q.name}].vr", q.vr, "must be an integer >= 0")
            if q.vr in vrs:
                raise DescriptionError(f"{section[:-1]}[{q.name}].vr", q.vr, "value reference used twice")
            vrs.add(q.vr)
            if isinstance(q, Quantity):
                if not (math.isfinite(q.value) and q.min <= q.value <= q.max):
                    raise DescriptionError(f"{section[:-1]}[{q.name}].value", q.value,
                                           f"must be finite and in [{q.min!r}, {q.max!r}]")
    _validate_layout(p)
    systems = {fs.name: fs for fs in p.fuzzy_systems}
    if len(systems) != len(p.fuzzy_systems):
        raise DescriptionError("fuzzy_systems", [fs.name for fs in p.fuzzy_systems], "names must be unique")
    for fs in p.fuzzy_systems:
        _validate_system(fs)
    known: dict[str, set[str]] = {"in": set(p.names("inputs")), "param": set(p.names("parameters")),
                                  "state": set(p.names("states")), "sig": set()}
    for s in p.steps:
        where = f"step[{s.target}]"
        if isinstance(s, FuzzyStep):
            sys_ = systems.get(s.system)
            if sys_ is None:
                raise DescriptionError(f"{where}.system", s.system, "unknown fuzzy system")
            if len(s.args) != len(sys_.inputs):
                raise DescriptionError(f"{where}.args", len(s.args),
                                       f"{sys_.name} takes {len(sys_.inputs)}")
            for a in s.args:
                _check_tree(a, where, known)
            _check_consequents(s, sys_, where, known)
            for what, sig in s.extra:
                catalog.check_fuzzy_output(f"{where}.extra", what, sys_.type, sys_.n_rules)
                known["sig"].add(sig)
        else:
            _check_tree(s.expr, where, known)
        if s.target in known["sig"] and not isinstance(s, FuzzyStep):
            raise DescriptionError(f"{where}.target", s.target, "assigned twice")
        known["sig"].add(s.target)
    for o in p.outputs:
        _check_tree(o.expr, f"output[{o.name}]", known)
    states = set(p.names("states"))
    for u in p.updates:
        if u.state not in states:
            raise DescriptionError("update.state", u.state, "is not a declared state")
        if u.method not in catalog.DISCRETISATIONS:
            raise DescriptionError(f"update[{u.state}].method", u.method,
                                   f"must be one of {catalog.DISCRETISATIONS}")
        _check_tree(u.rate, f"update[{u.state}].rate", known)
    if len({u.state for u in p.updates}) != len(p.updates):
        raise DescriptionError("updates", [u.state for u in p.updates], "one law per state")
    lawless = states - {u.state for u in p.updates}
    if lawless:
        name = sorted(lawless)[0]
        raise DescriptionError(f"state[{name}].update", None, "a state needs an update law "
                               "(c.update); a value that never changes is a constant "
                               "(c.constant)")
