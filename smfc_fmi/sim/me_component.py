"""An FMI 2.0 or 3.0 Model Exchange FMU as a :class:`~smfc_fmi.sim.component.Component`: the
master integrates its continuous states between communication points (fmpy's ``FMU2Model`` /
``FMU3Model``).

Solver: ``scipy.integrate.solve_ivp`` with method :data:`METHOD` (DOP853, explicit
Runge-Kutta of order 8) and tolerances :data:`RTOL` / :data:`ATOL`, restarted at every
communication point with the inputs held (zero-order hold, as a co-simulation plant sees
them). Events: time events end an integration interval exactly at the announced time;
step events (``completedIntegratorStep``) and state events (a sign change of an event
indicator) are handled at the end of the interval, i.e. **state events are not located**:
they take effect at the next communication point or time event (a limitation: a bouncing
ball would bounce up to one communication step late).
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Mapping, Sequence
from ctypes import POINTER, c_double
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import SimulationError
from .fmu_component import FMPY_LOAD

#: the integrator (scipy.integrate.solve_ivp) and its tolerances
METHOD = "DOP853"
RTOL = 1e-10
ATOL = 1e-12
#: event iterations at one instant before the FMU is considered stuck
_MAX_EVENT_ITERATIONS = 100


class MeComponent:
    """One instance of an FMI 2 or FMI 3 Model Exchange FMU, integrated by the master."""

    def __init__(self, fmu_path: str | Path, instance_name: str,
                 start_values: Mapping[str, float] | None = None, start_time: float = 0.0,
                 logging_on: bool = False) -> None:
        from fmpy import extract, read_model_description
        from fmpy.fmi1 import FMICallException
        from fmpy.fmi2 import FMU2Model
        from fmpy.fmi3 import FMU3Model

        self._exc = FMICallException
        self.path = Path(fmu_path)
        self.name = instance_name
        self.time = float(start_time)
        md = read_model_description(str(self.path), validate=False)
        if md.fmiVersion not in ("2.0", "3.0") or md.modelExchange is None:
            raise SimulationError(f"{self.path}: not an FMI 2.0 or 3.0 Model Exchange FMU "
                                  f"(fmiVersion {md.fmiVersion!r})")
        self.fmi_version = 2 if md.fmiVersion == "2.0" else 3
        #: name -> (value reference, FMI type) of every real variable
        self.vr = {v.name: (v.valueReference, v.type) for v in md.modelVariables
                   if v.type in ("Real", "Float64", "Float32")}
        self.nx = int(md.numberOfContinuousStates)
        self.nz = int(md.numberOfEventIndicators)
        self._next_event = math.inf
        self._fmu: Any = None
        self._dir: str | None = extract(str(self.path))
        try:
            cls = FMU2Model if self.fmi_version == 2 else FMU3Model
            with FMPY_LOAD:  # fmpy changes the working directory while it loads the binary
                fmu = cls(guid=md.guid, unzipDirectory=self._dir,
                          modelIdentifier=md.modelExchange.modelIdentifier,
                          instanceName=instance_name)
            v = self.fmi_version
            if v == 2:
                self._call("fmi2Instantiate", fmu.instantiate, False, None, logging_on)
            else:
                self._call("fmi3InstantiateModelExchange", fmu.instantiate, False, logging_on)
            self._fmu = fmu
            self._new_discrete_states = (fmu.newDiscreteStates if v == 2
                                         else fmu.updateDiscreteStates)
            self._get_derivatives = (fmu.getDerivatives if v == 2
                                     else fmu.getContinuousStateDerivatives)
            self._getters = {"Real": fmu.getReal} if v == 2 else {
                "Float64": fmu.getFloat64, "Float32": fmu.getFloat32}
            self._setters = {"Real": fmu.setReal} if v == 2 else {
                "Float64": fmu.setFloat64, "Float32": fmu.setFloat32}
            if v == 2:
                self._call("fmi2SetupExperiment", fmu.setupExperiment, None, self.time)
            if start_values:
                self.set(start_values)
            self._call(f"fmi{v}EnterInitializationMode", fmu.enterInitializationMode,
                       *((None, self.time) if v == 3 else ()))
            self._call(f"fmi{v}ExitInitializationMode", fmu.exitInitializationMode)
            self._event_iteration()
            self._x = np.zeros(self.nx)
            self._dx = np.zeros(self.nx)
            self._z = np.zeros(self.nz)
            self._read_states()
        except BaseException:
            self.close()
            raise

    # -- helpers -------------------------------------------------------------------------------
    def _call(self, what: str, fn: Any, *args: Any) -> Any:
        try:
            return fn(*args)
        except self._exc as e:
            raise SimulationError(f"{self.name}: {what} returned status {e.status}") from None
        except Exception as e:  # fmpy raises a bare Exception when instantiate returns NULL
            raise SimulationError(f"{self.name}: {what} failed: {e}") from None

    def _ptr(self, a: np.ndarray) -> Any:
        return a.ctypes.data_as(POINTER(c_double))

    def _event_iteration(self) -> None:
        """Event mode until the discrete states settle, then continuous-time mode; the next
        time event is remembered (inf when none)."""
        fmu = self._fmu
        for _ in range(_MAX_EVENT_ITERATIONS):
            needed, terminate, _, _, defined, t_next = self._call(
                "NewDiscreteStates / UpdateDiscreteStates", self._new_discrete_states)
            if terminate:
                raise SimulationError(f"{self.name}: the FMU requested termination at "
                                      f"t = {self.time!r}")
            if not needed:
                self._next_event = float(t_next) if defined else math.inf
                self._call("EnterContinuousTimeMode", fmu.enterContinuousTimeMode)
                return
        raise SimulationError(f"{self.name}: no stable discrete state after "
                              f"{_MAX_EVENT_ITERATIONS} event iterations at t = {self.time!r}")

    def _read_states(self) -> None:
        if self.nx:
            self._call("GetContinuousStates", self._fmu.getContinuousStates,
                       self._ptr(self._x), self.nx)

    def _indicators(self) -> np.ndarray:
        if self.nz:
            self._call("GetEventIndicators", self._fmu.getEventIndicators,
                       self._ptr(self._z), self.nz)
        return self._z.copy()

    def _put(self, t: float, x: np.ndarray) -> None:
        self._call("SetTime", self._fmu.setTime, t)
        if self.nx:
            xc = np.ascontiguousarray(x, dtype=float)
            self._call("SetContinuousStates", self._fmu.setContinuousStates,
                       self._ptr(xc), self.nx)

    def _rhs(self, t: float, x: np.ndarray) -> np.ndarray:
        self._put(t, x)
        self._call("GetDerivatives", self._get_derivatives, self._ptr(self._dx), self.nx)
        return self._dx.copy()

    def _integrate(self, t0: float, t1: float) -> None:
        from scipy.integrate import solve_ivp

        if self.nx and t1 > t0:
            sol = solve_ivp(self._rhs, (t0, t1), self._x.copy(), method=METHOD, rtol=RTOL,
                            atol=ATOL)
            if not sol.success or not np.all(np.isfinite(sol.y[:, -1])):
                raise SimulationError(f"{self.name}: {METHOD} failed on [{t0!r}, {t1!r}]: "
                                      f"{sol.message}")
            self._x = sol.y[:, -1].copy()
        self._put(t1, self._x)

    # -- Component protocol --------------------------------------------------------------------
    def _groups(self, names: Sequence[str]) -> dict[str, tuple[list[int], list[int]]]:
        """FMI type -> (positions in names, value references)."""
        out: dict[str, tuple[list[int], list[int]]] = {}
        for i, n in enumerate(names):
            if n not in self.vr:
                raise SimulationError(f"{self.name}: unknown variable {n!r}; known: "
                                      f"{sorted(self.vr)}")
            vr, typ = self.vr[n]
            pos, vrs = out.setdefault(typ, ([], []))
            pos.append(i)
            vrs.append(vr)
        return out

    def set(self, values: Mapping[str, float]) -> None:
        """Set inputs (or parameters and start values before initialisation)."""
        vals = [float(v) for v in values.values()]
        for typ, (pos, vrs) in self._groups(list(values)).items():
            self._call(f"Set{typ}", self._setters[typ], vrs, [vals[i] for i in pos])

    def get(self, names: Sequence[str]) -> list[float]:
        """Values at the current time and states, consistent with the inputs set."""
        out = [0.0] * len(names)
        for typ, (pos, vrs) in self._groups(names).items():
            for i, x in zip(pos, self._call(f"Get{typ}", self._getters[typ], vrs)):
                out[i] = float(x)
        return out

    def do_step(self, t: float, h: float) -> None:
        """Integrate from t to t + h with the inputs held, stopping at time events; step and
        state events are handled at the end of each interval (see the module docstring)."""
        if not (h > 0 and math.isfinite(h)) or abs(t - self.time) > 1e-9 * max(1.0, abs(t)):
            raise SimulationError(f"{self.name}: do_step({t!r}, {h!r}) at FMU time {self.time!r}")
        t_end, tc = t + h, t
        for _ in range(_MAX_EVENT_ITERATIONS):
            t1 = min(t_end, self._next_event)
            z0 = self._indicators()
            self._integrate(tc, t1)
            tc = t1
            step_event, terminate = self._call("CompletedIntegratorStep",
                                               self._fmu.completedIntegratorStep)
            if terminate:
                raise SimulationError(f"{self.name}: the FMU requested termination at t = {tc!r}")
            state_event = bool(np.any(np.signbit(z0) != np.signbit(self._indicators())))
            if step_event or state_event or tc >= self._next_event:
                self.time = tc
                self._call("EnterEventMode", self._fmu.enterEventMode)
                self._event_iteration()
                self._read_states()
            if tc >= t_end:
                self.time = t_end
                return
        raise SimulationError(f"{self.name}: more than {_MAX_EVENT_ITERATIONS} events in "
                              f"[{t!r}, {t_end!r}]")

    def close(self) -> None:
        """Terminate, free the instance and remove the extracted files (idempotent)."""
        fmu, self._fmu = self._fmu, None
        if fmu is not None:
            for fn in (fmu.terminate, fmu.freeInstance):
                try:
                    fn()
                except Exception:  # an instance that never got initialised cannot terminate
                    pass
        if self._dir is not None:
            shutil.rmtree(self._dir, ignore_errors=True)
            self._dir = None

    def __del__(self) -> None:  # pragma: no cover - best effort
        try:
            self.close()
        except Exception:
            pass


__all__ = ["ATOL", "METHOD", "MeComponent", "RTOL"]
