"""``smfc ssp``: a system as an SSP 1.0 package for other masters, and the project's master
running such a package.

The package (a zip) holds ``SystemStructure.ssd`` and ``resources/<component>.fmu``: the
controller FMUs (FMI 2, float64), the plant FMUs, and every source and channel as a small
tabulated C FMU (:mod:`..build.source_fmu`). Parameters (the plants' values and the system's
overrides) are bound inline (``ssd:ParameterBinding`` with an ``ssv:ParameterSet``); the
default experiment gives start and stop time and the macro step (the OSP fixed-step
annotation libcosim reads, also read back here).
"""

from __future__ import annotations

import shutil
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from collections.abc import Mapping
from pathlib import Path

from ..build.fmu import controller_fmu
from ..build.source_fmu import source_fmu, source_tables
from ..describe.controller import Controller
from ..describe.plant import Plant
from ..describe.system import Channel, Source, System, ports
from ..errors import DescriptionError
from .loop import Trajectory
from .plant import plant_fmu_file
from .system_master import run_system

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
OSP = "http://opensimulationplatform.com/SSP/OSPAnnotations"
_NS = {"ssd": SSD, "ssc": SSC, "ssv": SSV, "osp": OSP}
for _p, _u in _NS.items():
    ET.register_namespace(_p, _u)


def _q(ns: str, tag: str) -> str:
    return f"{{{_NS[ns]}}}{tag}"


def _fmus(system: System, work: Path) -> dict[str, Path]:
    """Component name -> its FMI 2 FMU file (everything checked before anything is built)."""
    for name, c in system.parts.items():
        if isinstance(c, Plant) and c.interface.fmi_version != "2.0":
            raise DescriptionError(f"system[{system.name}].components[{name}]", c.fmu_path,
                                   "is an FMI 3 FMU: an SSP export holds FMI 2 FMUs")
        if isinstance(c, (Source, Channel)):
            source_tables(system, name)
    out: dict[str, Path] = {}
    for name, c in system.parts.items():
        if isinstance(c, Controller):
            out[name] = controller_fmu(c.lower())
        elif isinstance(c, Plant):
            out[name] = plant_fmu_file(c)
        else:
            out[name] = source_fmu(system, name, work)
    return out


def _parameters(system: System, name: str) -> dict[str, float]:
    c = system.parts[name]
    if isinstance(c, Plant):
        return dict(c.start_values)
    return system.controller_parameters(name) if isinstance(c, Controller) else {}


def ssd_document(system: System) -> ET.ElementTree:
    """The SystemStructure.ssd of ``system`` (components at ``resources/<name>.fmu``)."""
    root = ET.Element(_q("ssd", "SystemStructureDescription"),
                      {"version": "1.0", "name": system.name, "generationTool": "smfc_fmi"})
    sys_el = ET.SubElement(root, _q("ssd", "System"), {"name": system.name,
                                                       "description": system.description})
    elements = ET.SubElement(sys_el, _q("ssd", "Elements"))
    for name, c in system.parts.items():
        comp = ET.SubElement(elements, _q("ssd", "Component"), {
            "name": name, "source": f"resources/{name}.fmu",
            "type": "application/x-fmu-sharedlibrary"})
        conns = ET.SubElement(comp, _q("ssd", "Connectors"))
        ins, outs, _ = ports(c)
        for kind, names in (("input", ins), ("output", outs)):
            for p in names:
                el = ET.SubElement(conns, _q("ssd", "Connector"), {"name": p, "kind": kind})
                ET.SubElement(el, _q("ssc", "Real"))
        params = _parameters(system, name)
        if params:
            binds = ET.SubElement(comp, _q("ssd", "ParameterBindings"))
            bind = ET.SubElement(binds, _q("ssd", "ParameterBinding"))
            values = ET.SubElement(bind, _q("ssd", "ParameterValues"))
            pset = ET.SubElement(values, _q("ssv", "ParameterSet"),
                                 {"version": "1.0", "name": f"{name}_parameters"})
            plist = ET.SubElement(pset, _q("ssv", "Parameters"))
            for k, v in params.items():
                p_el = ET.SubElement(plist, _q("ssv", "Parameter"), {"name": k})
                ET.SubElement(p_el, _q("ssv", "Real"), {"value": repr(float(v))})
    connections = ET.SubElement(sys_el, _q("ssd", "Connections"))
    for src, dst in system.links:
        (sc, sp), (dc, dp) = src.split("."), dst.split(".")
        ET.SubElement(connections, _q("ssd", "Connection"), {
            "startElement": sc, "startConnector": sp, "endElement": dc, "endConnector": dp})
    exp = ET.SubElement(root, _q("ssd", "DefaultExperiment"),
                        {"startTime": "0.0", "stopTime": repr(float(system.stop_time))})
    notes = ET.SubElement(exp, _q("ssd", "Annotations"))
    note = ET.SubElement(notes, _q("ssc", "Annotation"), {"type": "com.opensimulationplatform"})
    algo = ET.SubElement(note, _q("osp", "Algorithm"))
    ET.SubElement(algo, _q("osp", "FixedStepAlgorithm"), {"baseStepSize": repr(float(system.step or 0.0))})
    ET.indent(root)
    return ET.ElementTree(root)


def export_ssp(system: System, out: str | Path) -> Path:
    """Write ``system`` as the SSP 1.0 package ``out`` (.ssp); return its path."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="smfc_ssp_") as tmp:
        fmus = _fmus(system, Path(tmp))
        ssd = Path(tmp) / "SystemStructure.ssd"
        ssd_document(system).write(ssd, encoding="UTF-8", xml_declaration=True)
        with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
            z.write(ssd, "SystemStructure.ssd")
            for name, path in fmus.items():
                z.write(path, f"resources/{name}.fmu")
    return out


def extract_ssp(path: str | Path, dest: Path) -> Path:
    """Unpack the package ``path`` into ``dest``; return the .ssd path."""
    p = Path(path)
    if not zipfile.is_zipfile(p):
        raise DescriptionError("ssp", str(p), "is not an SSP package (a zip file)")
    with zipfile.ZipFile(p) as z:
        z.extractall(dest)
    ssd = dest / "SystemStructure.ssd"
    if not ssd.is_file():
        raise DescriptionError("ssp", str(p), "holds no SystemStructure.ssd")
    return ssd


def system_from_ssd(ssd: Path, master: str = "jacobi") -> System:
    """The system an .ssd describes: every component an FMU (as :meth:`Plant.fmu`, so the
    exchange order comes from its modelDescription), its parameter bindings set before
    initialisation, the connections, stop time and macro step."""
    root = ET.parse(ssd).getroot()
    sys_el = root.find("ssd:System", _NS)
    if sys_el is None:
        raise DescriptionError(str(ssd), None, "has no ssd:System")
    comps: dict[str, Plant] = {}
    for el in sys_el.iterfind("ssd:Elements/ssd:Component", _NS):
        params: Mapping[str, float] = {
            p.get("name", ""): float(v.get("value", "nan"))
            for p in el.iterfind(".//ssv:Parameter", _NS) for v in p.iterfind("ssv:Real", _NS)}
        name = el.get("name", "")
        comps[name] = Plant.fmu(ssd.parent / el.get("source", ""), parameters=params, name=name)
    conns = [(f"{c.get('startElement')}.{c.get('startConnector')}",
              f"{c.get('endElement')}.{c.get('endConnector')}")
             for c in sys_el.iterfind("ssd:Connections/ssd:Connection", _NS)]
    exp = root.find("ssd:DefaultExperiment", _NS)
    step = root.find(".//osp:FixedStepAlgorithm", _NS)
    if exp is None or step is None:
        raise DescriptionError(str(ssd), None, "needs a DefaultExperiment with its stop time "
                               "and the fixed-step annotation (baseStepSize)")
    return System(sys_el.get("name", "ssp"), comps, conns, float(exp.get("stopTime", "0")),
                  step=float(step.get("baseStepSize", "0")), master=master)


def run_ssp(path: str | Path, master: str = "jacobi") -> Trajectory:
    """Run the SSP package ``path`` with the project's master (``master``: "jacobi", what
    parallel masters do, or "gauss-seidel" from the FMUs' declared dependencies)."""
    tmp = Path(tempfile.mkdtemp(prefix="smfc_ssp_run_"))
    try:
        return run_system(system_from_ssd(extract_ssp(path, tmp), master))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


__all__ = ["export_ssp", "extract_ssp", "run_ssp", "ssd_document", "system_from_ssd"]
