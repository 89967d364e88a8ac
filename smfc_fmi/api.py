"""The functions of the public API that are more than another module's function under a
shorter name (see :mod:`smfc_fmi`, ``import smfc_fmi as sf``)."""

from __future__ import annotations

from pathlib import Path

from .build.fmu import build_controller_fmu
from .plan import Plan


def build_fmu(plan: Plan, path: str | Path, fmi: int = 2, numeric: str = "float64",
              cc: str | None = None) -> Path:
    """Write the FMI ``fmi`` (2 or 3) co-simulation FMU of ``plan`` to ``path``; return it.

    ``numeric`` is float64 or float32 (a fixed-point numeric raises
    :class:`~smfc_fmi.errors.DescriptionError` before anything is compiled)."""
    return build_controller_fmu(plan, Path(path), numeric=numeric, fmi_version=fmi, cc=cc)


__all__ = ["build_fmu"]
