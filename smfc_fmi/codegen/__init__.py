"""C code generation: plan -> step IR -> numeric backend -> C99 through the jinja2 templates."""

from ..backends import NUMERICS
from .render import render_cdef, render_config, render_controller, runtime_files, write_controller

__all__ = ["NUMERICS", "render_cdef", "render_config", "render_controller", "runtime_files",
           "write_controller"]
