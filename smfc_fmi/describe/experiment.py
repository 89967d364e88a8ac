"""Closed-loop experiments: a controller, a plant (describe/plant.py), the wiring and the reference signals.

An example file (``examples/*.py``) defines ``EXPERIMENT = Experiment(...)``; ``smfc run`` runs
every :class:`Run` in it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace

from ..errors import DescriptionError
from .checks import finite, identifier, positive
from .controller import Controller
from .plant import Plant
from .system import Source, System, master_name


@dataclass(frozen=True, eq=False)
class Run:
    """One closed-loop run.

    ``measure`` maps controller inputs to plant outputs, ``actuate`` plant inputs to controller
    outputs, ``references`` the remaining controller inputs to functions of time.
    ``track`` maps plant outputs to the reference input they follow (for iae and final error),
    ``surface`` names the controller output that is the sliding variable and ``boundary`` the
    |s| level used for the reaching time; ``control`` lists the control outputs (chattering,
    effort). ``events`` are the times of disturbances (load steps) and ``band`` the |error|
    level of the settling time (before the first event) and of each event's recovery time;
    ``labels`` renames the metric suffix of a tracked or control output
    (``{"theta": "pitch"}``: ``final_abs_error_pitch``).
    """

    name: str
    controller: Controller
    plant: Plant
    measure: Mapping[str, str]
    actuate: Mapping[str, str]
    references: Mapping[str, Callable[[float], float]]
    stop_time: float
    track: Mapping[str, str]
    surface: str
    boundary: float
    control: Sequence[str]
    description: str = ""
    #: "gauss-seidel" (the exchange ordered by feedthrough) or "jacobi" (see describe/system.py)
    master: str = "gauss-seidel"
    events: Sequence[float] = ()
    band: float | None = None
    labels: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        identifier("run.name", self.name)
        master_name(f"run[{self.name}].master", self.master)
        positive(f"run[{self.name}].stop_time", self.stop_time)
        positive(f"run[{self.name}].boundary", self.boundary)
        self._check_metrics()
        c = self.controller
        ins = {q.name for q in c.inputs}
        outs = {o[0] for o in c.outputs}
        wired = set(self.measure) | set(self.references)
        if wired != ins or set(self.measure) & set(self.references):
            raise DescriptionError(f"run[{self.name}].measure/references", sorted(wired),
                                   f"must cover each controller input once: {sorted(ins)}")
        for p_in, c_out in self.actuate.items():
            if c_out not in outs:
                raise DescriptionError(f"run[{self.name}].actuate[{p_in}]", c_out,
                                       f"is not a controller output; known: {sorted(outs)}")
        for name in [self.surface, *self.control]:
            if name not in outs:
                raise DescriptionError(f"run[{self.name}].surface/control", name,
                                       f"is not a controller output; known: {sorted(outs)}")
        for y, r in self.track.items():
            if r not in ins:
                raise DescriptionError(f"run[{self.name}].track[{y}]", r, "is not a controller input")
        for k, fn in self.references.items():
            if not callable(fn) or not math.isfinite(float(fn(0.0))):
                raise DescriptionError(f"run[{self.name}].references[{k}]", fn,
                                       "must be a function of time with finite values")
        self._check_plant()

    def _check_metrics(self) -> None:
        """``events`` positive increasing times (those after the stop time, as in a shortened
        run, get None figures), ``band`` > 0 when given (needed with events), ``labels``
        identifiers of tracked or control outputs."""
        w = f"run[{self.name}]"
        ev = [finite(f"{w}.events[{i}]", t) for i, t in enumerate(self.events)]
        if any(t <= 0.0 for t in ev) or any(b <= a for a, b in zip(ev, ev[1:])):
            raise DescriptionError(f"{w}.events", ev, "must be positive and increasing")
        object.__setattr__(self, "events", tuple(ev))
        if self.band is not None:
            positive(f"{w}.band", self.band)
        elif ev:
            raise DescriptionError(f"{w}.band", None, "events need a band (the recovery level)")
        for k, v in self.labels.items():
            if k not in self.track and k not in self.control:
                raise DescriptionError(f"{w}.labels[{k}]", k, "is neither tracked nor a control")
            identifier(f"{w}.labels[{k}]", v)
        object.__setattr__(self, "labels", dict(self.labels))

    def _check_plant(self) -> None:
        """The wiring against the plant's interface: measured and tracked names are real
        plant outputs, actuated names real plant inputs, units equal where both declare one."""
        c, p = self.controller, self.plant
        units_in = {q.name: q.unit for q in c.inputs}
        units_out = {o[0]: o[2] for o in c.outputs}
        for ci, po in self.measure.items():
            p.output(f"run[{self.name}].measure[{ci}]", po, units_in[ci], f"controller input {ci}")
        for y, r in self.track.items():
            p.output(f"run[{self.name}].track", y, units_in[r], f"reference input {r}")
        for pi, co in self.actuate.items():
            p.input(f"run[{self.name}].actuate", pi, units_out[co], f"controller output {co}")

    def system(self) -> System:
        """This run as a :class:`System` of components ``controller``, ``plant`` and
        ``references``: the same exchange, step for step."""
        conns = [*((f"plant.{po}", f"controller.{ci}") for ci, po in self.measure.items()),
                 *((f"references.{k}", f"controller.{k}") for k in self.references),
                 *((f"controller.{co}", f"plant.{pi}") for pi, co in self.actuate.items())]
        return System(self.name, {"controller": self.controller, "plant": self.plant,
                                  **({"references": Source(self.references)} if self.references
                                     else {})},
                      conns, self.stop_time, master=self.master,
                      description=self.description)


def run_plants(r: Run | System) -> list[Plant]:
    """The plants of a run or a system."""
    if isinstance(r, Run):
        return [r.plant]
    return [c for c in r.components.values() if isinstance(c, Plant)]


@dataclass(frozen=True, eq=False)
class Experiment:
    """The runs an example file declares, in order."""

    name: str
    runs: Sequence[Run | System]
    description: str = ""

    def __post_init__(self) -> None:
        identifier("experiment.name", self.name)
        if not self.runs:
            raise DescriptionError(f"experiment[{self.name}].runs", [], "declares no run")
        names = [r.name for r in self.runs]
        if len(set(names)) != len(names):
            raise DescriptionError(f"experiment[{self.name}].runs", names, "run names must be unique")
        object.__setattr__(self, "runs", list(self.runs))

    def with_plant(self, name: str, plant: Plant) -> Experiment:
        """The experiment with ``plant`` in place of every run's plant called ``name`` (the
        wiring is checked again against the new plant)."""
        def swapped(r: Run | System) -> Run | System:
            if isinstance(r, Run):
                return replace(r, plant=plant) if r.plant.name == name else r
            comps = {k: plant if isinstance(c, Plant) and c.name == name else c
                     for k, c in r.components.items()}
            return replace(r, components=comps) if comps != dict(r.components) else r

        names = sorted({p.name for r in self.runs for p in run_plants(r)})
        if name not in names:
            raise DescriptionError("plant", name, f"no run of experiment {self.name} uses it; "
                                   f"plants: {names}")
        runs = [swapped(r) for r in self.runs]
        return replace(self, runs=runs)

    def run(self, name: str) -> Run | System:
        for r in self.runs:
            if r.name == name:
                return r
        raise DescriptionError("run", name, f"unknown; known: {[r.name for r in self.runs]}")
