"""The float backends: ``float64`` (C double, libm -- bit-identical to the reference model) and
``float32`` (C float, the runtime's own smfc_math.h -- bit-identical on host and target).

Every IR operation is one C statement in ``smfc_real``: the four arithmetic operations as C
operators, every other operator as the runtime's ``smfc_<op>_f``. Literals are exact: doubles
print with ``repr``, floats with numpy's shortest round-trip float32 repr and an ``f`` suffix.
"""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np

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

#: runtime files of fuzzy systems: the type-1 engine, and IT2 / firings / first order
FUZZY_RUNTIME = ("smfc_fuzzy.h", "smfc_fuzzy.c")
EXT_RUNTIME = ("smfc_tr.h", "smfc_tr_shared.h", "smfc_tr.c", "smfc_fzx.h", "smfc_fzx.c")
#: rule semantics (weights, NOT, OR) and Mamdani inference
RULES_RUNTIME = ("smfc_mam.h", "smfc_mam_shared.h", "smfc_mam.c")


class FloatPrinter(Printer):
    backend: FloatBackend

    def value(self, v: Val) -> str:
        return self.backend.literal(v.value) if v.value is not None else c_name(v)

    def _decl(self, v: Val) -> str:
        return f"const smfc_real {c_name(v)}"

    def let(self, st: Let) -> list[Line]:
        op = catalog.OPS[st.op]
        args = [str(int(a.value)) if i in op.int_args and a.value is not None else self.value(a)
                for i, a in enumerate(st.args)]
        if op.infix is not None:
            rhs = f"{op.infix}{args[0]}" if op.arity == 1 else f"{args[0]} {op.infix} {args[1]}"
        else:
            rhs = f"smfc_{op.c}_f({', '.join(args)})"
        check = [domain_check(op, args[0], "_f")] if op.domain else []
        return check + [Line(f"{self._decl(st.result)} = {rhs};", st.comment)]

    def alias(self, st: Alias) -> list[Line]:
        return [Line(f"{self._decl(st.result)} = {self.value(st.source)};", st.comment)]

    def fuzzy_args(self, st: FuzzyEval) -> tuple[list[Line], list[str]]:
        lets = [let for stmts in (*st.arg_stmts, st.cons_stmts) for let in stmts]
        return [ln for let in lets for ln in self.statement(let)], [self.value(a) for a in st.args]

    def consequents(self, st: FuzzyEval) -> list[tuple[str, str]]:
        return [(self.value(lo), self.value(hi)) for lo, hi in st.cons]

    def output(self, o: OutputIR) -> tuple[list[Line], str, str]:
        lines = [ln for st in o.stmts for ln in self.statement(st)]
        return lines, self.value(o.value), ""

    def commit(self, c: Commit) -> Line:
        lit = self.backend.literal
        state = c_name(c.state)
        return Line(f"{state} = smfc_commit_f({c_name(c.next)}, {state}, {lit(c.lo)}, "
                    f"{lit(c.hi)}, &flags);", "")

    def nonfinite(self, outputs: list[str]) -> tuple[list[Line], str]:
        return [], "!(" + "\n        && ".join(f"smfc_isfinite_f(out->{o})" for o in outputs) + ")"

    def member(self, q: Quantity, kind: str) -> dict[str, Any]:
        notes = " ".join(n for n in (q.description, f"[{q.unit}]" if q.unit else "") if n)
        return {"name": q.name, "comment": comment(notes), "init": self.backend.literal(q.value),
                "init_note": ""}

    def output_member(self, name: str) -> dict[str, Any]:
        o = next(o for o in self.ir.plan.outputs if o.name == name)
        notes = " ".join(n for n in (o.description, f"[{o.unit}]" if o.unit else "") if n)
        return {"name": name, "comment": comment(notes)}

    def system(self, fs: FuzzySystem) -> dict[str, Any]:
        lit = self.backend.literal
        zero = lit(0.0)
        wide = fs.it2 or fs.mamdani  # the IT2 MF tables (smfc_fzx.h), type-1 kinds included
        inputs = []
        for inp in fs.inputs:
            mfs = []
            for label, mf in zip(inp.labels, inp.mfs):
                width = catalog.IT2_COEFFS if wide else catalog.T1_COEFFS
                p = [lit(c) for c in mf.coeffs] + [zero] * (width - len(mf.coeffs))
                kind = catalog.MF_KINDS[mf.kind]
                init = f"{{ {kind.enum}, {{ {', '.join(p[:catalog.T1_COEFFS])} }} }}"
                if wide:  # { { kind, { p0, p1, p2, p3 } }, { p4, p5 } } (smfc_fzx.h)
                    init = f"{{ {init}, {{ {', '.join(p[catalog.T1_COEFFS:])} }} }}"
                mfs.append({"label": label, "init": init, "written": mf.written})
            inputs.append({"name": inp.name, "range": inp.range, "mfs": mfs, "note": ""})
        ctx: dict[str, Any] = {"inputs": inputs, "mf_type": "smfc_it2_mf_f" if wide else "smfc_mf_f",
                               "input_type": "smfc_it2_input_f" if wide else "smfc_t1_input_f",
                               "no_fire": f"{lit(fs.no_fire)} /* no_fire */", "note": "", "tsk": None,
                               "weights": [lit(w) for w in fs.weights] or None,
                               "grade_type": "smfc_real"}
        if fs.mamdani:
            ctx["mam"] = mamdani_tables(fs, lit, lit, "smfc_real")
            ctx.update(q=f"{lit(fs.q)} /* q */", cons_type="smfc_real")
        elif fs.it2:
            stored = self.backend.stored
            ctx.update(c_lo=[lit(c) for c in fs.c_lo], c_hi=[lit(c) for c in fs.c_hi],
                       q=f"{lit(fs.q)} /* q */", cons_type="smfc_real",
                       cons_order=consequent_order(fs, [stored(c) for c in fs.c_lo],
                                                   [stored(c) for c in fs.c_hi],
                                                   reducers=self.backend.ordered_reducers))
        elif fs.order:
            ctx.update(cons_type="smfc_real",
                       tsk={"rows": [", ".join(lit(v) for v in r) for r in fs.consequents],
                            "row_type": "smfc_real", "note": "", "extra": []})
        else:
            ctx.update(cons=[lit(c) for c in fs.consequents], cons_type="smfc_real")
        return ctx


class FloatBackend(Backend):
    fixed = False
    base_runtime = COMMON_RUNTIME + ("smfc_math.h",)

    def __init__(self, name: str, ctype: str) -> None:
        self.name = name
        self.ctype = "smfc_real"
        self.value_type = ctype
        self.sfx = "_f"
        self.config_macro = f"SMFC_NUMERIC_{name.upper()}"
        self.value_note = f"smfc_real = {ctype}"
        self.host_note = f"Converts with C casts (double <-> {ctype})."
        #: the IT2 reducers run on the consequent orders decided at generation (float64: the
        #: sorting ones, bit for bit the reference's; float32: sortfree too)
        self.ordered_reducers = (catalog.FLOAT32_ORDERED_REDUCERS if name == "float32"
                                 else catalog.SORTING_REDUCERS)

    def printer(self, ir: StepIR) -> FloatPrinter:
        return FloatPrinter(self, ir)

    def stored(self, v: float) -> float:
        """The value of ``v`` as smfc_real holds it."""
        return float(np.float32(v)) if self.name == "float32" else float(v)

    def literal(self, v: float) -> str:
        """An exact C literal (infinities: HUGE_VAL / HUGE_VALF)."""
        if math.isnan(v):
            raise DescriptionError("literal", v, "NaN has no C literal")
        if math.isinf(v):
            huge = "HUGE_VAL" if self.name == "float64" else "HUGE_VALF"
            return huge if v > 0 else f"(-{huge})"
        if self.name == "float64":
            text = repr(float(v))
        else:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                f = np.float32(v)
            if not np.isfinite(f):
                raise DescriptionError("literal", v, "overflows float32")
            text = str(f)
        if not any(ch in text for ch in ".en"):
            text += ".0"
        if self.name == "float32":
            text += "f"
        return f"({text})" if text.startswith("-") else text

    def step_headers(self, plan: Plan, extended: bool) -> tuple[str, ...]:
        if not plan.fuzzy_systems:
            return ()
        rules = ("smfc_mam.h",) if uses_rules(plan) else ()
        return (("smfc_fuzzy.h", "smfc_fzx.h") if extended else ("smfc_fuzzy.h",)) + rules

    def runtime_files(self, plan: Plan, extended: bool) -> tuple[str, ...]:
        names = self.base_runtime
        if plan.fuzzy_systems:
            names += FUZZY_RUNTIME
        if extended:
            names += EXT_RUNTIME
        if uses_rules(plan):
            names += RULES_RUNTIME
        return names
