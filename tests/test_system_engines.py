"""Which master runs a system (smfc_fmi/sim/system_master.run_system): the compiled one for
FMU controllers with ``engine="c"`` when :func:`compilable` accepts the system (progress is
reported once, at 1.0), the Python master for ``engine="python"``, for SIL
controllers and for a system the compiled master cannot run (its components opened and
closed); an unknown engine is refused. The masters are replaced by recorders: this checks the
dispatch only (their equality bit for bit is tests/test_cmaster_systems.py)."""

from __future__ import annotations

from typing import Any

import pytest

from smfc_fmi import DescriptionError
from smfc_fmi.sim import system_master as sm

pytestmark = pytest.mark.unit


class _Comp:
    closed = 0

    def close(self) -> None:
        _Comp.closed += 1


@pytest.fixture
def calls(monkeypatch: pytest.MonkeyPatch) -> list[Any]:
    log: list[Any] = []
    monkeypatch.setattr(sm, "compilable", lambda s: None if s == "ok" else "has a source")
    monkeypatch.setattr(sm, "run_system_compiled", lambda s, d: log.append(("c", s)) or "C")
    monkeypatch.setattr(sm, "open_components", lambda s, kind, d: {"a": _Comp(), "b": _Comp()})
    monkeypatch.setattr(sm, "simulate_system", lambda s, comps, p: log.append(("py", s)) or "PY")
    _Comp.closed = 0
    return log


def test_engine_c_runs_the_compiled_master(calls: list[Any]) -> None:
    seen: list[float] = []
    assert sm.run_system("ok", "fmu", progress=seen.append) == "C"
    assert sm.run_system("ok") == "C"  # engine="c" and FMU controllers are the defaults
    assert calls == [("c", "ok"), ("c", "ok")] and seen == [1.0] and _Comp.closed == 0


@pytest.mark.parametrize("system, controllers, engine", [
    ("ok", "fmu", "python"), ("ok", "sil", "c"), ("ok", "sil", "python"),
    ("with_source", "fmu", "c")])
def test_everything_else_runs_the_python_master(calls: list[Any], system: str,
                                                controllers: str, engine: str) -> None:
    assert sm.run_system(system, controllers, engine=engine) == "PY"  # type: ignore[arg-type]
    assert calls == [("py", system)] and _Comp.closed == 2


def test_unknown_engine_is_refused(calls: list[Any]) -> None:
    with pytest.raises(DescriptionError, match="must be one of") as e:
        sm.run_system("ok", engine="fortran")  # type: ignore[arg-type]
    assert e.value.field == "engine" and calls == []
