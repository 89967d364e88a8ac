"""Sources and channels of a :class:`~smfc_fmi.describe.system.System` as small C FMUs for
other masters (``smfc ssp``): each signal tabulated at the macro steps t_k = k h and written
as a plant folder (plant.json + model.c from ``templates/source/``), built like every plant.

A source FMU outputs its row k = round(t / h); a channel FMU computes
out = gain[k] * in + offset[k] (gain 1 and offset add(t_k) before a fault, gain 0 and offset
the fault value from it on), the arithmetic of the project's channel, so a Jacobi master
gives the project's values bit for bit.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from ..codegen.jinja import environment
from ..describe.system import Channel, Source, System
from ..errors import DescriptionError
from .fmu import plant_fmu


def source_tables(system: System, name: str) -> tuple[list[str], list[float] | None, list[list[float]]]:
    """(outputs, gains or None for a source, offsets per row) of component ``name``: the
    signals at t_k = k h; a DescriptionError for what an FMU cannot output (a value that is
    not finite, a fault holding the last value or giving NaN)."""
    comp = system.parts[name]
    h = float(system.step or 0.0)
    times = [k * h for k in range(int(round(system.stop_time / h)) + 1)]
    if isinstance(comp, Source):
        outs = list(comp.outputs)
        rows = [[float(comp.outputs[o](t)) for o in outs] for t in times]
        bad = next(((t, o) for t, row in zip(times, rows) for o, v in zip(outs, row)
                    if not math.isfinite(v)), None)
        if bad is not None:
            raise DescriptionError(f"system[{system.name}].components[{name}].outputs[{bad[1]}]",
                                   f"t = {bad[0]!r}", "is not finite there: a source FMU cannot "
                                   "output it")
        return outs, None, rows
    assert isinstance(comp, Channel)
    f = comp.fault
    where = f"system[{system.name}].components[{name}].fault"
    if f is not None and (f.value is None or math.isnan(f.value)):
        raise DescriptionError(where, f, "a source FMU cannot hold the last value or output NaN "
                               "(FMI forbids non-finite outputs): give a finite stuck value")
    gains, offsets = [], []
    for t in times:
        faulted = f is not None and f.active(t)
        gains.append(0.0 if faulted else 1.0)
        if faulted:
            assert f is not None and f.value is not None
            offsets.append([float(f.value)])
        else:
            v = float(comp.add(t)) if comp.add is not None else 0.0
            if not math.isfinite(v):
                raise DescriptionError(f"system[{system.name}].components[{name}].add",
                                       f"t = {t!r}", "is not finite there: a source FMU cannot "
                                       "output it")
            offsets.append([v])
    return ["out"], gains, offsets


def source_folder(system: System, name: str, parent: Path) -> Path:
    """Write the plant folder ``parent/<name>/`` of source or channel ``name``."""
    outs, gains, offsets = source_tables(system, name)
    comp = system.parts[name]
    assert isinstance(comp, (Source, Channel))
    channel = gains is not None
    what = (comp.description or ("a channel: input plus a tabulated signal, then its fault"
                                 if channel else "tabulated signals of time"))
    folder = parent / name
    folder.mkdir(parents=True, exist_ok=True)
    variables = []
    if channel:
        variables.append({"name": "in", "valueReference": 0, "causality": "input",
                          "variability": "continuous", "start": 0.0, "description": "channel input"})
    for o in outs:
        variables.append({"name": o, "valueReference": len(variables), "causality": "output",
                          "variability": "continuous", "description": f"signal {o}",
                          "dependencies": ["in"] if channel else [],
                          "initial_dependencies": ["in"] if channel else []})
    h = float(system.step or 0.0)
    desc = {"name": name, "description": f"{what} (system {system.name}, tabulated every {h!r} s)",
            "default_experiment": {"startTime": 0.0, "stopTime": system.stop_time, "stepSize": h},
            "variables": variables}
    (folder / "plant.json").write_text(json.dumps(desc, indent=2) + "\n", encoding="utf-8")
    c = environment().get_template("source/model.c.j2").render(
        name=name, system=system.name, what=what, channel=channel, step=repr(h),
        rows=len(offsets), outputs=outs, gain=[repr(g) for g in gains or []],
        offset=[[repr(v) for v in row] for row in offsets])
    (folder / "model.c").write_text(c, encoding="utf-8")
    return folder


def source_fmu(system: System, name: str, work: Path) -> Path:
    """The (cached) FMI 2 FMU of source or channel ``name`` of ``system``; its folder is
    written under ``work``."""
    return plant_fmu(name, folder=source_folder(system, name, work))


__all__ = ["source_folder", "source_fmu", "source_tables"]
