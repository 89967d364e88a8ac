"""Systems: several controllers, plants and sources in one run, connected by name.

A :class:`System` names its components (``{"ctrl1": Controller, "pend1": Plant, "ref":
Source, "sensor1": Channel}``) and connects ports ``"component.port"``
(``("ctrl1.u", "pend1.u")``). Every controller input is connected; every input takes one
source. The exchange order at a sample is derived from the declared direct feedthrough (a
controller's outputs depend on all its inputs, a plant's on the inputs its plant.json or
modelDescription lists, a channel's output on its input, a source's on nothing): a component
is read after every component feeding it through a feedthrough input (Gauss–Seidel). A
cycle of feedthrough connections is an algebraic loop, refused at description time naming
the cycle. ``master="jacobi"`` instead reads every input from the previous macro step's
outputs (masters that step every FMU in parallel, e.g. libcosim).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..errors import DescriptionError
from .checks import finite, identifier, nonnegative, positive
from .controller import Controller
from .plant import Plant, read_plant_json

Signal = Callable[[float], float]
#: the masters: feedthrough-ordered exchange, or every input from the previous step
MASTERS = ("gauss-seidel", "jacobi")


def master_name(where: str, value: object) -> str:
    """A master name of :data:`MASTERS`."""
    if value not in MASTERS:
        raise DescriptionError(where, value, f"must be one of {MASTERS}")
    return str(value)


class Noise:
    """Seeded Gaussian noise held over ``period`` seconds: at t the value
    ``mean + sigma * z[k]``, k = floor(t / period) (to 1e-9 of a period), z the standard
    normal sequence of ``numpy.random.default_rng(seed)``; the same seed gives the same
    values whatever the order of the calls."""

    def __init__(self, sigma: float, seed: int, period: float, mean: float = 0.0) -> None:
        self.sigma = nonnegative("noise.sigma", sigma)
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise DescriptionError("noise.seed", seed, "expected an integer >= 0")
        self.seed = seed
        self.period = positive("noise.period", period)
        self.mean = finite("noise.mean", mean)
        self._rng = np.random.default_rng(seed)
        self._z = np.zeros(0)

    def __call__(self, t: float) -> float:
        k = max(0, int(math.floor(t / self.period + 1e-9)))
        if k >= self._z.size:
            self._z = np.concatenate([self._z, self._rng.standard_normal(max(k + 1, 2 * self._z.size)
                                                                         - self._z.size)])
        return self.mean + self.sigma * float(self._z[k])

    def __repr__(self) -> str:
        return f"Noise(sigma={self.sigma!r}, seed={self.seed!r}, period={self.period!r})"


class Table:
    """A tabulated signal held from each time to the next (zero-order hold; before the first
    time, the first value)."""

    def __init__(self, where: str, times: Sequence[float], values: Sequence[float]) -> None:
        self.times = [finite(f"{where}.time[{i}]", t) for i, t in enumerate(times)]
        self.values = [finite(f"{where}[{i}]", v) for i, v in enumerate(values)]
        if not self.times or any(b <= a for a, b in zip(self.times, self.times[1:])):
            raise DescriptionError(f"{where}.time", self.times[:5],
                                   "must be a non-empty, strictly increasing column")

    def __call__(self, t: float) -> float:
        i = int(np.searchsorted(self.times, t + 1e-9 * max(1.0, abs(t)), side="right")) - 1
        return self.values[max(i, 0)]


@dataclass(frozen=True, eq=False)
class Source:
    """Signals of time: ``outputs`` maps port names to functions of t (references,
    disturbances, :class:`Noise`); :meth:`csv` reads them from a CSV file."""

    outputs: Mapping[str, Signal]
    description: str = ""

    def __post_init__(self) -> None:
        if not self.outputs:
            raise DescriptionError("source.outputs", {}, "declares no output")
        for k, fn in self.outputs.items():
            identifier("source.outputs", k)
            if not callable(fn) or not math.isfinite(float(fn(0.0))):
                raise DescriptionError(f"source.outputs[{k}]", fn,
                                       "must be a function of time with finite values")
        object.__setattr__(self, "outputs", dict(self.outputs))

    @classmethod
    def csv(cls, path: str | Path, columns: Sequence[str] | None = None, time: str = "time",
            description: str = "") -> Source:
        """The columns of a CSV file with a header row (default: all but ``time``), each held
        from its row's time to the next."""
        p = Path(path)
        if not p.is_file():
            raise DescriptionError("source.csv", str(p), "no such file")
        with open(p, newline="") as fh:
            rows = list(csv.reader(fh))
        header = rows[0] if rows else []
        if time not in header:
            raise DescriptionError(f"source.csv[{p.name}].time", time, f"no such column; header: {header}")
        names = [c for c in header if c != time] if columns is None else list(columns)
        for c in names:
            if c not in header:
                raise DescriptionError(f"source.csv[{p.name}].columns", c,
                                       f"no such column; header: {header}")

        def column(c: str) -> list[float]:
            i = header.index(c)
            try:
                return [float(r[i]) for r in rows[1:]]
            except (ValueError, IndexError):
                raise DescriptionError(f"source.csv[{p.name}][{c}]", p.name,
                                       "has a missing or non-numeric value") from None

        ts = column(time)
        return cls({c: Table(f"source.csv[{p.name}][{c}]", ts, column(c)) for c in names},
                   description or f"columns of {p.name}")


@dataclass(frozen=True)
class Fault:
    """From time ``at`` on (for ``duration`` seconds when given, then the channel works
    again), a channel's output is ``value`` (a stuck sensor or actuator; ``math.nan`` for a
    dead one), or with ``value=None`` stays at its last value before ``at``."""

    at: float
    value: float | None = None
    duration: float | None = None

    def __post_init__(self) -> None:
        nonnegative("fault.at", self.at)
        if self.duration is not None:
            positive("fault.duration", self.duration)
        if self.value is not None and not (isinstance(self.value, (int, float))
                                           and not isinstance(self.value, bool)
                                           and not math.isinf(self.value)):
            raise DescriptionError("fault.value", self.value, "expected a finite number, NaN or None")

    def active(self, t: float) -> bool:
        def reached(x: float) -> bool:
            return t >= x - 1e-9 * max(1.0, abs(x))

        return reached(self.at) and (self.duration is None or not reached(self.at + self.duration))


@dataclass(frozen=True, eq=False)
class Channel:
    """A measurement or actuation channel: ``out = in + add(t)`` (a disturbance, an offset,
    :class:`Noise`), then the ``fault`` from its time on. Ports ``in`` and ``out``; ``out``
    depends on ``in`` (direct feedthrough)."""

    add: Signal | None = None
    fault: Fault | None = None
    description: str = ""

    outputs = ("out",)
    inputs = ("in",)

    def __post_init__(self) -> None:
        if self.add is not None and (not callable(self.add)
                                     or not math.isfinite(float(self.add(0.0)))):
            raise DescriptionError("channel.add", self.add, "must be a function of time with finite values")
        if self.fault is not None and not isinstance(self.fault, Fault):
            raise DescriptionError("channel.fault", self.fault, "expected a Fault")


Component = Controller | Plant | Source | Channel


def plant_feedthrough(plant: Plant) -> set[str]:
    """The plant inputs some output depends on, from plant.json ``dependencies`` or the
    modelDescription's ``<Outputs>`` (an output without a list depends on every input)."""
    inputs = {k for k, v in plant.interface.variables.items() if v.causality == "input"}
    if plant.fmu_path is None:
        desc = read_plant_json(Path(str(plant.folder)), plant.name)
        deps: set[str] = set()
        for v in desc.get("variables", []):
            if v.get("causality") == "output":
                d = v.get("dependencies")
                deps |= inputs if d is None else {str(x) for x in d}
        return deps & inputs
    from fmpy import read_model_description

    md = read_model_description(plant.fmu_path, validate=False)
    out: set[str] = set()
    for u in md.outputs:
        out |= inputs if u.dependencies is None else {d.name for d in u.dependencies}
    return out & inputs


def ports(comp: Component) -> tuple[dict[str, str], dict[str, str], set[str]]:
    """(inputs name -> unit, outputs name -> unit, feedthrough inputs) of a component."""
    if isinstance(comp, Controller):
        ins = {q.name: q.unit for q in comp.inputs}
        return ins, {o[0]: o[2] for o in comp.outputs}, set(ins)
    if isinstance(comp, Plant):
        vs = comp.interface.variables.values()
        return ({v.name: v.unit for v in vs if v.causality == "input"},
                {v.name: v.unit for v in vs if v.causality == "output"}, plant_feedthrough(comp))
    if isinstance(comp, Source):
        return {}, {k: "" for k in comp.outputs}, set()
    return {"in": ""}, {"out": ""}, {"in"}


def _port(where: str, text: object, names: Mapping[str, Component]) -> tuple[str, str]:
    if not isinstance(text, str) or text.count(".") != 1:
        raise DescriptionError(where, text, "expected 'component.port'")
    comp, port = text.split(".")
    if comp not in names:
        raise DescriptionError(where, text, f"no component {comp!r}; known: {sorted(names)}")
    return comp, port


def _labelled(where: str, value: Mapping[str, object] | Sequence[str]) -> dict[str, object]:
    items: dict[str, object] = (dict(value) if isinstance(value, Mapping)
                                else {str(p).replace(".", "_"): p for p in value})
    for k in items:
        identifier(where, k)
    return items


@dataclass(frozen=True, eq=False)
class System:
    """One run of several components.

    ``connections``: ("src.port", "dst.port") pairs (or a mapping src -> dst).
    ``track``: label -> ("plant.output", "source.output") (iae_<label>, final_abs_error_<label>);
    ``surfaces``: label -> "controller.output" with ``boundary`` (a number or label -> number)
    (reaching_time_<label>); ``control``: label -> "controller.output" (chattering_<label>,
    max_abs_u_<label>); lists of ports are labelled by the port with "." as "_".
    ``parameters``: "component.parameter" -> value, overriding a controller's parameter or a
    plant's. ``step``: the macro step (default: the controllers' common sample time).
    """

    name: str
    components: Mapping[str, Component]
    connections: Sequence[tuple[str, str]] | Mapping[str, str]
    stop_time: float
    track: Mapping[str, tuple[str, str]] = field(default_factory=dict)
    surfaces: Mapping[str, str] | Sequence[str] = field(default_factory=dict)
    boundary: float | Mapping[str, float] = 0.0
    control: Mapping[str, str] | Sequence[str] = field(default_factory=dict)
    parameters: Mapping[str, float] = field(default_factory=dict)
    step: float | None = None
    master: str = "gauss-seidel"
    description: str = ""
    #: the exchange order (component names), derived from the feedthrough
    order: tuple[str, ...] = field(init=False, repr=False)
    #: the connections as ("src.port", "dst.port") pairs
    links: tuple[tuple[str, str], ...] = field(init=False, repr=False)
    #: the components as run: ``components`` with ``parameters`` applied to the plants
    #: (``components`` stays as given, so ``replace(system, parameters=...)`` starts afresh)
    parts: Mapping[str, Component] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        identifier("system.name", self.name)
        w = f"system[{self.name}]"
        positive(f"{w}.stop_time", self.stop_time)
        master_name(f"{w}.master", self.master)
        comps = dict(self.components)
        if not comps:
            raise DescriptionError(f"{w}.components", {}, "declares no component")
        for k, c in comps.items():
            identifier(f"{w}.components", k)
            if not isinstance(c, (Controller, Plant, Source, Channel)):
                raise DescriptionError(f"{w}.components[{k}]", type(c).__name__,
                                       "expected a Controller, Plant, Source or Channel")
        object.__setattr__(self, "components", dict(comps))
        comps = self._overridden(comps)
        object.__setattr__(self, "parts", comps)
        pairs = list(self.connections.items()) if isinstance(self.connections, Mapping) \
            else [tuple(p) for p in self.connections]
        object.__setattr__(self, "connections", pairs)
        self._check_connections(comps, pairs)
        object.__setattr__(self, "links", tuple((str(a), str(b)) for a, b in pairs))
        self._check_outputs(comps)
        object.__setattr__(self, "step", self._macro_step(comps))
        object.__setattr__(self, "order", self._order(comps, pairs))

    # -- checks -----------------------------------------------------------------------------
    def _overridden(self, comps: dict[str, Component]) -> dict[str, Component]:
        """The components with ``parameters`` applied (plants re-validated; controllers
        checked here, the values are set before initialisation)."""
        w = f"system[{self.name}].parameters"
        plants: dict[str, dict[str, float]] = {}
        for key, value in self.parameters.items():
            comp, par = _port(w, key, comps)
            c = comps[comp]
            finite(f"{w}[{key}]", value)
            if isinstance(c, Controller):
                known = [q.name for q in c.parameters]
                if par not in known:
                    raise DescriptionError(w, key, f"is not a parameter of controller {comp}; "
                                           f"known: {known}")
            elif isinstance(c, Plant):
                plants.setdefault(comp, {})[par] = float(value)
            else:
                raise DescriptionError(w, key, f"component {comp} is a {type(c).__name__}: "
                                       "only controllers and plants have parameters")
        for comp, over in plants.items():
            p = comps[comp]
            assert isinstance(p, Plant)
            comps[comp] = replace(p, parameters={**p.parameters, **over})
        return comps

    def controller_parameters(self, comp: str) -> dict[str, float]:
        """The overridden parameters of controller ``comp``."""
        out = {}
        for key, value in self.parameters.items():
            c, par = key.split(".")
            if c == comp:
                out[par] = float(value)
        return out

    def _check_connections(self, comps: Mapping[str, Component],
                           pairs: Sequence[tuple[str, ...]]) -> None:
        w = f"system[{self.name}].connections"
        fed: dict[str, str] = {}
        for pair in pairs:
            if len(pair) != 2:
                raise DescriptionError(w, pair, "expected a ('src.port', 'dst.port') pair")
            src, dst = pair
            sc, sp = _port(w, src, comps)
            dc, dp = _port(w, dst, comps)
            s_out = ports(comps[sc])[1]
            d_in = ports(comps[dc])[0]
            if sp not in s_out:
                raise DescriptionError(w, src, f"is not an output of {sc}; known: {sorted(s_out)}")
            if dp not in d_in:
                raise DescriptionError(w, dst, f"is not an input of {dc}; known: {sorted(d_in)}")
            if dst in fed:
                raise DescriptionError(w, dst, f"is fed twice: by {fed[dst]} and {src}")
            fed[dst] = src
            su, du = s_out[sp], d_in[dp]
            if su and du and su != du:
                raise DescriptionError(w, f"{src} -> {dst}", f"connects unit {su!r} to unit {du!r}")
        for k, c in comps.items():
            if isinstance(c, (Controller, Channel)):
                for p in ports(c)[0]:
                    if f"{k}.{p}" not in fed:
                        raise DescriptionError(w, f"{k}.{p}", "input is not connected")

    def _check_outputs(self, comps: Mapping[str, Component]) -> None:
        w = f"system[{self.name}]"

        def output(where: str, text: object, kinds: tuple[type, ...]) -> None:
            c, p = _port(where, text, comps)
            if not isinstance(comps[c], kinds) or p not in ports(comps[c])[1]:
                raise DescriptionError(where, text, f"is not an output of a "
                                       f"{' or '.join(k.__name__ for k in kinds)}")

        for label, pair in _labelled(f"{w}.track", self.track).items():
            if not isinstance(pair, (tuple, list)) or len(pair) != 2:
                raise DescriptionError(f"{w}.track[{label}]", pair,
                                       "expected ('plant.output', 'source.output')")
            output(f"{w}.track[{label}]", pair[0], (Plant, Channel))
            output(f"{w}.track[{label}]", pair[1], (Source,))
        surfaces = _labelled(f"{w}.surfaces", self.surfaces)
        for label, port in [*surfaces.items(), *_labelled(f"{w}.control", self.control).items()]:
            output(f"{w}.surfaces/control[{label}]", port, (Controller,))
        for label in surfaces:
            positive(f"{w}.boundary[{label}]", self.boundary_of(label))

    def boundary_of(self, label: str) -> float:
        b = self.boundary
        if isinstance(b, Mapping):
            if label not in b:
                raise DescriptionError(f"system[{self.name}].boundary", sorted(b),
                                       f"gives no boundary for surface {label}")
            return float(b[label])
        return float(b)

    def _macro_step(self, comps: Mapping[str, Component]) -> float:
        w = f"system[{self.name}].step"
        times = sorted({c.sample_time for c in comps.values() if isinstance(c, Controller)})
        if self.step is None:
            if len(times) != 1:
                raise DescriptionError(w, None, f"the controllers' sample times {times} differ "
                                       "or there is no controller: give the macro step")
            h = times[0]
        else:
            h = positive(w, self.step)
            for t in times:
                if not math.isclose(t, h, rel_tol=1e-12):
                    raise DescriptionError(w, h, f"must equal every controller's sample time {times}")
        n = round(self.stop_time / h)
        if n <= 0 or not math.isclose(n * h, self.stop_time, rel_tol=1e-9, abs_tol=1e-12):
            raise DescriptionError(f"system[{self.name}].stop_time", self.stop_time,
                                   f"is not a whole number of macro steps of {h!r}")
        return h

    def _order(self, comps: Mapping[str, Component], pairs: Sequence[tuple[str, ...]]
               ) -> tuple[str, ...]:
        """Components in exchange order: Kahn's algorithm over the feedthrough connections,
        ties in declaration order; a cycle is an algebraic loop."""
        names = list(comps)
        after: dict[str, set[str]] = {k: set() for k in names}
        for src, dst in pairs:
            sc, dc = src.split(".")[0], dst.split(".")
            if dc[1] in ports(comps[dc[0]])[2]:
                after[dc[0]].add(sc)
        done: list[str] = []
        while len(done) < len(names):
            ready = [k for k in names if k not in done and after[k] <= set(done)]
            if not ready:
                raise DescriptionError(f"system[{self.name}].connections", self._cycle(after, done),
                                       "is an algebraic loop (every link is direct feedthrough)")
            done.append(ready[0])
        return tuple(done)

    @staticmethod
    def _cycle(after: Mapping[str, set[str]], done: Sequence[str]) -> str:
        """One cycle of the blocked components, as 'a -> b -> a' (in signal direction)."""
        node = next(k for k in after if k not in done)
        path: list[str] = []
        while node not in path:
            path.append(node)
            node = sorted(after[node] - set(done))[0]
        cyc = path[path.index(node):] + [node]
        return " -> ".join(reversed(cyc))

    # -- views ------------------------------------------------------------------------------
    def sources_of(self, comp: str) -> dict[str, str]:
        """Input port of ``comp`` -> the 'src.port' feeding it."""
        return {d.split(".")[1]: s for s, d in self.links if d.split(".")[0] == comp}

    def tracks(self) -> dict[str, tuple[str, str]]:
        """label -> (plant output, reference) ports."""
        out = {}
        for k, v in _labelled("track", self.track).items():
            assert isinstance(v, (tuple, list))  # checked at description time
            out[k] = (str(v[0]), str(v[1]))
        return out

    def ports_of(self, what: str) -> dict[str, str]:
        """``surfaces`` or ``control`` as label -> port."""
        return {k: str(v) for k, v in _labelled(what, getattr(self, what)).items()}

    def with_master(self, master: str) -> System:
        return replace(self, master=master)


__all__ = ["Channel", "Fault", "MASTERS", "Noise", "Source", "System", "Table",
           "master_name", "plant_feedthrough", "ports"]
