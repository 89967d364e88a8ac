"""modelDescription.xml carries each variable's description, unit and initial as described.

Rendered in Python (no compiler): a controller's variables from its plan, and every plant of
fmus/ from its plant.json, in FMI 2 and FMI 3. A plant variable without ``initial`` gets
the FMI default of its causality: parameters exact, outputs calculated, inputs none.
"""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import pytest
from conftest import ROOT, load_example

from smfc_fmi.build import fmu

PLANTS = sorted(p.parent.name for p in (ROOT / "fmus").glob("*/plant.json"))


def _xml(variables: list, version: int) -> dict[str, ET.Element]:
    text = fmu.render_model_description(model_name="m", model_identifier="m", guid="{0}",
                                        description="d", variables=variables,
                                        source_files=["m.c"], fmi_version=version)
    mv = ET.fromstring(text).find("ModelVariables")
    assert mv is not None
    return {v.attrib["name"]: v for v in mv}


def _unit(el: ET.Element, version: int) -> str | None:
    return (el if version == 3 else el[0]).attrib.get("unit")


@pytest.mark.unit
@pytest.mark.parametrize("version", [2, 3])
def test_controller_descriptions_and_units(version: int) -> None:
    plan = load_example().controller("fuzzy_gain").lower()
    got = _xml(fmu.controller_variables(plan, fmi_version=version), version)
    quantities = (*plan.inputs, *plan.outputs, *plan.parameters, *plan.states)
    assert {q.name for q in quantities} <= set(got)
    for q in quantities:
        assert got[q.name].attrib.get("description") == (q.description or None), q.name
        assert _unit(got[q.name], version) == (q.unit or None), q.name
    assert got["theta"].attrib["description"] == "measured angle"
    assert got["g_hat"].attrib["description"] == "nominal gravity (4.13)"


@pytest.mark.unit
@pytest.mark.parametrize("version", [2, 3])
@pytest.mark.parametrize("plant", PLANTS)
def test_plant_variables_as_in_plant_json(plant: str, version: int) -> None:
    desc = json.loads((ROOT / "fmus" / plant / "plant.json").read_text())
    got = _xml(fmu._plant_variables(desc), version)
    default = {"parameter": "exact", "output": "calculated"}
    for v in desc["variables"]:
        el = got[v["name"]]
        assert el.attrib["causality"] == v["causality"], v["name"]
        assert el.attrib.get("initial") == v.get("initial", default.get(v["causality"])), v
        assert el.attrib.get("description") == (v.get("description") or None), v["name"]
        assert _unit(el, version) == (v.get("unit") or None), v["name"]
