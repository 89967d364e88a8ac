"""The interval type-2 feedback-error-learning (FEL) controller of the book's Section 6.5-6.6
(Fig. 6.4, 6.203-6.219) as one block: a PD part in parallel with an adaptive IT2 TSK system
whose consequents, uncertain-mean centres and spreads are controller states, all learning by
the sliding-mode laws driven by sgn(u_f).

Everything is declared with the ordinary description API (states, vector signals, Euler
laws; the grades and firings by describe.antecedents), so the reference, C float64/float32,
Q16.16, FMU and target paths run it with no code of their own.

Structure (x_e = e, x_de = de; I terms on e, J on de, rule (i, j) = grid_rules row i,
column j, index k = i J + j):

* u_f = kP e + kD de (6.6.1; the caller gives e = x_d - x and de);
* grades (6.203) of IT2 Gaussians with uncertain mean [m1, m2] and spread sigma in the
  book's form exp(-(x - m)^2 / sigma^2) (``scale="sigma2"`` of the catalogue's it2_gmean
  kind: k = 1/sigma^2); lower/upper firings the products of lower/upper grades;
* u_n = sum_k theta_k zeta_k, zeta_k = q h_lo_k + (1 - q) h_hi_k (6.204, 6.205: the
  normalised lower and upper firings, describe.antecedents.zeta), u_c = u_f - u_n (the
  returned control).

Learning (forward Euler at the controller's T, every law driven by sgn(u_f), sign(0) = 0):

* centres, 6.212-6.215: dm1 = dm2 = -beta1 sigma^2 / (x - c) sgn(u_f), c = (m1 + m2)/2;
* spreads, 6.216-6.217: dsigma = -beta2 sigma^3 / (x - c)^2 sgn(u_f);
* consequents, 6.218: dtheta = -zeta / (zeta^T zeta) beta sgn(u_f);
* learning rate, 6.219: dbeta = gamma |u_f| - gamma nu beta.

Interpretations of the garbled print (each one stated here, once):

1. 6.212 and 6.213 (and 6.214, 6.215) print the same right-hand side for the lower and the
   upper centre: both endpoints move by the same rate, so the width of the uncertain mean
   never changes. The adapted state is therefore the mid centre c (``centres``), with m1 =
   c - w, m2 = c + w and w fixed; the denominator "x - m1/2 - m2/2" is x - c, as in the
   proof's zeta_ij = exp(-((e - c1i)/sigma1i)^2 - ((de - c2j)/sigma2j)^2).
2. beta1 (centres) and beta2 (spreads) are constant learning rates (block arguments); the
   adaptive rate of 6.219 is the beta of the consequent law 6.218 (the proof's Lyapunov
   function writes it alpha: the same quantity).
3. 6.218's denominator "sum_i sum_j (zeta_ij)^2" is zeta^T zeta of the zeta of 6.204 (the
   spec: -zeta / (zeta^T zeta) beta sgn(u_f)); it is >= 1/(I J) whenever a rule fires
   (sum zeta = 1), so 1/(zeta^T zeta) is taken as min(that, I J) and 0 when nothing fires.
4. The guard of the vanishing denominators (ONE rule, the same in every backend because it
   is an expression): x - c is replaced by d_g = sign+(x - c) max(|x - c|, delta), sign+(0)
   = +1, i.e. d_g = where(x - c >= 0, max(x - c, delta), min(x - c, -delta)); the spread
   law uses d_g^2. So |dc| <= beta1 sigma^2 / delta and |dsigma| <= beta2 sigma^3 / delta^2.
5. 6.207 "stopping the adaptation law whenever it does not satisfy" the bounds: every state's
   Euler step is clipped to its box (centres [c_lo, c_hi], spreads [B_sigma_m, B_sigma]), so
   a parameter whose step would leave the box stops on its bound and stays there while the
   law pushes outwards. The consequents and beta are clipped to their bounds the same way.

Cost (Q16.16 on the Cortex-M3, one loop of 3 x 3 rules ~10.7 k cycles): one division per
MF gives both of its reciprocals, Dn = -1/(sigma^2 d_g) (clipped to +-1/(sigma_min^2 delta),
its true range), -1/sigma^2 = Dn d_g and 1/d_g = -Dn sigma^2; zeta takes two divisions and
no rule firing (describe.antecedents.grid_zeta: the grid's firings are products, so their
sums are products of the grade sums); the Euler steps are written x_{k+1} = clip(x_k +
(T rate)_k) with T folded into the constant coefficients (``method="assign"``), each
constant multiplied last (a literal factor keeps 31 significant bits in Q formats).

Defaults (the book gives no numbers for this part): terms evenly spaced over each input's
range, uncertain-mean half-width w = ``spread`` times the spacing, sigma0 = the spacing (a
neighbour's grade e^-1), spread bounds [sigma0 / 2, 2 sigma0] (``sigma_bounds``), centre
bounds the input's range (6.207's B_m), theta in [-theta_max, theta_max], beta in
[0, beta_max].
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from ..errors import DescriptionError
from . import antecedents as ante
from .checks import finite, identifier, interval, nonnegative, positive
from .controller import Controller
from .expr import Expr, ExprLike, Ref, _wrap, abs_, clip, maximum, minimum, sign, where
from .fuzzy import IT2FuzzySystem, Variable, grid_rules
from .mf import IT2GaussianMean
from .vector import Vec, dot

#: the inputs of the fuzzy part (6.6.2): the error and its derivative
INPUTS = ("e", "de")


@dataclass(frozen=True)
class FELInput:
    """The adaptive antecedents of one input: the mid centres and spreads (states) and the
    fixed half-width of the uncertain means (m1 = c - width, m2 = c + width)."""

    centres: Vec
    sigma: Vec
    width: float
    centre_bounds: tuple[float, float]
    sigma_bounds: tuple[float, float]


@dataclass(frozen=True)
class FEL:
    """What :func:`fel_it2` declared: ``u`` the control u_c = u_f - u_n (a signal), the PD
    part ``u_f``, the fuzzy part ``u_n``, ``zeta`` (6.204), the states ``theta`` (rule
    consequents, grid order), ``beta`` (6.219) and ``inputs`` (antecedents of e and de), and
    the IT2 ``system`` (its MF parameters are the states); ``e``, ``de`` the input signals."""

    u: Ref
    e: Ref
    de: Ref
    u_f: Ref
    u_n: Ref
    zeta: Vec
    theta: Vec
    beta: Ref
    inputs: tuple[FELInput, FELInput]
    system: IT2FuzzySystem


def _layout(field: str, rng: tuple[float, float], n: int, spread: float,
            sigma: float | None) -> tuple[list[float], float, float]:
    """Centres evenly over ``rng``, the half-width of the uncertain mean and sigma0."""
    lo, hi = interval(f"{field}_range", rng)
    if isinstance(n, bool) or not isinstance(n, int) or not 2 <= n <= 9:
        raise DescriptionError(f"{field}_terms", n, "must be an integer in [2, 9]")
    step = (hi - lo) / (n - 1)
    s0 = step if sigma is None else positive(f"{field}_sigma", sigma)
    return [lo + step * i for i in range(n)], spread * step, s0


def _guarded(d: Any, delta: float) -> Any:
    """The one guard rule of the vanishing denominators (interpretation 4)."""
    return where(d >= 0.0, maximum(d, delta), minimum(d, -delta))


def _inside(v: Expr, lo: float, hi: float) -> Expr:
    """1 if lo <= v <= hi else 0."""
    return (v >= lo) * (v <= hi)


def fel_it2(c: Controller, name: str, e: ExprLike, de: ExprLike, *,
            kp: float, kd: float,
            e_range: tuple[float, float], de_range: tuple[float, float],
            terms: tuple[int, int] = (3, 3), spread: float = 0.1,
            sigma: tuple[float | None, float | None] = (None, None),
            sigma_bounds: tuple[float, float] = (0.5, 2.0),
            q: float = 0.5, beta1: float = 0.0, beta2: float = 0.0,
            gamma: float = 1.0, nu: float = 0.0, beta0: float = 0.0, beta_max: float = 100.0,
            theta_max: float = 10.0, delta: float = 0.05) -> FEL:
    """Declare the IT2 FEL controller ``name`` on error ``e`` and its derivative ``de``
    (Section 6.5-6.6; the module docstring states every equation and interpretation).

    ``kp``, ``kd``: PD gains; ``e_range``, ``de_range``: the universes the I x J = ``terms``
    MFs are spread over; ``spread``: uncertain-mean half-width / spacing; ``sigma``: initial
    spreads per input (None: the spacing); ``sigma_bounds``: factors of sigma0 giving
    [B_sigma_m, B_sigma] (6.207); ``q`` of 6.204; ``beta1``, ``beta2``: centre and spread
    rates (0: fixed antecedents); ``gamma``, ``nu``, ``beta0``, ``beta_max``: the learning
    rate law 6.219, its start and bound; ``theta_max``: consequent bound; ``delta``: the
    denominator guard. Returns the :class:`FEL` handle; ``handle.u`` is the control u_c.
    """
    identifier("fel_it2.name", name)
    f = f"fel_it2[{name}]"
    kp, kd = finite(f"{f}.kp", kp), finite(f"{f}.kd", kd)
    for k, v in (("beta1", beta1), ("beta2", beta2), ("gamma", gamma), ("nu", nu),
                 ("beta0", beta0)):
        nonnegative(f"{f}.{k}", v)
    positive(f"{f}.delta", delta)
    positive(f"{f}.theta_max", theta_max)
    if not 0.0 <= finite(f"{f}.q", q) <= 1.0:
        raise DescriptionError(f"{f}.q", q, "must be in [0, 1]")
    if not 0.0 <= finite(f"{f}.spread", spread) < 0.5:
        raise DescriptionError(f"{f}.spread", spread, "must be in [0, 0.5) (of the spacing)")
    b_lo, b_hi = interval(f"{f}.sigma_bounds", sigma_bounds)
    if not 0.0 < b_lo <= 1.0 <= b_hi:
        raise DescriptionError(f"{f}.sigma_bounds", sigma_bounds,
                               "factors of sigma0 with 0 < lo <= 1 <= hi")
    if not 0.0 <= beta0 <= positive(f"{f}.beta_max", beta_max):
        raise DescriptionError(f"{f}.beta0", beta0, f"must be in [0, beta_max = {beta_max}]")
    if not (isinstance(terms, Sequence) and len(terms) == 2):
        raise DescriptionError(f"{f}.terms", terms, "expected (I, J)")
    if not (isinstance(sigma, Sequence) and len(sigma) == 2):
        raise DescriptionError(f"{f}.sigma", sigma, "expected one initial spread per input")
    T = c.sample_time
    xs = (c.signal(f"{name}_e", _wrap(e, f"{f}.e")), c.signal(f"{name}_de", _wrap(de, f"{f}.de")))
    u_f = c.signal(f"{name}_uf", kp * xs[0] + kd * xs[1], "u_f = kP e + kD de (6.6.1)")
    sgn = c.signal(f"{name}_sgn", sign(u_f), "sgn(u_f), every law's driver (6.212-6.218)")

    declared: list[FELInput] = []
    variables = []
    for tag, rng, n, s in zip(INPUTS, (e_range, de_range), terms, sigma):
        centres, w, s0 = _layout(f"{f}.{tag}", rng, n, spread, s)
        sb = (b_lo * s0, b_hi * s0)
        cs = c.state(f"{name}_c{tag}", centres, rng, shape=(n,),
                     description=f"mid centres of the {tag} terms (6.203, 6.212-6.215)")
        sg = c.state(f"{name}_s{tag}", s0, sb, shape=(n,),
                     description=f"spreads of the {tag} terms (6.203, 6.216-6.217)")
        declared.append(FELInput(cs, sg, w, (float(rng[0]), float(rng[1])), sb))
        mfs: dict[str, Any] = {f"{tag}{i}": IT2GaussianMean(cs[i] - w, cs[i] + w, sg[i],
                                                            scale="sigma2") for i in range(n)}
        variables.append(Variable(tag, rng, mfs))
    n_e, n_de = terms
    fs = IT2FuzzySystem(f"{name}_fs", variables, grid_rules([[None] * n_de] * n_e),
                        reducer="bmm", q=q)
    theta = c.state(f"{name}_theta", 0.0, (-theta_max, theta_max), shape=(n_e * n_de,),
                    description="rule consequents theta_ij (6.204)")
    beta = c.state(f"{name}_beta", beta0, (0.0, beta_max),
                   description="adaptive learning rate (6.219)")

    lows, highs = [], []
    for x, tag, d in zip(xs, INPUTS, declared):
        dist, dn = _distances(c, name, tag, x, d, delta)
        nk = dn * _guarded(dist, delta)  # -1/sigma^2 (6.203)
        pairs = [ante.gmean_grades_mid(a, d.width, k) for a, k in zip(dist, nk)]
        lows.append(c.signal(f"{name}_glo{tag}", Vec([p[0] for p in pairs]),
                             f"lower grades of {tag} (6.203)"))
        highs.append(c.signal(f"{name}_ghi{tag}", Vec([p[1] for p in pairs]),
                              f"upper grades of {tag} (6.203)"))
        _antecedent_laws(c, tag, d, dn, sgn, beta1 * T, beta2 * T)
    zeta = c.signal(f"{name}_zeta", ante.grid_zeta(lows, highs, q),
                    "zeta of 6.204 (rule firings: products of the grades, 6.203)")
    u_n = c.signal(f"{name}_un", dot(theta, zeta), "u_n = sum theta zeta (6.204)")
    u = c.signal(f"{name}_u", u_f - u_n, "u_c = u_f - u_n (Fig. 6.4)")

    zz = dot(zeta, zeta)
    r_zz = minimum(where(zz > 0.0, 1.0 / zz, 0.0), float(n_e * n_de))
    step = c.signal(f"{name}_step", ((-T) * beta) * sgn * r_zz,
                    "-T beta sgn(u_f) / (zeta^T zeta) (6.218)")
    c.update(theta, theta + zeta * step, method="assign",
             description="dtheta = -zeta/(zeta^T zeta) beta sgn(u_f) (6.218), Euler")
    c.update(beta, beta + (T * gamma) * abs_(u_f) - (T * gamma * nu) * beta, method="assign",
             description="dbeta = gamma |u_f| - gamma nu beta (6.219), Euler")
    return FEL(u=u, e=xs[0], de=xs[1], u_f=u_f, u_n=u_n, zeta=zeta, theta=theta, beta=beta,
               inputs=(declared[0], declared[1]), system=fs)


def _distances(c: Controller, name: str, tag: str, x: Any, d: FELInput,
               delta: float) -> tuple[Vec, Vec]:
    """x - c per term and Dn = -1/(sigma^2 d_g), the one division per MF (module docstring)."""
    dist = c.signal(f"{name}_dist{tag}", x - d.centres, f"{tag} - c (6.212-6.217)")
    cap = 1.0 / (d.sigma_bounds[0] ** 2 * delta)  # |Dn| <= cap: the clip gives its interval
    dn = c.signal(f"{name}_dn{tag}", Vec([
        clip(-1.0 / ((s * s) * _guarded(a, delta)), -cap, cap) for a, s in zip(dist, d.sigma)]),
        "-1 / (sigma^2 d_g), d_g the guarded x - c")
    return dist, dn


def _antecedent_laws(c: Controller, tag: str, d: FELInput, dn: Vec, sgn: Expr,
                     b1: float, b2: float) -> None:
    """6.212-6.217 (T folded into b1 = T beta1, b2 = T beta2) with the guard (interpretation
    4); the states' clips stop them at the bounds of 6.207 (interpretation 5)."""
    if b1 == 0.0 and b2 == 0.0:
        c.update(d.centres, d.centres, method="assign", description="fixed centres (beta1 = 0)")
        c.update(d.sigma, d.sigma, method="assign", description="fixed spreads (beta2 = 0)")
        return
    ig = dn * (d.sigma * d.sigma)  # -1 / d_g
    u = (d.sigma * d.sigma) * (ig * sgn)  # -sigma^2 sgn(u_f) / d_g
    c.update(d.centres, d.centres + b1 * u, method="assign",
             description="dc = -beta1 sigma^2 / (x - c) sgn(u_f) (6.212-6.215), Euler")
    c.update(d.sigma, d.sigma + (-b2) * ((d.sigma * ig) * u), method="assign",
             description="dsigma = -beta2 sigma^3 / (x - c)^2 sgn(u_f) (6.216-6.217), Euler")
