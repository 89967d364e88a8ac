"""The master of a :class:`~smfc_fmi.describe.system.System`: its components as loop
components (controllers as FMUs or SIL, plants as FMUs, sources and channels in Python)
stepped at one macro step, the exchange Gauss–Seidel (in the system's feedthrough order) or
Jacobi.

Gauss–Seidel at t_k: in ``system.order`` each component gets its inputs from the outputs
already read at t_k, then its outputs are read; inputs that no output depends on are set
after all reads; then every component steps over [t_k, t_k + h]. For the single run this is
exactly :func:`.loop.closed_loop`.

Jacobi at t_k: every component's outputs are read (with the inputs set at t_(k-1)), then
every input is set from them and every component steps: what a master does that steps the
FMUs in parallel and exchanges afterwards. Its clock counts integer nanoseconds as libcosim's
does (t_k = k h_ns / 1e9, the step t_(k+1) - t_k), so libcosim gives the same values. Before
the first step, as many rounds of (read all, set all) as there are components propagate the
start values through every chain of feedthrough links (libcosim's initialisation does the
same); the last round is the first macro step's exchange.
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

import numpy as np

from ..build.cffi_build import build_controller
from ..build.fmu import controller_fmu
from ..describe.controller import Controller
from ..describe.plant import Plant
from ..describe.system import Channel, Source, System, ports
from ..errors import SimulationError
from ..reference import ReferenceController
from .component import Component
from .csystem import compilable, run_system_compiled
from .evaluate import check_engine
from .fmu_component import FmuComponent
from .loop import Trajectory, warning_count
from .plant import copy_plant_fmu, plant_component
from .sil import SteppedController


class _Clock:
    """Time t_k = k T of a Python component, T the system's macro step (what the tables of
    its source FMU hold), whatever the master's clock passes."""

    t = 0.0
    _k = 0
    step = 0.0

    def do_step(self, t: float, h: float) -> None:
        self._k += 1
        self.t = self._k * self.step

    def close(self) -> None:
        pass


class SourceComponent(_Clock):
    """A :class:`~smfc_fmi.describe.system.Source` as a loop component (outputs at its time)."""

    def __init__(self, source: Source, step: float) -> None:
        self.source, self.step = source, step

    def set(self, values: Mapping[str, float]) -> None:
        if values:
            raise SimulationError(f"a source has no inputs: {sorted(values)}")

    def get(self, names: Sequence[str]) -> list[float]:
        return [float(self.source.outputs[n](self.t)) for n in names]


class ChannelComponent(_Clock):
    """A :class:`~smfc_fmi.describe.system.Channel`: out = 1.0 * in + add(t) until the fault,
    then the fault's value (or the last output before it). The product by 1.0 is exact; it is
    the form the channel's source FMU computes (gain and offset tables)."""

    def __init__(self, channel: Channel, step: float) -> None:
        self.channel, self.step, self.x, self.last = channel, step, 0.0, 0.0

    def set(self, values: Mapping[str, float]) -> None:
        self.x = float(values.get("in", self.x))

    def get(self, names: Sequence[str]) -> list[float]:
        ch, f = self.channel, self.channel.fault
        if f is not None and f.active(self.t):
            y = self.last if f.value is None else float(f.value)
        else:
            y = 1.0 * self.x + (float(ch.add(self.t)) if ch.add is not None else 0.0)
            self.last = y
        return [y for _ in names]


def open_components(system: System, controllers: str = "fmu", fmu_dir: Path | None = None,
                    plant_paths: Mapping[str, Path] | None = None) -> dict[str, Component]:
    """Loop components of every component of ``system``: controllers as their FMUs
    (``controllers="fmu"``, copied to ``fmu_dir`` when given) or SIL float64 builds
    (``"sil"``), plants as their FMUs (``plant_paths`` overriding), with the system's
    parameter overrides set before initialisation."""
    out: dict[str, Component] = {}
    try:
        for name, c in system.parts.items():
            if isinstance(c, Controller):
                out[name] = _controller(system, name, c, controllers, fmu_dir)
            elif isinstance(c, Plant):
                path = (plant_paths or {}).get(name)
                if path is None and fmu_dir is not None:
                    path = copy_plant_fmu(c, fmu_dir)
                out[name] = plant_component(c, path, instance=name)
            elif isinstance(c, Source):
                out[name] = SourceComponent(c, float(system.step or 0.0))
            else:
                out[name] = ChannelComponent(c, float(system.step or 0.0))
    except BaseException:
        for comp in out.values():
            comp.close()
        raise
    return out


def _controller(system: System, name: str, c: Controller, how: str, fmu_dir: Path | None
                ) -> Component:
    plan = c.lower()
    params = system.controller_parameters(name)
    if how == "sil":
        if system.master == "jacobi":
            raise SimulationError(f"system[{system.name}]: the Jacobi master reads a "
                                  "controller's outputs before its new inputs are set, which "
                                  "only FMU controllers can do: use controllers='fmu'")
        impl, ref = build_controller(plan, "float64"), ReferenceController(plan)
        for k, v in params.items():
            impl.set_parameter(k, v)
            ref.set_parameter(k, v)
        return SteppedController(plan, impl, ref)
    path = controller_fmu(plan)
    if fmu_dir is not None:
        dest = fmu_dir / f"{plan.name}.fmu"
        shutil.copyfile(path, dest)
        path = dest
    return FmuComponent(path, name, start_values=params)


def _columns(system: System) -> list[tuple[str, list[str]]]:
    """(component, its output ports) in declaration order."""
    return [(k, list(ports(c)[1])) for k, c in system.parts.items()]


def simulate_system(system: System, comps: Mapping[str, Component],
                    progress: Callable[[float], None] | None = None) -> Trajectory:
    """Run ``system`` to its stop time on ``comps`` with its master; columns ``time``, every
    output as ``component.port`` and, for SIL controllers, ``component.flags`` (the step's
    flags). A non-finite output stops the run at that row (the trajectory ends there, with
    ``stopped`` set on it): the flags of a controller fed a NaN show there."""
    h = float(system.step or 0.0)
    n = int(round(system.stop_time / h))
    cols = _columns(system)
    flagged = [k for k, c in comps.items() if isinstance(c, SteppedController)]
    feeds = {k: [(port, src.split(".")[0], src.split(".")[1])
                 for port, src in system.sources_of(k).items()] for k in comps}
    through = {k: ports(system.parts[k])[2] for k in comps}
    rows: list[list[float]] = []
    stopped: str | None = None
    every = max(1, n // 20)
    values: dict[str, dict[str, float]] = {}

    def read(k: str) -> None:
        names = dict(cols)[k]
        values[k] = dict(zip(names, comps[k].get(names)))

    def feed(k: str, only: set[str] | None) -> None:
        vals = {p: values[sc][sp] for p, sc, sp in feeds[k] if only is None or p in only}
        if vals:
            comps[k].set(vals)

    jacobi = system.master == "jacobi"
    if jacobi:
        for c in comps.values():
            if isinstance(c, FmuComponent):
                c.on_grid = False  # the steps of the nanosecond clock, as given
        for _ in range(len(comps) - 1):
            for k in comps:
                read(k)
            for k in comps:
                feed(k, None)
    times = _grid(h, n, jacobi)
    for k_step in range(n + 1):
        t = times[k_step]
        if jacobi:
            for k in comps:
                read(k)
        else:
            for k in system.order:
                feed(k, through[k])
                read(k)
        row = [t, *(values[k][p] for k, names in cols for p in names)]
        row += [float(_flags(comps[k])) for k in flagged]
        rows.append(row)
        bad = [f"{k}.{p}" for k, names in cols for p in names if not math.isfinite(values[k][p])]
        if bad:
            stopped = f"non-finite {', '.join(bad)} at t = {t!r}"
            break
        if k_step == n:
            break
        for k in comps:
            feed(k, None if jacobi else {p for p, _, _ in feeds[k]} - through[k])
        for c in comps.values():
            c.do_step(t, times[k_step + 1] - t if jacobi else h)
        if progress is not None and k_step % every == 0:
            progress(k_step / n)
    if progress is not None:
        progress(1.0)
    names = ["time", *(f"{k}.{p}" for k, ps in cols for p in ps), *(f"{k}.flags" for k in flagged)]
    table = np.array(rows, dtype=float).reshape(len(rows), len(names))
    return Trajectory({nm: table[:, i].copy() for i, nm in enumerate(names)}, stopped,
                      warning_count(comps.values()))


def _grid(h: float, n: int, jacobi: bool) -> list[float]:
    """t_k = k h (Gauss–Seidel, h passed as is); for Jacobi the integer nanosecond clock of
    libcosim: t_k = (k h_ns) / 1e9, each step h_k = t_(k+1) - t_k."""
    if not jacobi:
        return [k * h for k in range(n + 1)]
    h_ns = round(h * 1e9)
    return [(k * h_ns) / 1e9 for k in range(n + 1)]


def _flags(c: Component) -> int:
    return c.last_flags if isinstance(c, SteppedController) else 0


def run_system(system: System, controllers: str = "fmu", fmu_dir: Path | None = None,
               progress: Callable[[float], None] | None = None, engine: str = "c") -> Trajectory:
    """Open the components of ``system``, simulate it and close them. With FMU controllers,
    co-simulation plants and ``engine="c"`` the compiled master runs it
    (:mod:`.csystem`, the same trajectory bit for bit); ``engine="python"`` (or a system
    the compiled master cannot run) runs :func:`simulate_system`."""
    check_engine(engine)
    if engine == "c" and controllers == "fmu" and compilable(system) is None:
        traj = run_system_compiled(system, fmu_dir)
        if progress is not None:
            progress(1.0)
        return traj
    comps = open_components(system, controllers, fmu_dir)
    try:
        return simulate_system(system, comps, progress)
    finally:
        for c in comps.values():
            c.close()


__all__ = ["ChannelComponent", "SourceComponent", "open_components", "run_system",
           "simulate_system"]
