"""Software-in-the-loop: the compiled controller in the loop, the reference model in lockstep.

Every step the C controller (built with cffi) and the float64 reference get the same inputs;
the C outputs drive the plant; the largest difference per output is recorded. Relative
differences are normalised by the output's peak magnitude over the run (a per-step relative
error is meaningless where the output crosses zero).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Protocol

from ..build.cffi_build import build_controller
from ..plan import Plan
from ..reference import ReferenceController


class Stepper(Protocol):
    def step(self, inputs: Sequence[float]) -> tuple[tuple[float, ...], int]: ...

    def reset(self) -> None: ...


@dataclass
class Lockstep:
    """Per-output largest |C - reference| and peak |reference| over a run; flag mismatches."""

    outputs: list[str]
    max_abs: list[float] = field(default_factory=list)
    peak: list[float] = field(default_factory=list)
    flag_mismatches: int = 0
    steps: int = 0
    #: steps where some output differs by more than ``OUTLIER`` of its peak (float32: the
    #: steps where rounding puts s on the other side of 0 and sign(s) flips)
    outlier_steps: int = 0
    OUTLIER = 1e-5

    def __post_init__(self) -> None:
        self.max_abs = [0.0] * len(self.outputs)
        self.peak = [0.0] * len(self.outputs)

    def record(self, y: Sequence[float], y_ref: Sequence[float], f: int, f_ref: int) -> None:
        self.steps += 1
        if f != f_ref:
            self.flag_mismatches += 1
        diffs = []
        for i, (a, b) in enumerate(zip(y, y_ref)):
            d = abs(a - b) if math.isfinite(a) and math.isfinite(b) else math.inf
            diffs.append(d)
            if d > self.max_abs[i]:
                self.max_abs[i] = d
            if abs(b) > self.peak[i]:
                self.peak[i] = abs(b)
        if any(d > self.OUTLIER * p for d, p in zip(diffs, self.peak)):
            self.outlier_steps += 1

    @property
    def max_rel(self) -> float:
        """max over outputs of max_k |y_k - y_ref_k| / max_k |y_ref_k|."""
        return max((d / p if p > 0 else (0.0 if d == 0 else math.inf))
                   for d, p in zip(self.max_abs, self.peak))

    def report(self) -> dict[str, float | int]:
        rep: dict[str, float | int] = {"steps": self.steps, "max_rel_diff": self.max_rel,
                                       "flag_mismatches": self.flag_mismatches,
                                       "outlier_steps": self.outlier_steps}
        rep.update({f"max_abs_diff_{n}": d for n, d in zip(self.outputs, self.max_abs)})
        return rep


class SteppedController:
    """A :class:`~smfc_fmi.sim.component.Component` over a step function (C or reference).

    ``get`` runs the step for the inputs set so far (once per sample) and ``do_step`` commits
    it, matching the FMU's sampling convention; ``shadow``, when given, is stepped with the same
    inputs and compared in :attr:`lockstep`. ``h`` must equal the sample time.
    """

    def __init__(self, plan: Plan, impl: Stepper, shadow: Stepper | None = None) -> None:
        self.plan = plan
        self.impl = impl
        self.shadow = shadow
        self.inputs = [q.value for q in plan.inputs]
        self._in_index = {n: i for i, n in enumerate(plan.names("inputs"))}
        self._out_index = {n: i for i, n in enumerate(plan.names("outputs"))}
        self._y: tuple[float, ...] | None = None
        self.flags_seen = 0
        self.no_fire_steps = 0
        self.lockstep = Lockstep(plan.names("outputs"))

    def set(self, values: Mapping[str, float]) -> None:
        if self._y is not None:
            raise RuntimeError("inputs set twice in one sample: the step already ran; do_step first")
        for k, v in values.items():
            self.inputs[self._in_index[k]] = float(v)

    def get(self, names: Sequence[str]) -> list[float]:
        if self._y is None:
            y, f = self.impl.step(self.inputs)
            self.flags_seen |= f
            self.no_fire_steps += f & 1
            if self.shadow is not None:
                y_ref, f_ref = self.shadow.step(self.inputs)
                self.lockstep.record(y, y_ref, f, f_ref)
            self._y = y
        return [self._y[self._out_index[n]] for n in names]

    def do_step(self, t: float, h: float) -> None:
        if not math.isclose(h, self.plan.sample_time, rel_tol=1e-9):
            raise ValueError(f"SIL steps at the sample time {self.plan.sample_time!r}, got h = {h!r}")
        if self._y is None:
            self.get([])
        self._y = None

    def close(self) -> None:
        pass


def sil_controller(plan: Plan, numeric: str = "float64") -> SteppedController:
    """The cffi build of ``plan`` in ``numeric`` with the float64 reference in lockstep."""
    return SteppedController(plan, build_controller(plan, numeric), ReferenceController(plan))


def reference_controller(plan: Plan) -> SteppedController:
    """The float64 reference model alone, as a loop component."""
    return SteppedController(plan, ReferenceController(plan))
