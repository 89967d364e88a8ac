"""A fuzzy system's evaluation specialised at generation (issue 12): what is constant then is
decided then. The MF kind of every grade and the t-norm are chosen here (no runtime switch),
the rule table becomes one line per rule (no index indirection), and the consequents stay in
their constant table, which the compiler folds. The arithmetic is the runtime engine's
operation for operation (c_runtime/smfc_fuzzy.c: f = ((1 g_1) g_2 ..., min from 1, then
num + f c and den + f in rule order), so the values are its values bit for bit.

Float backends: zero-order type-1 and IT2 TSK systems with AND rules of weight 1 (IT2: then
the runtime's type reducer, c_runtime/smfc_fzx.c smfc_it2_reduce_f). Fixed point: IT2 systems
of that shape, grades and firings as c_runtime/smfc_fzx_q.c's engine computes them (the first
grade, then the rounded products or minima in input order, smfc_fire_prod_q / smfc_fire_min_q)
and the largest upper firing, then smfc_it2_reduce_q (the far-tail firings when that is below
1/2, then the type reducer), so the raw values are the engine's. The others call the runtime
engines (the fixed-point type-1 engine rescales firings across rules: smfc_fuzzy_q.c).
"""

from __future__ import annotations

from typing import Any

from .. import catalog
from ..backends import Backend
from ..plan import FuzzySystem

#: the IT2 kinds with a fixed-point function of their own (c_runtime/smfc_fzx_q.h); the others
#: go through smfc_it2_mf_eval_q
FIXED_IT2_KINDS = frozenset({"it2_gmean", "it2_gsigma", "it2_twidth", "it2_tcentre"})


def kind_function(kind: str, sfx: str) -> str:
    """The runtime's function of one MF kind (c_runtime/smfc_fuzzy.h), e.g. smfc_mf_trap_f."""
    return f"{catalog.MF_KINDS[kind].enum.lower()}{sfx}"


def firing(terms: list[str], tnorm: str, one: str, fixed: bool = False) -> str:
    """C of a rule's firing over its grades' names, as the engines compute it: the product
    from the left (1 g = g exactly), or min folded from 1 (smfc_tnorm_min_f); fixed point:
    the first grade, then smfc_fire_prod_q or smfc_fire_min_q with each next one."""
    if not terms:
        return one
    if fixed:
        expr = terms[0]
        for t in terms[1:]:
            expr = f"smfc_fire_{tnorm}_q({expr}, {t})"
        return expr
    if tnorm == "prod":
        return " * ".join(terms)
    expr = one
    for t in terms:
        expr = f"smfc_tnorm_min_f({expr}, {t})"
    return expr


def straight(fs: FuzzySystem, c: str, backend: Backend) -> dict[str, Any] | None:
    """Template context of the straight-line evaluation of ``fs`` (tables prefixed ``c``), or
    None when the runtime engine evaluates it. IT2: the grades [lower, upper] ``g<j>_<k>l``,
    ``g<j>_<k>h`` and the firing intervals, then the type reduction (smfc_it2_reduce_f)."""
    if (backend.fixed and not fs.it2) or fs.mamdani or fs.order or fs.extended_rules:
        return None
    used = {(j, a) for ante in fs.antecedents for j, a in enumerate(ante) if a >= 0}
    grades = []
    for j, inp in enumerate(fs.inputs):
        for k, (label, mf) in enumerate(zip(inp.labels, inp.mfs)):
            if (j, k) not in used:
                continue
            kind = catalog.MF_KINDS[mf.kind]
            table = f"&{c}_mfs{j}[{k}]"
            g = {"var": f"g{j}_{k}", "note": f"{inp.name} is {label}", "it2": kind.it2}
            if not fs.it2:
                g["call"] = f"{kind_function(mf.kind, backend.sfx)}({table}, fz_in[{j}])"
            elif kind.it2:
                fn = ("smfc_it2_mf_eval_q" if backend.fixed and mf.kind not in FIXED_IT2_KINDS
                      else kind_function(mf.kind, backend.sfx))
                g["call"] = f"{fn}({table}, fz_in[{j}], &g{j}_{k}l, &g{j}_{k}h)"
            elif backend.fixed:  # a type-1 MF in an IT2 system: the interval [mu, mu]
                g["call"] = f"smfc_mf_eval_q({table}, fz_in[{j}])"
            else:
                g["call"] = f"{kind_function(mf.kind, backend.sfx)}(&{c}_mfs{j}[{k}].mf, fz_in[{j}])"
            grades.append(g)
    one = "SMFC_Q30_ONE" if backend.fixed else backend.literal(1.0)

    def rules(suffix: str) -> list[str]:
        return [firing([f"g{j}_{a}{suffix}" for j, a in enumerate(ante) if a >= 0], fs.tnorm, one,
                       backend.fixed) for ante in fs.antecedents]

    if fs.it2:
        return {"grades": grades, "rules": list(zip(rules("l"), rules("h")))}
    return {"grades": grades, "rules": rules("")}
