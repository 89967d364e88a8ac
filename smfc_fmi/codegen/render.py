"""Render a :class:`~smfc_fmi.plan.Plan` into C99 sources (jinja2 templates + c_runtime/).

``render_controller`` gives the text of every generated file; ``write_controller`` writes them
with the runtime files and ``plan.json`` into a directory that builds on its own with
``cc -std=c99 *.c -lm``. The output is deterministic: same plan and numeric, same bytes.
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

from ..errors import DescriptionError
from ..paths import runtime_dir
from ..plan import Plan
from . import fuzzy_ext
from .cexpr import C_TYPES, c_expr, c_literal, check_numeric, refs
from .jinja import comment
from .jinja import environment as _env
from .numeric import FIXED_NUMERICS, is_fixed

NUMERICS: tuple[str, ...] = ("float64", "float32")
#: every numeric the C backend renders: the float ones and fixed point (render_q.py)
ALL_NUMERICS: tuple[str, ...] = NUMERICS + FIXED_NUMERICS
#: runtime files every controller needs / the ones only fuzzy controllers need
RUNTIME_FILES: tuple[str, ...] = ("smfc_runtime.h", "smfc_math.h")
FUZZY_RUNTIME_FILES: tuple[str, ...] = ("smfc_fuzzy.h", "smfc_fuzzy.c")
#: default buffer limits of c_runtime/smfc_fuzzy.h (checked here, at render time)
SMFC_MAX_INPUTS = 4
SMFC_MAX_MFS_PER_INPUT = 16
#: the generated main driver without arguments: steps run / printed every
MAIN_STEPS = 300
MAIN_PRINT_EVERY = 50

_MF_KINDS = {"trap": ("SMFC_MF_TRAP", 4), "lshoulder": ("SMFC_MF_LSHOULDER", 2),
             "rshoulder": ("SMFC_MF_RSHOULDER", 2), "gauss": ("SMFC_MF_GAUSS", 2),
             "bell": ("SMFC_MF_BELL", 3), "sigmoid": ("SMFC_MF_SIGMOID", 2)}
_TNORMS = {"prod": "SMFC_TNORM_PROD", "min": "SMFC_TNORM_MIN"}
#: object-like macros of <math.h> and smfc headers: a struct member with such a name breaks
_RESERVED = frozenset(
    "HUGE_VAL HUGE_VALF HUGE_VALL INFINITY NAN FP_INFINITE FP_NAN FP_NORMAL FP_SUBNORMAL FP_ZERO "
    "FP_FAST_FMA FP_FAST_FMAF FP_FAST_FMAL FP_ILOGB0 FP_ILOGBNAN MATH_ERRNO MATH_ERREXCEPT "
    "math_errhandling _Bool _Complex _Imaginary".split())


def _member(section: str, name: str) -> str:
    if name in _RESERVED or name.startswith("SMFC_") or name.startswith("smfc_"):
        raise DescriptionError(f"{section}.name", name, "clashes with a C library or smfc macro")
    return name


def _quantity(q: dict, section: str, numeric: str) -> dict[str, Any]:
    notes = [q.get("description", ""), f"[{q['unit']}]" if q.get("unit") else ""]
    return {"name": _member(section, q["name"]), "comment": comment(" ".join(n for n in notes if n)),
            "value": c_literal(q["value"], numeric) if "value" in q else None,
            "min": c_literal(q["min"], numeric) if "min" in q else None,
            "max": c_literal(q["max"], numeric) if "max" in q else None}


def _fuzzy_system(plan: Plan, fs: dict, numeric: str) -> dict[str, Any]:
    where = f"fuzzy_system[{fs['name']}]"
    if fs.get("type") != "t1_wavg":
        raise DescriptionError(f"{where}.type", fs.get("type"), "the C backend supports t1_wavg")
    if fs["tnorm"] not in _TNORMS:
        raise DescriptionError(f"{where}.tnorm", fs["tnorm"], f"must be one of {tuple(_TNORMS)}")
    if not 1 <= len(fs["inputs"]) <= SMFC_MAX_INPUTS:
        raise DescriptionError(f"{where}.inputs", len(fs["inputs"]),
                               f"the C runtime takes 1..{SMFC_MAX_INPUTS} inputs per system "
                               "(SMFC_MAX_INPUTS in c_runtime/smfc_fuzzy.h)")
    inputs = []
    for inp in fs["inputs"]:
        if not 1 <= len(inp["mfs"]) <= SMFC_MAX_MFS_PER_INPUT:
            raise DescriptionError(f"{where}.inputs[{inp['name']}].mfs", len(inp["mfs"]),
                                   f"the C runtime takes 1..{SMFC_MAX_MFS_PER_INPUT} MFs per "
                                   "input (SMFC_MAX_MFS_PER_INPUT in c_runtime/smfc_fuzzy.h)")
        mfs = []
        for label, mf in zip(inp["labels"], inp["mfs"]):
            if mf["kind"] not in _MF_KINDS:
                raise DescriptionError(f"{where}.inputs[{inp['name']}].mfs[{label}].kind",
                                       mf["kind"], f"must be one of {tuple(_MF_KINDS)}")
            enum, n = _MF_KINDS[mf["kind"]]
            if len(mf["coeffs"]) != n:
                raise DescriptionError(f"{where}.inputs[{inp['name']}].mfs[{label}].coeffs",
                                       mf["coeffs"], f"{mf['kind']} takes {n} coefficients")
            coeffs = [c_literal(c, numeric) for c in mf["coeffs"]]
            coeffs += [c_literal(0.0, numeric)] * (4 - n)
            mfs.append({"label": label, "kind": enum, "coeffs": coeffs})
        inputs.append({"name": inp["name"], "range": inp["range"], "mfs": mfs})
    rules = []
    for ante, cons in zip(fs["antecedents"], fs["consequents"]):
        if len(ante) != len(inputs) or not all(
                -1 <= i < len(inputs[j]["mfs"]) for j, i in enumerate(ante)):
            raise DescriptionError(f"{where}.antecedents", ante, "index out of range")
        terms = [f"{inputs[j]['name']} is {inputs[j]['mfs'][i]['label']}"
                 for j, i in enumerate(ante) if i >= 0]
        rules.append({"ante": ", ".join(str(int(i)) for i in ante),
                      "cons": c_literal(cons, numeric),
                      "text": f"IF {' AND '.join(terms)} THEN y = {float(cons)!r}"})
    if len(fs["consequents"]) != len(rules) or not rules:
        raise DescriptionError(f"{where}.consequents", fs["consequents"], "one per rule needed")
    return {"name": fs["name"], "c": f"{plan.name}_{fs['name']}", "inputs": inputs,
            "rules": rules, "tnorm": _TNORMS[fs["tnorm"]], "tnorm_name": fs["tnorm"],
            "no_fire": c_literal(fs["no_fire"], numeric)}


def _trees(plan: Plan) -> list[list]:
    """Every expression tree the step evaluates."""
    trees = [a for s in plan["steps"]
             for a in (s["args"] if s["kind"] == "fuzzy" else [s["expr"]])]
    return trees + [o["expr"] for o in plan["outputs"]] + [u["rate"] for u in plan["updates"]]


def _uses(plan: Plan, kind: str) -> set[str]:
    return set().union(*(refs(t, kind) for t in _trees(plan)))


def _system(plan: Plan, fs: dict, numeric: str) -> dict[str, Any]:
    return fuzzy_ext.system_context(plan, fs, numeric, _fuzzy_system, _MF_KINDS)


def _steps(plan: Plan, numeric: str, systems: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    used = _uses(plan, "sig")
    out = []
    for s in plan["steps"]:
        desc = s.get("description") or ""
        step: dict[str, Any] = {"kind": s["kind"], "target": s["target"],
                                "used": s["target"] in used}
        if s["kind"] == "expr":
            step["expr"] = c_expr(s["expr"], numeric)
            step["comment"] = comment(f"{s['target']}: {desc}" if desc else s["target"])
        elif s["kind"] == "fuzzy":
            if s["system"] not in systems:
                raise DescriptionError(f"step[{s['target']}].system", s["system"], "unknown")
            step["system"] = f"{plan.name}_{s['system']}"
            step["args"] = [c_expr(a, numeric) for a in s["args"]]
            fuzzy_ext.annotate_step(step, s, systems[s["system"]], used)
            what = desc or ("hidden fuzzy call" if s.get("hidden") else "")
            step["comment"] = comment(f"{s['target']}: {what + '; ' if what else ''}fuzzy system "
                                      f"{s['system']}, y = sum(f c) / sum(f) (3.20)")
        else:
            raise DescriptionError(f"step[{s['target']}].kind", s["kind"], "unknown step kind")
        out.append(step)
    return out


def _context(plan: Plan, numeric: str) -> dict[str, Any]:
    states = {q["name"]: _quantity(q, "state", numeric) for q in plan["states"]}
    updates = []
    for u in plan["updates"]:
        if u.get("method", "euler") != "euler":
            raise DescriptionError(f"update[{u['state']}].method", u["method"], "must be euler")
        q = states[u["state"]]
        updates.append({"state": u["state"], "rate": c_expr(u["rate"], numeric), "min": q["min"],
                        "max": q["max"], "comment": comment(u.get("description", ""))})
    outputs = [{**_quantity(o, "output", numeric), "expr": c_expr(o["expr"], numeric)}
               for o in plan["outputs"]]
    systems = {fs["name"]: _system(plan, fs, numeric) for fs in plan["fuzzy_systems"]}
    steps = _steps(plan, numeric, systems)
    uses_self = bool(_uses(plan, "param") or _uses(plan, "state") or updates)
    uses_in = bool(_uses(plan, "in"))
    return {
        "name": plan.name, "NAME": plan.name, "digest": plan.digest, "numeric": numeric,
        "ctype": C_TYPES[numeric], "description": comment(plan["description"]),
        "T": c_literal(plan.sample_time, numeric), "T_repr": repr(float(plan.sample_time)),
        "inputs": [_quantity(q, "input", numeric) for q in plan["inputs"]],
        "outputs": outputs,
        "params": [_quantity(q, "parameter", numeric) for q in plan["parameters"]],
        "states": list(states.values()), "updates": updates, "steps": steps,
        "systems": list(systems.values()), "ext": fuzzy_ext.needs_runtime(plan),
        "uses_self": uses_self, "uses_in": uses_in,
        "max_inputs": max((len(fs["inputs"]) for fs in plan["fuzzy_systems"]), default=0),
        "max_mfs": max((len(i["mfs"]) for fs in plan["fuzzy_systems"] for i in fs["inputs"]),
                       default=0),
        "zero": c_literal(0.0, numeric),
        "n_fixed": MAIN_STEPS, "print_every": MAIN_PRINT_EVERY,
    }


def render_config(numeric: str) -> str:
    """Text of ``smfc_config.h`` for ``numeric``."""
    check_numeric(numeric)
    return _env().get_template("smfc_config.h.j2").render(numeric=numeric,
                                                          ctype=C_TYPES[numeric])


def render_controller(plan: Plan, numeric: str) -> dict[str, str]:
    """File name -> text of ``smfc_config.h``, ``NAME.h``, ``NAME.c`` and ``main_NAME.c``."""
    check_numeric(numeric)
    _member("controller", plan.name)
    if is_fixed(numeric):
        from .render_q import render_fixed

        return render_fixed(plan, numeric)
    ctx = _context(plan, numeric)
    env = _env()
    return {
        "smfc_config.h": render_config(numeric),
        f"{plan.name}.h": env.get_template("controller.h.j2").render(ctx),
        f"{plan.name}.c": env.get_template("controller.c.j2").render(ctx),
        f"main_{plan.name}.c": env.get_template("main.c.j2").render(ctx),
    }


def runtime_files(plan: Plan, numeric: str = "float64") -> list[Path]:
    """The c_runtime/ files a plan's generated C needs (in ``numeric``)."""
    if is_fixed(numeric):
        from .render_q import runtime_names

        return [runtime_dir() / n for n in runtime_names(plan)]
    names = RUNTIME_FILES + (FUZZY_RUNTIME_FILES if plan["fuzzy_systems"] else ())
    names += fuzzy_ext.EXT_RUNTIME_FILES if fuzzy_ext.needs_runtime(plan) else ()
    return [runtime_dir() / n for n in names]


def render_cdef(plan: Plan, numeric: str) -> str:
    """Declarations of the generated API for ``cffi.FFI.cdef`` (no preprocessor lines); fixed
    point adds its host boundary functions (render_q)."""
    check_numeric(numeric)
    n = plan.name
    lines = [f"typedef {'int32_t' if is_fixed(numeric) else C_TYPES[numeric]} smfc_real;"]
    for sect, key in (("INPUTS", "inputs"), ("OUTPUTS", "outputs"), ("PARAMS", "parameters"),
                      ("STATES", "states")):
        lines.append(f"#define {n}_N_{sect} {len(plan[key])}")
    for tag, key in (("inputs", "inputs"), ("outputs", "outputs"), ("params", "parameters"),
                     ("states", "states")):
        members = [f"smfc_real {q['name']};" for q in plan[key]] or ["smfc_real unused_;"]
        lines.append(f"typedef struct {{ {' '.join(members)} }} {n}_{tag}_t;")
    lines += [f"typedef struct {{ {n}_params_t p; {n}_states_t x; }} {n}_t;",
              f"void {n}_init({n}_t *self);", f"void {n}_reset({n}_t *self);",
              f"unsigned {n}_step({n}_t *self, const {n}_inputs_t *in, {n}_outputs_t *out);",
              f"unsigned {n}_step_v({n}_t *self, const smfc_real *in, smfc_real *out);"]
    if is_fixed(numeric):
        from .render_q import host_cdef

        lines += host_cdef(plan)
    return "\n".join(lines) + "\n"


def write_controller(plan: Plan, numeric: str, out_dir: str | Path) -> list[Path]:
    """Write the rendered files, the runtime files they need and ``plan.json``; return paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for fname, text in render_controller(plan, numeric).items():
        p = out / fname
        p.write_text(text, encoding="utf-8")
        paths.append(p)
    for src in runtime_files(plan, numeric):
        dst = out / src.name
        shutil.copyfile(src, dst)
        paths.append(dst)
    pj = out / "plan.json"
    pj.write_text(plan.json, encoding="utf-8")
    paths.append(pj)
    return paths
