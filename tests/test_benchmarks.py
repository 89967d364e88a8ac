"""The benchmarks' own claims: the yardstick's specialised fuzzy steps (benchmarks/
bench_specialised.py) compute exactly what the generated steps compute, and the batch SIL
call (benchmarks/bench_sil_call.py) and the co-simulation masters (benchmarks/bench_master.py)
run."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from conftest import ROOT

pytestmark = pytest.mark.c


def _bench(name: str, *args: str) -> dict:
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / name), *args],
                         capture_output=True, text=True, check=True, cwd=ROOT).stdout
    return json.loads(out)


def test_specialised_steps_equal_the_generated_ones_bit_for_bit() -> None:
    rep = _bench("bench_specialised.py", "--sets", "256", "--repeats", "1")
    assert set(rep) == {"it2", "t1"}
    for r in rep.values():
        assert r["max_abs_diff"] == 0.0
        assert r["generated_ns"] > 0 and r["specialised_ns"] > 0


def test_sil_call_benchmark_runs() -> None:
    rep = _bench("bench_sil_call.py", "--steps", "200", "--repeats", "1")
    assert set(rep["ns_per_step"]) == {"direct", "step", "batch", "reference"}
    assert rep["ratio_to_direct"]["direct"] == 1.0


def test_master_benchmark_runs() -> None:
    rep = _bench("bench_master.py", "--stop-time", "0.05", "--runs", "2", "--repeats", "1")
    assert rep["steps"] == 50 and rep["runs_per_call"] == 2
    assert set(rep["us_per_macro_step"]) == {"c", "c_single", "python", "fmpy_plant"}
    assert all(v > 0 for v in rep["us_per_macro_step"].values())
    assert rep["ratio_to_c"]["c"] == 1.0 and isinstance(rep["meets_target"], bool)
    sys_rep = rep["system"]
    assert sys_rep["name"] == "two_pendulums"
    for master in ("gauss-seidel", "jacobi"):
        assert sys_rep[master]["steps"] == 50
        assert set(sys_rep[master]["us_per_macro_step"]) == {"c", "c_single", "python"}
        assert all(v > 0 for v in sys_rep[master]["us_per_macro_step"].values())
