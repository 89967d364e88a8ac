"""C rendering context of the fuzzy systems beyond the zero-order type-1 weighted average:
first-order TSK rows, normalised firings (extra outputs ``h<i>``) and interval type-2 systems
(c_runtime/smfc_fzx.[ch] with the type reducers of c_runtime/smfc_tr.[ch])."""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import Any

from ..errors import DescriptionError
from ..plan import Plan
from .cexpr import c_literal

EXT_RUNTIME_FILES: tuple[str, ...] = ("smfc_tr.h", "smfc_tr.c", "smfc_fzx.h", "smfc_fzx.c")
_IT2_KINDS = {"it2_gmean": ("SMFC_MF_IT2_GMEAN", 4), "it2_gsigma": ("SMFC_MF_IT2_GSIGMA", 3),
              "it2_twidth": ("SMFC_MF_IT2_TWIDTH", 3), "it2_tcentre": ("SMFC_MF_IT2_TCENTRE", 4),
              "it2_ellip": ("SMFC_MF_IT2_ELLIP", 6)}
_REDUCERS = {"km": "SMFC_TR_KM", "ekm": "SMFC_TR_EKM", "iasc": "SMFC_TR_IASC",
             "eiasc": "SMFC_TR_EIASC", "sortfree": "SMFC_TR_SORTFREE", "nt": "SMFC_TR_NT",
             "bmm": "SMFC_TR_BMM", "first_order": "SMFC_TR_FIRST_ORDER", "wm": "SMFC_TR_WM"}
_EXTRA = re.compile(r"^(y_l|y_r|h|h_lo|h_hi)(\d*)$")


def is_extended(plan: Plan, fs: dict) -> bool:
    """True when ``fs`` needs the extended runtime (IT2, first order, or firings asked for)."""
    if fs["type"] == "it2" or fs.get("order", 0):
        return True
    return any(s["kind"] == "fuzzy" and s["system"] == fs["name"] and s.get("extra")
               for s in plan["steps"])


def needs_runtime(plan: Plan) -> bool:
    return any(is_extended(plan, fs) for fs in plan["fuzzy_systems"])


def system_context(plan: Plan, fs: dict, numeric: str,
                   t1_context: Callable[[Plan, dict, str], dict[str, Any]],
                   mf_kinds: dict[str, tuple[str, int]]) -> dict[str, Any]:
    """Template context of one system; ``t1_context`` renders type-1 tables and ``mf_kinds``
    maps type-1 MF kinds to their C enum and coefficient count."""
    where = f"fuzzy_system[{fs['name']}]"
    if fs["type"] != "it2":
        order = fs.get("order", 0)
        spec = dict(fs, consequents=[r[0] for r in fs["consequents"]]) if order else fs
        ctx = t1_context(plan, spec, numeric)
        ctx.update(it2=False, ext=is_extended(plan, fs), rows=None)
        if order:
            width = len(fs["inputs"]) + 1
            ctx["rows"] = [", ".join(c_literal(v, numeric) for v in row) for row in fs["consequents"]]
            ctx["row_width"] = width
            for rule, row in zip(ctx["rules"], fs["consequents"]):
                terms = " + ".join(f"{float(a)!r} {inp['name']}"
                                   for a, inp in zip(row[1:], fs["inputs"]))
                rule["text"] = rule["text"].rsplit(" THEN ", 1)[0] + f" THEN y = {float(row[0])!r} + {terms}"
        return ctx
    if fs["reducer"] not in _REDUCERS:
        raise DescriptionError(f"{where}.reducer", fs["reducer"], f"must be one of {tuple(_REDUCERS)}")
    inputs = []
    for inp in fs["inputs"]:
        mfs = []
        for label, mf in zip(inp["labels"], inp["mfs"]):
            zero = c_literal(0.0, numeric)
            if mf["kind"] in _IT2_KINDS:
                enum, n = _IT2_KINDS[mf["kind"]]
                if len(mf["coeffs"]) != n:
                    raise DescriptionError(f"{where}.inputs[{inp['name']}].mfs[{label}].coeffs",
                                           mf["coeffs"], f"{mf['kind']} takes {n} coefficients")
                p = [c_literal(c, numeric) for c in mf["coeffs"]] + [zero] * (6 - n)
            elif mf["kind"] in mf_kinds:
                enum, n = mf_kinds[mf["kind"]]
                p = [c_literal(v, numeric) for v in mf["coeffs"]] + [zero] * (6 - n)
            else:
                raise DescriptionError(f"{where}.inputs[{inp['name']}].mfs[{label}].kind", mf["kind"],
                                       f"must be one of {tuple(_IT2_KINDS) + tuple(mf_kinds)}")
            mfs.append({"label": label, "kind": enum, "p": p})
        inputs.append({"name": inp["name"], "range": inp["range"], "mfs": mfs})
    rules = []
    for ante, lo, hi in zip(fs["antecedents"], fs["c_lo"], fs["c_hi"]):
        terms = [f"{inputs[j]['name']} is {inputs[j]['mfs'][i]['label']}"
                 for j, i in enumerate(ante) if i >= 0]
        rules.append({"ante": ", ".join(str(int(i)) for i in ante), "lo": c_literal(lo, numeric),
                      "hi": c_literal(hi, numeric),
                      "text": f"IF {' AND '.join(terms)} THEN y in [{float(lo)!r}, {float(hi)!r}]"})
    return {"name": fs["name"], "c": f"{plan.name}_{fs['name']}", "it2": True, "ext": True,
            "inputs": inputs, "rules": rules, "n_grades": sum(len(i["mfs"]) for i in inputs),
            "tnorm": "SMFC_TNORM_MIN" if fs["tnorm"] == "min" else "SMFC_TNORM_PROD",
            "tnorm_name": fs["tnorm"], "reducer": _REDUCERS[fs["reducer"]],
            "reducer_name": fs["reducer"], "q": c_literal(fs["q"], numeric),
            "no_fire": c_literal(fs["no_fire"], numeric)}


def annotate_step(step: dict[str, Any], plan_step: dict, system: dict[str, Any],
                  used: set[str]) -> None:
    """Add what the extended step template needs: the system and the extra outputs (and
    whether later code reads each of them)."""
    if not system["ext"]:
        step["ext"] = False
        return
    extras = []
    for what, sig in sorted(plan_step.get("extra", {}).items()):
        m = _EXTRA.match(what)
        if m is None:
            raise DescriptionError(f"step[{plan_step['target']}].extra", what, "unknown output")
        kind, idx = m.group(1), m.group(2)
        if kind.startswith("h") and not (idx and int(idx) < len(system["rules"])):
            raise DescriptionError(f"step[{plan_step['target']}].extra", what, "rule index out of range")
        if (kind in ("y_l", "y_r", "h_lo", "h_hi")) != system["it2"]:
            raise DescriptionError(f"step[{plan_step['target']}].extra", what,
                                   "not an output of this kind of fuzzy system")
        extras.append({"sig": sig, "kind": kind, "index": int(idx) if idx else None,
                       "used": sig in used})
    step.update(ext=True, it2=system["it2"], sys=system, extras=extras,
                wants={e["kind"] for e in extras})
