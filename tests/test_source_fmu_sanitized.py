"""The source and channel FMUs of ``smfc ssp`` (templates/source/model.c.j2) under the
sanitizers: their C sources linked with the FMI call harness (tests/harness/fmu_harness.c)
and built with -fsanitize=address,undefined. Instantiate (the model zeroed, then
model_reset), step, reset and free touch exactly the model's own bytes -- model_reset clears
out[0 .. N_OUT - 1], nothing after the last output -- with no sanitizer report; the channel
passes its input (out = in + 0 before the fault)."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import require_tool
from test_fmu_fuzz import STEPPING, Target

from smfc_fmi.build.source_fmu import source_fmu
from smfc_fmi.describe.system import System
from smfc_fmi.spec_file import load_spec

pytestmark = pytest.mark.c

TWO = Path(__file__).resolve().parents[1] / "examples" / "two_pendulums.py"


@pytest.mark.parametrize("name", ["ref", "torque2"])
def test_source_fmu_clean_under_sanitizers(name: str, tmp_path: Path) -> None:
    require_tool("gcc")
    two = load_spec(TWO).experiment.runs[0]
    assert isinstance(two, System)
    fmu = source_fmu(two, name, tmp_path / "build")
    wd = tmp_path / "harness"
    wd.mkdir()
    t = Target(fmu, 2, wd)
    outs = [v.valueReference for v in t.vars if v.causality == "output"]
    ins = [v.valueReference for v in t.vars if v.causality == "input"]
    get = f"get 0 f64 {len(outs)} " + " ".join(map(str, outs))
    lines = [*STEPPING]
    if ins:
        lines.append(f"set 0 f64 1 {ins[0]} 0.375")
    lines += ["step 0 now 0.001", get, "reset 0", *STEPPING[1:], get, "free 0"]
    out = [ln for ln in t.run("\n".join(lines) + "\n").splitlines() if not ln.startswith("LOG ")]
    gets = [ln.split() for ln in out if ln.startswith("get")]
    assert [g[1] for g in gets] == ["0", "0"], out
    if ins:  # torque2 before its fault: out = in
        assert float(gets[0][2]) == 0.375, out
