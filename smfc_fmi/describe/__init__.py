"""The description layer: validated, immutable building blocks of a controller."""

from .adaptive import adaptive_gain, parameter_estimates
from .adaptive_fuzzy_smc import (
    direct_adaptive_fuzzy_smc,
    fuzzy_estimate,
    fuzzy_switching_gains,
    indirect_adaptive_fuzzy_smc,
    pi_switching,
    terminal_adaptive_fuzzy_smc,
    terminal_surface,
    zero_mf,
)
from .automaton import automaton_smc
from .controller import Controller
from .expr import (
    abs_,
    atan2,
    clip,
    cos,
    eq,
    exp,
    floor,
    ge,
    gt,
    le,
    log,
    lt,
    maximum,
    minimum,
    ne,
    pow,
    power,
    quantise,
    round_,
    sat,
    sign,
    sin,
    spow,
    sqrt,
    tanh,
    where,
)
from .fel import FEL, fel_it2
from .fuzzy import (
    FuzzySystem,
    IT2FuzzySystem,
    IT2MamdaniSystem,
    Linear,
    MamdaniSystem,
    Not,
    Rule,
    Variable,
    grid_rules,
)
from .fuzzy_adaptive import FirstOrder
from .fuzzy_blocks import (
    backward_difference,
    fuzzy_boundary_layer,
    fuzzy_sign,
    fuzzy_sign_ed,
    incremental_fuzzy_smc,
    table_4_4_system,
)
from .gradient import antecedent_tuning, derivative
from .least_squares import LeastSquares, least_squares_law
from .matrix import Mat, matmul, matrix, outer, trace, transpose
from .mf import (
    Bell,
    Gaussian,
    IT2Elliptic,
    IT2GaussianMean,
    IT2GaussianSigma,
    IT2TriangleCentre,
    IT2TriangleWidth,
    LeftShoulder,
    RightShoulder,
    Sigmoid,
    Trapezoid,
    Triangle,
)
from .references import sinusoid
from .smc import (
    integral_surface,
    linear_surface,
    surface_coefficients,
    switching,
    time_varying_surface,
)
from .vector import Vec, dot, matvec, norm, sum_, vector

__all__ = [
    "Controller", "adaptive_gain", "FuzzySystem", "IT2FuzzySystem", "IT2MamdaniSystem", "Linear",
    "MamdaniSystem", "Not", "Rule", "Variable",
    "grid_rules", "IT2Elliptic", "IT2GaussianMean", "IT2GaussianSigma", "IT2TriangleCentre",
    "IT2TriangleWidth",
    "Bell", "Gaussian", "LeftShoulder", "RightShoulder", "Sigmoid", "Trapezoid", "Triangle",
    "linear_surface", "switching", "sinusoid", "integral_surface", "surface_coefficients",
    "time_varying_surface",
    "parameter_estimates",
    "backward_difference", "fuzzy_boundary_layer", "fuzzy_sign", "fuzzy_sign_ed",
    "incremental_fuzzy_smc", "table_4_4_system", "automaton_smc",
    "abs_", "clip", "cos", "exp", "maximum", "minimum", "sat", "sign", "sin", "sqrt", "tanh",
    "atan2", "eq", "floor", "ge", "gt", "le", "log", "lt", "ne", "pow", "power", "quantise",
    "round_", "spow", "where",
    "FEL", "fel_it2", "antecedent_tuning", "derivative",
    "direct_adaptive_fuzzy_smc", "fuzzy_estimate", "fuzzy_switching_gains",
    "indirect_adaptive_fuzzy_smc", "pi_switching", "terminal_adaptive_fuzzy_smc",
    "terminal_surface", "zero_mf",
    "LeastSquares", "least_squares_law", "Mat", "matmul", "matrix", "outer", "trace", "transpose",
    "Vec", "dot", "matvec", "norm", "sum_", "vector", "FirstOrder",
]
