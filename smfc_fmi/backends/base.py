"""What every numeric backend provides to the one template set (templates/controller/).

A backend is an object (``float64``, ``float32``, ``q16.16``); the numeric is a string only at
the CLI and API edge (:func:`smfc_fmi.backends.get`). :meth:`Backend.printer` binds it to one
plan's step IR and prints every IR statement as C, one operation per line with its comment;
everything else -- the file layout, the fuzzy tables' shape, the step's structure -- is the
templates'.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from .. import catalog
from ..elements import caccess, cident
from ..ir import Alias, Commit, FuzzyEval, Let, OutputIR, StepIR, Val
from ..ir import lower as lower_ir
from ..plan import FuzzySystem, Plan, Quantity

#: files of c_runtime/ every controller needs, whatever its numeric
COMMON_RUNTIME: tuple[str, ...] = ("smfc_runtime.h", "smfc_enums.h")


def _chunks(values: list[str], n: int = 6) -> list[str]:
    """Table initialiser lines of ``n`` values."""
    return [", ".join(values[i:i + n]) for i in range(0, len(values), n)]


def uses_rules(plan: Plan) -> bool:
    """True when a system of ``plan`` needs c_runtime/smfc_mam*: Mamdani inference or rules
    beyond weight-1 AND rules."""
    return any(fs.mamdani or fs.extended_rules for fs in plan.fuzzy_systems)


def mamdani_tables(fs: FuzzySystem, grade: Callable[[float], str], value: Callable[[float], str],
                   ctype: str) -> dict[str, Any]:
    """Template context of a Mamdani system's sampled output: the grades of every output MF
    at the samples (``grade`` prints one), the samples (IT2), lo and dx (``value``); ``extra``:
    the initialisers a numeric's system struct adds at its end (none here)."""
    out = fs.output
    assert out is not None
    lo_rows = [{"label": lab, "written": mf.written, "lines": _chunks([grade(g) for g in lo])}
               for lab, mf, (lo, _) in zip(out.labels, out.mfs, fs.out_grades)]
    hi_rows = [{"label": lab, "written": mf.written, "lines": _chunks([grade(g) for g in hi])}
               for lab, mf, (_, hi) in zip(out.labels, out.mfs, fs.out_grades)]
    return {"n_samples": fs.resolution, "n_out": len(out.mfs), "out_lo": lo_rows,
            "out_hi": hi_rows if fs.it2 and hi_rows != lo_rows else None,
            "points": _chunks([value(x) for x in fs.samples]) if fs.it2 else None,
            "lo": value(out.range[0]), "dx": value(fs.step), "ctype": ctype,
            "range": out.range, "name": out.name, "extra": None}


#: most rules an order table indexes (unsigned short entries)
MAX_ORDERED_RULES = 65535


def consequent_order(fs: FuzzySystem, c_lo: Sequence[float], c_hi: Sequence[float],
                     bound: float = math.inf,
                     reducers: frozenset[str] = catalog.SORTING_REDUCERS) -> list[str] | None:
    """Initialiser lines of the two consequent orders a sorting reducer would sort an IT2
    system's constant consequents into (``c_lo``, ``c_hi``: the values as the backend stores
    them): the rules by ascending c_lo, then by ascending -c_hi, ties in rule order, as the
    runtime's sorts order the pairs (x, rule). The ordered reducer checks only the firings in
    the step, so the consequents are validated here: finite, c_lo <= c_hi and max|c| n below
    ``bound`` (the fixed-point reducer's limit). ``reducers``: those that take the orders
    (fixed point: sortfree too, catalog.FIXED_EXACT_REDUCERS). None when the step sorts (another reducer, rule
    semantics of c_runtime/smfc_mam*, too many rules, consequents the step's check refuses)."""
    n = len(c_lo)
    if (not fs.it2 or fs.mamdani or fs.extended_rules or fs.reducer not in reducers
            or n > MAX_ORDERED_RULES):
        return None
    if not all(math.isfinite(lo) and math.isfinite(hi) and lo <= hi for lo, hi in zip(c_lo, c_hi)):
        return None
    if max(abs(c) for c in (*c_lo, *c_hi)) * n >= bound:
        return None
    left = sorted(range(n), key=lambda r: (c_lo[r], r))
    right = sorted(range(n), key=lambda r: (-c_hi[r], r))
    return _chunks([f"{r}u" for r in left], 10) + _chunks([f"{r}u" for r in right], 10)


@dataclass(frozen=True)
class Line:
    """One C statement (or declaration) and the comment that explains it."""

    code: str
    comment: str = ""

    def __str__(self) -> str:
        return f"{self.code} /* {comment(self.comment)} */" if self.comment else self.code


#: how each reference kind is read inside <name>_step (``self`` and ``in`` are its arguments)
ACCESS: dict[str, str] = {"in": "in->{}", "param": "self->p.{}", "state": "self->x.{}",
                          "sig": "sig_{}", "tmp": "{}", "next": "n_{}"}


#: kinds read from a struct member (a vector element is ``w[3]`` of the array member ``w``)
MEMBER_KINDS = ("in", "param", "state")


def c_name(v: Val) -> str:
    """C text of a named value (not a literal): a struct member reads a vector element as
    ``self->x.w[3]`` (a matrix element ``self->x.P[0][1]``), a local value of an element is
    named ``sig_w_3``, ``n_w_3``."""
    return ACCESS[v.kind].format(caccess(v.name) if v.kind in MEMBER_KINDS else cident(v.name))


def domain_check(op: catalog.Op, arg: str, sfx: str) -> Line:
    """``flags |= smfc_dom_<domain><sfx>(arg);``: the step flag DOMAIN of an operation whose
    argument 0 is outside its domain (catalogue :data:`~smfc_fmi.catalog.DOMAINS`)."""
    return Line(f"flags |= smfc_dom_{op.domain}{sfx}({arg});",
                f"{op.name} needs {catalog.DOMAINS[op.domain][1]}")


def comment(text: str) -> str:
    """Text safe inside a one-line ``/* */`` comment."""
    return " ".join(str(text).split()).replace("*/", "* /").replace("??", "? ?")


class Printer(ABC):
    """A backend bound to one step IR."""

    def __init__(self, backend: Backend, ir: StepIR) -> None:
        self.backend = backend
        self.ir = ir

    @abstractmethod
    def let(self, st: Let) -> list[Line]: ...

    @abstractmethod
    def alias(self, st: Alias) -> list[Line]: ...

    @abstractmethod
    def fuzzy_args(self, st: FuzzyEval) -> tuple[list[Line], list[str]]:
        """The statements of the arguments (each argument's operations, then what brings it
        into the system's input format) and the C values of the arguments."""

    @abstractmethod
    def consequents(self, st: FuzzyEval) -> list[tuple[str, str]]:
        """C values (c_lo, c_hi) per rule of an evaluation's run-time consequents, in the
        system's consequent format (their statements are part of :meth:`fuzzy_args`)."""

    @abstractmethod
    def output(self, o: OutputIR) -> tuple[list[Line], str, str]:
        """(statements, C value, format note) of one output."""

    @abstractmethod
    def commit(self, c: Commit) -> Line: ...

    @abstractmethod
    def system(self, fs: FuzzySystem) -> dict[str, Any]:
        """Template context of one fuzzy system's constant tables."""

    @abstractmethod
    def member(self, q: Quantity, kind: str) -> dict[str, Any]:
        """A member of the parameter/state/input struct: C initialiser and notes."""

    @abstractmethod
    def output_member(self, name: str) -> dict[str, Any]: ...

    @abstractmethod
    def nonfinite(self, outputs: list[str]) -> tuple[list[Line], str]:
        """Statements before the test, and the C condition (one output's test per line) under
        which the step raises SMFC_FLAG_NONFINITE."""

    def extra_note(self, st: FuzzyEval, kind: str) -> str:
        """Format note of an extra output of a fuzzy evaluation (empty for floats)."""
        return ""

    def report(self) -> dict[str, Any] | None:
        """The per-value format report (``numeric.json``), for backends that have one."""
        return None

    def statement(self, st: Let | Alias) -> list[Line]:
        return self.let(st) if isinstance(st, Let) else self.alias(st)


class Backend(ABC):
    """One numeric: its C type, literals, runtime files and statement printer."""

    #: the numeric's name at the CLI and API edge
    name: str
    #: C type of every value in generated code
    ctype: str
    #: suffix of the runtime functions and types of this arithmetic (_f, _q)
    sfx: str
    #: the macro smfc_config.h defines
    config_macro: str
    #: the C type ``ctype`` stands for (cffi declarations)
    value_type: str
    #: what a value is, for the generated files' headers
    value_note: str
    #: how the host boundary converts doubles
    host_note: str
    #: fixed point (raw integer values with per-value formats)
    fixed: bool = False
    #: the c_runtime/ files of a controller without fuzzy systems
    base_runtime: tuple[str, ...] = COMMON_RUNTIME
    #: the reducers whose C takes consequent orders (smfc_tr_reduce_ordered_*): with run-time
    #: consequents the instance keeps them, re-sorted by insertion every step
    ordered_reducers: frozenset[str] = catalog.SORTING_REDUCERS
    #: evaluation order of independent operands in the step IR (smfc_fmi.ir.ORDERS): no value
    #: depends on it, only the compiled code's size and speed
    ir_order: str = "source"

    def lower(self, plan: Plan) -> StepIR:
        """The plan's step IR in this backend's evaluation order."""
        return lower_ir(plan, self.ir_order)

    @abstractmethod
    def printer(self, ir: StepIR) -> Printer: ...

    @abstractmethod
    def literal(self, v: float) -> str: ...

    @abstractmethod
    def runtime_files(self, plan: Plan, extended: bool) -> tuple[str, ...]:
        """The c_runtime/ files a plan's generated C needs in this numeric."""

    @abstractmethod
    def step_headers(self, plan: Plan, extended: bool) -> tuple[str, ...]:
        """The runtime headers a generated step includes."""

    def supports(self, plan: Plan) -> None:
        """Raise :class:`~smfc_fmi.errors.DescriptionError` naming what this backend cannot
        build (default: everything the plan holds is supported)."""
        self.printer(self.lower(plan))

    def __repr__(self) -> str:
        return f"<backend {self.name}>"
