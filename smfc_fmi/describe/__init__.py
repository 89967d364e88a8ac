"""The description layer: validated, immutable building blocks of a controller."""

from .adaptive import adaptive_gain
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
from .fuzzy_blocks import (
    backward_difference,
    fuzzy_boundary_layer,
    fuzzy_sign,
    fuzzy_sign_ed,
    incremental_fuzzy_smc,
    table_4_4_system,
)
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
from .smc import linear_surface, switching

__all__ = [
    "Controller", "adaptive_gain", "FuzzySystem", "IT2FuzzySystem", "IT2MamdaniSystem", "Linear",
    "MamdaniSystem", "Not", "Rule", "Variable",
    "grid_rules", "IT2Elliptic", "IT2GaussianMean", "IT2GaussianSigma", "IT2TriangleCentre",
    "IT2TriangleWidth",
    "Bell", "Gaussian", "LeftShoulder", "RightShoulder", "Sigmoid", "Trapezoid", "Triangle",
    "linear_surface", "switching",
    "backward_difference", "fuzzy_boundary_layer", "fuzzy_sign", "fuzzy_sign_ed",
    "incremental_fuzzy_smc", "table_4_4_system",
    "abs_", "clip", "cos", "exp", "maximum", "minimum", "sat", "sign", "sin", "sqrt", "tanh",
    "atan2", "eq", "floor", "ge", "gt", "le", "log", "lt", "ne", "pow", "power", "quantise",
    "round_", "spow", "where",
]
