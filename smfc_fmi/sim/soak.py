"""Soak: a compiled controller stepped for many samples on seeded, faulty inputs.

The inputs are a slowly varying random walk folded into each input's declared range plus random
disturbances, with fault episodes: NaN, +inf, -inf, a stuck (held) value, spikes beyond the
declared range. The compiled C (:meth:`CController.step_batch`) is stepped in chunks; after
every chunk the states are read from the C instance. What is checked (the promise of "Step
semantics" in the README, for every numeric):

* every state is finite and inside its declared [min, max] at every checkpoint (one LSB of the
  state's format for q16.16, the float rounding of the bound for float32);
* a step with a non-finite input has ``FLAG_NONFINITE`` or ``FLAG_DOMAIN`` set (the fault is
  never silently turned into a finite output with clean flags); q16.16 reads a non-finite input
  as its saturated Q value (NaN as 0) at the double boundary and sets ``FLAG_NONFINITE`` there;
* a step with a non-finite output has ``FLAG_NONFINITE`` set.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..backends import NUMERICS
from ..backends.fixed import formats
from ..build.cffi_build import CController, build_controller
from ..plan import FLAG_DOMAIN, FLAG_NONFINITE, Plan
from ..spec_file import Spec
from .run import unsupported

#: fault kinds of the generator, in the order of their codes in :attr:`Faults.kind`
FAULT_KINDS = ("nan", "+inf", "-inf", "stuck", "spike")


@dataclass(frozen=True)
class FaultModel:
    """The seeded input generator's settings (rates per step, lengths in steps)."""

    #: random-walk step as a fraction of the input's range (per sample)
    walk: float = 2e-3
    #: disturbance: probability per step of a new step offset, and its size (fraction of range)
    disturbance_rate: float = 1e-3
    disturbance: float = 0.2
    #: additive noise (fraction of range)
    noise: float = 5e-3
    #: fault episodes per step and input, and their longest length
    fault_rate: float = 5e-4
    fault_len: int = 50
    #: how far beyond the range a spike goes (multiples of the range)
    spike: float = 10.0


@dataclass
class Faults:
    """A generated input array and where its faults are."""

    inputs: np.ndarray
    #: (steps,) True where some input is NaN or +-inf
    nonfinite: np.ndarray
    #: (steps,) True where some input is faulted (any kind)
    faulted: np.ndarray


def _range(lo: float, hi: float) -> tuple[float, float]:
    """A finite nominal interval for an input's declared range (unbounded sides: +-1 wide)."""
    lo_f = lo if math.isfinite(lo) else (min(hi, 0.0) - 1.0 if math.isfinite(hi) else -1.0)
    hi_f = hi if math.isfinite(hi) else max(lo_f, 0.0) + 1.0
    return lo_f, hi_f


def _fold(y: np.ndarray, lo: float, hi: float) -> np.ndarray:
    """``y`` reflected into [lo, hi] (a triangle wave: continuous, stays a slow walk)."""
    w = hi - lo
    if w <= 0:
        return np.full_like(y, lo)
    t = np.mod((y - lo) / w, 2.0)
    return lo + w * np.where(t > 1.0, 2.0 - t, t)


def generate(plan: Plan, steps: int, seed: int = 0, model: FaultModel = FaultModel()) -> Faults:
    """``steps`` rows of inputs for ``plan`` (plan order) from ``seed``."""
    rng = np.random.default_rng(seed)
    n = len(plan.inputs)
    x = np.empty((steps, n))
    faulted = np.zeros(steps, dtype=bool)
    for j, q in enumerate(plan.inputs):
        lo, hi = _range(q.min, q.max)
        w = hi - lo
        start = min(max(q.value, lo), hi)
        walk = start + np.cumsum(rng.normal(0.0, model.walk * w, steps))
        jumps = rng.random(steps) < model.disturbance_rate
        offsets = np.cumsum(np.where(jumps, rng.normal(0.0, model.disturbance * w, steps), 0.0))
        col = _fold(walk + offsets + rng.normal(0.0, model.noise * w, steps), lo, hi)
        n_ep = rng.poisson(model.fault_rate * steps)
        for k0, length, kind in zip(rng.integers(0, max(steps, 1), n_ep),
                                    rng.integers(1, model.fault_len + 1, n_ep),
                                    rng.integers(0, len(FAULT_KINDS), n_ep)):
            sl = slice(int(k0), int(k0) + int(length))
            name = FAULT_KINDS[int(kind)]
            if name == "stuck":
                col[sl] = col[int(k0)]
            elif name == "spike":
                col[sl] = rng.choice([lo, hi]) + rng.choice([-1.0, 1.0]) * model.spike * w
            else:
                col[sl] = {"nan": math.nan, "+inf": math.inf, "-inf": -math.inf}[name]
            faulted[sl] = True
        x[:, j] = col
    nonfinite = ~np.all(np.isfinite(x), axis=1) if n else np.zeros(steps, dtype=bool)
    return Faults(x, nonfinite, faulted)


@dataclass
class SoakReport:
    """What a soak saw: counts, the range each state took at the checkpoints, violations."""

    plan: str
    numeric: str
    steps: int = 0
    fault_steps: int = 0
    nonfinite_input_steps: int = 0
    flagged_steps: int = 0
    checkpoints: int = 0
    #: state name -> [min seen, max seen, declared min, declared max]
    states: dict[str, list[float]] = field(default_factory=dict)
    violations: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.violations

    def summary(self) -> str:
        lines = [f"{self.plan} ({self.numeric}): {self.steps} steps, {self.fault_steps} fault "
                 f"steps ({self.nonfinite_input_steps} non-finite), {self.flagged_steps} "
                 f"flagged steps, {self.checkpoints} checkpoints: "
                 f"{'OK' if self.ok else f'{len(self.violations)} VIOLATIONS'}"]
        for name, (mn, mx, lo, hi) in self.states.items():
            lines.append(f"  {name}: [{mn:.6g}, {mx:.6g}] in bounds [{lo:.6g}, {hi:.6g}]")
        lines += [f"  violation: {v}" for v in self.violations[:10]]
        if len(self.violations) > 10:
            lines.append(f"  ... {len(self.violations) - 10} more")
        return "\n".join(lines)


def _tolerances(plan: Plan, ctrl: CController) -> list[float]:
    """How far past its bound a stored state may read: the bound's rounding in the numeric."""
    if ctrl.fixed:
        fmt = formats(plan)["states"]
        return [2.0 ** -fmt[q.name]["frac"] for q in plan.states]
    if ctrl.numeric == "float32":
        return [2.0 ** -23 * max(abs(q.min), abs(q.max), 1e-30)
                if math.isfinite(q.min) and math.isfinite(q.max) else 0.0 for q in plan.states]
    return [0.0] * len(plan.states)


def _check_states(rep: SoakReport, plan: Plan, values: Sequence[float], tol: Sequence[float],
                  at: int) -> None:
    for q, v, t in zip(plan.states, values, tol):
        seen = rep.states[q.name]
        if not math.isfinite(v):
            rep.violations.append(f"step {at}: state {q.name} = {v!r} is not finite")
            continue
        seen[0], seen[1] = min(seen[0], v), max(seen[1], v)
        if not q.min - t <= v <= q.max + t:
            rep.violations.append(f"step {at}: state {q.name} = {v!r} outside "
                                  f"[{q.min!r}, {q.max!r}]")


def _check_steps(rep: SoakReport, f: Faults, lo: int, y: np.ndarray, flags: np.ndarray) -> None:
    bad_in = f.nonfinite[lo:lo + len(y)]
    silent = bad_in & ((flags & (FLAG_NONFINITE | FLAG_DOMAIN)) == 0)
    bad_out = ~np.all(np.isfinite(y), axis=1) if y.shape[1] else np.zeros(len(y), dtype=bool)
    unflagged = bad_out & ((flags & FLAG_NONFINITE) == 0)
    for what, mask in (("non-finite input without FLAG_NONFINITE or FLAG_DOMAIN", silent),
                       ("non-finite output without FLAG_NONFINITE", unflagged)):
        k = np.flatnonzero(mask)
        if len(k):
            rep.violations.append(f"steps {lo + int(k[0])}...: {what} ({len(k)} steps)")
    rep.flagged_steps += int(np.count_nonzero(flags))


def soak(plan: Plan, steps: int = 1_000_000, seed: int = 0, numeric: str = "float64",
         chunk: int = 10_000, model: FaultModel = FaultModel(),
         ctrl: CController | None = None, faults: Faults | None = None) -> SoakReport:
    """Step the compiled ``plan`` in ``numeric`` over :func:`generate`'s inputs (or the
    ``faults`` given, e.g. shared by several numerics); check the states every ``chunk`` steps
    and at the end, the flags at every step."""
    ctrl = ctrl if ctrl is not None else build_controller(plan, numeric)
    ctrl.reset()
    f = faults if faults is not None else generate(plan, steps, seed, model)
    steps = len(f.inputs)
    rep = SoakReport(plan.name, ctrl.numeric, steps=steps,
                     fault_steps=int(np.count_nonzero(f.faulted)),
                     nonfinite_input_steps=int(np.count_nonzero(f.nonfinite)),
                     states={q.name: [math.inf, -math.inf, q.min, q.max] for q in plan.states})
    tol = _tolerances(plan, ctrl)
    _check_states(rep, plan, ctrl.states, tol, 0)
    for lo in range(0, steps, max(chunk, 1)):
        y, flags = ctrl.step_batch(f.inputs[lo:lo + chunk])
        _check_steps(rep, f, lo, y, flags)
        _check_states(rep, plan, ctrl.states, tol, lo + len(y))
        rep.checkpoints += 1
    return rep


def soaked_plans(plans: dict[str, Plan]) -> dict[str, Plan]:
    """The plans that have states (update laws): the ones a soak is about."""
    return {k: p for k, p in plans.items() if p.states}


def soak_spec(spec: Spec, run: str | None = None, steps: int = 1_000_000,
              seed: int = 0, numerics: Sequence[str] = NUMERICS,
              log: Callable[[str], None] = lambda _: None) -> list[SoakReport]:
    """Soak ``run`` of ``spec`` (a run or controller name; every plan with states when None)
    in every numeric of ``numerics`` that supports it (the others are logged and skipped)."""
    chosen = list(soaked_plans(spec.plans).values()) if run is None else [spec.plan(run)]
    reports = []
    for plan in chosen:
        faults = generate(plan, steps, seed)
        for numeric in numerics:
            why = unsupported(plan, numeric)
            if why is not None:
                log(f"{plan.name} ({numeric}): skipped, {why}")
                continue
            reports.append(soak(plan, steps, seed, numeric, faults=faults))
            log(reports[-1].summary())
    return reports
