"""The installed wheel carries templates/, c_runtime/ and fmus/ inside the package and runs the
README's small example (the pendulum; the main job, examples/helicopter_fel.py, is
tests/test_helicopter_fel.py's) from an empty folder, away from the source tree."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from conftest import EXAMPLE, ROOT

#: what is not part of the sources a wheel is built from: anywhere / only at the top level
_ANYWHERE = shutil.ignore_patterns(".git", "*.egg-info", "__pycache__", ".pytest_cache",
                                   ".hypothesis", ".ruff_cache", ".mypy_cache", "*.o", "*.so",
                                   "*.fmu")
_TOP = {"build", "dist", "out", "venv", ".venv"}


def _ignore(folder: str, names: list[str]) -> set[str]:
    top = _TOP.intersection(names) if Path(folder) == ROOT else set()
    return set(_ANYWHERE(folder, names)) | top


def _run(cmd: list[str], cwd: Path, env: dict[str, str]) -> str:
    proc = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, f"{cmd}\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}"
    return proc.stdout


@pytest.mark.slow
def test_wheel_in_a_fresh_venv_runs_the_example(tmp_path: Path) -> None:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    src = tmp_path / "src"
    shutil.copytree(ROOT, src, ignore=_ignore)
    dist = tmp_path / "dist"
    _run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation",
          "-w", str(dist), str(src)], tmp_path, env)
    wheel = next(dist.glob("smfc_fmi-*.whl"))
    with zipfile.ZipFile(wheel) as zf:
        names = set(zf.namelist())
    assert {"smfc_fmi/build/fmu.py", "smfc_fmi/target/emulate.py", "smfc_fmi/cli.py"} <= names
    for f in ("templates/fmu/modelDescription2.xml.j2", "templates/lpc1768/lpc1768.ld.j2",
              "c_runtime/fmu/smfc_fmu_core.c", "c_runtime/fmi2/smfc_fmi2.c",
              "c_runtime/fmi3/smfc_fmi3.c", "c_runtime/smfc_fuzzy.h", "fmus/pendulum/plant.json"):
        assert f"smfc_fmi/_data/{f}" in names, f
    assert not any(n.startswith(("tests/", "examples/", "share/")) or "/share/" in n
                   for n in names)

    venv = tmp_path / "venv"
    # numpy, fmpy, cffi, ... come from the system; no pip in the venv (no ensurepip needed):
    # the running pip installs into it
    _run([sys.executable, "-m", "venv", "--system-site-packages", "--without-pip", str(venv)],
         tmp_path, env)
    py, smfc = venv / "bin" / "python", venv / "bin" / "smfc"
    _run([sys.executable, "-m", "pip", "--python", str(py), "install", "-q", "--no-deps",
          "--force-reinstall", str(wheel)], tmp_path, env)

    work = tmp_path / "empty"
    work.mkdir()
    shutil.copyfile(EXAMPLE, work / EXAMPLE.name)
    # every module of the package comes from the venv (none from an editable install that
    # the system site-packages may hold)
    where = _run([str(py), "-c", "import sys, smfc_fmi, smfc_fmi.paths as p, smfc_fmi.cli, "
                  "smfc_fmi.sim.run, smfc_fmi.sim.target; print(p.data_root()); "
                  "print(*(m.__file__ for n, m in sorted(sys.modules.items()) "
                  "if n.startswith('smfc_fmi') and getattr(m, '__file__', None)))"],
                 work, env).split()
    assert Path(where[0]).name == "_data" and len(where) > 20
    for p in map(Path, where):
        assert p.is_relative_to(venv) and not p.is_relative_to(ROOT), p

    _run([str(smfc), "run", EXAMPLE.name, "--out", "out"], work, env)
    summary = json.loads((work / "out" / "summary.json").read_text())
    assert set(summary["runs"]) == {"fuzzy_gain", "conventional", "adaptive_gain"}
    assert all(summary["sil"][r]["float64"]["max_rel_diff"] <= 1e-12 for r in summary["runs"])
    assert {p.name for p in work.iterdir()} == {EXAMPLE.name, "out"}
