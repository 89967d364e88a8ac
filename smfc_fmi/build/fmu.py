"""FMI 2.0 and FMI 3.0 co-simulation FMUs of plants (``fmus/<name>/``) and controllers (plans).

Every FMU is one FMI adapter (``c_runtime/fmi2/smfc_fmi2.c`` or ``c_runtime/fmi3/smfc_fmi3.c``)
on the version-neutral core ``c_runtime/fmu/smfc_fmu_core.c``, compiled with one model file
(see ``c_runtime/fmu/smfc_fmu_model.h``, the same interface for both versions) and a generated
``smfc_fmu_config.h``. The variable list that feeds the config header also feeds
``modelDescription.xml`` (one jinja2 template per FMI version for plants and controllers, in
``templates/fmu/``), so value references and bounds are written once. The archive holds
``binaries/<platform>/<modelIdentifier>.so`` (``linux64`` for FMI 2, ``x86_64-linux`` for
FMI 3; other platforms on request, cross-built by :mod:`smfc_fmi.build.cross`), ``sources/`` with every file needed to rebuild the binary (listed in ``<SourceFiles>``
for FMI 2, in ``sources/buildDescription.xml`` for FMI 3; ``fmpy compile`` works on both) and
``documentation/index.html``; entries are written in sorted order with a fixed timestamp, so
the same inputs give the same bytes.
"""

from __future__ import annotations

import hashlib
import html
import math
import os
import re
import shutil
import tempfile
import zipfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._version import __version__ as _version
from ..backends import NUMERICS, get
from ..codegen.jinja import environment
from ..codegen.render import render_controller, runtime_files
from ..describe.plant import read_plant_json
from ..elements import cident, has_arrays, indices, shapes
from ..errors import BuildError, DescriptionError
from ..paths import plants_dir, runtime_dir, templates_dir
from ..plan import FuzzyStep, Plan, Tree, tree_refs
from . import cross
from .cc import compile_objects, find_cc, run

#: the sampling convention of every controller FMU (also written to its documentation/)
SAMPLING_CONVENTION = """\
The controller samples at t0 + k*T (t0 = the start time of the experiment, T = the plan's
sample time). At a sample instant the outputs are computed on demand from the inputs currently
set and the controller state x_k: the FMU has direct feedthrough, so a master that sets the
inputs and then reads the outputs sees u_k with no delay. doStep(t, h) executes the controller
step for every sample instant in [t, t+h) with the inputs held, commits the state x_{k+1} and
holds the outputs between sample instants. With fmpy.simulate_fmu, which applies the inputs at
the start of a step and records the outputs after it, the value recorded at t_{k+1} is u_k
(computed from the inputs at t_k): the one-step delay of co-simulation.
One doStep executes at most 1e6 controller steps (a longer step is an error and changes
nothing). Bad inputs: see the status table below."""

#: what a fixed-point controller FMU adds to the sampling convention (its documentation/)
FIXED_POINT_NOTE = """\
Fixed point: the C computes in Q formats (the NAME_FRAC_* macros of sources/NAME.h). Every value
crosses the interface as a double converted by NAME_host.h, as in the software-in-the-loop
harness: inputs at every step, parameters and states when set (a get of a parameter returns
the value set). The output flags holds the SMFC_FLAG_* bits of the last step (1 no rule
fired, 2 an output saturated, 4 an argument outside its domain); a saturated output is finite
and the step OK (logged)."""

PLANT_NOTES = """\
The plant integrates with the classical fixed-step RK4 method: doStep(t, h) takes
n = ceil(h/dt_max - 1e-9) equal substeps with the inputs held. The outputs are states and
are declared initial="calculated": before the first step they equal the initial-value
parameters. Parameters are fixed (settable before ExitInitializationMode only). A doStep that
needs more than 1e6 RK4 substeps is an error (it changes nothing)."""

#: FMU states of every FMU (also written to its documentation/)
FMU_STATE_NOTE = (
    "GetFMUState / SetFMUState and their serialization (canGetAndSetFMUState, "
    "canSerializeFMUState) save and restore everything: values, time, stopTime and the "
    "state-machine state. A state saved in Step Mode, serialized and set into a fresh instance "
    "(never initialised) continues in Step Mode; the serialized data is checked (size, FMU, "
    "checksum, consistency) and refused with an error otherwise.")

#: log categories of every FMU (the order of the core's SMFC_CAT_* enum)
LOG_CATEGORIES: tuple[tuple[str, str], ...] = (
    ("logEvents", "Instantiation, resources, initialization, reset and model events"),
    ("logStatusWarning", "Warnings (for example clamped inputs, unusable resource location)"),
    ("logStatusDiscard", "Discarded steps (always logged)"),
    ("logStatusError", "Errors (always logged)"),
    ("logAll", "All of the above"),
)

#: what each FMU does with bad input: (situation, status, what happens). Written into every
#: FMU's documentation/index.html; the same for FMI 2 and FMI 3 (fmi2X = fmi3X).
BAD_INPUTS: tuple[tuple[str, str, str], ...] = (
    ("NaN or +-inf value in Set (any variable)", "Error",
     "the whole call is rejected, nothing changes; logged under logStatusError"),
    ("input outside its declared [min, max]", "Warning",
     "clamped to the bound, the rest of the call applies; logged under logStatusWarning"),
    ("parameter or state outside its [min, max]", "Error", "the whole call is rejected"),
    ("fixed parameter or state set after initialization; output or time set", "Error",
     "the whole call is rejected"),
    ("unknown value reference, wrong type (Float32 vs Float64), nValues != "
     "nValueReferences, NULL array", "Error", "the whole call is rejected"),
    ("a call in the wrong state (e.g. doStep before ExitInitializationMode)", "Error",
     "refused, the instance is unchanged"),
    ("doStep with h <= 0, h or t + h not finite", "Error",
     "refused, the instance is unchanged (still at t)"),
    ("doStep at a communication point != the FMU time (tolerance 1e-9 * max(1, abs(t)))",
     "Error",
     "refused, the instance is unchanged"),
    ("doStep past a defined stopTime (same tolerance)", "Error",
     "refused, the instance is unchanged"),
    ("doStep asking for too much work (> 1e6 controller samples or plant substeps)", "Error",
     "refused, the instance is unchanged"),
    ("a model result that is not finite in doStep", "Discard",
     "nothing is committed, the FMU stays at t; terminated / terminateSimulation = true, "
     "lastSuccessfulTime = t; SetFMUState, Reset, Terminate and Get remain allowed; always "
     "logged under logStatusDiscard"),
    ("a value to Get that is not finite (e.g. an overflowing output)", "Error",
     "the values are written but never reported as OK; logged"),
    ("GUID (FMI 2) / instantiationToken (FMI 3) mismatch, wrong FMU type, missing instance "
     "name or callbacks, eventModeUsed (FMI 3)", "NULL",
     "Instantiate returns NULL after logging the reason (when a logger is given)"),
    ("NULL, garbage or unsupported resource location", "(OK)",
     "the FMU needs no resources: the location is parsed (file: URIs with or without "
     "trailing slash, percent-encoding, native paths), logged under logEvents, or logged "
     "under logStatusWarning and ignored"),
    ("NULL instance", "Error", "returned at once (FreeInstance: ignored)"),
    ("FMU state that is NULL, freed or of another instance", "Error",
     "refused without being dereferenced (each instance keeps a registry of its states)"),
    ("serialized state of another FMU, of the wrong size, corrupted (checksum) or "
     "inconsistent (no such lifecycle state, a value outside its range)", "Error",
     "refused, nothing allocated"),
    ("an unsupported function (Model Exchange, event mode, clocks, derivatives, ...)",
     "Error", "logged, nothing changes"),
)

FMI_VERSIONS: tuple[int, ...] = (2, 3)
#: the numerics a controller FMU is built in (every numeric: a fixed-point FMU converts at its
#: interface with the host boundary NAME_host.h, as the SIL harness does)
FMU_NUMERICS: tuple[str, ...] = NUMERICS
#: the output of a fixed-point controller FMU that exports the SMFC_FLAG_* bits of its step
FLAGS_OUTPUT = "flags"
FLAGS_DESCRIPTION = ("SMFC_FLAG_* bits of the last step as a number: 1 no rule fired, 2 an "
                     "output saturated, 4 an argument outside its domain")
_HEADERS = {2: ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"),
            3: ("fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h")}
#: (c_runtime subfolder, file) of each version's layer: the adapter plus the shared core
_CORE = (("fmu", "smfc_fmu_core.c"), ("fmu", "smfc_fmu_core.h"), ("fmu", "smfc_fmu_model.h"))
_LAYER = {2: (("fmi2", "smfc_fmi2.c"), *_CORE), 3: (("fmi3", "smfc_fmi3.c"), *_CORE)}
_TEMPLATES = tuple(f"fmu/{n}" for n in (
    "modelDescription2.xml.j2", "modelDescription3.xml.j2", "buildDescription.xml.j2",
    "smfc_fmu_config.h.j2", "fmu_controller_model.c.j2")) + ("common/contract_off.j2",)
_KINDS = {("parameter", "fixed"): "SMFC_FMU_PARAMETER_FIXED",
          ("parameter", "tunable"): "SMFC_FMU_PARAMETER_TUNABLE",
          ("input", "continuous"): "SMFC_FMU_INPUT", ("input", "discrete"): "SMFC_FMU_INPUT",
          ("output", "continuous"): "SMFC_FMU_OUTPUT", ("output", "discrete"): "SMFC_FMU_OUTPUT",
          ("local", "discrete"): "SMFC_FMU_LOCAL", ("local", "continuous"): "SMFC_FMU_LOCAL"}
_C_TYPES = {"Float64": "SMFC_FMU_FLOAT64", "Float32": "SMFC_FMU_FLOAT32"}
_ZIP_DATE = (2000, 1, 1, 0, 0, 0)
_MAX_VR = 1 << 16


def fmi_headers_dir() -> Path:
    """fmpy's bundled FMI 2.0 and 3.0 headers (``fmpy/c-code``)."""
    import fmpy

    d = Path(fmpy.__file__).resolve().parent / "c-code"
    if not (d / "fmi2Functions.h").is_file() or not (d / "fmi3Functions.h").is_file():
        raise BuildError(f"FMI headers not found in {d}")
    return d


fmi2_headers_dir = fmi_headers_dir


def _check_version(fmi_version: int) -> int:
    if fmi_version not in FMI_VERSIONS:
        raise BuildError(f"fmi_version={fmi_version!r}: must be one of {FMI_VERSIONS}")
    return int(fmi_version)


def check_fmu_numeric(numeric: str) -> str:
    """``numeric`` if a controller FMU can be built in it (every known numeric), else the
    DescriptionError of :func:`smfc_fmi.backends.get` naming it (before anything is rendered)."""
    return get(numeric).name


def flags_output(numeric: str) -> str | None:
    """The name of the flags output of a controller FMU in ``numeric``: fixed point only (a
    saturated output is finite, so nothing else would tell the master; float FMUs discard a
    step whose output is not finite)."""
    return FLAGS_OUTPUT if get(numeric).fixed else None


def platform_dir(fmi_version: int) -> str:
    """``binaries/`` subfolder of this machine: ``linux64`` (FMI 2), ``x86_64-linux`` (FMI 3)."""
    import fmpy

    return fmpy.platform if _check_version(fmi_version) == 2 else fmpy.platform_tuple


def cache_dir() -> Path:
    """Build cache: ``$SMFC_CACHE`` or ``~/.cache/smfc_fmi``."""
    env = os.environ.get("SMFC_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "smfc_fmi"


def guid_from(text: str) -> str:
    """A deterministic ``{8-4-4-4-12}`` GUID from a text (its SHA-256)."""
    h = hashlib.sha256(text.encode()).hexdigest()
    return f"{{{h[:8]}-{h[8:12]}-{h[12:16]}-{h[16:20]}-{h[20:32]}}}"


# -- variables ---------------------------------------------------------------------------------
def _bound(v: Any) -> float | None:
    """A finite bound or None (plans store infinities as "inf"/"-inf")."""
    if v is None:
        return None
    x = float(v)
    return x if math.isfinite(x) else None


def _c_double(x: float | None, default: str = "0.0") -> str:
    if x is None:
        return default
    r = repr(float(x))
    return r if any(c in r for c in ".en") else r + ".0"


def _f32(x: float | None) -> float | None:
    """The float32 nearest to x (as a Python float), None stays None."""
    if x is None:
        return None
    with np.errstate(over="ignore"):
        y = float(np.float32(x))
    if not math.isfinite(y):
        raise DescriptionError("Float32 value", x, "is outside the float32 range")
    return y


def _xml_number(x: float, typ: str) -> str:
    """Shortest text that reads back as exactly x in the variable's type."""
    return str(np.float32(x)) if typ == "Float32" else repr(float(x))


def _variable(name: str, vr: int, causality: str, variability: str, *, initial: str | None = None,
              start: float | None = None, lo: Any = None, hi: Any = None, unit: str = "",
              description: str = "", dependencies: Sequence[str] | None = None,
              initial_dependencies: Sequence[str] | None = None,
              typ: str = "Float64") -> dict[str, Any]:
    """One FMI variable. For ``typ="Float32"`` start and bounds are rounded to float32 (so
    the XML, the C table and the values the model stores agree exactly). ``dependencies``:
    the inputs an output depends on between steps (``<Outputs>``), ``initial_dependencies``:
    the knowns (inputs and initial="exact" variables) it depends on in Initialization Mode
    (``<InitialUnknowns>``); None = undeclared, which the standard reads as "all"."""
    kind = _KINDS.get((causality, variability))
    if kind is None:
        raise DescriptionError(f"variable[{name}]", (causality, variability),
                               "unsupported causality/variability")
    if not isinstance(vr, int) or not 0 <= vr < _MAX_VR:
        raise DescriptionError(f"variable[{name}].valueReference", vr, f"must be in 0..{_MAX_VR}")
    if start is not None and not math.isfinite(float(start)):
        raise DescriptionError(f"variable[{name}].start", start, "must be finite")
    if typ not in _C_TYPES:
        raise DescriptionError(f"variable[{name}].type", typ, f"must be one of {tuple(_C_TYPES)}")
    mn, mx = _bound(lo), _bound(hi)
    st = None if start is None else float(start)
    if typ == "Float32":
        st, mn, mx = _f32(st), _f32(mn), _f32(mx)
    return {"name": name, "vr": vr, "causality": causality, "variability": variability,
            "initial": initial, "start": st, "type": typ, "c_type": _C_TYPES[typ],
            "min": mn, "max": mx, "unit": unit or "", "description": description or "",
            "dependencies": None if dependencies is None else list(dependencies),
            "initial_dependencies": None if initial_dependencies is None
            else list(initial_dependencies), "kind": kind,
            "x_start": None if st is None else _xml_number(st, typ),
            "x_min": None if mn is None else _xml_number(mn, typ),
            "x_max": None if mx is None else _xml_number(mx, typ),
            "c_start": _c_double(st), "c_min": _c_double(mn, "-HUGE_VAL"),
            "c_max": _c_double(mx, "HUGE_VAL")}


def _plant_variables(desc: Mapping[str, Any]) -> list[dict[str, Any]]:
    out = []
    for v in desc["variables"]:
        caus, var = v["causality"], v.get("variability", "continuous")
        initial = v.get("initial")
        if initial is None and caus == "parameter":
            initial = "exact"
        if initial is None and caus == "output":
            initial = "calculated"
        out.append(_variable(v["name"], v["valueReference"], caus, var, initial=initial,
                             start=v.get("start"), lo=v.get("min"), hi=v.get("max"),
                             unit=v.get("unit", ""), description=v.get("description", ""),
                             dependencies=v.get("dependencies"),
                             initial_dependencies=v.get("initial_dependencies")))
    return out


def _knowns(plan: Plan) -> dict[str, set[tuple[str, str]]]:
    """Per output the (kind, name) of every input ("in"), parameter ("param") and state
    ("state") its value is computed from, through the signals of the step (structural direct
    feedthrough, read from the plan's expression trees)."""
    sig: dict[str, set[tuple[str, str]]] = {}

    def refs(t: Tree) -> set[tuple[str, str]]:
        out = {(k, n) for k in ("in", "param", "state") for n in tree_refs(t, k)}
        for n in tree_refs(t, "sig"):
            out |= sig[n]
        return out

    for step in plan.steps:
        if isinstance(step, FuzzyStep):
            used = set().union(*(refs(a) for a in step.args))
            for target in (step.target, *(s for _, s in step.extra)):
                sig[target] = used
        else:
            sig[step.target] = refs(step.expr)
    return {o.name: refs(o.expr) for o in plan.outputs}


def output_dependencies(plan: Plan) -> dict[str, tuple[list[str], list[str]]]:
    """Per output of a controller FMU, in the FMU's variable order: the inputs it depends on
    between steps (``<Outputs>``) and the inputs, parameters and states it depends on in
    Initialization Mode (``<InitialUnknowns>``; parameters and states are initial="exact")."""
    order = [(k, q.name) for k, section in (("in", plan.inputs), ("param", plan.parameters),
                                            ("state", plan.states)) for q in section]
    out = {}
    for name, known in _knowns(plan).items():
        used = [kn for kn in order if kn in known]
        out[name] = ([n for k, n in used if k == "in"], [n for _, n in used])
    return out


def controller_variables(plan: Plan, numeric: str = "float64",
                         fmi_version: int = 2) -> list[dict[str, Any]]:
    """The FMI variables of a controller FMU, in plan order: inputs, outputs, parameters,
    states (all read from the plan), and in fixed point the output ``flags`` after the plan's
    outputs. FMI 3 FMUs of a float32 controller declare Float32 variables; everything else is
    Float64 (FMI 2: Real)."""
    typ = "Float32" if _check_version(fmi_version) == 3 and numeric == "float32" else "Float64"
    ins = plan.inputs
    out = [_variable(q.name, q.vr, "input", "continuous", start=q.value, lo=q.min, hi=q.max,
                     unit=q.unit, description=q.description, typ=typ) for q in ins]
    deps = output_dependencies(plan)
    out += [_variable(o.name, o.vr, "output", "discrete", initial="calculated", unit=o.unit,
                      description=o.description, dependencies=deps[o.name][0],
                      initial_dependencies=deps[o.name][1], typ=typ)
            for o in plan.outputs]
    flags = flags_output(numeric)
    if flags is not None:  # the step evaluates every signal: it depends on every known
        top = max(max(q.vr for q in (*ins, *plan.parameters, *plan.states)),
                  max(o.vr for o in plan.outputs))
        out.append(_variable(flags, top + 1, "output", "discrete", initial="calculated",
                             description=FLAGS_DESCRIPTION, dependencies=plan.names("inputs"),
                             initial_dependencies=[q.name for q in (*ins, *plan.parameters,
                                                                    *plan.states)], typ=typ))
    out += [_variable(q.name, q.vr, "parameter", "tunable" if q.tunable else "fixed",
                      initial="exact", start=q.value, lo=q.min, hi=q.max, unit=q.unit,
                      description=q.description, typ=typ) for q in plan.parameters]
    out += [_variable(q.name, q.vr, "local", "discrete", initial="exact", start=q.value,
                      lo=q.min, hi=q.max, unit=q.unit, description=q.description, typ=typ)
            for q in plan.states]
    return out


def fmi3_arrays(variables: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """The FMI 3 variables of a variable list: the elements ``w[0]`` ... of a vector (or
    ``P[0,0]`` ... of a matrix) become one array variable ``w`` with the value reference of
    its first element and ``dims`` (its <Dimension>s), the elements' starts as its start list,
    the loosest of their bounds as its min and max (the FMU still checks each element's own),
    and the union of their dependencies (array names); a scalar stays as it is (``dims``
    None). The elements' value references are consecutive (the plan numbers them so)."""
    out: list[dict[str, Any]] = []
    k = 0
    for base, shape in shapes("variables", [v["name"] for v in variables]):
        n = math.prod(shape) if shape else 1
        group = list(variables[k:k + n])
        k += n
        if not shape:
            out.append({**group[0], "dims": None})
            continue
        if [v["vr"] for v in group] != list(range(group[0]["vr"], group[0]["vr"] + n)):
            raise DescriptionError(f"variable[{base}].valueReference", [v["vr"] for v in group],
                                   "the elements of an FMI 3 array need consecutive value "
                                   "references")
        first = group[0]
        lo = [v["min"] for v in group]
        hi = [v["max"] for v in group]
        starts = [v["x_start"] for v in group]
        arr = {**first, "name": base, "dims": list(shape),
               "min": None if None in lo else min(lo), "max": None if None in hi else max(hi),
               "start": None if None in starts else first["start"],
               "x_start": None if None in starts else " ".join(starts)}
        arr["x_min"] = None if arr["min"] is None else _xml_number(arr["min"], first["type"])
        arr["x_max"] = None if arr["max"] is None else _xml_number(arr["max"], first["type"])
        for what in ("dependencies", "initial_dependencies"):
            deps = [v[what] for v in group]
            arr[what] = None if None in deps else list(dict.fromkeys(
                d for ds in deps for d in ds))
        out.append(arr)
    for v in out:  # dependencies name the FMI 3 variables: an element's array
        for what in ("dependencies", "initial_dependencies"):
            if v[what] is not None:
                v[what] = list(dict.fromkeys(indices(d)[0] for d in v[what]))
    return out


def fmi3_sizes(variables: Sequence[dict[str, Any]]) -> list[int] | None:
    """Values per value reference of an FMI 3 FMU with arrays (1 for a scalar, the size of an
    array at its first element's value reference, 0 at the others and where unused); None when
    no variable is an array (the config then declares no sizes)."""
    if not has_arrays([v["name"] for v in variables]):
        return None
    sizes = [1] * (max(v["vr"] for v in variables) + 1)
    for a in fmi3_arrays(variables):
        if a["dims"]:
            n = math.prod(a["dims"])
            sizes[a["vr"]:a["vr"] + n] = [n] + [0] * (n - 1)
    return sizes


def time_value_reference(variables: Sequence[dict[str, Any]]) -> int:
    """The value reference of FMI 3's independent variable ``time``: 0 when no variable uses
    it (controllers: plans number from 1), else one past the largest."""
    vrs = {v["vr"] for v in variables}
    return 0 if 0 not in vrs else max(vrs) + 1


def _check(variables: Sequence[dict[str, Any]]) -> None:
    names = [v["name"] for v in variables]
    vrs = [v["vr"] for v in variables]
    # C names too: theta[3] and theta_3 would share SMFC_IDX_theta_3
    for what, seq in (("name", [cident(n) for n in names]), ("valueReference", vrs)):
        dup = sorted({x for x in seq if seq.count(x) > 1}, key=str)
        if dup:
            raise DescriptionError(f"variables.{what}", dup, "must be unique")
    for v in variables:
        if not cident(v["name"]).isidentifier():
            raise DescriptionError("variable.name", v["name"], "must be a C identifier or the "
                                   "element name of a vector (theta[3])")
        for what in ("dependencies", "initial_dependencies"):
            for dep in v[what] or []:
                if dep not in names:
                    raise DescriptionError(f"variable[{v['name']}].{what}", dep, "unknown")


# -- rendering ---------------------------------------------------------------------------------
def render_model_description(*, model_name: str, model_identifier: str, guid: str,
                             description: str, variables: Sequence[dict[str, Any]],
                             source_files: Sequence[str],
                             default_experiment: Mapping[str, float] | None = None,
                             fmi_version: int = 2) -> str:
    """``modelDescription.xml`` (FMI 2.0 or 3.0 CS) of a variable list; ``guid`` is the
    instantiationToken for FMI 3 (``source_files`` are listed only in FMI 2)."""
    _check(variables)
    version = _check_version(fmi_version)
    units = sorted({v["unit"] for v in variables if v["unit"]})
    de = {k: repr(float(x)) for k, x in (default_experiment or {}).items()}
    common = dict(model_name=model_name, model_identifier=model_identifier,
                  description=description, generation_tool=f"smfc_fmi {_version}",
                  variables=variables, units=units, default_experiment=de,
                  log_categories=LOG_CATEGORIES,
                  naming="structured" if has_arrays([v["name"] for v in variables]) else "flat")
    if version == 3:  # vectors and matrices are FMI 3 arrays
        variables = fmi3_arrays(variables)
        common["variables"] = variables
    is_unknown = [v for v in variables
                  if v["causality"] == "output" and v["initial"] in ("calculated", "approx")]
    if version == 2:  # ModelStructure refers to variables by 1-based index (FMI 2), by vr (3)
        ref = {v["name"]: i + 1 for i, v in enumerate(variables)}
    else:
        ref = {v["name"]: v["vr"] for v in variables}

    def unknown(v: dict[str, Any], what: str) -> dict[str, Any]:
        deps = v[what]
        # every dependency of kind "dependent": no finer structure is claimed
        return {"ref": ref[v["name"]],
                "dependencies": None if deps is None else [ref[d] for d in deps],
                "kinds": None if deps is None else ["dependent"] * len(deps)}

    outputs = [unknown(v, "dependencies") for v in variables if v["causality"] == "output"]
    initial = [unknown(v, "initial_dependencies") for v in is_unknown]
    if version == 2:
        return environment().get_template("fmu/modelDescription2.xml.j2").render(
            guid=guid, source_files=list(source_files), outputs=outputs,
            initial_unknowns=initial, **common)
    return environment().get_template("fmu/modelDescription3.xml.j2").render(
        token=guid, time_vr=time_value_reference(variables), outputs=outputs,
        initial_unknowns=initial, **common)


def render_build_description(model_identifier: str, description: str,
                             source_files: Sequence[str]) -> str:
    """``sources/buildDescription.xml`` of an FMI 3 source FMU."""
    return environment().get_template("fmu/buildDescription.xml.j2").render(
        model_identifier=model_identifier, description=description,
        source_files=list(source_files))


def render_fmu_config(model_identifier: str, guid: str, variables: Sequence[dict[str, Any]],
                      fmi_version: int = 2) -> str:
    """``smfc_fmu_config.h``: token, variable table and vr -> index map for the core."""
    _check(variables)
    version = _check_version(fmi_version)
    if version == 2 and any(v["type"] != "Float64" for v in variables):
        raise DescriptionError("variables.type", sorted({v["type"] for v in variables}),
                               "FMI 2 has Real (Float64) variables only")
    vr_index = [-1] * (max(v["vr"] for v in variables) + 1)
    for i, v in enumerate(variables):
        vr_index[v["vr"]] = i
    return environment().get_template("fmu/smfc_fmu_config.h.j2").render(
        model_identifier=model_identifier, token=guid, variables=variables, vr_index=vr_index,
        fmi_version=version, time_vr=time_value_reference(variables) if version == 3 else None,
        vr_sizes=fmi3_sizes(variables) if version == 3 else None)


def bad_inputs_markdown() -> str:
    """The bad-input status table (:data:`BAD_INPUTS`) as Markdown (README-ready)."""
    lines = ["| situation | status | what happens |", "|---|---|---|"]
    lines += [f"| {a} | {b} | {c} |" for a, b, c in BAD_INPUTS]
    return "\n".join(lines) + "\n"


def _documentation(title: str, description: str, notes: str,
                   variables: Sequence[dict[str, Any]], fmi_version: int) -> str:
    rows = "\n".join(
        f"<tr><td>{html.escape(v['name'])}</td><td>{v['vr']}</td><td>{v['type']}</td>"
        f"<td>{v['causality']}</td><td>{v['variability']}</td>"
        f"<td>{'' if v['start'] is None else html.escape(v['x_start'])}</td>"
        f"<td>{html.escape(v['unit'])}</td><td>{html.escape(v['description'])}</td></tr>"
        for v in variables)
    if fmi_version == 3:
        rows = (f"<tr><td>time</td><td>{time_value_reference(variables)}</td><td>Float64</td>"
                "<td>independent</td><td>continuous</td><td></td><td>s</td>"
                "<td>simulation time (read-only)</td></tr>\n" + rows)
    bad = "\n".join(f"<tr><td>{html.escape(a)}</td><td>{html.escape(b)}</td>"
                    f"<td>{html.escape(c)}</td></tr>" for a, b, c in BAD_INPUTS)
    cats = ", ".join(n for n, _ in LOG_CATEGORIES)
    return (f"<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{html.escape(title)}"
            f"</title></head><body>\n<h1>{html.escape(title)}</h1>\n"
            f"<p>{html.escape(description)}</p>\n<p>FMI {fmi_version}.0 co-simulation, "
            "generated by smfc_fmi. The C sources are in sources/: <code>fmpy compile</code> "
            "rebuilds the binary.</p>\n"
            f"<h2>Behaviour</h2>\n<pre>{html.escape(notes)}</pre>\n"
            f"<h2>FMU states</h2>\n<p>{html.escape(FMU_STATE_NOTE)}</p>\n"
            "<h2>Bad inputs: status and effect</h2>\n<p>Every call that is refused leaves the "
            "instance usable and unchanged. Errors and discarded steps are always logged; the "
            f"other messages when logging is on for their category ({cats}).</p>\n"
            "<table border=\"1\"><tr><th>situation</th><th>status</th><th>what happens</th>"
            f"</tr>\n{bad}\n</table>\n"
            "<h2>Variables</h2>\n<table border=\"1\"><tr><th>name</th><th>vr</th><th>type</th>"
            "<th>causality</th><th>variability</th><th>start</th><th>unit</th>"
            f"<th>description</th></tr>\n{rows}\n</table>\n</body></html>\n")


# -- building ----------------------------------------------------------------------------------
def _layer_sources(fmi_version: int = 2) -> dict[str, bytes]:
    """The FMI headers, the adapter and the core of one FMI version (file name -> bytes)."""
    version = _check_version(fmi_version)
    files = {n: (fmi_headers_dir() / n).read_bytes() for n in _HEADERS[version]}
    files.update({n: (runtime_dir() / d / n).read_bytes() for d, n in _LAYER[version]})
    return files


def _templates() -> dict[str, bytes]:
    """The templates an FMU is rendered with and the modules that write its
    modelDescription.xml and compile it (part of every cache key: an edit of either rebuilds)."""
    files = {n: (templates_dir() / n).read_bytes() for n in _TEMPLATES}
    here = Path(__file__).parent
    files.update({f"smfc_fmi/build/{m}": (here / m).read_bytes() for m in ("fmu.py", "cc.py")})
    return files


def _digest(files: Mapping[str, bytes], *extra: str) -> str:
    h = hashlib.sha256()
    for name in sorted(files):
        h.update(name.encode() + b"\0" + hashlib.sha256(files[name]).digest())
    for e in extra:
        h.update(e.encode() + b"\0")
    return h.hexdigest()


def _compile_so(src_dir: Path, c_files: Sequence[str], so: Path, cc: str | None = None) -> None:
    compiler = find_cc(cc)
    objs = compile_objects([src_dir / f for f in c_files], so.parent / "obj", include=[src_dir],
                           cc=compiler, extra=["-fvisibility=hidden"])
    so.parent.mkdir(parents=True, exist_ok=True)
    run([compiler, "-shared", "-o", str(so), *map(str, objs), "-lm"])
    shutil.rmtree(so.parent / "obj")


def _zip_dir(stage: Path, out_path: Path) -> None:
    out_path.parent.mkdir(parents=True, exist_ok=True)
    tmp = out_path.with_name(out_path.name + f".{os.getpid()}.tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zf:
        for p in sorted(stage.rglob("*")):
            if p.is_file():
                info = zipfile.ZipInfo(p.relative_to(stage).as_posix(), _ZIP_DATE)
                info.compress_type = zipfile.ZIP_DEFLATED
                info.external_attr = 0o644 << 16
                zf.writestr(info, p.read_bytes())
    os.replace(tmp, out_path)


_INCLUDE = re.compile(rb'^\s*#\s*include\s+"([^"]+)"', re.M)


#: the c_runtime/ folders a header missing from an FMU's sources is taken from (plant/: what
#: the bundled plant models share)
_INCLUDE_DIRS = ("", "plant")


def _complete_sources(files: dict[str, bytes]) -> None:
    """Make the sources self-contained: every ``#include "x.h"`` must be among them; a header
    missing from the model's files is taken from ``c_runtime/`` or ``c_runtime/plant/`` (else
    BuildError)."""
    todo = list(files)
    while todo:
        for inc in _INCLUDE.findall(files[todo.pop()]):
            name = inc.decode()
            if name in files:
                continue
            found = [runtime_dir() / d / name for d in _INCLUDE_DIRS
                     if (runtime_dir() / d / name).is_file()]
            if "/" in name or not found:
                raise BuildError(f"the FMU sources include {name!r}, which is neither among "
                                 f"them nor in {runtime_dir()}")
            src = found[0]
            files[name] = src.read_bytes()
            todo.append(name)


def _package(*, model_identifier: str, model_name: str, guid: str, description: str,
             variables: list[dict[str, Any]], model_files: Mapping[str, bytes], notes: str,
             out_path: Path, default_experiment: Mapping[str, float] | None,
             cc: str | None = None, fmi_version: int = 2,
             platforms: Sequence[str] | None = None) -> Path:
    """Render, compile (for ``platforms``, see :mod:`smfc_fmi.build.cross`) and zip one FMU."""
    version = _check_version(fmi_version)
    plats = cross.resolve_platforms(platforms)
    files = dict(_layer_sources(version))
    files.update(model_files)
    files["smfc_fmu_config.h"] = render_fmu_config(model_identifier, guid, variables,
                                                   version).encode()
    _complete_sources(files)
    c_files = sorted(n for n in files if n.endswith(".c"))
    if version == 3:
        files["buildDescription.xml"] = render_build_description(
            model_identifier, description, c_files).encode()
    xml = render_model_description(model_name=model_name, model_identifier=model_identifier,
                                   guid=guid, description=description, variables=variables,
                                   source_files=c_files, default_experiment=default_experiment,
                                   fmi_version=version)
    with tempfile.TemporaryDirectory(prefix="smfc_fmu_") as td:
        stage = Path(td) / "fmu"
        src = stage / "sources"
        src.mkdir(parents=True)
        for name, data in files.items():
            (src / name).write_bytes(data)
        (stage / "modelDescription.xml").write_text(xml, encoding="utf-8")
        doc = stage / "documentation"
        doc.mkdir()
        (doc / "index.html").write_text(_documentation(model_name, description, notes,
                                                       variables, version), encoding="utf-8")
        if cross.host_platform() in plats:
            _compile_so(src, c_files,
                        stage / "binaries" / platform_dir(version) / f"{model_identifier}.so", cc)
        cross.build_binaries(src, c_files, stage, model_identifier, version, plats)
        cross.check_binaries(stage, model_identifier, version, plats, fmi_headers_dir())
        _zip_dir(stage, out_path)
    return out_path


def _platforms_key(platforms: Sequence[str] | None) -> tuple[str, ...]:
    """The cache-key part of a platform selection: nothing for the host only."""
    plats = cross.resolve_platforms(platforms)
    return () if plats == (cross.host_platform(),) else ("platforms:" + ",".join(plats),)


def _plant_inputs(name: str, fmi_version: int = 2, folder: Path | None = None,
                  platforms: Sequence[str] | None = None,
                  ) -> tuple[dict[str, Any], dict[str, bytes], str]:
    d = Path(folder) if folder is not None else plants_dir() / name
    desc_path = d / "plant.json"
    desc = read_plant_json(d, name)
    model_files = {p.name: p.read_bytes() for p in sorted(d.iterdir())
                   if p.suffix in (".c", ".h")}
    version = _check_version(fmi_version)
    # the key covers the runtime headers the model includes (c_runtime/plant/smfc_plant.h)
    sources = {**_layer_sources(version), "smfc_fmu_config.h": b"", **model_files}
    _complete_sources(sources)
    key = _digest({**sources, **_templates(), "plant.json": desc_path.read_bytes()},
                  f"fmi{version}", _version, *_platforms_key(platforms))
    return desc, model_files, key


def _plant_cache_path(name: str, key: str, fmi_version: int) -> Path:
    suffix = "" if fmi_version == 2 else f"-fmi{fmi_version}"
    return cache_dir() / "fmus" / f"{name}{suffix}-{key[:16]}.fmu"


def build_plant_fmu(name: str, out_dir: Path | None = None, cc: str | None = None,
                    fmi_version: int = 2, folder: Path | None = None,
                    out_path: Path | None = None, platforms: Sequence[str] | None = None) -> Path:
    """Build the plant ``fmus/<name>/`` (or the plant source folder ``folder``, whose name is
    ``name``) as an FMI ``fmi_version`` CS FMU with binaries for ``platforms`` (default: the
    host) into ``out_path``, else ``out_dir/<name>.fmu`` (default: the cache,
    ``<cache>/fmus/<name>[-fmi3]-<hash>.fmu``); return the path."""
    version = _check_version(fmi_version)
    desc, model_files, key = _plant_inputs(name, version, folder, platforms)
    out = (Path(out_path) if out_path is not None
           else Path(out_dir) / f"{name}.fmu" if out_dir is not None
           else _plant_cache_path(name, key, version))
    return _package(model_identifier=name, model_name=name, guid=guid_from("plant:" + key),
                    description=desc.get("description", ""),
                    variables=_plant_variables(desc), model_files=model_files,
                    notes=PLANT_NOTES, out_path=out,
                    default_experiment=desc.get("default_experiment"), cc=cc,
                    fmi_version=version, platforms=platforms)


def plant_fmu(name: str, fmi_version: int = 2, folder: Path | None = None,
              platforms: Sequence[str] | None = None) -> Path:
    """The cached FMU of plant ``name`` (from ``fmus/<name>/`` or ``folder``), built when its
    sources changed."""
    version = _check_version(fmi_version)
    _, _, key = _plant_inputs(name, version, folder, platforms)
    path = _plant_cache_path(name, key, version)
    return (path if path.is_file()
            else build_plant_fmu(name, fmi_version=version, folder=folder, platforms=platforms))


def controller_guid(plan: Plan, numeric: str = "float64", fmi_version: int = 2) -> str:
    """The GUID (FMI 2) / instantiationToken (FMI 3) of a controller FMU: derived from the
    plan digest, the numeric and the FMI version."""
    return guid_from(f"controller:{plan.digest}:{numeric}:fmi{_check_version(fmi_version)}")


def build_controller_fmu(plan: Plan, out_path: Path, numeric: str = "float64",
                         fmi_version: int = 2, cc: str | None = None,
                         platforms: Sequence[str] | None = None) -> Path:
    """Write the FMI 2 or FMI 3 CS FMU of a controller plan, with binaries for ``platforms``
    (default: the host; see :mod:`smfc_fmi.build.cross`), to ``out_path``; return it.

    Sampling convention (also in the FMU's documentation/index.html): the controller samples
    at t0 + k*T; at a sample instant the outputs are computed on demand from the inputs
    currently set and the state x_k (direct feedthrough); ``doStep(t, h)`` executes the
    controller step for every sample instant in [t, t+h) with the inputs held, commits the
    state and holds the outputs between sample instants.
    """
    check_fmu_numeric(numeric)
    version = _check_version(fmi_version)
    rendered = render_controller(plan, numeric)
    model_files = {n: t.encode() for n, t in rendered.items()
                   if n.endswith((".c", ".h")) and not n.startswith("main_")}
    model_files.update({p.name: p.read_bytes() for p in runtime_files(plan, numeric)})
    model_files["model.c"] = environment().get_template("fmu/fmu_controller_model.c.j2").render(
        name=plan.name, digest=plan.digest, numeric=numeric, fmi_version=version,
        host_note=get(numeric).host_note, flags_output=flags_output(numeric),
        T=repr(float(plan.sample_time)), inputs=plan.inputs, outputs=plan.outputs,
        params=plan.parameters, states=plan.states).encode()
    description = plan.description or f"controller {plan.name}"
    return _package(model_identifier=plan.name, model_name=plan.name,
                    guid=controller_guid(plan, numeric, version), description=description,
                    variables=controller_variables(plan, numeric, version),
                    model_files=model_files, out_path=Path(out_path),
                    notes=SAMPLING_CONVENTION + ("\n" + FIXED_POINT_NOTE
                                                 if flags_output(numeric) else ""),
                    default_experiment={"startTime": 0.0, "stepSize": plan.sample_time}, cc=cc,
                    fmi_version=version, platforms=platforms)


def controller_fmu(plan: Plan, numeric: str = "float64", fmi_version: int = 2,
                   platforms: Sequence[str] | None = None) -> Path:
    """The cached FMU of a controller plan, built when the plan or the sources changed."""
    check_fmu_numeric(numeric)
    version = _check_version(fmi_version)
    rendered = {n: t.encode() for n, t in render_controller(plan, numeric).items()}
    rendered.update({p.name: p.read_bytes() for p in runtime_files(plan, numeric)})
    key = _digest({**_layer_sources(version), **_templates(), **rendered}, plan.digest, numeric,
                  f"fmi{version}", _version, *_platforms_key(platforms))
    suffix = "" if version == 2 else f"-fmi{version}"
    path = cache_dir() / "fmus" / f"{plan.name}-{numeric}{suffix}-{key[:16]}.fmu"
    return (path if path.is_file()
            else build_controller_fmu(plan, path, numeric, version, platforms=platforms))


def rebuild_from_sources(fmu_path: Path, out_path: Path, cmake_options: Mapping[str, str]
                         | None = None) -> Path:
    """Rebuild the binary of a source FMU the way ``fmpy compile`` does (CMake, from
    ``sources/`` and the SourceFiles / buildDescription.xml list) and write the FMU with the
    new binary to ``out_path``. Needs cmake on PATH."""
    from fmpy import extract
    from fmpy.build import build_platform_binary

    if shutil.which("cmake") is None:
        raise BuildError("cmake is not installed (needed to rebuild an FMU from its sources)")
    with tempfile.TemporaryDirectory(prefix="smfc_rebuild_") as td:
        unzipdir = Path(extract(str(fmu_path), str(Path(td) / "fmu")))
        shutil.rmtree(unzipdir / "binaries", ignore_errors=True)
        build = Path(td) / "build"
        build.mkdir()
        try:
            build_platform_binary(unzipdir, build, cmake_options=dict(cmake_options or {}))
        except Exception as e:  # subprocess.CalledProcessError with cmake's output on stdout
            raise BuildError(f"rebuilding {fmu_path} from its sources failed: {e}") from None
        _zip_dir(unzipdir, Path(out_path))
    return Path(out_path)


__all__ = ["BAD_INPUTS", "FIXED_POINT_NOTE", "FLAGS_OUTPUT", "FMI_VERSIONS", "FMU_NUMERICS",
           "FMU_STATE_NOTE", "LOG_CATEGORIES", "flags_output",
           "SAMPLING_CONVENTION", "bad_inputs_markdown", "build_controller_fmu", "build_plant_fmu", "cache_dir",
           "check_fmu_numeric", "controller_fmu", "controller_guid", "controller_variables",
           "fmi2_headers_dir", "fmi_headers_dir", "guid_from", "output_dependencies", "plant_fmu",
           "platform_dir", "rebuild_from_sources", "render_build_description", "render_fmu_config",
           "render_model_description", "time_value_reference", "fmi3_arrays", "fmi3_sizes"]
