"""Small validators shared by the description classes; each names the field and the value."""

from __future__ import annotations

import math

from ..catalog import check_identifier
from ..errors import DescriptionError


def finite(field: str, value: object) -> float:
    """A finite real number (bools, strings, NaN and infinities are rejected)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise DescriptionError(field, value, "expected a real number")
    v = float(value)
    if not math.isfinite(v):
        raise DescriptionError(field, value, "must be finite (NaN and infinity are not allowed)")
    return v


def positive(field: str, value: object) -> float:
    v = finite(field, value)
    if v <= 0.0:
        raise DescriptionError(field, value, "must be > 0")
    return v


def nonnegative(field: str, value: object) -> float:
    v = finite(field, value)
    if v < 0.0:
        raise DescriptionError(field, value, "must be >= 0")
    return v


def identifier(field: str, value: object) -> str:
    """A name usable as a C identifier and an FMI variable name (the catalogue's rule)."""
    return check_identifier(field, value)


def interval(field: str, value: object) -> tuple[float, float]:
    """A closed interval (lo, hi) with lo < hi, both finite."""
    if not isinstance(value, (tuple, list)) or len(value) != 2:
        raise DescriptionError(field, value, "expected a pair (lo, hi)")
    lo, hi = finite(f"{field}[0]", value[0]), finite(f"{field}[1]", value[1])
    if not lo < hi:
        raise DescriptionError(field, value, "needs lo < hi")
    return lo, hi
