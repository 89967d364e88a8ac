"""The parameter space of a sweep or a tuning campaign, and its samples.

A dimension is an override name (:mod:`smfc_fmi.sim.overrides`: ``lam``, ``plant.m``) with a
closed interval and, for a grid, a number of values: ``lam=5:20:16`` is 16 values
``numpy.linspace(5, 20, 16)`` (5, 6, ..., 20 exactly). Grids are the Cartesian product with the
first dimension varying slowest; ``random`` draws uniformly, ``lhs`` is a Latin hypercube (each
of the n equal strata of every dimension holds exactly one point); both from
``numpy.random.default_rng(seed)``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..describe.experiment import Run
from ..errors import DescriptionError
from ..plan import Plan
from ..sim.overrides import PLANT_PREFIX, split

#: the sampling methods of a sweep
SAMPLES = ("grid", "random", "lhs")
#: the pymoo algorithms of ``smfc tune --algorithm``
ALGORITHMS = ("nsga2", "smsemoa")


@dataclass(frozen=True)
class Dimension:
    """One swept or tuned parameter: ``[lo, hi]`` and the grid size ``n`` (None: not given)."""

    name: str
    lo: float
    hi: float
    n: int | None = None

    def grid(self) -> list[float]:
        """The ``n`` grid values from lo to hi (one value lo when lo == hi)."""
        n = self.n if self.n is not None else 2
        return [float(v) for v in np.linspace(self.lo, self.hi, n)]


def parse_dimension(text: str) -> Dimension:
    """``NAME=LO:HI`` or ``NAME=LO:HI:N`` (a DescriptionError naming ``--param`` otherwise)."""
    name, sep, rng = text.partition("=")
    parts = rng.split(":")
    if not sep or not name.strip() or len(parts) not in (2, 3):
        raise DescriptionError("--param", text, "expected NAME=LO:HI or NAME=LO:HI:N")
    try:
        lo, hi = float(parts[0]), float(parts[1])
        n = int(parts[2]) if len(parts) == 3 else None
    except ValueError:
        raise DescriptionError("--param", text, "LO and HI must be numbers, N an integer") from None
    return dimension(name.strip(), lo, hi, n)


def dimension(name: str, lo: float, hi: float, n: int | None = None) -> Dimension:
    """A checked :class:`Dimension`: finite lo <= hi, n >= 1."""
    if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
        raise DescriptionError(f"--param {name}", f"{lo}:{hi}", "needs finite LO <= HI")
    if n is not None and n < 1:
        raise DescriptionError(f"--param {name}", n, "N must be >= 1")
    return Dimension(name, float(lo), float(hi), n)


def declared(plan: Plan) -> list[Dimension]:
    """Every tunable parameter of ``plan`` with a finite declared range (the default decision
    variables of ``smfc tune``)."""
    return [Dimension(q.name, q.min, q.max) for q in plan.parameters
            if q.tunable and math.isfinite(q.min) and math.isfinite(q.max) and q.min < q.max]


def resolve(plan: Plan, given: Sequence[Dimension]) -> list[Dimension]:
    """The given dimensions, or the plan's declared ones when none is given (DescriptionError
    when there are none, or a name appears twice)."""
    dims = list(given) if given else declared(plan)
    if not dims:
        raise DescriptionError("--param", None, f"controller {plan.name} declares no tunable "
                               f"parameter with a finite range: give --param NAME=LO:HI "
                               f"(plant parameters as {PLANT_PREFIX}NAME)")
    names = [d.name for d in dims]
    if len(set(names)) != len(names):
        raise DescriptionError("--param", names, "a parameter is given twice")
    return dims


def check(run: Run, plan: Plan, dims: Sequence[Dimension]) -> None:
    """Every dimension names an override of ``run`` whose interval is allowed (both ends
    checked by :func:`smfc_fmi.sim.overrides.split`)."""
    split(run, plan, {d.name: d.lo for d in dims})
    split(run, plan, {d.name: d.hi for d in dims})


def grid(dims: Sequence[Dimension]) -> list[dict[str, float]]:
    """The Cartesian product of every dimension's grid (first dimension slowest)."""
    missing = [d.name for d in dims if d.n is None]
    if missing:
        raise DescriptionError("--param", missing, "a grid needs NAME=LO:HI:N for each parameter")
    names = [d.name for d in dims]
    return [dict(zip(names, vals)) for vals in itertools.product(*(d.grid() for d in dims))]


def unit_samples(method: str, n: int, k: int, seed: int) -> np.ndarray:
    """``n`` points in [0, 1)^k: ``random`` (uniform) or ``lhs`` (one point per stratum
    [i/n, (i+1)/n) of every coordinate, strata paired by independent permutations)."""
    rng = np.random.default_rng(seed)
    if method == "random":
        return rng.random((n, k))
    if method == "lhs":
        strata = np.stack([rng.permutation(n) for _ in range(k)], axis=1)
        return (strata + rng.random((n, k))) / n
    raise DescriptionError("--sample", method, f"must be one of {SAMPLES}")


def sample(dims: Sequence[Dimension], method: str = "grid", n: int | None = None,
           seed: int = 0) -> list[dict[str, float]]:
    """The points of a sweep: :func:`grid`, or ``n`` seeded ``random`` / ``lhs`` points."""
    if method == "grid":
        return grid(dims)
    if n is None or n < 1:
        raise DescriptionError("--n", n, f"--sample {method} needs --n N >= 1")
    u = unit_samples(method, n, len(dims), seed)
    lo = np.array([d.lo for d in dims])
    hi = np.array([d.hi for d in dims])
    pts = lo + u * (hi - lo)
    return [{d.name: float(pts[i, j]) for j, d in enumerate(dims)} for i in range(n)]


__all__ = ["ALGORITHMS", "Dimension", "SAMPLES", "check", "declared", "dimension", "grid", "parse_dimension",
           "resolve", "sample", "unit_samples"]
