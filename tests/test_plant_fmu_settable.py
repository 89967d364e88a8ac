"""Which variables of a plant FMU take a start value (describe/plant.py fmu_interface): inputs
and parameters, and variables with initial exact or approx unless they are constants; not
outputs or locals with initial calculated. Read from a modelDescription.xml in a zip (no
binaries are needed to read the interface)."""

from __future__ import annotations

import zipfile
from pathlib import Path

import pytest

from smfc_fmi.describe.plant import fmu_interface

pytestmark = pytest.mark.unit

#: name -> (attributes, settable)
VARIABLES = {
    "k": ('causality="parameter" variability="fixed" initial="exact"', True),
    "u": ('causality="input" variability="continuous"', True),
    "y": ('causality="output" variability="continuous" initial="calculated"', False),
    "x0": ('causality="local" variability="continuous" initial="exact"', True),
    "x1": ('causality="local" variability="continuous" initial="approx"', True),
    "w": ('causality="local" variability="continuous" initial="calculated"', False),
    "c": ('causality="local" variability="constant" initial="exact"', False),
}


def _fmu(tmp_path: Path) -> Path:
    rows = []
    for i, (name, (attrs, _)) in enumerate(VARIABLES.items()):
        start = "" if 'initial="calculated"' in attrs or "output" in attrs else ' start="1.0"'
        rows.append(f'<ScalarVariable name="{name}" valueReference="{i}" {attrs}>'
                    f'<Real unit="m"{start}/></ScalarVariable>')
    outputs = list(VARIABLES).index("y") + 1
    md = ('<?xml version="1.0" encoding="UTF-8"?>\n'
          '<fmiModelDescription fmiVersion="2.0" modelName="p" guid="{0}">'
          '<CoSimulation modelIdentifier="p"/><UnitDefinitions><Unit name="m"/></UnitDefinitions>'
          f'<ModelVariables>{"".join(rows)}</ModelVariables>'
          f'<ModelStructure><Outputs><Unknown index="{outputs}"/></Outputs></ModelStructure>'
          '</fmiModelDescription>')
    path = tmp_path / "p.fmu"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("modelDescription.xml", md)
    return path


def test_settable_variables_of_an_fmu(tmp_path: Path) -> None:
    iface = fmu_interface(_fmu(tmp_path))
    assert (iface.fmi_version, iface.kind) == ("2.0", "cs")
    got = {n: v.settable for n, v in iface.variables.items()}
    assert got == {n: s for n, (_, s) in VARIABLES.items()}
    assert {v.unit for v in iface.variables.values()} == {"m"}
