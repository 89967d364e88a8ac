"""The plant of a run as a loop component: its FMU file (built from C for a source plant, the
given file for ``Plant.fmu``) opened as a co-simulation :class:`FmuComponent` or, for a Model
Exchange FMU, a :class:`MeComponent` integrated by the master."""

from __future__ import annotations

import shutil
from collections.abc import Mapping
from pathlib import Path

from ..build.fmu import plant_fmu
from ..describe.plant import Plant
from .component import Component
from .fmu_component import FmuComponent
from .me_component import MeComponent


def plant_fmu_file(plant: Plant) -> Path:
    """The FMU file of ``plant`` (a source plant is built into the cache when it changed)."""
    if plant.fmu_path is not None:
        return Path(plant.fmu_path)
    return plant_fmu(plant.name, folder=Path(plant.folder) if plant.folder else None)


def copy_plant_fmu(plant: Plant, dest_dir: Path) -> Path:
    """The plant's FMU copied to ``dest_dir/<name>.fmu`` (left alone when it is that file)."""
    src, dest = plant_fmu_file(plant), dest_dir / f"{plant.name}.fmu"
    if not dest.exists() or not dest.samefile(src):
        shutil.copyfile(src, dest)
    return dest


def plant_component(plant: Plant, path: Path | None = None, instance: str = "plant",
                    start_values: Mapping[str, float] | None = None) -> Component:
    """An initialised instance of ``plant`` (from ``path``, default :func:`plant_fmu_file`)
    with its parameters and start values set (``start_values`` in place of
    :attr:`Plant.start_values` when given)."""
    fmu = path if path is not None else plant_fmu_file(plant)
    start = plant.start_values if start_values is None else dict(start_values)
    if plant.interface.kind == "me":
        return MeComponent(fmu, instance, start_values=start)
    return FmuComponent(fmu, instance, start_values=start)


__all__ = ["copy_plant_fmu", "plant_component", "plant_fmu_file"]
