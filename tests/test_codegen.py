"""C renderer: deterministic text, exact literals, strict compiles, stand-alone builds."""

from __future__ import annotations

import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import load_example

from smfc_fmi.backends import FLOAT_NUMERICS as NUMERICS
from smfc_fmi.backends import get
from smfc_fmi.build.cc import FP_FLAGS, STRICT_FLAGS, compile_objects
from smfc_fmi.codegen import render as render_mod
from smfc_fmi.codegen import render_cdef, render_controller, write_controller
from smfc_fmi.codegen.render import BUILD_LINE
from smfc_fmi.describe import Controller, FuzzySystem, Rule, Triangle, Variable
from smfc_fmi.errors import DescriptionError
from smfc_fmi.paths import runtime_dir
from smfc_fmi.reference import ReferenceController

KINDS = ("fuzzy_gain", "conventional", "adaptive_gain")
COMPILERS = ("gcc", "/usr/bin/clang")


EXAMPLE = load_example()
PLANS = {k: EXAMPLE.controller(k).lower() for k in KINDS}


def _need(cc: str) -> str:
    if shutil.which(cc) is None:
        pytest.fail(f"compiler {cc} not found")
    return cc


# -- text ------------------------------------------------------------------------------------
@pytest.mark.parametrize("numeric", NUMERICS)
@pytest.mark.parametrize("kind", KINDS)
def test_render_is_deterministic_and_complete(kind: str, numeric: str) -> None:
    plan = PLANS[kind]
    a, b = render_controller(plan, numeric), render_controller(plan, numeric)
    assert a == b
    name = plan.name
    fixed = numeric == "q16.16"
    files = ["smfc_config.h", f"{name}.h", f"{name}.c", f"{name}_host.h", f"{name}_host.c",
             f"main_{name}.c"] + (["numeric.json"] if fixed else [])
    assert sorted(a) == sorted(files)
    for text in a.values():
        assert "{{" not in text and "{%" not in text and "{#" not in text
        assert text.endswith("\n")
    macro = "FIXED" if fixed else numeric.upper()
    assert f"#define SMFC_NUMERIC_{macro} 1" in a["smfc_config.h"]
    h, c = a[f"{name}.h"], a[f"{name}.c"]
    assert plan.digest in h and plan.digest in c and numeric in c
    t, sfx = ("smfc_q", "_q") if fixed else ("smfc_real", "_f")
    for proto in (f"void {name}_init({name}_t *self);", f"void {name}_reset({name}_t *self);",
                  f"unsigned {name}_step({name}_t *self, const {name}_inputs_t *in, "
                  f"{name}_outputs_t *out);",
                  f"unsigned {name}_step_v({name}_t *self, const {t} *in, {t} *out);",
                  f"#define {name}_N_INPUTS 5", f"#define {name}_N_OUTPUTS 3"):
        assert proto in h
    assert "(4.11)" in c and "(4.13)" in c  # steps cite the book
    assert "%f" not in c
    if plan.fuzzy_systems:
        assert f"static const smfc_t1_system{sfx} {name}_gain_sys" in c
        assert "(3.20)" in c


def test_write_controller_twice_gives_identical_bytes(tmp_path: Path) -> None:
    plan = PLANS["fuzzy_gain"]
    first = write_controller(plan, "float64", tmp_path / "a")
    second = write_controller(plan, "float64", tmp_path / "b")
    assert [p.name for p in first] == [p.name for p in second]
    for p, q in zip(first, second):
        assert p.read_bytes() == q.read_bytes()
    names = {p.name for p in first}
    assert {"smfc_runtime.h", "smfc_fuzzy.h", "smfc_fuzzy.c", "plan.json"} <= names
    assert (tmp_path / "a" / "plan.json").read_text() == plan.json
    plain = {p.name for p in write_controller(PLANS["conventional"], "float32", tmp_path / "c")}
    assert "smfc_fuzzy.c" not in plain and "smfc_runtime.h" in plain


def test_unknown_numeric() -> None:
    with pytest.raises(DescriptionError, match="numeric"):
        render_controller(PLANS["conventional"], "q15")


def test_struct_order_matches_plan() -> None:
    plan = PLANS["adaptive_gain"]
    h = render_controller(plan, "float64")[f"{plan.name}.h"]
    fields = re.findall(r"smfc_real (\w+);", h.split("/* inputs, in plan order */")[1])
    expect = (plan.names("inputs") + plan.names("outputs") + plan.names("parameters")
              + plan.names("states"))
    assert fields == expect
    empty = render_controller(PLANS["conventional"], "float64")["pendulum_conventional.h"]
    assert "smfc_real unused_;" in empty
    assert "smfc_real unused_;" in render_cdef(PLANS["conventional"], "float64")


# -- literals and expressions ----------------------------------------------------------------
def c_literal(v: float | str, numeric: str) -> str:
    return get(numeric).literal(float(v))


@pytest.mark.parametrize("v", [0.0, 1.0, 3, 0.1, -0.4, 1e-05, 2.5000000000000004, 1e16, 1e-300,
                               123456789.123, -0.0, math.pi])
def test_literals_round_trip(v: float) -> None:
    d = c_literal(v, "float64")
    assert float(d.strip("()")) == float(v) and ("." in d or "e" in d)
    f = c_literal(v, "float32").strip("()")
    assert f.endswith("f") and ("." in f or "e" in f)
    assert np.float32(float(f[:-1])) == np.float32(v)
    assert "%" not in d


def test_literal_specials() -> None:
    assert c_literal("inf", "float64") == "HUGE_VAL"
    assert c_literal("-inf", "float32") == "(-HUGE_VALF)"
    assert c_literal(1e-05, "float32") == "1e-05f"
    assert c_literal(0.1, "float32") == "0.1f"
    assert c_literal(1.0, "float64") == "1.0"
    with pytest.raises(DescriptionError):
        c_literal(1e300, "float32")
    with pytest.raises(DescriptionError):
        c_literal(float("nan"), "float64")


def test_one_operation_per_statement_in_reference_order() -> None:
    """The step IR: the reference's association, one named temporary per operation."""
    plan = PLANS["adaptive_gain"]
    c64 = render_controller(plan, "float64")[f"{plan.name}.c"]
    assert "const smfc_real t_s_1 = self->p.lam * sig_e;\n    const smfc_real sig_s = t_s_1 + sig_de;" \
        in c64.replace(" /* sliding variable s = lambda e + de (4.11) */", "")
    c32 = render_controller(plan, "float32")[f"{plan.name}.c"]
    for stmt in ("const smfc_real t_u_6 = smfc_sin_f(in->theta);",
                 "const smfc_real t_u_9 = smfc_sign_f(sig_s);",
                 "const smfc_real t_u_10 = self->x.K_hat * t_u_9;",
                 "const smfc_real tn_K_hat_6 = 0.001f * tn_K_hat_5;",
                 "self->x.K_hat = smfc_commit_f(n_K_hat, self->x.K_hat, 0.0f, 5.0f, &flags);"):
        assert stmt in c32, stmt
    assert c32.index("t_u_9 =") < c32.index("t_u_10 =") < c32.index("sig_u =")


def test_render_time_limits() -> None:
    n = render_mod.SMFC_MAX_MFS_PER_INPUT + 1
    terms = {f"T{i}": Triangle(i - 1.0, float(i), i + 1.0) for i in range(n)}
    fs = FuzzySystem("big", [Variable("x", (-1.0, float(n)), terms)],
                     [Rule((k,), 1.0) for k in terms])
    c = Controller("too_big", 1e-3)
    x = c.input("x")
    c.output("y", c.signal("y", fs(x)))
    with pytest.raises(DescriptionError, match="SMFC_MAX_MFS_PER_INPUT"):
        render_controller(c.lower(), "float64")
    header = (runtime_dir() / "smfc_enums.h").read_text()
    for macro in ("SMFC_MAX_INPUTS", "SMFC_MAX_MFS_PER_INPUT"):
        m = re.search(rf"#define {macro} (\d+)", header)
        assert m is not None and int(m.group(1)) == getattr(render_mod, macro)


# -- compiles --------------------------------------------------------------------------------
@pytest.mark.parametrize("cc", COMPILERS)
@pytest.mark.parametrize("numeric", NUMERICS)
@pytest.mark.parametrize("kind", KINDS)
def test_strict_compile(kind: str, numeric: str, cc: str, tmp_path: Path) -> None:
    plan = PLANS[kind]
    write_controller(plan, numeric, tmp_path)
    sources = sorted(tmp_path.glob("*.c"))
    assert len(sources) == (4 if plan.fuzzy_systems else 3)
    compile_objects(sources, tmp_path / "obj", include=[tmp_path], cc=_need(cc))  # -Werror


def _run_fixed(plan, numeric: str, out: Path) -> list[list[float]]:
    write_controller(plan, numeric, out)
    cc = "cc" if shutil.which("cc") else "gcc"
    line = BUILD_LINE.replace("cc ", f"{cc} ", 1)
    subprocess.run(f"{line} -o main", shell=True, cwd=out, check=True)
    text = subprocess.run([str(out / "main")], capture_output=True, text=True, check=True).stdout
    return [[float(v) for v in line.split()] for line in text.splitlines()]


@pytest.mark.parametrize("kind", KINDS)
def test_directory_builds_on_its_own(kind: str, tmp_path: Path) -> None:
    plan = PLANS[kind]
    ref = ReferenceController(plan)
    start = [q.value for q in plan.inputs]
    expect = {}
    for k in range(render_mod.MAIN_STEPS):
        expect[k] = ref.step(start)
    rows = _run_fixed(plan, "float64", tmp_path / "f64")
    assert [int(r[0]) for r in rows] == [0, 50, 100, 150, 200, 250, 299]
    for r in rows:
        outs, flags = expect[int(r[0])]
        assert r[1:-1] == list(outs) and int(r[-1]) == flags
    rows32 = _run_fixed(plan, "float32", tmp_path / "f32")
    assert len(rows32) == len(rows)


def test_odd_names_do_not_clash(tmp_path: Path) -> None:
    """Signals named like C functions or step locals are prefixed; everything still compiles."""
    c = Controller("odd", 1e-3)
    sin_in = c.input("sin", 0.25)
    flags = c.parameter("flags", 2.0)
    n = c.state("n", 0.5, (-1.0, 1.0))
    e = c.signal("exp", sin_in * flags)
    c.signal("x", e + 1.0)  # unused signal
    o = c.signal("out", e - n)
    c.update(n, -o)
    c.output("self", o)
    plan = c.lower()
    for numeric in NUMERICS:
        d = tmp_path / numeric
        write_controller(plan, numeric, d)
        for cc in COMPILERS:
            compile_objects(sorted(d.glob("*.c")), d / cc.replace("/", "_"), include=[d],
                            cc=_need(cc))
    cmd = [shutil.which("gcc") or "cc", *STRICT_FLAGS, *FP_FLAGS, "odd.c", "odd_host.c", "main_odd.c", "-lm",
           "-o", "m"]
    subprocess.run(cmd, cwd=tmp_path / "float64", check=True)
    rows = subprocess.run([str(tmp_path / "float64" / "m")], capture_output=True, text=True,
                          check=True).stdout.splitlines()
    ref = ReferenceController(plan)
    outs = [ref.step([0.25]) for _ in range(render_mod.MAIN_STEPS)]
    assert float(rows[-1].split()[1]) == outs[-1][0][0]


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-q"]))
