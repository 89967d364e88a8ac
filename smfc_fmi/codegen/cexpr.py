"""Expression trees and numbers printed as C for one numeric.

Every binary operation is parenthesised exactly like :func:`smfc_fmi.reference.model.py_expr`,
so the float64 C evaluates the same operations in the same order as the reference model.
Literals are exact: doubles print with ``repr`` and floats with numpy's shortest round-trip
float32 repr and an ``f`` suffix (never ``%f``-style formatting).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping

import numpy as np

from ..errors import DescriptionError

#: numeric -> C type of its values (smfc_real; "q16.16": smfc_q raw fixed-point values, numeric.py)
C_TYPES: dict[str, str] = {"float64": "double", "float32": "float", "q16.16": "int32_t"}

_BIN = {"add": "+", "sub": "-", "mul": "*", "div": "/"}
_FN = {"abs": "smfc_abs_f", "sign": "smfc_sign_f", "sat": "smfc_sat_f", "sin": "smfc_sin_f",
       "cos": "smfc_cos_f", "exp": "smfc_exp_f", "tanh": "smfc_tanh_f", "sqrt": "smfc_sqrt_f",
       "min": "smfc_min_f", "max": "smfc_max_f", "clip": "smfc_clip_f"}
_ARITY = {"abs": 1, "sign": 1, "sat": 1, "sin": 1, "cos": 1, "exp": 1, "tanh": 1, "sqrt": 1,
          "min": 2, "max": 2, "clip": 3}

#: how each reference kind is read inside <name>_step (self, in are its arguments)
STEP_ACCESS: dict[str, str] = {"in": "in->{}", "param": "self->p.{}", "state": "self->x.{}",
                               "sig": "sig_{}"}


def check_numeric(numeric: str) -> str:
    """``numeric`` if supported, else :class:`DescriptionError`."""
    if numeric not in C_TYPES:
        raise DescriptionError("numeric", numeric, f"must be one of {tuple(C_TYPES)}")
    return numeric


def c_literal(value: float | int | str, numeric: str) -> str:
    """An exact C literal of ``numeric`` (``"inf"``/``"-inf"`` plan strings give HUGE_VAL)."""
    check_numeric(numeric)
    v = float(value)
    if math.isnan(v):
        raise DescriptionError("literal", value, "NaN has no C literal")
    if math.isinf(v):
        huge = "HUGE_VAL" if numeric == "float64" else "HUGE_VALF"
        return huge if v > 0 else f"(-{huge})"
    if numeric == "float64":
        text = repr(v)
    else:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            f = np.float32(v)
        if not np.isfinite(f):
            raise DescriptionError("literal", value, "overflows float32")
        text = str(f)
    if not any(ch in text for ch in ".en"):
        text += ".0"
    if numeric == "float32":
        text += "f"
    return f"({text})" if text.startswith("-") else text


def c_expr(tree: list, numeric: str, access: Mapping[str, str] = STEP_ACCESS) -> str:
    """C source of an expression tree; ``access`` maps ref kinds to format strings."""
    k = tree[0]
    if k == "num":
        return c_literal(tree[1], numeric)
    if k in ("in", "param", "state", "sig"):
        return access[k].format(tree[1])
    if k in _BIN and len(tree) == 3:
        return f"({c_expr(tree[1], numeric, access)} {_BIN[k]} {c_expr(tree[2], numeric, access)})"
    if k == "neg" and len(tree) == 2:
        return f"(-{c_expr(tree[1], numeric, access)})"
    if k in _FN and len(tree) == _ARITY[k] + 1:
        return f"{_FN[k]}({', '.join(c_expr(a, numeric, access) for a in tree[1:])})"
    raise DescriptionError("expression.op", k, "unknown operator or wrong arity for the C backend")


def refs(tree: list, kind: str) -> set[str]:
    """Names of the ``kind`` references (in, param, state, sig) inside an expression tree."""
    k = tree[0]
    if k == kind:
        return {tree[1]}
    if k == "num" or k in STEP_ACCESS:
        return set()
    out: set[str] = set()
    for a in tree[1:]:
        if isinstance(a, list):
            out |= refs(a, kind)
    return out
