"""The one jinja2 environment of the project: every template (controller, FMU, LPC1768) is
loaded from the templates root through it, with the same settings."""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import cache
from typing import Any

import jinja2

from ..backends.base import comment
from ..elements import caccess, cident, shapes
from ..paths import templates_dir


def struct_members(members: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """The members of a generated struct from its quantities (dicts with ``name`` and
    ``comment``), in order: a scalar as it is, the elements ``w[0]`` ... ``w[n-1]`` of a vector
    as one array member ``w[n]``, those of an n x m matrix as ``P[n][m]`` (their comment once
    when they share it, else each distinct one in element order)."""
    out: list[dict[str, Any]] = []
    k = 0
    for base, shape in shapes("struct", [m["name"] for m in members]):
        n = math.prod(shape)
        if not shape:
            out.append(members[k])
            k += 1
            continue
        notes = list(dict.fromkeys(m["comment"] for m in members[k:k + n] if m["comment"]))
        text = notes[0] if len(notes) == 1 else f"per element: {'; '.join(notes)}" if notes else ""
        out.append({"name": base + "".join(f"[{d}]" for d in shape), "comment": text})
        k += n
    return out


@cache
def environment() -> jinja2.Environment:
    """The cached environment: loader at the templates root (names like ``fmu/x.j2``), strict
    undefined variables, trailing newlines kept, block tags trimmed, no autoescaping; the
    filter ``cident`` gives the C identifier of a (vector element) name: ``w[3]`` -> ``w_3``,
    ``caccess`` the access of a struct member: ``P[0,1]`` -> ``P[0][1]``."""
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(templates_dir())),
                             undefined=jinja2.StrictUndefined, keep_trailing_newline=True,
                             trim_blocks=True, lstrip_blocks=True, autoescape=False)
    env.filters["cident"] = cident
    env.filters["caccess"] = caccess
    env.filters["struct_members"] = struct_members
    return env


__all__ = ["comment", "environment", "struct_members"]
