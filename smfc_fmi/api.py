"""The functions of the public API that are more than another module's function under a
shorter name (see :mod:`smfc_fmi`, ``import smfc_fmi as sf``)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from .build.cross import resolve_platforms
from .build.fmu import build_controller_fmu
from .plan import Plan


def build_fmu(plan: Plan, path: str | Path, fmi: int = 2, numeric: str = "float64",
              cc: str | None = None, platforms: str | Sequence[str] | None = None) -> Path:
    """Write the FMI ``fmi`` (2 or 3) co-simulation FMU of ``plan`` to ``path``; return it.

    ``numeric`` is float64, float32 or q16.16 (the fixed-point C, every value converted at
    the FMU interface by the host boundary ``NAME_host.h`` as in SIL, the step flags as the
    output ``flags``); an unknown one raises :class:`~smfc_fmi.errors.DescriptionError` before
    anything is compiled. ``platforms``
    selects the binaries (default: the host only; ``"all"``, or FMI 3 platform tuples such as
    ``["x86_64-linux", "x86_64-windows"]``, cross-built with zig: see
    :mod:`smfc_fmi.build.cross`); ``sources/`` is always included."""
    return build_controller_fmu(plan, Path(path), numeric=numeric, fmi_version=fmi, cc=cc,
                                platforms=resolve_platforms(platforms))


__all__ = ["build_fmu"]
