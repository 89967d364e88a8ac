"""Array element names: how a vector of the description lives in the plan, C, FMI and CSV.

A vector ``w`` of n elements is n scalar quantities (or signals, or outputs) of the plan named
``w[0]`` ... ``w[n-1]``: 0-based, consecutive in their section and so with consecutive value
references. A small matrix ``P`` of n x m elements is named ``P[0,0]``, ``P[0,1]`` ...
``P[n-1,m-1]`` (row-major, the structured naming convention's ``name[i,j]``). Nothing else
of the plan knows about arrays: every layer that reads scalars reads the elements unchanged,
and one lowering serves every numeric. The element name is

* the FMI variable name (the structured naming convention, FMI 2 and FMI 3) and the CSV column;
* in :func:`caccess` form the C access of a member of the instance, input or output struct
  (``self->x.w[3]``, ``self->x.P[0][1]``: the struct holds one array member ``w[25]`` or
  ``P[2][2]``, :func:`shapes`);
* in :func:`cident` form (``w_3``, ``P_0_1``) the name of every local C value and Python reference name
  derived from it (signals ``sig_w_3``, temporaries ``t_w_3_1``, next states ``n_w_3``).

This module imports only the catalogue and the errors.
"""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Sequence

from .catalog import check_identifier
from .errors import DescriptionError

#: the largest number of elements of one vector
MAX_ELEMENTS = 4096
_INDEX = r"(?:0|[1-9][0-9]*)"
_ELEMENT = re.compile(rf"^(.+)\[({_INDEX}(?:,{_INDEX})?)\]$")


def element(base: str, i: int | tuple[int, ...]) -> str:
    """The name of element ``i`` of vector ``base`` (``base[i]``) or element ``(i, j)`` of a
    matrix (``base[i,j]``)."""
    return f"{base}[{','.join(map(str, i)) if isinstance(i, tuple) else i}]"


def indices(name: str) -> tuple[str, tuple[int, ...]]:
    """(base, indices) of an element name: ``P[0,1]`` -> ("P", (0, 1)); (name, ()) for a scalar."""
    m = _ELEMENT.match(name)
    return (name, ()) if m is None else (m.group(1), tuple(int(k) for k in m.group(2).split(",")))


def split(name: str) -> tuple[str, int | None]:
    """(base, first index) of an element name; (name, None) for a scalar."""
    base, ix = indices(name)
    return (base, ix[0]) if ix else (name, None)


def cident(name: str) -> str:
    """The C identifier of a name: ``w[3]`` -> ``w_3``, ``P[0,1]`` -> ``P_0_1``; a scalar's
    name is its own."""
    base, ix = indices(name)
    return "_".join((base, *map(str, ix)))


def caccess(name: str) -> str:
    """The C access of a struct member: ``w[3]`` as it is, ``P[0,1]`` -> ``P[0][1]``."""
    base, ix = indices(name)
    return base + "".join(f"[{k}]" for k in ix)


def check_name(field: str, name: object) -> str:
    """A scalar identifier or the element name of a vector or matrix with an identifier as base."""
    if not isinstance(name, str):
        return check_identifier(field, name)
    base, ix = indices(name)
    check_identifier(field, base)
    if any(k >= MAX_ELEMENTS for k in ix):
        raise DescriptionError(field, name, f"an index must be below {MAX_ELEMENTS}")
    return name


def shapes(field: str, names: Sequence[str]) -> list[tuple[str, tuple[int, ...]]]:
    """The struct members of a section: (base, shape) per vector ((n,)), matrix ((n, m)) and
    scalar (()), in order. The elements of an array must be consecutive, row-major, numbered
    from 0 and fill their shape, and an array's base name must not also be a scalar's."""
    groups: list[tuple[str, list[tuple[int, ...]]]] = []
    for name in names:
        base, ix = indices(name)
        if ix and groups and groups[-1][0] == base and groups[-1][1]:
            groups[-1][1].append(ix)
        else:
            groups.append((base, [ix] if ix else []))
    out: list[tuple[str, tuple[int, ...]]] = []
    seen: set[str] = set()
    for base, ixs in groups:
        dims = {len(ix) for ix in ixs}
        shape = tuple(max(ix[d] for ix in ixs) + 1 for d in range(min(dims))) if ixs else ()
        if base in seen or len(dims) > 1 or (
                ixs and ixs != list(itertools.product(*map(range, shape)))):
            bad = element(base, ixs[0]) if ixs else base
            raise DescriptionError(field, bad, "the elements of a vector or matrix must be "
                                   "consecutive, row-major, numbered from 0, with a base name "
                                   "of its own")
        seen.add(base)
        out.append((base, shape))
    return out


def layout(field: str, names: Sequence[str]) -> list[tuple[str, int]]:
    """:func:`shapes` as (base, number of elements), 0 for a scalar."""
    return [(base, math.prod(shape) if shape else 0) for base, shape in shapes(field, names)]


def has_arrays(names: Sequence[str]) -> bool:
    """True when one of ``names`` is a vector or matrix element."""
    return any(indices(n)[1] for n in names)
