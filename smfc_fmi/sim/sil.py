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
from typing import Any, Protocol

import numpy as np

from ..build.cffi_build import CController, build_controller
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
        """One step: C outputs ``y`` and flags ``f`` against the reference's."""
        n = len(self.outputs)
        self.record_many(np.asarray(y, dtype=float).reshape(1, n),
                         np.asarray(y_ref, dtype=float).reshape(1, n), np.array([f]),
                         np.array([f_ref]))

    def record_many(self, y: np.ndarray, y_ref: np.ndarray, f: np.ndarray,
                    f_ref: np.ndarray) -> None:
        """Every row of (steps, outputs) arrays: C outputs ``y`` and flags ``f`` against the
        reference's, in step order (the peaks run over the steps as they come)."""
        if len(y) == 0:
            return
        with np.errstate(invalid="ignore", over="ignore"):
            d = np.abs(y - y_ref)
        d[~(np.isfinite(y) & np.isfinite(y_ref))] = math.inf
        peak = np.fmax.accumulate(np.abs(y_ref), axis=0)  # a NaN reference never sets the peak
        peak = np.fmax(peak, np.asarray(self.peak))
        self.steps += len(y)
        self.flag_mismatches += int(np.count_nonzero(np.asarray(f) != np.asarray(f_ref)))
        self.outlier_steps += int(np.count_nonzero(np.any(d > self.OUTLIER * peak, axis=1)))
        self.max_abs = [max(a, float(b)) for a, b in zip(self.max_abs, d.max(axis=0))]
        self.peak = [float(v) for v in peak[-1]]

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
        #: the flags of the last step
        self.last_flags = 0
        self.no_fire_steps = 0
        self._lockstep = Lockstep(plan.names("outputs"))
        #: (y, y_ref, f, f_ref) of the steps not yet in the lockstep (recorded in bulk)
        self._pending: list[tuple[tuple[float, ...], tuple[float, ...], int, int]] = []

    @property
    def lockstep(self) -> Lockstep:
        """The comparison with the shadow over every step so far."""
        if self._pending:
            y, y_ref, f, f_ref = zip(*self._pending)
            self._pending = []
            n = len(self._lockstep.outputs)
            self._lockstep.record_many(np.array(y, dtype=float).reshape(-1, n),
                                       np.array(y_ref, dtype=float).reshape(-1, n),
                                       np.array(f), np.array(f_ref))
        return self._lockstep

    def set(self, values: Mapping[str, float]) -> None:
        if self._y is not None:
            raise RuntimeError("inputs set twice in one sample: the step already ran; do_step first")
        for k, v in values.items():
            self.inputs[self._in_index[k]] = float(v)

    def get(self, names: Sequence[str]) -> list[float]:
        if self._y is None:
            y, f = self.impl.step(self.inputs)
            self.flags_seen |= f
            self.last_flags = f
            self.no_fire_steps += f & 1
            if self.shadow is not None:
                y_ref, f_ref = self.shadow.step(self.inputs)
                self._pending.append((y, y_ref, f, f_ref))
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


def set_parameters(ctrl: SteppedController, values: Mapping[str, float]) -> SteppedController:
    """``ctrl`` with tunable parameters set in the compiled controller and its reference."""
    for stepper in (ctrl.impl, ctrl.shadow):
        if stepper is None:
            continue
        for name, value in values.items():
            if not isinstance(stepper, (CController, ReferenceController)):
                raise TypeError(f"{type(stepper).__name__} takes no parameters")
            stepper.set_parameter(name, value)
    return ctrl


def reference_controller(plan: Plan) -> SteppedController:
    """The float64 reference model alone, as a loop component."""
    return SteppedController(plan, ReferenceController(plan))


@dataclass
class Batch:
    """Outputs and flags of a controller stepped over a (steps, inputs) array, and with
    ``compare=True`` the float64 reference over the same inputs and their :class:`Lockstep`."""

    outputs: np.ndarray
    flags: np.ndarray
    reference: np.ndarray | None = None
    reference_flags: np.ndarray | None = None
    lockstep: Lockstep | None = None


def batch(plan: Plan, inputs: Any, numeric: str = "float64", compare: bool = False,
          parameters: Mapping[str, float] | None = None) -> Batch:
    """Step the compiled controller over every row of ``inputs`` (shape (steps, inputs), plan
    order) from its initial state in one C call; ``parameters`` overrides tunable parameters
    first. ``compare`` also steps the float64 reference (in Python, step by step) and fills
    ``reference`` and ``lockstep``."""
    ctrl = build_controller(plan, numeric)
    ctrl.reset()
    for name, value in (parameters or {}).items():
        ctrl.set_parameter(name, value)
    y, flags = ctrl.step_batch(inputs)
    out = Batch(y, flags)
    if compare:
        ref = ReferenceController(plan)
        for name, value in (parameters or {}).items():
            ref.set_parameter(name, value)
        rows = [ref.step(row) for row in np.asarray(inputs, dtype=float).reshape(len(y), -1).tolist()]
        out.reference = np.array([r[0] for r in rows], dtype=float).reshape(y.shape)
        out.reference_flags = np.array([r[1] for r in rows], dtype=np.uint32)
        out.lockstep = Lockstep(plan.names("outputs"))
        out.lockstep.record_many(y, out.reference, flags, out.reference_flags)
    return out


class _Sil:
    """``sf.sil(plan, numeric)``: the compiled controller with the reference in lockstep, as a
    loop component (:func:`sil_controller`); ``sf.sil.batch(plan, inputs, numeric=...)``: many
    steps in one call (:func:`batch`)."""

    def __call__(self, plan: Plan, numeric: str = "float64") -> SteppedController:
        return sil_controller(plan, numeric)

    batch = staticmethod(batch)

    def __repr__(self) -> str:
        return "<smfc_fmi.sil: sil(plan, numeric) and sil.batch(plan, inputs, numeric)>"


sil = _Sil()
