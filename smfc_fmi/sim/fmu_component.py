"""An FMI 2.0 or FMI 3.0 co-simulation FMU as a :class:`~smfc_fmi.sim.component.Component`
(via fmpy's ``FMU2Slave`` / ``FMU3Slave``, chosen from the modelDescription's fmiVersion).

The FMU is extracted to a temporary directory, instantiated, set up at ``start_time``, given
its start values and initialised. ``set``/``get`` take names; the value-reference arrays of a
name list are built once (one group per FMI type: Real, Float64, Float32) and re-used, and the
FMI functions are called directly so that the per-call overhead is a ctypes call. Warnings
(for example a clamped controller input) are counted in :attr:`FmuComponent.warnings`;
anything worse raises :class:`~smfc_fmi.errors.SimulationError` with the FMU's log messages.
"""

from __future__ import annotations

import math
import shutil
import threading
from collections import deque
from collections.abc import Mapping, Sequence
from ctypes import byref, c_bool, c_double, c_float, c_uint
from pathlib import Path
from typing import Any

from ..describe.plant import REAL_TYPES
from ..errors import SimulationError
from .fmi3_arrays import ArrayLayout

_STATUS = ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")
#: fmpy changes the working directory while it loads an FMU's binary (and changes it back):
#: one load at a time per process, so that threads (a Dask worker's) cannot leave each other
#: in a directory that is then deleted
FMPY_LOAD = threading.Lock()


class FmuComponent:
    """One instance of an FMI 2 or FMI 3 CS FMU driven step by step (no fmpy master loop)."""

    def __init__(self, fmu_path: str | Path, instance_name: str,
                 start_values: Mapping[str, float] | None = None, start_time: float = 0.0,
                 logging_on: bool = False) -> None:
        from fmpy import extract, read_model_description
        from fmpy.fmi1 import FMICallException

        self._exc = FMICallException
        self.path = Path(fmu_path)
        self.name = instance_name
        self._start_time = float(start_time)
        self.time = self._start_time
        self.warnings = 0
        #: send :meth:`grid_step` for h (True, fmpy's steps) or h as given (a master's own clock)
        self.on_grid = True
        #: the last log messages of the FMU: (status, category, message)
        self.messages: deque[tuple[int, str, str]] = deque(maxlen=50)
        self._fmu: Any = None
        self._dir: str | None = None
        md = read_model_description(str(self.path), validate=False)
        if md.fmiVersion not in ("2.0", "3.0") or md.coSimulation is None:
            raise SimulationError(f"{self.path}: not an FMI 2.0 or 3.0 co-simulation FMU "
                                  f"(fmiVersion {md.fmiVersion!r})")
        self.fmi_version = 2 if md.fmiVersion == "2.0" else 3
        self.model_description = md
        #: name -> value reference, and name -> FMI type, of every real variable
        self.vr: dict[str, int] = {}
        self.types: dict[str, str] = {}
        self._time_vr: int | None = None
        for v in md.modelVariables:
            if v.causality == "independent":
                self._time_vr = v.valueReference
            if v.type in REAL_TYPES:
                self.vr[v.name] = v.valueReference
                self.types[v.name] = v.type
        #: FMI 3 array variables, addressed by element names (None: no arrays)
        layout = ArrayLayout(md.modelVariables, REAL_TYPES) if self.fmi_version == 3 else None
        self._layout = layout if layout is not None and layout.arrays else None
        self.inputs = [v.name for v in md.modelVariables if v.causality == "input"]
        self.outputs = [v.name for v in md.modelVariables if v.causality == "output"]
        if self._layout is not None:
            self.inputs, self.outputs = map(self._layout.expand, (self.inputs, self.outputs))
            for e, (a, _) in self._layout.where.items():
                self.vr[e], self.types[e] = self.vr[a], self.types[a]
        self._arrays: dict[tuple[str, ...], list[tuple[Any, list[int], Any, Any, int]]] = {}
        self._dir = extract(str(self.path))
        try:
            if self.fmi_version == 2:
                self._instantiate2(md, logging_on)
            else:
                self._instantiate3(md, logging_on)
            self._initialize(start_values)
        except BaseException:
            self.close()
            raise

    # -- instantiation ---------------------------------------------------------------------------
    def _log(self, status: int, category: bytes | None, message: bytes | None) -> None:
        self.messages.append((int(status), (category or b"").decode(errors="replace"),
                              (message or b"").decode(errors="replace")))

    def _instantiated(self, fmu: Any, fn: Any, *args: Any) -> None:
        self._fmu = fmu
        try:
            fn(*args)
        except Exception as e:  # fmpy raises a bare Exception on NULL
            msgs = "; ".join(m for _, _, m in self.messages)
            raise SimulationError(f"{self.name}: instantiation failed ({e}): {msgs}") from None
        self._c = fmu.component

    def _instantiate2(self, md: Any, logging_on: bool) -> None:
        from fmpy import calloc, free
        from fmpy.fmi2 import (
            FMU2Slave,
            fmi2CallbackAllocateMemoryTYPE,
            fmi2CallbackFreeMemoryTYPE,
            fmi2CallbackFunctions,
            fmi2CallbackLoggerTYPE,
        )

        def log(env: Any, inst: bytes, status: int, category: bytes, message: bytes) -> None:
            self._log(status, category, message)

        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(log)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        try:
            from fmpy.logging import addLoggerProxy

            addLoggerProxy(byref(cb))  # formats the printf-style message in C
        except Exception:  # pragma: no cover - the proxy ships with fmpy's binaries
            pass
        self._callbacks = cb  # keep the ctypes callbacks alive
        with FMPY_LOAD:
            fmu = FMU2Slave(guid=md.guid, unzipDirectory=self._dir,
                            modelIdentifier=md.coSimulation.modelIdentifier,
                            instanceName=self.name)
        self._instantiated(fmu, lambda: fmu.instantiate(callbacks=cb, loggingOn=logging_on))
        # the raw ctypes functions (argtypes set by fmpy): they return the status
        dll = fmu.dll
        self._get = {"Real": dll.fmi2GetReal}
        self._set = {"Real": dll.fmi2SetReal}
        self._do_step = dll.fmi2DoStep

    def _instantiate3(self, md: Any, logging_on: bool) -> None:
        from fmpy.fmi3 import FMU3Slave

        def log(env: Any, status: int, category: bytes, message: bytes) -> None:
            self._log(status, category, message)

        with FMPY_LOAD:
            fmu = FMU3Slave(guid=md.guid, unzipDirectory=self._dir,
                            modelIdentifier=md.coSimulation.modelIdentifier,
                            instanceName=self.name)
        self._instantiated(fmu, lambda: fmu.instantiate(loggingOn=logging_on, logMessage=log))
        dll = fmu.dll
        self._get = {"Float64": dll.fmi3GetFloat64, "Float32": dll.fmi3GetFloat32}
        self._set = {"Float64": dll.fmi3SetFloat64, "Float32": dll.fmi3SetFloat32}
        self._do_step = dll.fmi3DoStep
        self._step_out = (c_bool(), c_bool(), c_bool(), c_double())
        self._step_refs = tuple(byref(x) for x in self._step_out)

    def _initialize(self, start_values: Mapping[str, float] | None) -> None:
        dll = self._fmu.dll
        if self.fmi_version == 2:
            self._check("fmi2SetupExperiment", dll.fmi2SetupExperiment, self._c, 0, 0.0,
                        self.time, 0, 0.0)
            if start_values:
                self.set(start_values)
            self._check("fmi2EnterInitializationMode", dll.fmi2EnterInitializationMode,
                        self._c)
            self._check("fmi2ExitInitializationMode", dll.fmi2ExitInitializationMode, self._c)
        else:
            if start_values:
                self.set(start_values)
            self._check("fmi3EnterInitializationMode", dll.fmi3EnterInitializationMode,
                        self._c, False, 0.0, self.time, False, 0.0)
            self._check("fmi3ExitInitializationMode", dll.fmi3ExitInitializationMode, self._c)

    # -- helpers -------------------------------------------------------------------------------
    def _fail(self, what: str, status: int) -> SimulationError:
        msgs = "; ".join(m for _, _, m in list(self.messages)[-5:])
        return SimulationError(f"{self.name}: {what} returned "
                               f"{_STATUS[status] if 0 <= status < 6 else status}"
                               f"{': ' + msgs if msgs else ''}")

    def _check(self, what: str, fn: Any, *args: Any) -> int:
        """Call a raw FMI function: count a warning, raise on anything worse."""
        status = int(fn(*args))
        if status == 1:
            self.warnings += 1
        elif status != 0:
            raise self._fail(what, status)
        return status

    def _call(self, what: str, fn: Any, *args: Any) -> Any:
        """Call an fmpy wrapper method, turning its exception into SimulationError."""
        try:
            return fn(*args)
        except self._exc as e:
            raise self._fail(what, e.status) from None

    def _groups(self, names: Sequence[str]) -> list[tuple[Any, list[int], Any, Any, int]]:
        """(type, positions in names, vr array, value buffer, n) per FMI type of ``names``."""
        key = tuple(names)
        groups = self._arrays.get(key)
        if groups is None:
            by_type: dict[str, list[tuple[int, int]]] = {}
            for i, n in enumerate(key):
                if n not in self.vr:
                    raise SimulationError(f"{self.name}: unknown variable {n!r}; known: "
                                          f"{sorted(self.vr)}")
                by_type.setdefault(self.types[n], []).append((i, self.vr[n]))
            groups = []
            for typ, items in by_type.items():
                ctype = c_float if typ == "Float32" else c_double
                groups.append((typ, [i for i, _ in items],
                               (c_uint * len(items))(*[vr for _, vr in items]),
                               (ctype * len(items))(), len(items)))
            self._arrays[key] = groups
        return groups

    def _access_arrays(self, what: str, names: Sequence[str],
                       values: Sequence[float] | None) -> list[float]:
        """Get or set (``values`` given) by element names on an FMI 3 FMU with arrays: each
        array is moved whole (:mod:`.fmi3_arrays`); returns the values got."""
        layout = self._layout
        assert layout is not None
        out = [0.0] * len(names)
        for n in names:
            if n not in self.vr:
                raise SimulationError(f"{self.name}: unknown variable {n!r}; known: "
                                      f"{sorted(self.vr)}")
        for typ in dict.fromkeys(self.types[n] for n in names):
            ix = [i for i, n in enumerate(names) if self.types[n] == typ]
            heads, pos = layout.plan([names[i] for i in ix])
            size = sum(layout.arrays[h][1] if h in layout.arrays else 1 for h in heads)
            vr = (c_uint * len(heads))(*[self.vr[h] for h in heads])
            buf = ((c_float if typ == "Float32" else c_double) * size)()
            if values is not None:
                layout.fill(heads, buf)
                for i, p in zip(ix, pos):
                    buf[p] = values[i]
                    if names[i] in layout.where:
                        layout.last[names[i]] = float(values[i])
            fn = (self._set if values is not None else self._get)[typ]
            self._check(f"fmi3{what}{typ}", fn, self._c, vr, len(heads), buf, size)
            for i, p in zip(ix, pos):
                out[i] = buf[p]
        return out

    # -- Component protocol --------------------------------------------------------------------
    def set(self, values: Mapping[str, float]) -> None:
        """Set inputs (or tunable parameters, or start values before initialisation)."""
        if self._layout is not None:
            self._access_arrays("Set", list(values), list(values.values()))
            return
        vals = list(values.values())
        fmi3 = self.fmi_version == 3
        for typ, pos, vr, buf, n in self._groups(list(values)):
            for j, i in enumerate(pos):
                buf[j] = vals[i]
            if fmi3:
                self._check(f"fmi3Set{typ}", self._set[typ], self._c, vr, n, buf, n)
            else:
                self._check("fmi2SetReal", self._set[typ], self._c, vr, n, buf)

    def get(self, names: Sequence[str]) -> list[float]:
        """Values by name at the current time (outputs consistent with the inputs set)."""
        if self._layout is not None:
            return self._access_arrays("Get", names, None)
        groups = self._groups(names)
        fmi3 = self.fmi_version == 3
        out = [0.0] * len(names)
        for typ, pos, vr, buf, n in groups:
            if fmi3:
                self._check(f"fmi3Get{typ}", self._get[typ], self._c, vr, n, buf, n)
            else:
                self._check("fmi2GetReal", self._get[typ], self._c, vr, n, buf)
            if len(groups) == 1:
                return buf[:n]
            for j, i in enumerate(pos):
                out[i] = buf[j]
        return out

    def grid_step(self, t: float, h: float) -> float:
        """The step size sent for ``do_step(t, h)``: when t is on the grid t0 + k h, the
        distance to the next grid point, ``t0 + (k+1) h - t`` (what fmpy and fmusim send:
        the grid is not accumulated, so the FMU sees bit for bit the same steps as under
        those masters); otherwise h."""
        k = round((t - self._start_time) / h)
        if k >= 0 and abs(t - (self._start_time + k * h)) <= 1e-9 * max(1.0, abs(t)):
            step = (self._start_time + (k + 1) * h) - t
            if step > 0:
                return step
        return h

    def do_step(self, t: float, h: float) -> None:
        """``doStep(t, h')`` with h' = :meth:`grid_step` (t, h); anything but OK raises
        :class:`SimulationError`."""
        if self.on_grid and h > 0 and math.isfinite(h) and math.isfinite(t):
            h = self.grid_step(t, h)
        if self.fmi_version == 3:
            status = self._do_step(self._c, t, h, True, *self._step_refs)
        else:
            status = self._do_step(self._c, t, h, 1)
        if status != 0:
            raise self._fail(f"fmi{self.fmi_version}DoStep({t!r}, {h!r})", status)
        self.time = t + h

    def close(self) -> None:
        """Terminate, free the instance and remove the extracted files (idempotent)."""
        fmu, self._fmu = self._fmu, None
        if fmu is not None and getattr(fmu, "component", None) is not None:
            try:
                if self.fmi_version == 2:
                    fmu.fmi2Terminate(fmu.component)
                else:
                    fmu.fmi3Terminate(fmu.component)
            except Exception:  # an instance that never got initialised cannot terminate
                pass
            try:
                fmu.freeInstance()
            except Exception:
                pass
        if self._dir is not None:
            shutil.rmtree(self._dir, ignore_errors=True)
            self._dir = None

    # -- FMU state -----------------------------------------------------------------------------
    def _fn(self, name: str) -> tuple[str, Any]:
        """The fmpy wrapper method of an FMU-state operation and its FMI function name."""
        names2 = {"getFMUState": "getFMUstate", "setFMUState": "setFMUstate",
                  "freeFMUState": "freeFMUstate", "serializeFMUState": "serializeFMUstate",
                  "deserializeFMUState": "deSerializeFMUstate"}
        meth = name if self.fmi_version == 3 else names2[name]
        return f"fmi{self.fmi_version}{name[0].upper()}{name[1:]}", getattr(self._fmu, meth)

    def get_fmu_state(self) -> Any:
        """A new FMU state (free it with :meth:`free_fmu_state`)."""
        return self._call(*self._fn("getFMUState"))

    def set_fmu_state(self, state: Any) -> None:
        """Restore an FMU state; :attr:`time` is read back from the FMU (FMI 2: the last
        successful time; FMI 3: the independent variable)."""
        self._call(*self._fn("setFMUState"), state)
        if self.fmi_version == 2:
            self.time = self._call("fmi2GetRealStatus", self._fmu.getRealStatus, 2)
        elif self._time_vr is not None:
            self.time = self._call("fmi3GetFloat64", self._fmu.getFloat64, [self._time_vr])[0]

    def free_fmu_state(self, state: Any) -> None:
        self._call(*self._fn("freeFMUState"), state)

    def serialize_fmu_state(self, state: Any) -> bytes:
        return self._call(*self._fn("serializeFMUState"), state)

    def deserialize_fmu_state(self, data: bytes) -> Any:
        return self._call(*self._fn("deserializeFMUState"), data)

    def reset(self, start_values: Mapping[str, float] | None = None) -> None:
        """Reset (start values restored) and initialise again at the start time."""
        dll = self._fmu.dll
        reset = dll.fmi2Reset if self.fmi_version == 2 else dll.fmi3Reset
        self._check(f"fmi{self.fmi_version}Reset", reset, self._c)
        self.time = self._start_time
        self._initialize(start_values)

    def __enter__(self) -> FmuComponent:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __del__(self) -> None:  # pragma: no cover - best effort
        try:
            self.close()
        except Exception:
            pass


__all__ = ["FmuComponent"]
