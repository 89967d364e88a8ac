"""Array element names: how a vector of the description lives in the plan, C, FMI and CSV.

A vector ``w`` of n elements is n scalar quantities (or signals, or outputs) of the plan named
``w[0]`` ... ``w[n-1]``: 0-based, consecutive in their section and so with consecutive value
references. Nothing else of the plan knows about arrays: every layer that reads scalars reads
the elements unchanged, and one lowering serves every numeric. The element name is

* the FMI variable name (the structured naming convention, FMI 2 and FMI 3) and the CSV column;
* the C access of a member of the instance, input or output struct (``self->x.w[3]``: the
  struct holds one array member ``w[25]``, :func:`layout`);
* in :func:`cident` form (``w_3``) the name of every local C value and Python reference name
  derived from it (signals ``sig_w_3``, temporaries ``t_w_3_1``, next states ``n_w_3``).

This module imports only the catalogue and the errors.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

from .catalog import check_identifier
from .errors import DescriptionError

#: the largest number of elements of one vector
MAX_ELEMENTS = 4096
_ELEMENT = re.compile(r"^(.+)\[(0|[1-9][0-9]*)\]$")


def element(base: str, i: int) -> str:
    """The name of element ``i`` of vector ``base``: ``base[i]``."""
    return f"{base}[{i}]"


def split(name: str) -> tuple[str, int | None]:
    """(base, index) of an element name; (name, None) for a scalar."""
    m = _ELEMENT.match(name)
    return (name, None) if m is None else (m.group(1), int(m.group(2)))


def cident(name: str) -> str:
    """The C identifier of a name: ``w[3]`` -> ``w_3``; a scalar's name is its own."""
    base, i = split(name)
    return name if i is None else f"{base}_{i}"


def check_name(field: str, name: object) -> str:
    """A scalar identifier or the element name of a vector with an identifier as base."""
    if not isinstance(name, str):
        return check_identifier(field, name)
    base, i = split(name)
    check_identifier(field, base)
    if i is not None and i >= MAX_ELEMENTS:
        raise DescriptionError(field, name, f"an index must be below {MAX_ELEMENTS}")
    return name


def layout(field: str, names: Sequence[str]) -> list[tuple[str, int]]:
    """The struct members of a section: (base, n) per vector (n elements) and (name, 0) per
    scalar, in order. The elements of a vector must be consecutive and numbered 0..n-1, and a
    vector's base name must not also be a scalar's."""
    out: list[tuple[str, int]] = []
    seen: set[str] = set()
    for name in names:
        base, i = split(name)
        if i is not None and i > 0 and out and out[-1] == (base, i):
            out[-1] = (base, i + 1)
            continue
        if base in seen or (i is not None and i > 0):
            raise DescriptionError(field, name, "the elements of a vector must be consecutive, "
                                   "numbered from 0, with a base name of its own")
        seen.add(base)
        out.append((base, 0 if i is None else 1))
    return out


def has_arrays(names: Sequence[str]) -> bool:
    """True when one of ``names`` is a vector element."""
    return any(split(n)[1] is not None for n in names)
