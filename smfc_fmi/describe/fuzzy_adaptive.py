"""Adaptive TSK systems: consequents that are controller states (issue 9, part 2; book
Section 6.5, 6.204 and the learning laws 6.212-6.219).

A system called with ``consequents=w`` (a vector state, one element per rule), a pair of them
``(lo, hi)`` (IT2: interval consequents) or ``FirstOrder(c0, a_1, ..., a_p)`` (first-order
rules y_i = c0_i + sum_j a_j_i x_j, every coefficient a vector state, x_j the call's
arguments) gives

* type 1: y = sum_i y_i xi_i, xi_i = f_i / sum f (3.20 with the normalised firings);
* interval type 2 with ``reducer="bmm"``: y = sum_i theta_i zeta_i with
  zeta_i = q f_lo_i / sum f_lo + (1 - q) f_hi_i / sum f_hi (6.204; theta the crisp
  consequents, or the midpoints of the interval ones); when every lower firing is 0
  the lower part is undefined and zeta_i = f_hi_i / sum f_hi (the BMM reducer's rule,
  smfc_fmi.fuzzy.reducers). Both are linear in the consequents: resolved into scalar
  expressions at description time (the system's firings and a dot product that reads the
  states, ``self->x.w[i]`` in C);
* interval type 2 with any other reducer (km, ekm, iasc, eiasc, sortfree, nt, first_order,
  wm): the evaluation carries the consequent expressions (plan.FuzzyStep.consequents); the
  reference model reduces the current consequents from scratch, the C step reads them from
  the instance and, for the reducers that sort, re-sorts the previous step's consequent
  order by insertion (kept in the instance: smfc_tr_warm_orders_*). A pair (lo, hi) with
  lo_i > hi_i is refused by the reducer in the step: the no_fire value and its flag.

The firing vectors (``firings``, ``firings_lo``, ``firings_hi``, ``zeta``) are vector
expressions of the system's normalised firing outputs, so update laws use them as any other
vector (theta' = -gamma s zeta, 6.212).

Not yet (refused with a DescriptionError naming it): a non-zero ``no_fire`` with the linear
(type-1, bmm) forms. Membership-function parameters as states (adaptive antecedents) are
describe.antecedents (the bmm form only: :func:`check_reducer`).
"""

from __future__ import annotations

from typing import Any

from ..errors import DescriptionError
from .expr import Expr, Ref, Shaped, where
from .vector import Vec, dot, sum_

#: the IT2 reducer whose output is linear in the consequents through the firings (6.204):
#: resolved at description time; every other reducer reads its consequents in the step
LINEAR_REDUCERS = ("bmm",)
#: the message of every refusal of an expression where a number is required by an MF
ANTECEDENT_LATER = ("membership-function parameters as expressions (adaptive antecedents) are "
                    "supported for Gaussian, IT2GaussianMean and Triangle only "
                    "(describe.antecedents); give a number")


def _label(x: object) -> str:
    return x.text() if isinstance(x, (Expr, Vec)) else repr(x)


def state_vector(field: str, v: object, n: int) -> Vec:
    """``v`` checked as a vector of n controller states (the consequents of n rules)."""
    if not isinstance(v, Vec):
        raise DescriptionError(field, _label(v), f"expected a vector state of {n} elements "
                               "(c.state(name, ..., shape=(n,)), one consequent per rule)")
    if len(v) != n:
        raise DescriptionError(field, f"{v.label}: ({len(v)},)",
                               f"one consequent per rule: expected ({n},)")
    bad = [x.text() for x in v if not (isinstance(x, Ref) and x.kind == "state")]
    if bad:
        raise DescriptionError(field, bad[0], "consequents must be controller states "
                               "(elements of a c.state(...) vector)")
    return v


class FirstOrder:
    """First-order state consequents y_i = c0_i + sum_j a_j_i x_j: ``c0`` and one slope
    vector per input of the system, each a vector state of one element per rule."""

    def __init__(self, c0: object, *slopes: object) -> None:
        self.c0 = c0
        self.slopes = slopes

    def outputs(self, system: str, n: int, args: tuple[Expr, ...]) -> Vec:
        """The rule outputs y_i over the call's arguments."""
        field = f"fuzzy_system[{system}](consequents=FirstOrder(...))"
        if len(self.slopes) != len(args):
            raise DescriptionError(field, len(self.slopes),
                                   f"one slope vector per input ({len(args)})")
        c0 = state_vector(f"{field}.c0", self.c0, n)
        slopes = [state_vector(f"{field}.a[{j}]", a, n) for j, a in enumerate(self.slopes)]
        out = []
        for i in range(n):
            y: Expr = c0[i]
            for a, x in zip(slopes, args):
                y = y + a[i] * x
            out.append(y)
        return Vec(out)


def rule_outputs(system: str, v: object, n: int, args: tuple[Expr, ...]) -> Vec:
    """The rule outputs of a type-1 system with state consequents (a vector or FirstOrder)."""
    if isinstance(v, FirstOrder):
        return v.outputs(system, n, args)
    return state_vector(f"fuzzy_system[{system}](consequents=...)", v, n)


def check_no_fire(system: str, no_fire: float) -> None:
    if no_fire != 0.0:
        raise DescriptionError(f"fuzzy_system[{system}].no_fire", no_fire,
                               "must be 0 with state consequents (sum(w xi) is 0 when no rule fires)")


def it2_ends(system: str, v: object, n: int, args: tuple[Expr, ...]) -> tuple[Vec, Vec]:
    """The consequents (c_lo, c_hi) of an IT2 system with state consequents: one vector or
    FirstOrder (crisp: c_lo = c_hi), or a pair of vectors (lo, hi)."""
    field = f"fuzzy_system[{system}](consequents=...)"
    if isinstance(v, (tuple, list)):
        if len(v) != 2:
            raise DescriptionError(field, len(v), "expected a vector state or a pair (lo, hi)")
        return state_vector(f"{field}[0]", v[0], n), state_vector(f"{field}[1]", v[1], n)
    c = rule_outputs(system, v, n, args)
    return c, c


def it2_consequents(system: str, v: object, n: int, args: tuple[Expr, ...]) -> Vec:
    """The crisp consequent vector theta of the linear (bmm) form: the crisp consequents, or
    the midpoints of a pair (lo, hi)."""
    lo, hi = it2_ends(system, v, n, args)
    if lo is hi:
        return lo
    return Vec([0.5 * (a + b) for a, b in zip(lo, hi)])


def check_reducer(system: str, reducer: str) -> None:
    """Adaptive antecedents give the BMM output of 6.204 only (lowered into expressions)."""
    if reducer not in LINEAR_REDUCERS:
        raise DescriptionError(f"fuzzy_system[{system}].reducer", reducer,
                               f"adaptive antecedents need one of {LINEAR_REDUCERS} (6.204); "
                               "the sorting reducers with adaptive antecedents are not yet "
                               "supported")


def zeta(lo: Vec, hi: Vec, q: float) -> Vec:
    """zeta_i of 6.204 from the normalised lower and upper firings (weight q; the upper part
    alone when every lower firing is 0: then sum(lo) = 0, else it is 1)."""
    if q == 0.0:
        return hi
    lower_fires = sum_(lo) > 0.5
    return Vec([where(lower_fires, q * a + (1.0 - q) * b, b) for a, b in zip(lo, hi)])


def weighted(theta: Vec, firings: Vec) -> Any:
    """sum_i theta_i firings_i (folded left to right)."""
    return dot(theta, firings)


def refuse_expression(field: str, value: object) -> None:
    """An MF parameter given as an expression (a state, a signal): refused, naming the slice."""
    if isinstance(value, (Expr, Shaped)):
        raise DescriptionError(field, _label(value), ANTECEDENT_LATER)
