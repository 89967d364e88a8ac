"""The compiled co-simulation master: the exchange loop of :func:`.loop.closed_loop` in C
(``c_runtime/cosim/smfc_cosim.c``), driving the FMU binaries through their FMI 2.0 / 3.0
functions, many runs per call.

A :class:`Program` is a list of components (FMU files with start values) and the operations
of one macro step on named signals; :func:`gauss_seidel` writes the Python master's order
for a run (plant outputs, references, controller inputs, controller outputs, record, plant
inputs, controller step, plant step). :class:`CompiledSystem` extracts and loads the FMUs
once, evaluates the reference functions of time once per macro step time in Python (the
same floats the Python master computes, so trajectories are bit for bit the same) and runs
batches of start-value sets in one C call. :class:`CompiledMaster` and :func:`run_compiled`
do this for a :class:`~smfc_fmi.describe.experiment.Run` with parameter overrides.
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from ..build.cosim_build import build_cosim
from ..build.fmu import controller_fmu
from ..describe.experiment import Run
from ..errors import SimulationError
from .loop import Trajectory
from .overrides import split_overrides
from .plant import plant_fmu_file

_STATUS = ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")
#: operation kinds, in the order of smfc_cosim.h's SMFC_CM_* numbers
KINDS = ("get", "set", "source", "record", "step", "copy", "channel")
_S = TypeVar("_S", bound="CompiledSystem")


@dataclass(frozen=True)
class Component:
    """An FMU of a system: its instance name, file and start values (set before
    initialisation in every run, before the run's own start values)."""

    name: str
    path: Path
    start: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class Op:
    """One operation of a macro step: ``get``/``set`` the FMU ``component``'s ``variables``
    from/to ``signals`` (pairwise), ``source`` the reference ``variables`` into ``signals``,
    ``record`` the recorded signals (the run ends there at the last step), ``step`` the
    component, ``copy`` the signals ``variables`` into ``signals``, ``channel`` a channel
    (``variables``: its add, mode and value sources; ``signals``: its in, out and last)."""

    kind: str
    component: str | None = None
    variables: tuple[str, ...] = ()
    signals: tuple[str, ...] = ()


@dataclass(frozen=True)
class Program:
    """Components, the operations of one macro step, the recorded signals (trajectory
    columns after ``time``), the signals that must stay finite, and the references
    (functions of t_k = k h). ``init``: operations run once before step 0; ``nanosecond``:
    the FMUs' clock is t_k = k h_ns / 1e9 (libcosim's, the Jacobi system master's)."""

    name: str
    components: tuple[Component, ...]
    ops: tuple[Op, ...]
    record: tuple[str, ...]
    check: tuple[str, ...]
    sources: Mapping[str, Callable[[float], float]]
    init: tuple[Op, ...] = ()
    nanosecond: bool = False


def gauss_seidel(run: Run, controller: Path, plant: Path,
                 plant_start: Mapping[str, float] | None = None) -> Program:
    """The exchange order of :func:`.loop.closed_loop` (direct feedthrough, Gauss-Seidel)
    for ``run`` with the controller FMU ``controller`` and the plant FMU ``plant``."""
    y_names = tuple(dict.fromkeys([*run.measure.values(), *run.track]))
    refs = tuple(run.references)
    c_outs = tuple(o[0] for o in run.controller.outputs)
    c_ins = (*run.measure, *refs)
    c_src = (*run.measure.values(), *refs)
    start = dict(run.plant.start_values if plant_start is None else plant_start)
    return Program(
        name=run.name,
        components=(Component("controller", controller), Component("plant", plant, start)),
        ops=(Op("get", "plant", y_names, y_names),
             Op("source", None, refs, refs),
             Op("set", "controller", c_ins, c_src),
             Op("get", "controller", c_outs, c_outs),
             Op("record"),
             Op("set", "plant", tuple(run.actuate), tuple(run.actuate.values())),
             Op("step", "controller"),
             Op("step", "plant")),
        record=(*y_names, *refs, *c_outs),
        check=(*y_names, *c_outs),
        sources=dict(run.references))


def steps_of(name: str, stop_time: float, h: float) -> int:
    """Macro steps of a run of ``stop_time`` (SimulationError if not a whole number)."""
    n = int(round(stop_time / h))
    if n <= 0 or not math.isclose(n * h, stop_time, rel_tol=1e-9, abs_tol=1e-12):
        raise SimulationError(f"run[{name}].stop_time = {stop_time!r} is not a whole "
                              f"number of steps of {h!r}")
    return n


class _Loaded:
    """One extracted and loaded FMU: value references by name, and the C handle."""

    def __init__(self, mod: Any, comp: Component) -> None:
        import fmpy
        from fmpy import extract, read_model_description

        md = read_model_description(str(comp.path), validate=False)
        if md.fmiVersion not in ("2.0", "3.0") or md.coSimulation is None:
            raise SimulationError(f"{comp.path}: the compiled master runs FMI 2.0 and 3.0 "
                                  f"co-simulation FMUs (fmiVersion {md.fmiVersion!r}, "
                                  f"co-simulation {md.coSimulation is not None})")
        self.name = comp.name
        self.version = 2 if md.fmiVersion == "2.0" else 3
        arrays = [v.name for v in md.modelVariables if v.dimensions]
        if arrays:
            raise SimulationError(f"{comp.path}: the compiled master exchanges scalars; the FMI 3 "
                                  f"array variables {arrays} need engine='python' (or the FMI 2 "
                                  "FMU, one variable per element)")
        real = "Real" if self.version == 2 else "Float64"
        self.vr = {v.name: v.valueReference for v in md.modelVariables if v.type == real}
        self.other = {v.name: v.type for v in md.modelVariables if v.type != real}
        self.dir = extract(str(comp.path))
        plat = fmpy.platform if self.version == 2 else fmpy.platform_tuple
        lib = Path(self.dir, "binaries", plat,
                   md.coSimulation.modelIdentifier + fmpy.sharedLibraryExtension)
        res = Path(self.dir, "resources")
        self._keep = [mod.ffi.new("char[]", s.encode()) for s in
                      (self.name, md.guid, res.as_uri() if self.version == 2
                       else str(res) + "/")]
        err = mod.ffi.new("char[]", 512)
        self.handle = mod.lib.smfc_cm_load(str(lib).encode(), self.version, *self._keep,
                                           err, 512)
        if self.handle == mod.ffi.NULL:
            shutil.rmtree(self.dir, ignore_errors=True)
            raise SimulationError(mod.ffi.string(err).decode(errors="replace"))
        self._mod = mod

    def ref(self, name: str) -> int:
        """The value reference of a float64 variable ``name``."""
        if name in self.vr:
            return int(self.vr[name])
        if name in self.other:
            raise SimulationError(f"{self.name}: variable {name!r} has type "
                                  f"{self.other[name]}; the compiled master exchanges "
                                  f"float64 values only (use --master python)")
        raise SimulationError(f"{self.name}: unknown variable {name!r}; known: "
                              f"{sorted(self.vr)}")

    def close(self) -> None:
        if self.handle is not None:
            self._mod.lib.smfc_cm_unload(self.handle)
            self.handle = None
            shutil.rmtree(self.dir, ignore_errors=True)


class CompiledSystem:
    """A :class:`Program` loaded for the C master at macro step ``h`` over ``steps`` steps.

    :meth:`run` takes one start-value set per run (``{component: {variable: value}}``, set
    after the components' own start values) and returns one :class:`Trajectory` (its
    ``warnings``: the get/set/initialisation calls of the run that returned Warning) or
    :class:`SimulationError` per run. One call at a time per object (the loaded FMUs hold the
    instances of the current run); use one object per thread or process.
    """

    def __init__(self, program: Program, h: float, steps: int, sanitize: bool = False) -> None:
        self.program, self.h, self.steps = program, float(h), int(steps)
        self._mod = mod = build_cosim(sanitize=sanitize)
        self._ffi = mod.ffi
        self._fmus: list[_Loaded] = []
        try:
            for c in program.components:
                self._fmus.append(_Loaded(mod, c))
            self._compile()
        except BaseException:
            self.close()
            raise

    def _compile(self) -> None:
        """The C system: operations, value references, slots, the sources array."""
        program, ffi = self.program, self._ffi
        self._index = {c.name: i for i, c in enumerate(program.components)}
        signals = list(dict.fromkeys(
            [*program.record, *program.check,
             *(s for op in (*program.init, *program.ops) for s in op.signals)]))
        slot = {s: i for i, s in enumerate(signals)}
        sources = list(program.sources)
        ops, vrs, slots = [], [], []
        for op in (*program.init, *program.ops):
            if op.kind not in KINDS or (op.component is not None
                                        and op.component not in self._index):
                raise SimulationError(f"program {program.name}: operation {op} names an unknown "
                                      f"kind or component; kinds {KINDS}, components "
                                      f"{sorted(self._index)}")
            if len(op.variables) != len(op.signals):
                raise SimulationError(f"program {program.name}: operation {op} pairs "
                                      f"{len(op.variables)} variables with {len(op.signals)} "
                                      "signals")
            comp = self._index[op.component] if op.component is not None else 0
            if op.kind in ("get", "set"):
                vrs += [self._fmus[comp].ref(v) for v in op.variables]
            elif op.kind == "copy":
                vrs += [slot[v] for v in op.variables]
            elif set(op.variables) <= set(sources):
                vrs += [sources.index(v) for v in op.variables]
            else:
                raise SimulationError(f"program {program.name}: unknown sources "
                                      f"{sorted(set(op.variables) - set(sources))}; known: "
                                      f"{sources}")
            slots += [slot[s] for s in op.signals]
            ops.append((KINDS.index(op.kind), comp, len(vrs) - len(op.variables),
                        len(op.variables)))
        t = [k * self.h for k in range(self.steps + 1)]
        h_ns = round(self.h * 1e9)
        clock = [(k * h_ns) / 1e9 for k in range(self.steps + 1)] if program.nanosecond else t
        self.time = np.array(clock, dtype=np.float64)
        fns = list(program.sources.values())
        self._sources = np.array([[float(fn(tk)) for fn in fns] for tk in t],
                                 dtype=np.float64).reshape(len(t), len(fns))
        self._arrays = {"ops": ffi.new("smfc_cm_op[]", max(len(ops), 1)),
                        "vr": ffi.new("unsigned[]", vrs or [0]),
                        "slot": ffi.new("unsigned[]", slots or [0]),
                        "record": ffi.new("unsigned[]", [slot[s] for s in program.record] or [0]),
                        "check": ffi.new("unsigned[]", [slot[s] for s in program.check] or [0]),
                        "fmus": ffi.new("smfc_cm_fmu *[]", [f.handle for f in self._fmus])}
        for i, (kind, comp, first, n) in enumerate(ops):
            o = self._arrays["ops"][i]
            o.kind, o.comp, o.first, o.n = kind, comp, first, n
        a = self._arrays
        self._sys = ffi.new("smfc_cm_system *", {
            "n_components": len(self._fmus), "fmus": a["fmus"], "n_ops": len(ops),
            "ops": a["ops"], "n_entries": len(vrs), "vr": a["vr"], "slot": a["slot"],
            "n_slots": len(signals), "n_record": len(program.record), "record": a["record"],
            "n_check": len(program.check), "check": a["check"], "n_sources": len(fns),
            "sources": ffi.from_buffer("double[]", self._sources), "steps": self.steps,
            "h": self.h, "n_init": len(program.init),
            "times": ffi.from_buffer("double[]", self.time)})

    def _starts(self, starts: Sequence[Mapping[str, Mapping[str, float]]]) -> tuple[Any, list]:
        """The C start-value sets: each component's own, then the run's."""
        ffi, keep = self._ffi, []
        arr = ffi.new("smfc_cm_start[]", max(len(starts), 1))
        for r, run_start in enumerate(starts):
            unknown = set(run_start) - set(self._index)
            if unknown:
                raise SimulationError(f"start values for unknown components {sorted(unknown)}; "
                                      f"known: {sorted(self._index)}")
            comps, vrs, vals = [], [], []
            for i, comp in enumerate(self.program.components):
                for name, value in {**comp.start, **run_start.get(comp.name, {})}.items():
                    comps.append(i)
                    vrs.append(self._fmus[i].ref(name))
                    vals.append(float(value))
            bufs = (ffi.new("unsigned[]", comps or [0]), ffi.new("unsigned[]", vrs or [0]),
                    ffi.new("double[]", vals or [0.0]))
            keep.append(bufs)
            arr[r].n, arr[r].comp, arr[r].vr, arr[r].value = len(comps), *bufs
        keep.append(arr)
        return arr, keep

    def run(self, starts: Sequence[Mapping[str, Mapping[str, float]]]) -> list[Trajectory | SimulationError]:
        """One run per start-value set, in one C call."""
        if not starts:
            return []
        arr, _keep = self._starts(starts)
        n_rec = len(self.program.record)
        rows = np.zeros((len(starts), self.steps + 1, n_rec), dtype=np.float64)
        results = self._ffi.new("smfc_cm_result[]", len(starts))
        self._mod.lib.smfc_cm_run(self._sys, len(starts), arr,
                                  self._ffi.from_buffer("double[]", rows), results)
        return [self._outcome(results[r], rows[r]) for r in range(len(starts))]

    def _outcome(self, res: Any, rows: np.ndarray) -> Trajectory | SimulationError:
        name, lib, string = self.program.name, self._mod.lib, self._ffi.string
        t = float(self.time[min(res.step, self.steps)])
        if res.status == lib.SMFC_CM_OK:
            cols = {"time": self.time}
            cols.update({s: rows[:, i].copy() for i, s in enumerate(self.program.record)})
            return Trajectory(cols, warnings=int(res.warnings))
        if res.status == lib.SMFC_CM_NONFINITE:
            return SimulationError(f"run[{name}]: non-finite signal at t = {t!r}")
        msg = string(res.message).decode(errors="replace")
        if res.status != lib.SMFC_CM_FMI_ERROR:
            return SimulationError(f"run[{name}]: compiled master: {msg}")
        comp = self.program.components[res.comp].name
        call = string(res.call).decode()
        if call.endswith("DoStep"):
            call += f"({t!r}, {float(self.time[res.step + 1]) - t!r})"
        status = (_STATUS[res.fmi_status] if 0 <= res.fmi_status < len(_STATUS)
                  else "NULL" if res.fmi_status == -1 else str(res.fmi_status))
        return SimulationError(f"run[{name}]: {comp}: {call} returned {status} at t = {t!r}"
                               + (f": {msg}" if msg else ""))

    def close(self) -> None:
        """Unload the FMUs and remove their extracted files (idempotent)."""
        for f in self._fmus:
            f.close()
        self._fmus = []

    def __del__(self) -> None:  # pragma: no cover - best effort
        try:
            self.close()
        except Exception:
            pass

    def __enter__(self: _S) -> _S:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class CompiledMaster(CompiledSystem):
    """The compiled master for ``run``: the controller FMU of its plan (from the build cache
    unless ``controller`` is given) and its plant FMU, in :func:`gauss_seidel` order.
    :meth:`evaluate_overrides` runs one parameter set per run (see
    :func:`.overrides.split_overrides`)."""

    def __init__(self, run: Run, controller: Path | None = None, plant: Path | None = None,
                 sanitize: bool = False) -> None:
        self.run_spec = run
        plan = run.controller.lower()
        ctrl = Path(controller) if controller is not None else controller_fmu(plan)
        plant_path = Path(plant) if plant is not None else plant_fmu_file(run.plant)
        if run.plant.interface.kind != "cs":
            raise SimulationError(f"run[{run.name}]: the compiled master runs co-simulation "
                                  "plants; a Model Exchange plant needs --master python")
        super().__init__(gauss_seidel(run, ctrl, plant_path), plan.sample_time,
                         steps_of(run.name, run.stop_time, plan.sample_time), sanitize)

    def run_overrides(self, overrides: Sequence[Mapping[str, float]]) -> list[Trajectory | SimulationError]:
        """One run per override set (``{"lam": 12.0, "plant.m": 1.1}``)."""
        starts = []
        for ov in overrides:
            ctrl, plant = split_overrides(self.run_spec, ov)
            starts.append({"controller": ctrl, "plant": plant})
        return self.run(starts)


def run_compiled(run: Run, overrides: Sequence[Mapping[str, float]] | None = None,
                 controller: Path | None = None, plant: Path | None = None,
                 sanitize: bool = False) -> Any:
    """``run`` on the compiled master: one :class:`Trajectory` (a failed run raises its
    :class:`SimulationError`) when ``overrides`` is None, else one Trajectory or
    SimulationError per override set, all in one C call."""
    with CompiledMaster(run, controller, plant, sanitize) as m:
        out = m.run_overrides([{}] if overrides is None else overrides)
    if overrides is not None:
        return out
    if isinstance(out[0], SimulationError):
        raise out[0]
    return out[0]


__all__ = ["CompiledMaster", "CompiledSystem", "Component", "KINDS", "Op", "Program",
           "gauss_seidel", "run_compiled", "steps_of"]
