"""Packaging hook (everything else is in pyproject.toml): the wheel carries the top-level
templates/, c_runtime/ and fmus/ inside the package, as ``smfc_fmi/_data/...``, where
:mod:`smfc_fmi.paths` finds them with importlib.resources. An editable install reads them from
the source tree instead, so nothing is copied then."""

from __future__ import annotations

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent
#: the data folders, copied whole (minus build products)
DATA = ("templates", "c_runtime", "fmus")
IGNORE = shutil.ignore_patterns("__pycache__", "*.o", "*.so", "*.fmu", ".*")


class BuildPyWithData(build_py):
    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):
            return
        dest = Path(self.build_lib) / "smfc_fmi" / "_data"
        for name in DATA:
            shutil.copytree(ROOT / name, dest / name, ignore=IGNORE, dirs_exist_ok=True)


setup(cmdclass={"build_py": BuildPyWithData})
