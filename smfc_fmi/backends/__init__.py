"""Numeric backends: objects that print the step IR as C in one arithmetic.

``get("float64")`` is the edge where a numeric stops being a string; everything below the CLI
and the public API passes :class:`~smfc_fmi.backends.base.Backend` objects.
"""

from __future__ import annotations

from ..errors import DescriptionError
from .base import Backend
from .fixed import FixedBackend
from .floating import FloatBackend

BACKENDS: dict[str, Backend] = {b.name: b for b in (
    FloatBackend("float64", "double"), FloatBackend("float32", "float"), FixedBackend("q16.16"))}
#: every numeric, in the order the CLI lists them
NUMERICS: tuple[str, ...] = tuple(BACKENDS)
#: the float numerics (host libm / smfc_math.h arithmetic)
FLOAT_NUMERICS: tuple[str, ...] = tuple(n for n, b in BACKENDS.items() if not b.fixed)


def get(numeric: str | Backend) -> Backend:
    """The backend of a numeric name (a backend is returned as it is)."""
    if isinstance(numeric, Backend):
        return numeric
    b = BACKENDS.get(numeric) if isinstance(numeric, str) else None
    if b is None:
        raise DescriptionError("numeric", numeric, f"must be one of {NUMERICS}")
    return b


__all__ = ["BACKENDS", "FLOAT_NUMERICS", "NUMERICS", "Backend", "FixedBackend", "FloatBackend", "get"]
