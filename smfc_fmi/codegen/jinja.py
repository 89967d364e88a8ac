"""The one jinja2 environment of the project: every template (controller, FMU, LPC1768) is
loaded from the templates root through it, with the same settings."""

from __future__ import annotations

from functools import cache

import jinja2

from ..backends.base import comment
from ..paths import templates_dir


@cache
def environment() -> jinja2.Environment:
    """The cached environment: loader at the templates root (names like ``fmu/x.j2``), strict
    undefined variables, trailing newlines kept, block tags trimmed, no autoescaping."""
    return jinja2.Environment(loader=jinja2.FileSystemLoader(str(templates_dir())),
                              undefined=jinja2.StrictUndefined, keep_trailing_newline=True,
                              trim_blocks=True, lstrip_blocks=True, autoescape=False)


__all__ = ["comment", "environment"]
