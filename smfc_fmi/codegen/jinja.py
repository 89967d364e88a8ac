"""The one jinja2 environment of the project (every template under templates/)."""

from __future__ import annotations

from functools import cache

import jinja2

from ..backends.base import comment
from ..paths import templates_dir

__all__ = ["comment", "environment"]


@cache
def environment() -> jinja2.Environment:
    """Strict (undefined names fail), deterministic, no autoescape: templates write C and XML."""
    return jinja2.Environment(loader=jinja2.FileSystemLoader(str(templates_dir())),
                              undefined=jinja2.StrictUndefined, keep_trailing_newline=True,
                              trim_blocks=True, lstrip_blocks=True, autoescape=False)

