"""``smfc plant build NAME --out X`` routes X (smfc_fmi/cli.py): a path ending in .fmu (any
case) is the FMU file, anything else a directory to write NAME.fmu into, no --out the build
cache. The build itself is replaced by a recorder (the builds are tested in test_plants.py)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner

import smfc_fmi as sf
from smfc_fmi.cli import main

pytestmark = pytest.mark.unit


@pytest.fixture
def calls(monkeypatch: pytest.MonkeyPatch) -> list[dict[str, Any]]:
    seen: list[dict[str, Any]] = []

    def build(name: str, out_dir: Path | None = None, **kw: Any) -> Path:
        seen.append({"name": name, "out_dir": out_dir, **kw})
        return Path("/built") / f"{name}.fmu"

    monkeypatch.setattr(sf, "build_plant_fmu", build)
    return seen


@pytest.mark.parametrize(("out", "out_dir", "out_path"), [
    (None, None, None),
    ("fmus_out", Path("fmus_out"), None),
    ("x/pend.fmu", None, Path("x/pend.fmu")),
    ("x/PEND.FMU", None, Path("x/PEND.FMU")),
])
def test_out_is_a_file_or_a_directory(calls: list[dict[str, Any]], out: str | None,
                                      out_dir: Path | None, out_path: Path | None) -> None:
    args = ["plant", "build", "pendulum", "--fmi", "3"] + (["--out", out] if out else [])
    r = CliRunner().invoke(main, args)
    assert r.exit_code == 0, r.output
    assert r.stdout.strip() == str(Path("/built/pendulum.fmu"))
    assert calls == [{"name": "pendulum", "out_dir": out_dir, "out_path": out_path,
                      "fmi_version": 3, "folder": None, "platforms": "host"}]


def test_a_plant_folder_is_built_under_its_own_name(calls: list[dict[str, Any]],
                                                    tmp_path: Path) -> None:
    folder = tmp_path / "motor"
    folder.mkdir()
    (folder / "plant.json").write_text("{}")
    r = CliRunner().invoke(main, ["plant", "build", str(folder), "--platforms", "all"])
    assert r.exit_code == 0, r.output
    assert r.stdout.strip() == str(Path("/built/motor.fmu"))
    assert calls == [{"name": "motor", "out_dir": None, "out_path": None, "fmi_version": 2,
                      "folder": folder, "platforms": "all"}]
