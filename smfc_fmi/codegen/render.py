"""Render a :class:`~smfc_fmi.plan.Plan` into C99 sources: plan -> step IR -> backend -> the one
template set of ``templates/controller/``.

``render_controller`` gives the text of every generated file; ``write_controller`` writes them
with the runtime files and ``plan.json`` into a directory that builds on its own with
:data:`BUILD_LINE`. The output is deterministic: same plan and numeric, same bytes.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

from .. import catalog
from ..backends import Backend, get
from ..backends.base import Line, Printer, comment
from ..elements import caccess, cident
from ..errors import DescriptionError
from ..ir import FuzzyEval, StepIR
from ..paths import runtime_dir
from ..plan import FuzzyStep, FuzzySystem, Plan
from .jinja import environment, struct_members
from .runtime_version import RUNTIME_VERSION
from .specialise import straight

#: the documented build line of a generated directory (contraction off: see smfc_runtime.h)
BUILD_LINE = "cc -std=c99 -ffp-contract=off *.c -lm"
#: buffer limits of the C runtime (catalog.LIMITS, in c_runtime/smfc_enums.h), checked at render
SMFC_MAX_INPUTS = catalog.MAX_INPUTS
SMFC_MAX_MFS_PER_INPUT = catalog.MAX_MFS_PER_INPUT
#: the generated main driver without arguments: steps run / printed every
MAIN_STEPS = 300
MAIN_PRINT_EVERY = 50
#: generated files only the host compiles (double boundary, main driver), never a target
HOST_ONLY: tuple[str, ...] = ("_host.c", "main_")


def is_extended(plan: Plan, fs: FuzzySystem) -> bool:
    """True when ``fs`` needs the extended runtime (IT2, first order, or firings asked for)."""
    if fs.it2 or fs.order or fs.mamdani or fs.extended_rules:
        return True
    return any(isinstance(s, FuzzyStep) and s.system == fs.name and s.extra for s in plan.steps)


def needs_extended(plan: Plan) -> bool:
    return any(is_extended(plan, fs) for fs in plan.fuzzy_systems)


def _check_limits(fs: FuzzySystem) -> None:
    where = f"fuzzy_system[{fs.name}]"
    if fs.output is not None and len(fs.output.mfs) > 255:
        raise DescriptionError(f"{where}.output.mfs", len(fs.output.mfs),
                               "the C tables take at most 255 output MFs")
    if not 1 <= len(fs.inputs) <= SMFC_MAX_INPUTS:
        raise DescriptionError(f"{where}.inputs", len(fs.inputs),
                               f"the C runtime takes 1..{SMFC_MAX_INPUTS} inputs per system "
                               "(SMFC_MAX_INPUTS in c_runtime/smfc_enums.h)")
    for inp in fs.inputs:
        if not 1 <= len(inp.mfs) <= SMFC_MAX_MFS_PER_INPUT:
            raise DescriptionError(f"{where}.inputs[{inp.name}].mfs", len(inp.mfs),
                                   f"the C runtime takes 1..{SMFC_MAX_MFS_PER_INPUT} MFs per "
                                   "input (SMFC_MAX_MFS_PER_INPUT in c_runtime/smfc_enums.h)")


def _rule_text(fs: FuzzySystem, r: int, runtime: bool = False) -> str:
    terms = [f"{fs.inputs[j].name} is {fs.inputs[j].labels[i]}" if i >= 0 else
             f"{fs.inputs[j].name} is not {fs.inputs[j].labels[-2 - i]}"
             for j, i in enumerate(fs.antecedents[r]) if i != -1]
    op = " OR " if fs.rule_ops[r] == "or" else " AND "
    w = fs.rule_weights[r]
    weight = f" (weight {w!r})" if w != 1.0 else ""
    if fs.mamdani:
        out = fs.output
        assert out is not None
        then = f"{out.name} is {out.labels[fs.consequents[r]]}"
    elif runtime:
        then = f"y in [c_lo[{r}], c_hi[{r}]] (read in the step)"
    elif fs.it2:
        then = f"y in [{fs.c_lo[r]!r}, {fs.c_hi[r]!r}]"
    elif fs.order:
        row = fs.consequents[r]
        then = "y = " + " + ".join([repr(float(row[0]))] + [
            f"{float(a)!r} {fs.inputs[j].name}" for j, a in enumerate(row[1:])])
    else:
        then = f"y = {float(fs.consequents[r])!r}"
    return comment(f"IF {op.join(terms)} THEN {then}{weight}")


def _how(fs: FuzzySystem) -> str:
    """What the evaluation computes, with the book's equations."""
    if fs.mamdani:
        res = f"{fs.resolution} samples of the output range"
        if fs.it2:
            return (f"Mamdani type-2, {fs.implication} implication, {fs.aggregation} aggregation, "
                    f"{res}, type reducer {fs.reducer}, y = (y_l + y_r) / 2")
        return (f"Mamdani, {fs.implication} implication, {fs.aggregation} aggregation, {res}, "
                f"{fs.defuzz} ({catalog.DEFUZZ[fs.defuzz].doc})")
    if fs.it2:
        r = catalog.REDUCERS[fs.reducer]
        return f"type reducer {fs.reducer} ({r.doc}), y = (y_l + y_r) / 2"
    if fs.order:
        return "first-order TSK, y = sum(f y_i) / sum(f) (3.20)"
    return "y = sum(f c) / sum(f) (3.20)"


def runtime_systems(ir: StepIR) -> set[str]:
    """The systems some evaluation of which reads its consequents at run time."""
    return {st.system.name for st in ir.statements() if isinstance(st, FuzzyEval) and st.cons}


def orders(ir: StepIR, backend: Backend) -> dict[int, dict[str, Any]]:
    """The consequent orders the instance keeps (by evaluation): one per evaluation with
    run-time consequents whose reducer takes orders in this numeric (smfc_tr_warm_orders)."""
    out = {}
    for st in ir.statements():
        if not isinstance(st, FuzzyEval) or not st.cons:
            continue
        fs = st.system
        if fs.reducer in backend.ordered_reducers and not fs.extended_rules:
            name = f"order_{cident(st.result.name)}"
            out[id(st)] = {"name": name, "n": fs.n_rules, "comment": comment(
                f"{fs.name} at {st.result.name}: the rules by ascending c_lo, then by ascending "
                f"-c_hi ({fs.reducer}), re-sorted from here every step")}
    return out


def _system(printer: Printer, plan: Plan, fs: FuzzySystem, runtime: bool) -> dict[str, Any]:
    _check_limits(fs)
    ctx = printer.system(fs)
    if runtime:  # its consequents are read in the step: nothing decided from the table
        ctx["cons_order"] = None
    kind = {"it2": "interval type-2 system", "mamdani": "Mamdani system",
            "it2_mamdani": "interval type-2 Mamdani system"}.get(fs.type, "fuzzy system")
    ctx.update(
        name=fs.name, c=f"{plan.name}_{fs.name}", it2=fs.it2,
        rules=[{"ante": ", ".join(str(i) for i in a), "text": _rule_text(fs, r, runtime)}
               for r, a in enumerate(fs.antecedents)],
        tnorm=catalog.TNORMS[fs.tnorm].enum, snorm=catalog.SNORMS[fs.snorm].enum,
        mamdani=fs.mamdani, rule_ext=fs.extended_rules or fs.mamdani,
        is_or=[1 if op == "or" else 0 for op in fs.connectives] or None,
        consequents=list(fs.consequents) if fs.mamdani else None,
        implication=catalog.IMPLICATIONS[fs.implication].enum if fs.mamdani else "",
        aggregation=catalog.AGGREGATIONS[fs.aggregation].enum if fs.mamdani else "",
        defuzz=catalog.DEFUZZ[fs.defuzz if fs.type == "mamdani" else "centroid"].enum,
        reducer=catalog.REDUCERS[fs.reducer if fs.it2 else "km"].enum,
        n_grades=sum(len(i.mfs) for i in fs.inputs), tnorm_name=fs.tnorm,
        straight=None if runtime else straight(fs, f"{plan.name}_{fs.name}", printer.backend),
        title=comment(f"{kind} {fs.name}: {len(fs.inputs)} input(s), {fs.n_rules} rule(s), "
                      f"t-norm {fs.tnorm}, {_how(fs)}{ctx['note']}"))
    return ctx


def _signal(printer: Printer, systems: dict[str, dict[str, Any]], sig: Any,
            kept: dict[int, dict[str, Any]]) -> dict[str, Any]:
    lines: list[Line] = []
    out: dict[str, Any] = {"name": cident(sig.name), "used": sig.used, "sys": None}
    desc = sig.description
    text = f"{sig.name}: {desc}" if desc else sig.name
    for st in sig.stmts:
        if isinstance(st, FuzzyEval):
            arg_lines, args = printer.fuzzy_args(st)
            lines += arg_lines
            fs = st.system
            what = desc or "hidden fuzzy call"
            text = f"{sig.name}: {what}; {'interval type-2 ' if fs.it2 else ''}fuzzy system " \
                   f"{fs.name}, {_how(fs)}"
            order = kept.get(id(st))
            out.update(sys=systems[fs.name], args=args, wants=st.wants,
                       firings="h" in st.wants, cons=printer.consequents(st),
                       order=None if order is None else order["name"],
                       extras=[{"sig": e.result.name, "kind": e.kind, "index": e.index,
                                "used": e.used, "note": printer.extra_note(st, e.kind)}
                               for e in st.extras])
        else:
            lines += printer.statement(st)
    out.update(lines=lines, comment=comment(text))
    return out


def _updates(printer: Printer, ir: StepIR) -> list[dict[str, Any]]:
    groups: list[dict[str, Any]] = []
    current: list[Line] = []
    laws = {u.state: u.description for u in ir.plan.updates}
    how = {u.state: " (x + T rate, forward Euler)" if u.method == "euler" else " (assigned)"
           for u in ir.plan.updates}
    for st in ir.updates:
        current += printer.statement(st)
        if st.result.kind == "next":
            law = laws[st.result.name]
            groups.append({"comment": comment(f"{st.result.name}: {law}" if law else st.result.name)
                           + how[st.result.name], "lines": current})
            current = []
    return groups


def context(plan: Plan, backend: Backend) -> dict[str, Any]:
    """The template context of ``plan`` in ``backend``'s numeric."""
    catalog.check_identifier("controller.name", plan.name)
    ir = backend.lower(plan)
    p = backend.printer(ir)
    runtime = runtime_systems(ir)
    systems = {fs.name: _system(p, plan, fs, fs.name in runtime) for fs in plan.fuzzy_systems}
    kept = orders(ir, backend)
    signals = [_signal(p, systems, s, kept) for s in ir.signals]
    outputs = []
    for o in ir.outputs:
        lines, code, note = p.output(o)
        outputs.append({**p.output_member(o.name), "lines": lines, "code": code, "note": note})
    ext = needs_extended(plan)
    report = p.report()
    return {
        "name": plan.name, "digest": plan.digest, "numeric": backend.name, "B": backend,
        "ctype": backend.ctype, "sfx": backend.sfx, "fixed": backend.fixed,
        "config_macro": backend.config_macro, "value_note": backend.value_note,
        "host_note": backend.host_note,
        "description": comment(plan.description), "T_repr": repr(float(plan.sample_time)),
        "inputs": [{**p.member(q, "in"), "start": repr(q.value)} for q in plan.inputs],
        "params": [p.member(q, "param") for q in plan.parameters],
        "states": [p.member(q, "state") for q in plan.states], "orders": list(kept.values()),
        "outputs": outputs, "signals": signals, "systems": list(systems.values()),
        "updates": _updates(p, ir), "commits": [p.commit(c) for c in ir.commits],
        "nonfinite": p.nonfinite([caccess(o.name) for o in plan.outputs]),  # (statements, condition)
        "headers": backend.step_headers(plan, ext),
        "uses_self": bool(plan.uses("param") or plan.uses("state") or plan.updates),
        "uses_in": bool(plan.uses("in")),
        "max_inputs": max((len(fs.inputs) for fs in plan.fuzzy_systems), default=0),
        "max_mfs": max((len(i.mfs) for fs in plan.fuzzy_systems for i in fs.inputs), default=0),
        "zero": backend.literal(0.0), "runtime_version": RUNTIME_VERSION,
        "n_fixed": MAIN_STEPS, "print_every": MAIN_PRINT_EVERY, "build_line": BUILD_LINE,
        "report": report,
    }


def render_config(numeric: str | Backend) -> str:
    """Text of ``smfc_config.h`` for ``numeric``."""
    b = get(numeric)
    return environment().get_template("controller/config.h.j2").render(
        numeric=b.name, config_macro=b.config_macro, value_note=b.value_note)


def render_controller(plan: Plan, numeric: str | Backend) -> dict[str, str]:
    """File name -> text: ``smfc_config.h``, ``NAME.h``, ``NAME.c``, ``NAME_host.h``,
    ``NAME_host.c``, ``main_NAME.c`` and, for fixed point, ``numeric.json``."""
    b = get(numeric)
    ctx = context(plan, b)
    env = environment()
    n = plan.name
    files = {
        "smfc_config.h": render_config(b),
        f"{n}.h": env.get_template("controller/controller.h.j2").render(ctx),
        f"{n}.c": env.get_template("controller/controller.c.j2").render(ctx),
        f"{n}_host.h": env.get_template("controller/host.h.j2").render(ctx),
        f"{n}_host.c": env.get_template("controller/host.c.j2").render(ctx),
        f"main_{n}.c": env.get_template("controller/main.c.j2").render(ctx),
    }
    if ctx["report"] is not None:
        files["numeric.json"] = json.dumps(ctx["report"], indent=1, sort_keys=True) + "\n"
    return files


def runtime_files(plan: Plan, numeric: str | Backend) -> list[Path]:
    """The c_runtime/ files a plan's generated C needs (in ``numeric``)."""
    b = get(numeric)
    return [runtime_dir() / f for f in b.runtime_files(plan, needs_extended(plan))]


def render_cdef(plan: Plan, numeric: str | Backend) -> str:
    """Declarations of the generated API and its host boundary for ``cffi.FFI.cdef`` (no
    preprocessor lines)."""
    b = get(numeric)
    n, t = plan.name, b.ctype
    lines = [f"typedef {b.value_type} {t};"]
    for sect, key in (("INPUTS", "inputs"), ("OUTPUTS", "outputs"), ("PARAMS", "parameters"),
                      ("STATES", "states")):
        lines.append(f"#define {n}_N_{sect} {len(getattr(plan, key))}")
    for tag, key in (("inputs", "inputs"), ("outputs", "outputs"), ("params", "parameters"),
                     ("states", "states")):
        qs = struct_members([{"name": q.name, "comment": ""} for q in getattr(plan, key)])
        members = [f"{t} {q['name']};" for q in qs] or [f"{t} unused_;"]
        lines.append(f"typedef struct {{ {' '.join(members)} }} {n}_{tag}_t;")
    kept = "".join(f" unsigned short {o['name']}[{2 * o['n']}];"
                   for o in orders(b.lower(plan), b).values())
    lines += [f"typedef struct {{ {n}_params_t p; {n}_states_t x;{kept} }} {n}_t;",
              f"void {n}_init({n}_t *self);", f"void {n}_reset({n}_t *self);",
              f"unsigned {n}_step({n}_t *self, const {n}_inputs_t *in, {n}_outputs_t *out);",
              f"unsigned {n}_step_v({n}_t *self, const {t} *in, {t} *out);",
              f"void {n}_inputs_from_d(const double *in, {t} *v);",
              f"void {n}_outputs_to_d(const {t} *v, double *out);",
              f"unsigned {n}_step_d({n}_t *self, const double *in, double *out);",
              f"unsigned {n}_step_batch_d({n}_t *self, const double *in, size_t n_steps, "
              "double *out, unsigned *flags);",
              f"void {n}_set_param_d({n}_t *self, unsigned i, double v);",
              f"double {n}_get_param_d(const {n}_t *self, unsigned i);",
              f"void {n}_set_state_d({n}_t *self, unsigned i, double v);",
              f"double {n}_get_state_d(const {n}_t *self, unsigned i);"]
    return "\n".join(lines) + "\n"


def write_controller(plan: Plan, numeric: str | Backend, out_dir: str | Path) -> list[Path]:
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


__all__ = ["BUILD_LINE", "HOST_ONLY", "context", "render_cdef", "render_config", "render_controller",
           "runtime_files", "write_controller"]
