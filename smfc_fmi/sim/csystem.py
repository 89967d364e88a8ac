"""A :class:`~smfc_fmi.describe.system.System` on the compiled co-simulation master
(:mod:`.cmaster`): the exchange of :func:`.system_master.simulate_system` written as a
:class:`~.cmaster.Program`, bit for bit the same trajectory.

Controllers run as their FMUs and plants as their co-simulation FMUs. Sources and the
``add(t)`` of channels are evaluated in Python once per macro step time t_k = k T (T the
system's step: the clock of the Python master's sources and channels), a channel's fault as
two more columns (mode 0 none, 1 stuck at its value, 2 hold the last output, and the value);
a channel is a C operation on its input, output and last-output slots. Gauss–Seidel in
``System.order`` (feedthrough inputs set before each read, the others after the record),
or Jacobi (read all, record, set all, step all, on the nanosecond clock, after
``len(components) - 1`` initial rounds of read all, set all). A non-finite output stops the
run at its row (``Trajectory.stopped`` names the signals and the time, as the Python master
does); a failing FMI call raises :class:`~smfc_fmi.errors.SimulationError` naming the
component, the call and the time.
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..build.fmu import controller_fmu
from ..describe.controller import Controller
from ..describe.plant import Plant
from ..describe.system import Channel, Source, System, ports
from ..errors import SimulationError
from .cmaster import CompiledSystem, Component, Op, Program, steps_of
from .loop import Trajectory
from .plant import copy_plant_fmu, plant_fmu_file


def compilable(system: System) -> str | None:
    """Why ``system`` cannot run on the compiled master (None when it can)."""
    for name, c in system.parts.items():
        if isinstance(c, Plant) and c.interface.kind != "cs":
            return f"component {name} is a Model Exchange plant"
        if isinstance(c, Plant):
            f32 = sorted(v.name for v in c.interface.variables.values() if v.type == "Float32")
            if f32:
                return f"plant {name} has Float32 variables {f32}"
    return None


def _fmu_components(system: System, fmu_dir: Path | None) -> tuple[Component, ...]:
    """The FMU files and start values of the controllers and plants (as
    :func:`.system_master.open_components` opens them)."""
    out = []
    for name, c in system.parts.items():
        if isinstance(c, Controller):
            plan = c.lower()
            path = controller_fmu(plan)
            if fmu_dir is not None:
                path = Path(shutil.copyfile(path, fmu_dir / f"{plan.name}.fmu"))
            out.append(Component(name, path, system.controller_parameters(name)))
        elif isinstance(c, Plant):
            path = copy_plant_fmu(c, fmu_dir) if fmu_dir is not None else plant_fmu_file(c)
            out.append(Component(name, path, dict(c.start_values)))
    return tuple(out)


def _channel_sources(name: str, ch: Channel) -> dict[str, Callable[[float], float]]:
    """The add, mode and value columns of channel ``name`` as functions of t."""
    add, f = ch.add, ch.fault

    def mode(t: float) -> float:
        if f is None or not f.active(t):
            return 0.0
        return 2.0 if f.value is None else 1.0

    return {f"{name}#add": (lambda t: float(add(t))) if add is not None else (lambda t: 0.0),
            f"{name}#mode": mode,
            f"{name}#value": lambda t: float(f.value) if f is not None and f.value is not None
            else 0.0}


def system_program(system: System, fmu_dir: Path | None = None) -> Program:
    """The :class:`~.cmaster.Program` of ``system`` with its master's exchange."""
    parts = system.parts
    comps = _fmu_components(system, fmu_dir)
    outs = {k: list(ports(c)[1]) for k, c in parts.items()}
    through = {k: ports(c)[2] for k, c in parts.items()}
    feeds = system.sources_of
    sources: dict[str, Callable[[float], float]] = {}
    for k, c in parts.items():
        if isinstance(c, Source):
            sources.update({f"{k}.{p}": c.outputs[p] for p in outs[k]})
        elif isinstance(c, Channel):
            sources.update(_channel_sources(k, c))

    def read(k: str) -> Op:
        c = parts[k]
        sig = tuple(f"{k}.{p}" for p in outs[k])
        if isinstance(c, Source):
            return Op("source", None, sig, sig)
        if isinstance(c, Channel):
            return Op("channel", None, (f"{k}#add", f"{k}#mode", f"{k}#value"),
                      (f"{k}.in", f"{k}.out", f"{k}#last"))
        return Op("get", k, tuple(outs[k]), sig)

    def feed(k: str, only: set[str] | None) -> list[Op]:
        pairs = [(p, s) for p, s in feeds(k).items() if only is None or p in only]
        if not pairs:
            return []
        if isinstance(parts[k], Channel):
            return [Op("copy", None, tuple(s for _, s in pairs), (f"{k}.in",))]
        return [Op("set", k, tuple(p for p, _ in pairs), tuple(s for _, s in pairs))]

    steps = [Op("step", c.name) for c in comps]
    init: list[Op] = []
    ops: list[Op] = []
    if system.master == "jacobi":
        for _ in range(len(parts) - 1):
            init += [read(k) for k in parts]
            init += [op for k in parts for op in feed(k, None)]
        ops = [*(read(k) for k in parts), Op("record"),
               *(op for k in parts for op in feed(k, None)), *steps]
    else:
        for k in system.order:
            ops += [*feed(k, through[k]), read(k)]
        ops.append(Op("record"))
        ops += [op for k in parts for op in feed(k, set(feeds(k)) - through[k])]
        ops += steps
    record = tuple(f"{k}.{p}" for k in parts for p in outs[k])
    return Program(name=system.name, components=comps, ops=tuple(ops), record=record,
                   check=record, sources=sources, init=tuple(init),
                   nanosecond=system.master == "jacobi")


class CompiledSystemMaster(CompiledSystem):
    """``system`` loaded on the compiled master; :meth:`trajectory` runs it once."""

    def __init__(self, system: System, fmu_dir: Path | None = None,
                 sanitize: bool = False) -> None:
        why = compilable(system)
        if why is not None:
            raise SimulationError(f"system[{system.name}]: the compiled master runs FMU "
                                  f"controllers and co-simulation plants: {why} "
                                  "(use engine='python')")
        self.system = system
        h = float(system.step or 0.0)
        super().__init__(system_program(system, fmu_dir), h,
                         steps_of(system.name, system.stop_time, h), sanitize)

    def _outcome(self, res: Any, rows: np.ndarray) -> Trajectory | SimulationError:
        if res.status != self._mod.lib.SMFC_CM_NONFINITE:
            return super()._outcome(res, rows)
        n = int(res.step) + 1
        names = self.program.record
        bad = [s for s, v in zip(names, rows[n - 1]) if not math.isfinite(v)]
        stopped = f"non-finite {', '.join(bad)} at t = {float(self.time[n - 1])!r}"
        cols = {"time": self.time[:n].copy(), **{s: rows[:n, i].copy()
                                                for i, s in enumerate(names)}}
        return Trajectory(cols, stopped, int(res.warnings))

    def trajectory(self, start: Mapping[str, Mapping[str, float]] | None = None) -> Trajectory:
        """One run (``start``: extra start values per component); an FMI failure raises."""
        out = self.run([dict(start or {})])[0]
        if isinstance(out, SimulationError):
            raise out
        return out


def run_system_compiled(system: System, fmu_dir: Path | None = None,
                        sanitize: bool = False) -> Trajectory:
    """``system`` on the compiled master (the trajectory of
    ``run_system(system, "fmu", engine="python")``, bit for bit)."""
    with CompiledSystemMaster(system, fmu_dir, sanitize) as m:
        return m.trajectory()


__all__ = ["CompiledSystemMaster", "compilable", "run_system_compiled", "system_program"]
