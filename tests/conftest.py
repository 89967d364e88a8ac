"""Shared fixtures: the bundled pendulum example, loaded from examples/."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "pendulum_fuzzy_gain.py"


def load_example(path: Path = EXAMPLE):
    name = f"example_{path.stem}"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="session")
def pendulum():
    """The example module (controller(kind), EXPERIMENT, REFERENCES, PLANT, GAIN)."""
    return load_example()


@pytest.fixture(scope="session")
def pendulum_plans(pendulum):
    return {r.name: r.controller.lower() for r in pendulum.EXPERIMENT.runs}


def require_tool(name: str) -> str:
    """Path of an external tool; skips locally when missing, fails in CI (SMFC_REQUIRE_TOOLS=1)."""
    import os
    import shutil

    path = shutil.which(name)
    if path is None:
        msg = f"required tool {name!r} is not installed"
        if os.environ.get("SMFC_REQUIRE_TOOLS") or os.environ.get("CI"):
            pytest.fail(msg)
        pytest.skip(msg)
    return path


EXAMPLES = sorted((ROOT / "examples").glob("*.py"))


def example_plans() -> dict:
    """``"<example>/<run>"`` -> plan of every run of every example."""
    plans = {}
    for path in EXAMPLES:
        mod = load_example(path)
        for run in mod.EXPERIMENT.runs:
            plans[f"{path.stem}/{run.name}"] = run.controller.lower()
    return plans
