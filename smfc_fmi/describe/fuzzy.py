"""Fuzzy systems: linguistic variables, rule bases (explicit and grid tables; rule weights,
NOT antecedents and OR rules with MATLAB's semantics), zero-order / first-order TSK
weighted-average output (book eq. 3.20, 4.8-4.9), interval type-2 TSK, and Mamdani inference
(type-1 and interval type-2) over a sampled output universe.

A system is called like a function on expressions; the call is an expression node, so one
system can serve as a gain schedule, a switching term or an approximator. ``evaluate`` runs
the float64 reference model on numbers or numpy arrays.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import catalog, plan
from ..errors import DescriptionError
from ..reference.fuzzy import system as reference_system
from . import antecedents as ante
from . import fuzzy_adaptive as adaptive
from .checks import finite, identifier, interval
from .expr import Expr, ExprLike, FuzzyCall, _wrap
from .mf import IT2MembershipFunction, MembershipFunction
from .rule_text import ParsedRule, parse_rule
from .vector import Vec

ArrayLike = Any  # a float or anything numpy.asarray takes

TNORMS = tuple(catalog.TNORMS)
#: s-norms of OR rules
SNORMS = tuple(catalog.SNORMS)
#: Mamdani implication, aggregation and (type-1) defuzzification methods
IMPLICATIONS = tuple(catalog.IMPLICATIONS)
AGGREGATIONS = tuple(catalog.AGGREGATIONS)
DEFUZZ = tuple(catalog.DEFUZZ)
#: type reducers of interval type-2 systems (smfc_fmi.fuzzy.type_reduce methods)
REDUCERS = tuple(catalog.REDUCERS)
_MF_TYPES = (MembershipFunction, IT2MembershipFunction)


@dataclass(frozen=True)
class Linear:
    """First-order TSK consequent y = c0 + sum_j a_j x_j over the system's inputs."""

    c0: float
    a: tuple[float, ...]

    def __init__(self, c0: float, *a: float) -> None:
        object.__setattr__(self, "c0", finite("linear.c0", c0))
        object.__setattr__(self, "a", tuple(finite(f"linear.a[{j}]", v) for j, v in enumerate(a)))

    def row(self) -> list[float]:
        return [self.c0, *self.a]


@dataclass(frozen=True)
class Variable:
    """A linguistic input variable: a name, a universe ``range`` and labelled MFs."""

    name: str
    range: tuple[float, float]
    terms: Mapping[str, MembershipFunction]

    def __post_init__(self) -> None:
        identifier("variable.name", self.name)
        object.__setattr__(self, "range", interval(f"variable[{self.name}].range", self.range))
        if not isinstance(self.terms, Mapping) or not self.terms:
            raise DescriptionError(f"variable[{self.name}].terms", self.terms, "needs at least one term")
        for label, mf in self.terms.items():
            identifier(f"variable[{self.name}].terms label", label)
            if not isinstance(mf, _MF_TYPES):
                raise DescriptionError(f"variable[{self.name}].terms[{label}]", mf,
                                       "expected a membership function")
        object.__setattr__(self, "terms", dict(self.terms))

    @property
    def labels(self) -> list[str]:
        return list(self.terms)


@dataclass(frozen=True)
class Not:
    """A negated antecedent term in :attr:`Rule.when`: grade 1 - mu (MATLAB: a negative MF
    index)."""

    label: str

    def __post_init__(self) -> None:
        identifier("not.label", self.label)


@dataclass(frozen=True)
class Rule:
    """IF input_1 is A_1 AND ... THEN y = consequent. ``None`` in ``when`` means "any" (the
    input is not used), ``Not(label)`` the complement 1 - mu. ``op`` joins the used antecedents
    with the system's ``tnorm`` (``"and"``) or ``snorm`` (``"or"``); the firing is multiplied
    by ``weight`` in [0, 1] (MATLAB's rule weight and connection)."""

    when: tuple[str | Not | None, ...]
    then: str | float | Linear | tuple[float, float] | None
    weight: float = 1.0
    op: str = "and"

    def __post_init__(self) -> None:
        w = finite("rule.weight", self.weight)
        if not 0.0 <= w <= 1.0:
            raise DescriptionError("rule.weight", self.weight, "must be in [0, 1]")
        if self.op not in catalog.CONNECTIVES:
            raise DescriptionError("rule.op", self.op, f"must be one of {catalog.CONNECTIVES}")
        if isinstance(self.when, (str, Not)) or not isinstance(self.when, Sequence):
            raise DescriptionError("rule.when", self.when, "expected one label (or None) per input")
        object.__setattr__(self, "when", tuple(self.when))


def rule_of(p: ParsedRule) -> Rule:
    """The :class:`Rule` of a parsed rule (text or a ``.fis`` rule line): negated labels
    become :class:`Not`, the connective ``op``, the weight ``weight``."""
    when = tuple(Not(lab) if neg and lab is not None else lab
                 for lab, neg in zip(p.when, p.negated))
    return Rule(when, p.then, weight=p.weight, op=p.connective)


def grid_rules(table: Sequence[Sequence[str | float | None]]) -> list[Rule | _GridRule]:
    """Rules of a two-input table: ``table[i][j]`` is the output for term i of input 1 and term j
    of input 2, in the order the terms were declared (book Tables 4.1, 4.3, 4.4)."""
    if not table or not all(isinstance(r, Sequence) and not isinstance(r, str) for r in table):
        raise DescriptionError("rules.table", table, "expected a non-empty list of rows")
    return [_GridRule(i, j, v) for i, row in enumerate(table) for j, v in enumerate(row)]


@dataclass(frozen=True)
class _GridRule:
    i: int
    j: int
    then: str | float | None


@dataclass(frozen=True, eq=False)
class FuzzySystem:
    """A type-1 TSK fuzzy system with weighted-average output sum(f y) / sum(f) (3.20).

    ``outputs`` maps output labels to consequents; a rule's ``then`` is a label, a number
    (zero-order TSK / singleton) or a :class:`Linear` (first-order TSK).
    ``rules`` is a list of :class:`Rule` or the result of :func:`grid_rules` for two inputs.
    ``no_fire`` is returned when every firing is 0 (the step reports it with a status flag).
    Calling the system gives its output; ``firing(i, ...)`` the normalised firing h_i,
    ``firings(...)`` the vector of all of them. ``fs(x1, x2, consequents=w)`` with a vector
    state ``w`` (one element per rule) is the adaptive system sum_i w_i h_i
    (describe.fuzzy_adaptive); its rules may then have ``then=None``.
    """

    name: str
    inputs: Sequence[Variable]
    rules: Sequence[Rule | _GridRule]  # or rule texts (rule_text), parsed on construction
    outputs: Mapping[str, float] = field(default_factory=dict)
    tnorm: str = "prod"
    no_fire: float = 0.0
    snorm: str = "max"

    def __post_init__(self) -> None:
        identifier("fuzzy_system.name", self.name)
        fs = f"fuzzy_system[{self.name}]"
        if not self.inputs or not all(isinstance(v, Variable) for v in self.inputs):
            raise DescriptionError(f"{fs}.inputs", self.inputs, "expected a non-empty list of Variable")
        object.__setattr__(self, "inputs", list(self.inputs))
        names = [v.name for v in self.inputs]
        if len(set(names)) != len(names):
            raise DescriptionError(f"{fs}.inputs", names, "input names must be unique")
        if self.tnorm not in TNORMS:
            raise DescriptionError(f"{fs}.tnorm", self.tnorm, f"must be one of {TNORMS}")
        if self.snorm not in SNORMS:
            raise DescriptionError(f"{fs}.snorm", self.snorm, f"must be one of {SNORMS}")
        self._check_no_fire(fs)
        outs = dict(self.outputs)
        for k, v in outs.items():
            identifier(f"{fs}.outputs label", k)
            self._value(f"{fs}.outputs[{k}]", v)
        object.__setattr__(self, "outputs", outs)
        self._check_mfs(fs)
        if not self.rules:
            raise DescriptionError(f"{fs}.rules", list(self.rules), "the rule base is empty")
        object.__setattr__(self, "rules", [self._text_rule(f"{fs}.rules[{k}]", r)
                                           for k, r in enumerate(self.rules)])
        self._check_rules(fs)
        #: MF parameters given as expressions: the system is lowered into expressions
        object.__setattr__(self, "adaptive_antecedents", any(
            ante.has_expression(mf) for v in self.inputs for mf in v.terms.values()))

    def _text_rule(self, fieldname: str, r: Rule | _GridRule | str) -> Rule | _GridRule:
        """A rule given as text, parsed over this system's inputs and output labels."""
        if not isinstance(r, str):
            return r
        return rule_of(parse_rule(r, [v.name for v in self.inputs],
                                  [v.labels for v in self.inputs], list(self.outputs), fieldname))

    def _check_rules(self, fs: str) -> None:
        if any(isinstance(r, _GridRule) for r in self.rules):
            if len(self.inputs) != 2 or not all(isinstance(r, _GridRule) for r in self.rules):
                raise DescriptionError(f"{fs}.rules", "grid table",
                                       f"a grid table needs exactly 2 inputs, got {len(self.inputs)}")
            n1, n2 = (len(v.terms) for v in self.inputs)
            grid = [r for r in self.rules if isinstance(r, _GridRule)]
            rows = max(r.i for r in grid) + 1
            if rows != n1 or any(sum(1 for r in grid if r.i == i) != n2 for i in range(rows)):
                raise DescriptionError(f"{fs}.rules.table", "shape", f"must be {n1} x {n2} "
                                       f"(terms of {self.inputs[0].name} x {self.inputs[1].name})")
        for k, r in enumerate(self.rules):
            if isinstance(r, Rule):
                if len(r.when) != len(self.inputs):
                    raise DescriptionError(f"{fs}.rules[{k}].when", r.when,
                                           f"needs {len(self.inputs)} labels, one per input")
                for v, lab in zip(self.inputs, r.when):
                    name = lab.label if isinstance(lab, Not) else lab
                    if lab is not None and (not isinstance(name, str) or name not in v.terms):
                        raise DescriptionError(f"{fs}.rules[{k}].when", lab,
                                               f"unknown label for input {v.name}; known: {v.labels}")
                if all(lab is None for lab in r.when):
                    raise DescriptionError(f"{fs}.rules[{k}].when", r.when, "names no input term")
            self._consequent(f"{fs}.rules[{k}].then", r.then)

    def _check_no_fire(self, fs: str) -> None:
        finite(f"{fs}.no_fire", self.no_fire)

    def _check_mfs(self, fs: str) -> None:
        for v in self.inputs:
            for label, mf in v.terms.items():
                if not isinstance(mf, MembershipFunction):
                    raise DescriptionError(f"{fs}.inputs[{v.name}].terms[{label}]", type(mf).__name__,
                                           "a type-1 system needs type-1 MFs (use IT2FuzzySystem)")

    def _value(self, fieldname: str, v: object) -> object:
        """Check one consequent value: a number or a Linear over the inputs."""
        if isinstance(v, Linear):
            if len(v.a) != len(self.inputs):
                raise DescriptionError(fieldname, v, f"needs {len(self.inputs)} input coefficients")
            return v
        return finite(fieldname, v)

    def _consequent(self, fieldname: str, then: object) -> object:
        if then is None:  # given at call time by a consequent vector state
            return None
        if isinstance(then, str):
            if then not in self.outputs:
                raise DescriptionError(fieldname, then, f"unknown output label; known: {list(self.outputs)}")
            return self._value(fieldname, self.outputs[then])
        return self._value(fieldname, then)

    def _planned(self, fieldname: str, then: object) -> object:
        """A consequent for the plan: an open one (``then=None``, given by a state vector at
        call time) plans as 0 (the plan's outputs y, y_l, y_r are then unused)."""
        c = self._consequent(fieldname, then)
        return self._value(fieldname, 0.0) if c is None else c

    def _call(self, what: str, args: tuple[ExprLike, ...]) -> FuzzyCall:
        return FuzzyCall(self, self._args(args), what)

    def _rule_index(self, i: int) -> int:
        if isinstance(i, bool) or not isinstance(i, int) or not 0 <= i < len(self.rules):
            raise DescriptionError(f"fuzzy_system[{self.name}].firing", i,
                                   f"rule index must be in [0, {len(self.rules) - 1}]")
        return i

    def __call__(self, *args: ExprLike, consequents: object = None) -> Expr:
        if consequents is not None:
            return self._adaptive(args, consequents)
        open_rules = [k for k, r in enumerate(self.rules) if r.then is None]
        if open_rules:
            raise DescriptionError(f"fuzzy_system[{self.name}].rules[{open_rules[0]}].then", None,
                                   "a rule without consequent needs fs(..., consequents=w)")
        if self.adaptive_antecedents:  # type: ignore[attr-defined]
            return self._expression_output(self._args(args))
        return self._call("y", args)

    # -- lowered into expressions (describe.antecedents) ----------------------------------------
    def _args(self, args: tuple[ExprLike, ...]) -> tuple[Expr, ...]:
        if len(args) != len(self.inputs):
            raise DescriptionError(f"fuzzy_system[{self.name}](...)", len(args),
                                   f"expects {len(self.inputs)} arguments")
        return tuple(_wrap(a, f"fuzzy_system[{self.name}] argument") for a in args)

    def _lowered(self, args: tuple[ExprLike, ...]) -> ante.Lowered:
        return ante.lower_call(self, self._args(args), it2=False)

    def _expression_output(self, args: tuple[Expr, ...]) -> Expr:
        """sum_i y_i h_i with the rules' consequents (zero or first order)."""
        ys: list[object] = []
        for k, r in enumerate(self.rules):
            c = self._consequent(f"fuzzy_system[{self.name}].rules[{k}].then", r.then)
            ys.append(c.c0 + sum(a * x for a, x in zip(c.a, args)) if isinstance(c, Linear) else c)
        return ante.output(ys, self.firings(*args))

    def grades(self, *args: ExprLike) -> tuple[Vec, ...]:
        """Per input, the vector of its terms' grades at its argument (declared order), as
        expressions (describe.antecedents; MF parameters may be states)."""
        return self._lowered(args).grades_hi

    def strengths(self, *args: ExprLike) -> Vec:
        """The raw rule firings f_i (t-norm of the grades), as expressions."""
        return self._lowered(args).f_hi

    def _adaptive(self, args: tuple[ExprLike, ...], consequents: object) -> Expr:
        """sum_i w_i h_i with w a vector state (3.20 with state consequents)."""
        adaptive.check_no_fire(self.name, float(self.no_fire))
        xs = self._call("y", args).args
        w = adaptive.rule_outputs(self.name, consequents, len(self.rules), xs)
        return adaptive.weighted(w, self.firings(*args))

    def firing(self, i: int, *args: ExprLike) -> Expr:
        """Normalised firing h_i = f_i / sum(f) (the fuzzy basis function; 0 when none fires)."""
        if self.adaptive_antecedents:  # type: ignore[attr-defined]
            return self.firings(*args)[self._rule_index(i)]
        return self._call(f"h{self._rule_index(i)}", args)

    def firings(self, *args: ExprLike) -> Vec:
        """The vector of normalised firings xi = (h_0, ..., h_{n-1}) in rule order."""
        if self.adaptive_antecedents:  # type: ignore[attr-defined]
            return ante.normalised(self.strengths(*args))
        return Vec([self.firing(i, *args) for i in range(len(self.rules))])

    def _no_plan(self) -> None:
        if self.adaptive_antecedents:  # type: ignore[attr-defined]
            raise DescriptionError(f"fuzzy_system[{self.name}]", "adaptive MF parameters",
                                   "is lowered into expressions (describe.antecedents): it has "
                                   "no plan entry nor evaluate(); use it in a controller")

    def _antecedents(self) -> tuple[tuple[int, ...], ...]:
        """MF index per input and rule: -1 = any, -(i + 2) = NOT MF i (plan.FuzzySystem)."""
        ante: list[tuple[int, ...]] = []
        for r in self.rules:
            if isinstance(r, _GridRule):
                ante.append((r.i, r.j))
            else:
                ante.append(tuple(-1 if lab is None else
                                  (-2 - v.labels.index(lab.label) if isinstance(lab, Not)
                                   else v.labels.index(lab))
                                  for v, lab in zip(self.inputs, r.when)))
        return tuple(ante)

    def _rule_semantics(self) -> dict[str, Any]:
        """Plan fields of the rule semantics: weights and connectives (empty when every rule
        is a weight-1 AND rule), the s-norm."""
        rules = [r for r in self.rules if isinstance(r, Rule)]
        weights = tuple(float(r.weight) if isinstance(r, Rule) else 1.0 for r in self.rules)
        ops = tuple(r.op if isinstance(r, Rule) else "and" for r in self.rules)
        return {"weights": weights if any(r.weight != 1.0 for r in rules) else (),
                "connectives": ops if any(r.op != "and" for r in rules) else (),
                "snorm": self.snorm}

    def evaluate(self, *xs: ArrayLike, what: str = "y") -> Any:
        """The system on numbers: ``fs.evaluate(x1, x2, ...)`` with floats or numpy arrays
        (broadcast together) gives a float or an array of the output ``what`` ("y", or an
        extra output: y_l, y_r, h<i>, h_lo<i>, h_hi<i>). This is the float64 reference
        model's evaluation (smfc_fmi.reference.fuzzy) of ``self.lower()``."""
        where = f"fuzzy_system[{self.name}].evaluate"
        self._no_plan()
        if len(xs) != len(self.inputs):
            raise DescriptionError(where, len(xs), f"expects {len(self.inputs)} arguments")
        spec = self.lower()
        if what != "y":
            catalog.check_fuzzy_output(f"{where}.what", what, spec.kind, spec.n_rules)
        ev = reference_system(spec)
        arrays = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in xs))
        out = np.empty(arrays[0].shape)
        for idx in np.ndindex(out.shape):
            point = [float(a[idx]) for a in arrays]
            if what == "y":
                out[idx] = ev(point)[0]
            else:
                out[idx] = ev.full(point)[2][what]
        return float(out) if out.ndim == 0 else out

    def _inputs_plan(self) -> tuple[plan.FuzzyInput, ...]:
        return tuple(plan.FuzzyInput(v.name, (float(v.range[0]), float(v.range[1])),
                                     tuple(v.labels), tuple(mf.lower() for mf in v.terms.values()))
                     for v in self.inputs)

    def lower(self) -> plan.FuzzySystem:
        """Plan entry: MFs per input as written, rule antecedent indices (-1 = any) and
        consequents (numbers, or for first-order TSK rows [c0, a_1, ..., a_p])."""
        self._no_plan()
        cons = [self._planned(f"rules[{k}].then", r.then) for k, r in enumerate(self.rules)]
        order = 1 if any(isinstance(c, Linear) for c in cons) else 0
        rows: tuple[object, ...]
        if order:
            rows = tuple(tuple(c.row()) if isinstance(c, Linear)
                         else (float(c),) + (0.0,) * len(self.inputs)  # type: ignore[arg-type]
                         for c in cons)
        else:
            rows = tuple(float(c) for c in cons)  # type: ignore[arg-type]
        return plan.FuzzySystem(
            name=self.name, type="t1_wavg", tnorm=self.tnorm, no_fire=float(self.no_fire),
            inputs=self._inputs_plan(), antecedents=self._antecedents(), order=order,
            consequents=rows, **self._rule_semantics())


@dataclass(frozen=True, eq=False)
class IT2FuzzySystem(FuzzySystem):
    """An interval type-2 TSK system: interval antecedents (IT2 MFs; a type-1 MF counts as an
    interval of width 0), crisp or interval consequents (a number or a pair (lo, hi)), firing
    intervals [t-norm of lower grades, t-norm of upper grades] (6.203), and the centre-of-sets
    type reducer ``reducer`` (option ``q`` for bmm). The output is y = (y_l + y_r) / 2;
    ``interval_left``/``interval_right`` give y_l, y_r and ``firing_lo``/``firing_hi`` the
    normalised lower/upper firings f/sum(f) of 6.204.
    """

    reducer: str = "eiasc"
    q: float = 0.5

    def __post_init__(self) -> None:
        if self.reducer not in REDUCERS:
            raise DescriptionError(f"fuzzy_system[{self.name}].reducer", self.reducer,
                                   f"must be one of {REDUCERS}")
        q = finite(f"fuzzy_system[{self.name}].q", self.q)
        if not 0.0 <= q <= 1.0:
            raise DescriptionError(f"fuzzy_system[{self.name}].q", self.q, "must be in [0, 1]")
        super().__post_init__()

    def _check_mfs(self, fs: str) -> None:
        pass  # type-1 and interval type-2 MFs are both allowed

    def _value(self, fieldname: str, v: object) -> object:
        """A crisp consequent c (as the interval (c, c)) or an interval (lo, hi), lo <= hi."""
        if isinstance(v, Linear):
            raise DescriptionError(fieldname, v, "first-order consequents are type-1 only")
        if isinstance(v, (tuple, list)):
            if len(v) != 2:
                raise DescriptionError(fieldname, v, "expected a pair (lo, hi)")
            lo, hi = finite(f"{fieldname}[0]", v[0]), finite(f"{fieldname}[1]", v[1])
            if lo > hi:
                raise DescriptionError(fieldname, v, "needs lo <= hi")
            return (lo, hi)
        x = finite(fieldname, v)
        return (x, x)

    def interval_left(self, *args: ExprLike, consequents: object = None) -> Expr:
        """y_l (with ``consequents``: those read in the step, a reducer other than bmm)."""
        self._no_interval("interval_left")
        return self._ends("y_l", args, consequents)

    def interval_right(self, *args: ExprLike, consequents: object = None) -> Expr:
        self._no_interval("interval_right")
        return self._ends("y_r", args, consequents)

    def _ends(self, what: str, args: tuple[ExprLike, ...], consequents: object) -> Expr:
        if consequents is None:
            return self._call(what, args)
        if self.reducer in adaptive.LINEAR_REDUCERS:
            raise DescriptionError(f"fuzzy_system[{self.name}].{what}", self.reducer,
                                   "with bmm state consequents y_l = y_r = y: call the system")
        return self._adaptive(args, consequents, what)

    def _no_interval(self, what: str) -> None:
        if self.adaptive_antecedents:  # type: ignore[attr-defined]
            raise DescriptionError(f"fuzzy_system[{self.name}].{what}", "adaptive MF parameters",
                                   "a system lowered into expressions gives its BMM output, "
                                   "zeta and firings, not the type-reduced interval")

    def _lowered(self, args: tuple[ExprLike, ...]) -> ante.Lowered:
        return ante.lower_call(self, self._args(args), it2=True)

    def _expression_output(self, args: tuple[Expr, ...]) -> Expr:
        """sum_i c_i zeta_i (6.204) with the consequents' midpoints (the BMM output, 3.61)."""
        adaptive.check_reducer(self.name, self.reducer)
        ys = [_midpoint(self._consequent(f"fuzzy_system[{self.name}].rules[{k}].then",
                                         r.then))  # type: ignore[arg-type]
              for k, r in enumerate(self.rules)]
        return ante.output(ys, self.zeta(*args))

    def grades(self, *args: ExprLike) -> tuple[Vec, ...]:
        raise DescriptionError(f"fuzzy_system[{self.name}].grades", "IT2",
                               "an IT2 system has grades_lo and grades_hi")

    def grades_lo(self, *args: ExprLike) -> tuple[Vec, ...]:
        """Per input, the lower grades of its terms (6.203), as expressions."""
        return self._lowered(args).grades_lo

    def grades_hi(self, *args: ExprLike) -> tuple[Vec, ...]:
        """Per input, the upper grades of its terms (6.203), as expressions."""
        return self._lowered(args).grades_hi

    def strengths(self, *args: ExprLike) -> Vec:
        raise DescriptionError(f"fuzzy_system[{self.name}].strengths", "IT2",
                               "an IT2 system has strengths_lo and strengths_hi")

    def strengths_lo(self, *args: ExprLike) -> Vec:
        """The raw lower rule firings (products of lower grades, 6.203), as expressions."""
        return self._lowered(args).f_lo

    def strengths_hi(self, *args: ExprLike) -> Vec:
        """The raw upper rule firings (products of upper grades, 6.203), as expressions."""
        return self._lowered(args).f_hi

    def firing(self, i: int, *args: ExprLike) -> FuzzyCall:
        raise DescriptionError(f"fuzzy_system[{self.name}].firing", i,
                               "an IT2 system has firing_lo and firing_hi")

    def firing_lo(self, i: int, *args: ExprLike) -> Expr:
        """Normalised lower firing f_lo_i / sum(f_lo) (6.204; 0 when every f_lo is 0)."""
        if self.adaptive_antecedents:  # type: ignore[attr-defined]
            return self.firings_lo(*args)[self._rule_index(i)]
        return self._call(f"h_lo{self._rule_index(i)}", args)

    def firing_hi(self, i: int, *args: ExprLike) -> Expr:
        """Normalised upper firing f_hi_i / sum(f_hi) (6.204; 0 when every f_hi is 0)."""
        if self.adaptive_antecedents:  # type: ignore[attr-defined]
            return self.firings_hi(*args)[self._rule_index(i)]
        return self._call(f"h_hi{self._rule_index(i)}", args)

    def firings(self, *args: ExprLike) -> Vec:
        raise DescriptionError(f"fuzzy_system[{self.name}].firings", "IT2",
                               "an IT2 system has firings_lo, firings_hi and zeta")

    def firings_lo(self, *args: ExprLike) -> Vec:
        """The vector of normalised lower firings (6.204)."""
        if self.adaptive_antecedents:  # type: ignore[attr-defined]
            return ante.normalised(self.strengths_lo(*args))
        return Vec([self.firing_lo(i, *args) for i in range(len(self.rules))])

    def firings_hi(self, *args: ExprLike) -> Vec:
        """The vector of normalised upper firings (6.204)."""
        if self.adaptive_antecedents:  # type: ignore[attr-defined]
            return ante.normalised(self.strengths_hi(*args))
        return Vec([self.firing_hi(i, *args) for i in range(len(self.rules))])

    def zeta(self, *args: ExprLike) -> Vec:
        """zeta_i = q h_lo_i + (1 - q) h_hi_i of 6.204 (h_hi_i when every f_lo is 0)."""
        if self.adaptive_antecedents:  # type: ignore[attr-defined]
            low = self._lowered(args)
            return ante.zeta(low.f_lo, low.f_hi, float(self.q))
        return adaptive.zeta(self.firings_lo(*args), self.firings_hi(*args), float(self.q))

    def _adaptive(self, args: tuple[ExprLike, ...], consequents: object, what: str = "y") -> Expr:
        """bmm: u = sum_i theta_i zeta_i (6.204) with theta the state consequents (the
        midpoints of a pair); any other reducer: the evaluation reads the consequents in the
        step (describe.fuzzy_adaptive)."""
        if self.adaptive_antecedents:  # type: ignore[attr-defined]
            adaptive.check_reducer(self.name, self.reducer)
        call = self._call(what, args)
        if self.reducer not in adaptive.LINEAR_REDUCERS:
            lo, hi = adaptive.it2_ends(self.name, consequents, len(self.rules), call.args)
            return FuzzyCall(self, call.args, what, tuple(zip(lo, hi)))
        adaptive.check_no_fire(self.name, float(self.no_fire))
        theta = adaptive.it2_consequents(self.name, consequents, len(self.rules), call.args)
        y = adaptive.weighted(theta, self.zeta(*args))
        return y

    def lower(self) -> plan.FuzzySystem:
        self._no_plan()
        cons = [self._planned(f"rules[{k}].then", r.then) for k, r in enumerate(self.rules)]
        return plan.FuzzySystem(
            name=self.name, type="it2", tnorm=self.tnorm, no_fire=float(self.no_fire),
            inputs=self._inputs_plan(), antecedents=self._antecedents(),
            c_lo=tuple(float(c[0]) for c in cons),  # type: ignore[index]
            c_hi=tuple(float(c[1]) for c in cons),  # type: ignore[index]
            reducer=self.reducer, q=float(self.q), **self._rule_semantics())


def _midpoint(r: tuple[float, float]) -> float:
    return 0.5 * (r[0] + r[1])


@dataclass(frozen=True, eq=False)
class MamdaniSystem(FuzzySystem):
    """A type-1 Mamdani system: rule firings (``tnorm`` / ``snorm``, NOT, weights), the
    implication of each firing with its output MF (``implication``: min clips, prod scales),
    the aggregation of the implied sets (``aggregation``: max, sum, probor) sampled at
    ``resolution`` points x_k = lo + k (hi - lo) / (N - 1) of ``output_range``, and the
    defuzzification of the samples (``defuzz``: centroid, bisector, mom, som, lom), as MATLAB's
    evalfis does. ``outputs`` maps labels to MFs of the output variable ``output_name``; a
    rule's ``then`` is an output label. ``no_fire`` (default: the middle of ``output_range``,
    MATLAB's choice) is the output when the aggregated set is 0 everywhere.
    """

    outputs: Mapping[str, MembershipFunction] = field(default_factory=dict)  # type: ignore[assignment]
    tnorm: str = "min"
    no_fire: float | None = None  # type: ignore[assignment]
    output_range: tuple[float, float] | None = None
    output_name: str = "y"
    implication: str = "min"
    aggregation: str = "max"
    defuzz: str = "centroid"
    resolution: int = 101

    def __post_init__(self) -> None:
        fs = f"fuzzy_system[{self.name}]"
        if self.output_range is None:
            raise DescriptionError(f"{fs}.output_range", None, "a Mamdani system needs (lo, hi)")
        object.__setattr__(self, "output_range", interval(f"{fs}.output_range", self.output_range))
        identifier(f"{fs}.output_name", self.output_name)
        for name, value, known in (("implication", self.implication, IMPLICATIONS),
                                   ("aggregation", self.aggregation, AGGREGATIONS)):
            if value not in known:
                raise DescriptionError(f"{fs}.{name}", value, f"must be one of {known}")
        self._check_method(fs)
        n = self.resolution
        if isinstance(n, bool) or not isinstance(n, int) or not 2 <= n <= catalog.MAX_RESOLUTION:
            raise DescriptionError(f"{fs}.resolution", n,
                                   f"must be an integer in [2, {catalog.MAX_RESOLUTION}]")
        if not isinstance(self.outputs, Mapping) or not self.outputs:
            raise DescriptionError(f"{fs}.outputs", self.outputs, "needs at least one output MF")
        super().__post_init__()

    def _check_method(self, fs: str) -> None:
        if self.defuzz not in DEFUZZ:
            raise DescriptionError(f"{fs}.defuzz", self.defuzz, f"must be one of {DEFUZZ}")

    def _check_no_fire(self, fs: str) -> None:
        if self.no_fire is None:
            object.__setattr__(self, "no_fire", _midpoint(self.output_range))  # type: ignore[arg-type]
        finite(f"{fs}.no_fire", self.no_fire)

    def _value(self, fieldname: str, v: object) -> object:
        """An output MF (type-1)."""
        if not isinstance(v, MembershipFunction):
            raise DescriptionError(fieldname, type(v).__name__,
                                   "a Mamdani output needs a type-1 membership function")
        return v

    def _consequent(self, fieldname: str, then: object) -> object:
        if not isinstance(then, str) or then not in self.outputs:
            raise DescriptionError(fieldname, then, f"a Mamdani rule's then is an output label; "
                                   f"known: {list(self.outputs)}")
        return then

    def firing(self, i: int, *args: ExprLike) -> FuzzyCall:
        raise DescriptionError(f"fuzzy_system[{self.name}].firing", i,
                               "a Mamdani system gives its crisp output only")

    def _output_plan(self) -> plan.FuzzyInput:
        lo, hi = self.output_range  # type: ignore[misc]
        return plan.FuzzyInput(self.output_name, (float(lo), float(hi)), tuple(self.outputs),
                               tuple(mf.lower() for mf in self.outputs.values()))

    def _mamdani_fields(self) -> dict[str, Any]:
        labels = list(self.outputs)
        return {"name": self.name, "tnorm": self.tnorm, "no_fire": float(self.no_fire),  # type: ignore[arg-type]
                "inputs": self._inputs_plan(), "antecedents": self._antecedents(),
                "consequents": tuple(labels.index(r.then) for r in self.rules),  # type: ignore[arg-type]
                "output": self._output_plan(), "implication": self.implication,
                "aggregation": self.aggregation, "resolution": int(self.resolution),
                **self._rule_semantics()}

    def lower(self) -> plan.FuzzySystem:
        """Plan entry: inputs and output as written, antecedent indices, the output MF index
        of every rule and the inference methods."""
        return plan.FuzzySystem(type="mamdani", defuzz=self.defuzz, **self._mamdani_fields())


@dataclass(frozen=True, eq=False)
class IT2MamdaniSystem(MamdaniSystem):
    """An interval type-2 Mamdani system (MATLAB's type-2 Mamdani): firing intervals from the
    lower and upper antecedent grades, lower and upper aggregated output sets from the lower
    and upper output MF grades at the ``resolution`` sample points, then the centroid type
    reduction ``reducer`` (any of :data:`REDUCERS`, ``q`` for bmm) over (x_k, lower mu_k, upper
    mu_k) and y = (y_l + y_r) / 2. Input and output MFs may be type-1 or interval type-2.
    ``interval_left``/``interval_right`` give y_l, y_r."""

    reducer: str = "km"
    q: float = 0.5

    def _check_method(self, fs: str) -> None:
        if self.reducer not in REDUCERS:
            raise DescriptionError(f"{fs}.reducer", self.reducer, f"must be one of {REDUCERS}")
        q = finite(f"{fs}.q", self.q)
        if not 0.0 <= q <= 1.0:
            raise DescriptionError(f"{fs}.q", self.q, "must be in [0, 1]")

    def _check_mfs(self, fs: str) -> None:
        pass  # type-1 and interval type-2 MFs are both allowed

    def _value(self, fieldname: str, v: object) -> object:
        if not isinstance(v, _MF_TYPES):
            raise DescriptionError(fieldname, type(v).__name__,
                                   "a Mamdani output needs a membership function")
        return v

    def interval_left(self, *args: ExprLike) -> FuzzyCall:
        return self._call("y_l", args)

    def interval_right(self, *args: ExprLike) -> FuzzyCall:
        return self._call("y_r", args)

    def lower(self) -> plan.FuzzySystem:
        return plan.FuzzySystem(type="it2_mamdani", reducer=self.reducer, q=float(self.q),
                                **self._mamdani_fields())
