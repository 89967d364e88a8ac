"""Float64 evaluation of the plan's fuzzy systems (type-1 and interval type-2), formula for
formula and operation for operation the same as the C runtime; the MF grades are the
catalogue's."""

from __future__ import annotations

import math
from collections.abc import Sequence

from .. import catalog
from ..fuzzy.reducers import reduce_interval
from ..plan import FuzzySystem


def mf_eval(kind: str, p: Sequence[float], x: float) -> float:
    """Grade of x in the type-1 MF of the given kind and coefficients (the catalogue's)."""
    return catalog.mf_grade(kind, p, x)


def it2_mf_eval(kind: str, p: Sequence[float], x: float) -> tuple[float, float]:
    """(lower, upper) grade of x; a type-1 kind gives the degenerate interval (mu, mu)."""
    return catalog.it2_grade(kind, p, x)


def _fire(fs: FuzzySystem, lo: list[list[float]], hi: list[list[float]]) -> list[float]:
    """Rule firings from the grades ``lo`` (NOT takes 1 - ``hi``; type-1: ``lo is hi``): the
    t-norm (AND) or s-norm (OR) of the used antecedents, times the rule weight."""
    use_min = fs.tnorm == "min"
    use_max = fs.snorm == "max"
    out = []
    for ante, op, w in zip(fs.antecedents, fs.rule_ops, fs.rule_weights):
        conj = op == "and"
        f = 1.0 if conj else 0.0
        for j, idx in enumerate(ante):
            if idx == -1:
                continue
            g = lo[j][idx] if idx >= 0 else 1.0 - hi[j][-2 - idx]
            if conj:
                if use_min:
                    f = g if g < f else f
                else:
                    f = f * g
            elif use_max:
                f = g if g > f else f
            else:
                f = f + g - f * g
        out.append(f * w if w != 1.0 else f)
    return out


def _grades(mfs: list[list[tuple[str, tuple[float, ...]]]],
            xs: Sequence[float]) -> tuple[list[list[float]], list[list[float]]]:
    """(lower, upper) grades of every input in every MF of its variable."""
    g = [[it2_mf_eval(k, p, x) for k, p in row] for row, x in zip(mfs, xs)]
    return [[a for a, _ in gi] for gi in g], [[b for _, b in gi] for gi in g]


def _normalised(f: Sequence[float]) -> list[float]:
    """f_i / sum(f), summed in rule order; all 0 when the sum is not > 0."""
    total = 0.0
    for v in f:
        total = total + v
    return [v / total for v in f] if total > 0.0 else [0.0] * len(f)


class T1System:
    """A lowered type-1 weighted-average system (an entry of ``plan.fuzzy_systems``)."""

    def __init__(self, spec: FuzzySystem) -> None:
        self.name = spec.name
        self.spec = spec
        self.mfs = [[(m.kind, m.coeffs) for m in inp.mfs] for inp in spec.inputs]
        self.rules = list(spec.antecedents)
        self.order = spec.order
        self.cons = [tuple(c) if self.order else float(c) for c in spec.consequents]
        self.no_fire = spec.no_fire

    def firings(self, xs: Sequence[float]) -> list[float]:
        """Rule firings f_i (product or minimum of the antecedent grades)."""
        grades = [[mf_eval(k, p, x) for k, p in mfs] for mfs, x in zip(self.mfs, xs)]
        return _fire(self.spec, grades, grades)

    def _rule_outputs(self, xs: Sequence[float]) -> list[float]:
        if not self.order:
            return self.cons  # type: ignore[return-value]
        out = []
        for row in self.cons:
            y = row[0]  # type: ignore[index]
            for a, x in zip(row[1:], xs):  # type: ignore[index]
                y = y + a * x
            out.append(y)
        return out

    def __call__(self, xs: Sequence[float]) -> tuple[float, bool]:
        """(weighted average, no_fire flag): sum(f y) / sum(f), or no_fire when sum(f) == 0."""
        y, nf, _ = self.full(xs)
        return y, nf

    def full(self, xs: Sequence[float]) -> tuple[float, bool, dict[str, float]]:
        """Output, no_fire flag and the extra outputs h<i> (normalised firings)."""
        f = self.firings(xs)
        num = 0.0
        den = 0.0
        for fi, c in zip(f, self._rule_outputs(xs)):
            num = num + fi * c
            den = den + fi
        extra = {f"h{i}": h for i, h in enumerate(_normalised(f))}
        if not den > 0.0:
            return self.no_fire, True, extra
        return num / den, False, extra


class IT2System:
    """A lowered interval type-2 system: firing intervals, type reduction, y = (y_l + y_r)/2."""

    def __init__(self, spec: FuzzySystem) -> None:
        self.name = spec.name
        self.spec = spec
        self.mfs = [[(m.kind, m.coeffs) for m in inp.mfs] for inp in spec.inputs]
        self.rules = list(spec.antecedents)
        self.c_lo = list(spec.c_lo)
        self.c_hi = list(spec.c_hi)
        self.no_fire = spec.no_fire
        self.reducer = spec.reducer
        self.q = spec.q

    def firings(self, xs: Sequence[float]) -> tuple[list[float], list[float]]:
        """Lower and upper rule firings: t-norms of the lower and of the upper grades (6.203)."""
        lo, hi = _grades(self.mfs, xs)
        return _fire(self.spec, lo, hi), _fire(self.spec, hi, lo)

    def __call__(self, xs: Sequence[float],
                 cons: tuple[list[float], list[float]] | None = None) -> tuple[float, bool]:
        y, nf, _ = self.full(xs, cons)
        return y, nf

    def full(self, xs: Sequence[float], cons: tuple[list[float], list[float]] | None = None
             ) -> tuple[float, bool, dict[str, float]]:
        """y, no_fire flag and the extras y_l, y_r, h_lo<i>, h_hi<i>. When no upper firing is
        > 0 (or a firing is not finite) y_l = y_r = no_fire and the flag is set. ``cons``:
        consequents read at run time (c_lo, c_hi), reduced from scratch; when one is not
        finite or c_lo > c_hi the reducer refuses them: the no_fire result, as in C."""
        f_lo, f_hi = self.firings(xs)
        c_lo, c_hi = (self.c_lo, self.c_hi) if cons is None else cons
        fired = all(math.isfinite(v) for v in f_lo + f_hi) and any(v > 0.0 for v in f_hi)
        if cons is not None:
            fired = fired and all(math.isfinite(a) and math.isfinite(b) and a <= b
                                  for a, b in zip(c_lo, c_hi))
        if fired:
            y_l, y_r = reduce_interval(self.reducer, c_lo, c_hi, f_lo, f_hi, self.q)
        else:
            y_l = y_r = self.no_fire
        extra = {"y_l": y_l, "y_r": y_r}
        extra.update({f"h_lo{i}": h for i, h in enumerate(_normalised(f_lo))})
        extra.update({f"h_hi{i}": h for i, h in enumerate(_normalised(f_hi))})
        return 0.5 * (y_l + y_r), not fired, extra


class MamdaniSystem:
    """A lowered Mamdani system, type-1 (``defuzz``) or interval type-2 (``reducer``): firings,
    implication and aggregation at the output samples x_k, then defuzzification or type
    reduction over them."""

    def __init__(self, spec: FuzzySystem) -> None:
        self.spec = spec
        self.name = spec.name
        self.mfs = [[(m.kind, m.coeffs) for m in inp.mfs] for inp in spec.inputs]
        self.imp = catalog.IMPLICATIONS[spec.implication].ref
        self.agg = catalog.AGGREGATIONS[spec.aggregation].ref
        self.lo = spec.output.range[0]  # type: ignore[union-attr]
        self.dx = spec.step
        self.no_fire = spec.no_fire

    def aggregate(self, f: Sequence[float], upper: bool) -> list[float]:
        """mu_k = aggregation over the rules with f > 0 of implication(f, output grade at x_k);
        rules that do not fire add nothing (0 is the identity of every aggregation)."""
        grades = self.spec.out_grades
        side = 1 if upper else 0
        mu = [0.0] * self.spec.resolution
        for fr, c in zip(f, self.spec.consequents):
            if fr > 0.0:
                g = grades[c][side]
                for k in range(len(mu)):
                    mu[k] = self.agg(mu[k], self.imp(fr, g[k]))
        return mu

    def firings(self, xs: Sequence[float]) -> tuple[list[float], list[float]]:
        """Lower and upper rule firings (equal for type-1): weights, NOT and OR applied."""
        lo, hi = _grades(self.mfs, xs)
        if not self.spec.it2:
            f = _fire(self.spec, lo, lo)
            return f, f
        return _fire(self.spec, lo, hi), _fire(self.spec, hi, lo)

    def sets(self, xs: Sequence[float]) -> tuple[list[float], list[float]]:
        """The lower and upper aggregated output sets at the samples ``spec.samples`` (equal
        for type-1)."""
        f_lo, f_hi = self.firings(xs)
        if not self.spec.it2:
            mu = self.aggregate(f_lo, False)
            return mu, mu
        return self.aggregate(f_lo, False), self.aggregate(f_hi, True)

    def __call__(self, xs: Sequence[float]) -> tuple[float, bool]:
        y, nf, _ = self.full(xs)
        return y, nf

    def full(self, xs: Sequence[float]) -> tuple[float, bool, dict[str, float]]:
        """y, no_fire flag and (IT2) y_l, y_r. Type-1: x = lo + dx num / den with (num, den)
        the defuzzification's sample position (catalog.DEFUZZ). When no sample is > 0 (or,
        IT2, one is not finite) the output is no_fire and the flag is set."""
        mu_lo, mu_hi = self.sets(xs)
        fired = any(m > 0.0 for m in mu_hi)
        if not self.spec.it2:
            if not fired:
                return self.no_fire, True, {}
            num, den = catalog.DEFUZZ[self.spec.defuzz].ref(mu_hi)
            return self.lo + self.dx * (num / den), False, {}
        fired = fired and all(math.isfinite(v) for v in mu_lo + mu_hi)
        if fired:
            pts = list(self.spec.samples)
            y_l, y_r = reduce_interval(self.spec.reducer, pts, pts, mu_lo, mu_hi, self.spec.q)
        else:
            y_l = y_r = self.no_fire
        return 0.5 * (y_l + y_r), not fired, {"y_l": y_l, "y_r": y_r}


def system(spec: FuzzySystem) -> T1System | IT2System | MamdaniSystem:
    """The evaluator of a plan's fuzzy system entry."""
    if spec.mamdani:
        return MamdaniSystem(spec)
    return IT2System(spec) if spec.it2 else T1System(spec)
