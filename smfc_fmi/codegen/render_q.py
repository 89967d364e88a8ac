"""Rendering of the fixed-point backend (numeric ``"q16.16"``): plan -> C with int32 Q values.

The generated API keeps the shape of the float API (``NAME_t``, ``NAME_init/reset/step/
step_v``, ``NAME_inputs_t`` ...) with ``smfc_q`` (int32_t) raw values; the fraction bits
of every member are ``NAME_FRAC_<IN|OUT|PARAM|STATE>_<member>`` macros in ``NAME.h`` (from
:mod:`smfc_fmi.codegen.numeric`). ``NAME_host.c`` is a host-only boundary wrapper that
converts double <-> Q (SIL, the main driver); the target build never compiles it, so it pulls
in no soft double.
"""

from __future__ import annotations

import json
import re
from typing import Any

from ..errors import DescriptionError
from ..plan import Plan
from . import fuzzy_ext
from .numeric import (
    QTNORMS,
    UNIT_FRAC,
    Lowerer,
    QVal,
    frac_for,
    fuzzy_system,
    it2_system,
    limit,
    q_name,
    q_raw,
)

#: buffer limits of c_runtime/smfc_runtime.h (checked at render time)
SMFC_MAX_INPUTS = 4
SMFC_MAX_MFS_PER_INPUT = 16


def _cmt(text: str) -> str:
    from .render import comment

    return comment(text)


def _member_row(q: dict, frac: int, lo: float, hi: float, kind: str) -> dict[str, Any]:
    notes = [q.get("description", ""), f"[{q['unit']}]" if q.get("unit") else ""]
    text = " ".join(n for n in notes if n)
    return {"name": q["name"], "frac": frac, "q": q_name(frac),
            "comment": _cmt(f"{q_name(frac)}{', ' + text if text else ''}"),
            "value": (q_raw(float(q["value"]), frac) if "value" in q else None),
            "value_real": repr(float(q["value"])) if "value" in q else None,
            "range": f"[{lo:.9g}, {hi:.9g}]", "kind": kind}


def lower_plan(plan: Plan) -> dict[str, Any]:
    """Template context of the fixed-point files, including the ``numeric`` report."""
    from .render import _member, _uses

    low = Lowerer(plan)
    name = plan.name
    _member("controller", name)
    rows: dict[str, list[dict[str, Any]]] = {}
    for kind, section, tag in (("in", "inputs", "IN"), ("param", "parameters", "PARAM"),
                               ("state", "states", "STATE")):
        rows[tag] = []
        for q in plan[section]:
            _member(section[:-1], q["name"])
            v = low.refs[kind][q["name"]]
            rows[tag].append(_member_row(q, v.frac, v.lo, v.hi, tag))
    systems = {fs["name"]: _system_ctx(plan, fs, name) for fs in plan["fuzzy_systems"]}
    used = _uses(plan, "sig")
    steps = []
    sig_fmt: dict[str, Any] = {}
    for s in plan["steps"]:
        desc = s.get("description") or ""
        if s["kind"] == "expr":
            v = low.expr(s["expr"])
            ref = low.define(s["target"], v)
            steps.append({"kind": "expr", "target": s["target"], "code": v.code,
                          "used": s["target"] in used,
                          "comment": _cmt(f"{s['target']}: {desc + '; ' if desc else ''}"
                                          f"{q_name(v.frac)} in [{v.lo:.9g}, {v.hi:.9g}]")})
        elif s["kind"] == "fuzzy":
            if s["system"] not in systems:
                raise DescriptionError(f"step[{s['target']}].system", s["system"], "unknown")
            sq = systems[s["system"]]
            args = []
            for a, inp in zip(s["args"], sq["inputs"]):
                av = low.expr(a)
                args.append(Lowerer.cvt(av, inp["frac"]))
            v = QVal("", sq["frac"], sq["lo"], sq["hi"])
            ref = low.define(s["target"], v)
            extras = _extras(s, sq, used)
            for e in extras:
                if e["kind"] in ("y_l", "y_r"):
                    ev = QVal("", sq["frac"], sq["lo"], sq["hi"])
                else:
                    ev = QVal("", UNIT_FRAC, 0.0, 1.0)
                sig_fmt[e["sig"]] = low.define(e["sig"], ev).fmt
            what = desc or ("hidden fuzzy call" if s.get("hidden") else "")
            how = ("type reducer " + sq["reducer_name"] + ", y = (y_l + y_r) / 2"
                   if sq["it2"] else "y = sum(f y_i) / sum(f) (3.20)")
            steps.append({"kind": "fuzzy", "target": s["target"], "system": sq["c"],
                          "args": args, "used": s["target"] in used, "sys": sq,
                          "ext": sq["ext"], "extras": extras,
                          "wants": {e["kind"] for e in extras},
                          "comment": _cmt(f"{s['target']}: {what + '; ' if what else ''}fuzzy "
                                          f"system {s['system']}, {how}, "
                                          f"{q_name(sq['frac'])}")})
        else:
            raise DescriptionError(f"step[{s['target']}].kind", s["kind"],
                                   "the fixed-point backend supports expr and fuzzy steps")
        sig_fmt[s["target"]] = ref.fmt
    outputs = []
    for o in plan["outputs"]:
        _member("output", o["name"])
        v = low.expr(o["expr"])
        outputs.append({**_member_row(o, v.frac, v.lo, v.hi, "OUT"), "code": v.code})
    updates = []
    states = {q["name"]: q for q in plan["states"]}
    T = float(plan.sample_time)
    for u in plan["updates"]:
        if u.get("method", "euler") != "euler":
            raise DescriptionError(f"update[{u['state']}].method", u["method"], "must be euler")
        q = states[u["state"]]
        sv = low.refs["state"][u["state"]]
        n = low.expr(["add", ["state", u["state"]], ["mul", ["num", T], u["rate"]]])
        lo, hi = float(q["min"]), float(q["max"])
        lim = limit(sv.frac)
        lo_v = low.literal(max(lo, -lim), sv.frac) if lo > -lim else \
            QVal(str(-(2**31 - 1)), sv.frac, -lim, -lim)
        hi_v = low.literal(min(hi, lim), sv.frac) if hi < lim else \
            QVal(str(2**31 - 1), sv.frac, lim, lim)
        commit = low.clip(QVal(f"n_{u['state']}", n.frac, n.lo, n.hi), lo_v, hi_v, sv.frac).code
        updates.append({"state": u["state"], "code": n.code, "commit": commit,
                        "comment": _cmt(f"{u.get('description', '')}; x + T rate in "
                                        f"{q_name(n.frac)}, clipped to [{lo!r}, {hi!r}] in "
                                        f"{q_name(sv.frac)}")})
    uses_self = bool(plan["parameters"] or plan["states"])
    uses_in = bool(_uses(plan, "in"))
    numeric = {
        "numeric": "q16.16", "plan": plan.digest,
        "rules": "value = raw / 2^frac, int32 raw, symmetric saturation at +-(2^31-1), "
                 "round half up (division: half away from zero); frac_for(range) = "
                 "clamp(30 - ceil(log2 max|range|), 16, 30)",
        "inputs": {r["name"]: _fmt_row(r) for r in rows["IN"]},
        "parameters": {r["name"]: _fmt_row(r) for r in rows["PARAM"]},
        "states": {r["name"]: _fmt_row(r) for r in rows["STATE"]},
        "signals": sig_fmt,
        "outputs": {r["name"]: _fmt_row(r) for r in outputs},
        "fuzzy_systems": {k: {"inputs": {i["name"]: {"frac": i["frac"], "q": q_name(i["frac"])}
                                         for i in v["inputs"]},
                              "output": {"frac": v["frac"], "q": q_name(v["frac"])},
                              "type": "it2" if v["it2"] else "t1_wavg",
                              **({"reducer": v["reducer_name"]} if v["it2"] else {}),
                              **({"tsk_frac": v["tsk_frac"]} if v.get("order") else {})}
                          for k, v in systems.items()},
        "warnings": low.warnings,
    }
    return {
        "name": name, "digest": plan.digest, "numeric": "q16.16", "ctype": "smfc_q",
        "description": _cmt(plan["description"]), "T_repr": repr(T),
        "inputs": rows["IN"], "params": rows["PARAM"], "states": rows["STATE"],
        "outputs": outputs, "steps": steps, "updates": updates,
        "systems": list(systems.values()), "uses_self": uses_self, "uses_in": uses_in,
        "ext": fuzzy_ext.needs_runtime(plan),
        "max_inputs": max((len(fs["inputs"]) for fs in plan["fuzzy_systems"]), default=0),
        "max_mfs": max((len(i["mfs"]) for fs in plan["fuzzy_systems"] for i in fs["inputs"]),
                       default=0),
        "numeric_json": json.dumps(numeric, indent=1, sort_keys=True) + "\n",
        "report": numeric,
        "default_frac": frac_for(float("inf"), 0.0),
    }


def _system_ctx(plan: Plan, fs: dict, name: str) -> dict[str, Any]:
    """Template context of one fuzzy system (type-1 zero/first order, or IT2)."""
    where = f"fuzzy_system[{fs['name']}]"
    if fs.get("tnorm") not in QTNORMS:
        raise DescriptionError(f"{where}.tnorm", fs.get("tnorm"), f"must be one of "
                               f"{tuple(QTNORMS)}")
    if len(fs["inputs"]) > SMFC_MAX_INPUTS or any(len(i["mfs"]) > SMFC_MAX_MFS_PER_INPUT
                                                   for i in fs["inputs"]):
        raise DescriptionError(f"{where}.inputs", len(fs["inputs"]), "exceeds SMFC_MAX_INPUTS "
                               "/ SMFC_MAX_MFS_PER_INPUT of c_runtime/smfc_runtime.h")
    it2 = fs.get("type") == "it2"
    if it2:
        sysq = it2_system(fs)
    elif fs.get("type") == "t1_wavg":
        sysq = fuzzy_system(fs)
    else:
        raise DescriptionError(f"{where}.type", fs.get("type"), "must be t1_wavg or it2")
    labels = [i["labels"] for i in fs["inputs"]]
    rules = []
    for r, ante in enumerate(fs["antecedents"]):
        terms = [f"{fs['inputs'][j]['name']} is {labels[j][i]}" for j, i in enumerate(ante)
                 if i >= 0]
        if it2:
            then = f"y in [{float(fs['c_lo'][r])!r}, {float(fs['c_hi'][r])!r}]"
            raw = {"lo": sysq["c_lo"][r], "hi": sysq["c_hi"][r]}
        elif sysq["order"]:
            row = [float(v) for v in fs["consequents"][r]]
            then = "y = " + " + ".join([repr(row[0])] + [
                f"{a!r} {fs['inputs'][j]['name']}" for j, a in enumerate(row[1:])])
            raw = {"cons": sysq["cons"][r], "row": ", ".join(str(v) for v in sysq["rows"][r])}
        else:
            then = f"y = {float(fs['consequents'][r])!r}"
            raw = {"cons": sysq["cons"][r]}
        rules.append({"ante": ", ".join(str(int(i)) for i in ante),
                      "text": _cmt(f"IF {' AND '.join(terms)} THEN {then}"), **raw})
    return {**sysq, "name": fs["name"], "c": f"{name}_{fs['name']}", "rules": rules,
            "it2": it2, "ext": fuzzy_ext.is_extended(plan, fs), "tnorm_name": fs["tnorm"],
            "tnorm": QTNORMS[fs["tnorm"]], "no_fire_real": repr(float(fs["no_fire"])),
            "n_grades": sum(len(i["mfs"]) for i in fs["inputs"]),
            "reducer_name": sysq.get("reducer_name", ""),
            "q_real": repr(float(fs.get("q", 0.5)))}


def _extras(s: dict, sq: dict[str, Any], used: set[str]) -> list[dict[str, Any]]:
    """The extra outputs a fuzzy step names (y_l, y_r, h<i>, h_lo<i>, h_hi<i>)."""
    out = []
    for what, sig in sorted(s.get("extra", {}).items()):
        m = _EXTRA.match(what)
        if m is None:
            raise DescriptionError(f"step[{s['target']}].extra", what, "unknown output")
        kind, idx = m.group(1), m.group(2)
        if kind.startswith("h") and not (idx and int(idx) < len(sq["rules"])):
            raise DescriptionError(f"step[{s['target']}].extra", what,
                                   "rule index out of range")
        if (kind in ("y_l", "y_r", "h_lo", "h_hi")) != sq["it2"]:
            raise DescriptionError(f"step[{s['target']}].extra", what,
                                   "not an output of this kind of fuzzy system")
        out.append({"sig": sig, "kind": kind, "index": int(idx) if idx else None,
                    "used": sig in used})
    return out


_EXTRA = re.compile(r"^(y_l|y_r|h|h_lo|h_hi)(\d*)$")


def _fmt_row(r: dict[str, Any]) -> dict[str, Any]:
    return {"frac": r["frac"], "q": r["q"], "range": r["range"]}


#: runtime files of a fixed-point controller (the fuzzy ones only when it has fuzzy systems)
Q_RUNTIME_FILES: tuple[str, ...] = ("smfc_runtime.h", "smfc_enums.h", "smfc_fix.h", "smfc_fix.c",
                                    "smfc_fix_host.h")
Q_FUZZY_RUNTIME_FILES: tuple[str, ...] = ("smfc_fuzzy_q.h", "smfc_fuzzy_q.c")
#: the extended fixed-point engine (IT2, first-order TSK, normalised firings)
Q_EXT_RUNTIME_FILES: tuple[str, ...] = ("smfc_tr_q.h", "smfc_tr_q.c", "smfc_fzx_q.h",
                                        "smfc_fzx_q.c")
#: files of a fixed-point build that only the host compiles (double boundary, main driver)
Q_HOST_ONLY = ("_host.c", "main_")


def render_fixed(plan: Plan, numeric: str) -> dict[str, str]:
    """File name -> text: smfc_config.h, NAME.h, NAME.c, NAME_host.h, NAME_host.c,
    main_NAME.c and numeric.json."""
    from .render import MAIN_PRINT_EVERY, MAIN_STEPS, _env, render_config

    ctx = lower_plan(plan)
    ctx.update(n_fixed=MAIN_STEPS, print_every=MAIN_PRINT_EVERY)
    env = _env()
    n = plan.name
    return {
        "smfc_config.h": render_config(numeric),
        f"{n}.h": env.get_template("controller_q.h.j2").render(ctx),
        f"{n}.c": env.get_template("controller_q.c.j2").render(ctx),
        f"{n}_host.h": env.get_template("host_q.h.j2").render(ctx),
        f"{n}_host.c": env.get_template("host_q.c.j2").render(ctx),
        f"main_{n}.c": env.get_template("main_q.c.j2").render(ctx),
        "numeric.json": ctx["numeric_json"],
    }


def runtime_names(plan: Plan) -> tuple[str, ...]:
    return (Q_RUNTIME_FILES + (Q_FUZZY_RUNTIME_FILES if plan["fuzzy_systems"] else ())
            + (Q_EXT_RUNTIME_FILES if fuzzy_ext.needs_runtime(plan) else ()))


def host_cdef(plan: Plan) -> list[str]:
    """cffi declarations of the host boundary functions (NAME_host.h) of a fixed-point build."""
    n = plan.name
    return [f"void {n}_inputs_to_q(const double *in, smfc_q *q);",
            f"void {n}_outputs_to_d(const smfc_q *q, double *out);",
            f"unsigned {n}_step_d({n}_t *self, const double *in, double *out);",
            f"void {n}_set_param_d({n}_t *self, unsigned i, double v);",
            f"double {n}_get_param_d(const {n}_t *self, unsigned i);",
            f"void {n}_set_state_d({n}_t *self, unsigned i, double v);",
            f"double {n}_get_state_d(const {n}_t *self, unsigned i);"]
