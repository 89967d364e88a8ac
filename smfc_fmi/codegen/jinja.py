"""The one jinja2 environment of the project: every template (controller, FMU, LPC1768) is
loaded from the templates root through it, with the same settings."""

from __future__ import annotations

from collections.abc import Sequence
from functools import cache
from typing import Any

import jinja2

from ..backends.base import comment
from ..elements import cident, layout
from ..paths import templates_dir


def struct_members(members: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """The members of a generated struct from its quantities (dicts with ``name`` and
    ``comment``), in order: a scalar as it is, the elements ``w[0]`` ... ``w[n-1]`` of a vector
    as one array member ``w[n]`` (their comment once when they share it, else each distinct
    one in element order)."""
    out: list[dict[str, Any]] = []
    k = 0
    for base, n in layout("struct", [m["name"] for m in members]):
        if n == 0:
            out.append(members[k])
            k += 1
            continue
        notes = list(dict.fromkeys(m["comment"] for m in members[k:k + n] if m["comment"]))
        text = notes[0] if len(notes) == 1 else f"per element: {'; '.join(notes)}" if notes else ""
        out.append({"name": f"{base}[{n}]", "comment": text})
        k += n
    return out


@cache
def environment() -> jinja2.Environment:
    """The cached environment: loader at the templates root (names like ``fmu/x.j2``), strict
    undefined variables, trailing newlines kept, block tags trimmed, no autoescaping; the
    filter ``cident`` gives the C identifier of a (vector element) name: ``w[3]`` -> ``w_3``."""
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(templates_dir())),
                             undefined=jinja2.StrictUndefined, keep_trailing_newline=True,
                             trim_blocks=True, lstrip_blocks=True, autoescape=False)
    env.filters["cident"] = cident
    env.filters["struct_members"] = struct_members
    return env


__all__ = ["comment", "environment", "struct_members"]
