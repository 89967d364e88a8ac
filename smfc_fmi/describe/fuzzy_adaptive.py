"""Adaptive TSK systems: zero-order consequents that are controller states (issue 9, part 2,
first slice; book Section 6.5, 6.204 and the learning laws 6.212-6.219).

A system called with ``consequents=w`` (a vector state, one element per rule) gives

* type 1: y = sum_i w_i xi_i, xi_i = f_i / sum f (3.20 with the normalised firings), and
* interval type 2 (``reducer="bmm"``): y = sum_i theta_i zeta_i with
  zeta_i = q f_lo_i / sum f_lo + (1 - q) f_hi_i / sum f_hi (6.204; theta the crisp
  consequents, or the midpoints of the interval ones (lo, hi)); when every lower firing is 0
  the lower part is undefined and zeta_i = f_hi_i / sum f_hi (the BMM reducer's rule,
  smfc_fmi.fuzzy.reducers).

The firing vectors (``firings``, ``firings_lo``, ``firings_hi``, ``zeta``) are vector
expressions of the system's normalised firing outputs, so update laws use them as any other
vector (theta' = -gamma s zeta, 6.212). The output is resolved into scalar expressions at
description time: the plan, the step IR and every backend see the system's firings and an
ordinary dot product that reads the states (``self->x.w[i]`` in C).

Not in this slice (refused with a DescriptionError naming it): first-order consequents as
states, reducers other than bmm with state consequents (the sorting reducers would need the
order of the consequents at run time) and a non-zero ``no_fire`` with state consequents.
Membership-function parameters as states (adaptive antecedents) are describe.antecedents.
"""

from __future__ import annotations

from typing import Any

from ..errors import DescriptionError
from .expr import Expr, Ref, Shaped, where
from .vector import Vec, dot, sum_

#: the IT2 reducer whose output is linear in the consequents through the firings (6.204)
STATE_REDUCERS = ("bmm",)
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


def check_no_fire(system: str, no_fire: float) -> None:
    if no_fire != 0.0:
        raise DescriptionError(f"fuzzy_system[{system}].no_fire", no_fire,
                               "must be 0 with state consequents (sum(w xi) is 0 when no rule fires)")


def it2_consequents(system: str, reducer: str, v: object, n: int) -> Vec:
    """The crisp consequent vector theta of an IT2 system with state consequents: one vector,
    or the midpoints of a pair of vectors (lo, hi)."""
    check_reducer(system, reducer)
    field = f"fuzzy_system[{system}](consequents=...)"
    if isinstance(v, (tuple, list)):
        if len(v) != 2:
            raise DescriptionError(field, len(v), "expected a vector state or a pair (lo, hi)")
        lo, hi = state_vector(f"{field}[0]", v[0], n), state_vector(f"{field}[1]", v[1], n)
        return Vec([0.5 * (a + b) for a, b in zip(lo, hi)])
    return state_vector(field, v, n)


def check_reducer(system: str, reducer: str) -> None:
    """State consequents and adaptive antecedents give the BMM output of 6.204 only."""
    if reducer not in STATE_REDUCERS:
        raise DescriptionError(f"fuzzy_system[{system}].reducer", reducer,
                               f"state consequents and adaptive antecedents need one of "
                               f"{STATE_REDUCERS} (6.204); other reducers with state "
                               "consequents are not yet supported")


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
