"""Fuzzy switching blocks of book Chapter 4, built from the description API.

* :func:`fuzzy_sign`: the two-MF replacement of sign (4.1-4.3), equal to sat(s / phi);
* :func:`fuzzy_sign_ed`: the 7 x 7 replacement of sign on (e, de), Table 4.1;
* :func:`fuzzy_boundary_layer`: phi(t) = phi(t - 1) + dphi(t) with dphi from a fuzzy system
  on |s| and the chattering index |du/dt| (4.14-4.15, Table 4.2);
* :func:`incremental_fuzzy_smc`: u(k + 1) = u(k) + du(k), du from Table 4.3 on (s, ds) (4.21);
* :func:`backward_difference`: x_k - x_{k-1} (per sample or per second), the Delta s of Fig. 4.8a;
* :func:`table_4_4_system`: the interval type-2 switching system of Table 4.4 (Section 4.3).

The book gives the rule tables but not the MF breakpoints nor the output singletons; each
function states what it chooses and takes a ``system`` argument to replace it. Every block
lowers to ordinary signals, states and fuzzy systems: no backend code of its own.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from ..errors import DescriptionError
from .checks import positive
from .controller import Controller
from .expr import Expr, ExprLike, Ref, _wrap, abs_, clip
from .fuzzy import FuzzySystem, IT2FuzzySystem, Rule, Variable, grid_rules
from .mf import IT2GaussianMean, LeftShoulder, MembershipFunction, RightShoulder, Triangle

#: the seven labels of Fig. 4.1 and Tables 4.1, from the most negative
LABELS_7 = ("NB", "NM", "NS", "Z", "PS", "PM", "PB")
#: the five labels of Table 4.3 and of Table 4.4, from the most negative
LABELS_5 = ("NB", "NS", "ZO", "PS", "PB")
LABELS_4_4 = ("NB", "N", "Z", "P", "PB")

#: Table 4.1 as printed: rows e = NB..PB, columns as printed (read as de = PB..NB, see
#: :func:`fuzzy_sign_ed_system`); N, Z, P = -1, 0, 1
TABLE_4_1 = (
    ("P", "N", "N", "N", "N", "N", "N"),
    ("P", "P", "N", "N", "N", "N", "N"),
    ("P", "P", "P", "N", "N", "N", "N"),
    ("P", "P", "P", "Z", "N", "N", "N"),
    ("P", "P", "P", "P", "N", "N", "N"),
    ("P", "P", "P", "P", "P", "N", "N"),
    ("P", "P", "P", "P", "P", "P", "N"),
)
#: Table 4.2 (read from the text, the printed table is garbled): rows |s| = small, big;
#: columns chattering index = small, big. Small |s| with chattering widens the layer (PB),
#: a big |s| narrows it (NB, NS), neither keeps it (Z).
TABLE_4_2 = (("Z", "PB"), ("NB", "NS"))
#: Table 4.3 as printed: rows s = NB..ZO..PB, columns ds = PB, PS, ZO, NS, NB
TABLE_4_3 = (
    ("ZO", "PS", "PB", "PB", "PB"),
    ("NS", "ZO", "PS", "PB", "PB"),
    ("NB", "NS", "ZO", "PS", "PB"),
    ("NB", "NB", "NS", "ZO", "PS"),
    ("NB", "NB", "NB", "NS", "ZO"),
)
#: Table 4.4 as printed: rows s = NB..PB, columns Delta s = NB..PB
TABLE_4_4 = (
    ("PB", "P", "PS", "NS", "NS"),
    ("P", "P", "PS", "NS", "NS"),
    ("P", "PS", "Z", "NS", "N"),
    ("PS", "PS", "NS", "N", "N"),
    ("PS", "PS", "N", "N", "NB"),
)
#: output singletons of Table 4.4 (not in the book): seven equally spaced values on [-1, 1]
SINGLETONS_4_4 = {"NB": -1.0, "N": -2 / 3, "NS": -1 / 3, "Z": 0.0, "PS": 1 / 3, "P": 2 / 3, "PB": 1.0}


def _reversed_columns(table: Sequence[Sequence[str]]) -> list[list[str]]:
    """A table printed with its column input from PB to NB, in the declared order NB..PB."""
    return [list(row)[::-1] for row in table]


def partition(labels: Sequence[str], lo: float = -1.0, hi: float = 1.0) -> dict[str, MembershipFunction]:
    """len(labels) >= 2 equally spaced triangles on [lo, hi] (each reaching its neighbours'
    centres), the end ones shoulders: a partition of unity, the layout of Fig. 4.1."""
    n = len(labels)
    if n < 2:
        raise DescriptionError("partition.labels", list(labels), "needs at least two labels")
    step = (hi - lo) / (n - 1)
    c = [lo + i * step for i in range(n)]
    mfs: dict[str, MembershipFunction] = {labels[0]: LeftShoulder(c[0], c[1]),
                                          labels[-1]: RightShoulder(c[-2], c[-1])}
    for i in range(1, n - 1):
        mfs[labels[i]] = Triangle(c[i - 1], c[i], c[i + 1])
    return {lab: mfs[lab] for lab in labels}


def _over(field: str, x: ExprLike, scale: ExprLike) -> Expr:
    """x / scale, or x for a literal scale 1; a literal scale must be > 0 (``field``)."""
    if isinstance(scale, Expr):
        return _wrap(x) / scale
    return _wrap(x) if positive(field, scale) == 1.0 else _wrap(x) / _wrap(scale)


def _scaled(field: str, x: ExprLike, scale: ExprLike) -> Expr:
    """clip(x / scale, -1, 1): an input normalised to the universe [-1, 1] of the blocks."""
    return clip(_over(field, x, scale), -1.0, 1.0)


# -- the two fuzzy replacements of sign (4.1-4.3, Table 4.1) ---------------------------------------
def fuzzy_sign_system(name: str = "fuzzy_sign") -> FuzzySystem:
    """The two-MF system of (4.1)-(4.3): mu_P = clip((s + 1)/2, 0, 1), mu_N = 1 - mu_P, rules
    "s is N -> -1", "s is P -> 1", output (mu_P - mu_N)/(mu_P + mu_N) = sat(s)."""
    return FuzzySystem(name, [Variable("s", (-1.0, 1.0), {
        "N": LeftShoulder(-1.0, 1.0), "P": RightShoulder(-1.0, 1.0)})],
        rules=[Rule(("N",), -1.0), Rule(("P",), 1.0)])


def fuzzy_sign(s: ExprLike, phi: ExprLike = 1.0, system: FuzzySystem | None = None) -> Expr:
    """sz(s / phi) of (4.3): the fuzzy replacement of sign(s) with the boundary layer phi
    (equal to sat(s / phi), the observation the book cites from [6])."""
    return (system or fuzzy_sign_system())(_over("fuzzy_sign.phi", s, phi))


def fuzzy_sign_ed_system(name: str = "fuzzy_sign_ed") -> FuzzySystem:
    """Table 4.1 on (e, de), each on [-1, 1] with the seven triangles of Fig. 4.1 (equally
    spaced: breakpoints are not in the book), outputs N, Z, P = -1, 0, 1, weighted average.

    Orientation (ambiguous in print): the columns are read as de = PB..NB. Then the output is
    sign(e + de) wherever e + de is not 0, and the switching curve lies in quadrants II and IV
    as the text says (as printed, with de = NB..PB, it would run along e = de: unstable)."""
    mfs = partition(LABELS_7)
    return FuzzySystem(name, [Variable("e", (-1.0, 1.0), mfs), Variable("de", (-1.0, 1.0), mfs)],
                       rules=grid_rules(_reversed_columns(TABLE_4_1)),
                       outputs={"N": -1.0, "Z": 0.0, "P": 1.0})


def fuzzy_sign_ed(e: ExprLike, de: ExprLike, e_scale: ExprLike = 1.0, de_scale: ExprLike = 1.0,
                  system: FuzzySystem | None = None) -> Expr:
    """Table 4.1's replacement of sign(s) directly from the error and its rate, normalised
    to the universe: fz(clip(e / e_scale, -1, 1), clip(de / de_scale, -1, 1))."""
    return (system or fuzzy_sign_ed_system())(_scaled("fuzzy_sign_ed.e_scale", e, e_scale),
                                                _scaled("fuzzy_sign_ed.de_scale", de, de_scale))


# -- differences -------------------------------------------------------------------------------
def backward_difference(c: Controller, name: str, x: ExprLike, bounds: tuple[float, float],
                        per_second: bool = True) -> Ref:
    """Signal ``name`` = (x_k - x_{k-1}) / T (``per_second``) or x_k - x_{k-1}, with the state
    ``name_prev`` (x_{-1} = 0, clipped to ``bounds``) updated by x_{k+1, prev} = x_k."""
    prev = c.state(f"{name}_prev", 0.0, bounds, description=f"{name}: the previous sample")
    xv = _wrap(x)
    d = xv - prev
    c.update(prev, xv, method="assign", description="unit delay")
    if per_second:
        return c.signal(name, d / c.sample_time, "backward difference (x_k - x_{k-1}) / T")
    return c.signal(name, d, "backward difference x_k - x_{k-1}")


# -- fuzzy adaptive boundary layer (4.14-4.15, Table 4.2) ------------------------------------------
def boundary_layer_system(name: str = "dphi", nb: float = -1.0, ns: float = -0.25,
                          pb: float = 1.0) -> FuzzySystem:
    """Table 4.2 on (|s|, chattering index), both normalised to [0, 1] with "small" =
    LeftShoulder(0, 1) and "big" = RightShoulder(0, 1); outputs NB, NS, Z, PB = ``nb``,
    ``ns``, 0, ``pb`` (the book gives none: -1, -0.25, 0, 1 by default)."""
    sb = {"small": LeftShoulder(0.0, 1.0), "big": RightShoulder(0.0, 1.0)}
    return FuzzySystem(name, [Variable("abs_s", (0.0, 1.0), sb), Variable("chatter", (0.0, 1.0), sb)],
                       rules=grid_rules([list(r) for r in TABLE_4_2]),
                       outputs={"NB": nb, "NS": ns, "Z": 0.0, "PB": pb})


def fuzzy_boundary_layer(c: Controller, phi: Ref, s: ExprLike, u: ExprLike, *,
                         s_scale: ExprLike, chatter_scale: ExprLike, rate: ExprLike,
                         u_bounds: tuple[float, float],
                         system: FuzzySystem | None = None) -> Ref:
    """The law of the boundary-layer width ``phi`` (a state declared with its bounds, used as
    sat(s / phi) in u, 4.14): phi_{k+1} = clip(phi_k + dphi_k, bounds) (4.15) with

        dphi_k = rate * F(clip(|s_k| / s_scale, 0, 1), clip(G_k / chatter_scale, 0, 1)),
        G_k = |u_k - u_{k-1}| / T  (the chattering index |du/dt| of Fig. 4.6),

    F = :func:`boundary_layer_system` unless ``system`` is given. Declares the state
    ``<phi>_du_prev`` (u_{k-1}, bounds ``u_bounds``) and the signals ``<phi>_du``,
    ``<phi>_chatter``, ``<phi>_rate``; returns dphi."""
    if not isinstance(phi, Ref) or phi.kind != "state":
        raise DescriptionError("fuzzy_boundary_layer.phi", phi, "must be a declared state")
    n = phi.name
    du = backward_difference(c, f"{n}_du", u, u_bounds)
    chatter = c.signal(f"{n}_chatter", abs_(du), "chattering index |du/dt| (Fig. 4.6)")
    f = system or boundary_layer_system(f"{n}_table")
    a = clip(_over("fuzzy_boundary_layer.s_scale", abs_(s), s_scale), 0.0, 1.0)
    g = clip(_over("fuzzy_boundary_layer.chatter_scale", chatter, chatter_scale), 0.0, 1.0)
    d = c.signal(f"{n}_rate", _wrap(rate) * f(a, g),
                 "dphi from |s| and the chattering index (Table 4.2)")
    c.update(phi, phi + d, method="assign", description="phi(t) = phi(t - 1) + dphi(t) (4.15)")
    return d


# -- direct incremental fuzzy SMC (4.20-4.21, Table 4.3) -------------------------------------------
def incremental_system(name: str = "du", values: Sequence[float] = (-1.0, -0.5, 0.0, 0.5, 1.0),
                       ) -> FuzzySystem:
    """Table 4.3 on (s, ds), each on [-1, 1] with five equally spaced triangles NB, NS, ZO,
    PS, PB (the book gives no breakpoints), outputs NB..PB = ``values`` (default -1, -0.5, 0,
    0.5, 1: not in the book). Its columns are printed ds = PB..NB."""
    if len(values) != 5:
        raise DescriptionError("incremental_system.values", list(values), "needs 5 values NB..PB")
    mfs = partition(LABELS_5)
    return FuzzySystem(name, [Variable("s", (-1.0, 1.0), mfs), Variable("ds", (-1.0, 1.0), mfs)],
                       rules=grid_rules(_reversed_columns(TABLE_4_3)),
                       outputs=dict(zip(LABELS_5, values)))


def incremental_fuzzy_smc(c: Controller, name: str, s: ExprLike, ds: ExprLike, *,
                          du_max: ExprLike, bounds: tuple[float, float], initial: float = 0.0,
                          s_scale: ExprLike = 1.0, ds_scale: ExprLike = 1.0,
                          system: FuzzySystem | None = None) -> Ref:
    """The direct incremental SMFC (4.20-4.21): the state ``name`` (the control u_k, clipped
    to ``bounds``) with u_{k+1} = u_k + du_k, du_k = du_max * F(clip(s / s_scale, -1, 1),
    clip(ds / ds_scale, -1, 1)), F = :func:`incremental_system` (Table 4.3). For plants with
    g(x) > 0 and s growing with the state (rule 4.20: s > 0 -> u decreases). Declares the
    signal ``<name>_du``; returns u_k."""
    u = c.state(name, initial, bounds, description="control of the incremental SMFC (4.21)")
    f = system or incremental_system(f"{name}_table")
    du = c.signal(f"{name}_du", _wrap(du_max) * f(_scaled("incremental_fuzzy_smc.s_scale", s, s_scale),
                                           _scaled("incremental_fuzzy_smc.ds_scale", ds, ds_scale)),
                  "du from Table 4.3 on (s, ds)")
    c.update(u, u + du, method="assign", description="u(k+1) = u(k) + du(k) (4.21)")
    return u


# -- the interval type-2 system of Table 4.4 -------------------------------------------------------
def table_4_4_system(name: str = "fz", reducer: str = "sortfree", spread: float = 0.1,
                     sigma: float = 0.3) -> IT2FuzzySystem:
    """Table 4.4 on (s, Delta s) normalised to [-1, 1]: five Gaussians with uncertain mean
    [c - spread, c + spread], centres -1, -0.5, 0, 0.5, 1, exp(-d^2/sigma^2) (6.203), outputs
    :data:`SINGLETONS_4_4`, the sorting-free reducer of Section 4.3 by default (the book gives
    the table and the reducer only: shapes, widths and singletons are chosen)."""
    def var(v: str) -> Variable:
        # Variable accepts IT2 MFs (its annotation names the type-1 base class only)
        terms: dict[str, Any] = {lab: IT2GaussianMean(x - spread, x + spread, sigma, scale="sigma2")
                                 for lab, x in zip(LABELS_4_4, (-1.0, -0.5, 0.0, 0.5, 1.0))}
        return Variable(v, (-1.0, 1.0), terms)
    return IT2FuzzySystem(name, [var("s_n"), var("ds_n")], grid_rules([list(r) for r in TABLE_4_4]),
                          SINGLETONS_4_4, reducer=reducer)


__all__ = [
    "LABELS_4_4", "LABELS_5", "LABELS_7", "SINGLETONS_4_4", "TABLE_4_1", "TABLE_4_2", "TABLE_4_3",
    "TABLE_4_4", "backward_difference", "boundary_layer_system", "fuzzy_boundary_layer",
    "fuzzy_sign", "fuzzy_sign_ed", "fuzzy_sign_ed_system", "fuzzy_sign_system",
    "incremental_fuzzy_smc", "incremental_system", "partition", "table_4_4_system",
]
