"""Shared fixtures (the bundled pendulum example, its experiment run once per session) and the
test markers: ``unit`` (pure Python) and ``c`` (compiles C) are assigned here, ``slow`` is
explicit. A test marked ``unit`` that reaches for a C compiler fails."""

from __future__ import annotations

import fcntl
import functools
import importlib
import importlib.util
import json
import math
import os
import pkgutil
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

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



def compile_q16_with_gcc_and_clang(plan, out: Path) -> None:
    """The q16.16 C of ``plan`` compiles with gcc and with clang (each in ``out / cc``); a
    missing compiler fails the test."""
    from smfc_fmi.build.cc import compile_objects
    from smfc_fmi.codegen import write_controller

    for cc in ("gcc", "clang"):
        if shutil.which(cc) is None:
            pytest.fail(f"{cc} not found")
        d = out / cc
        write_controller(plan, "q16.16", d)
        compile_objects(sorted(d.glob("*.c")), d / "obj", include=[d], cc=cc)

#: the whole fixed-point runtime for cffi: smfc_fix.h (with the exact helpers), the type-1
#: systems, the type reducers and the IT2 systems, their tables spelled as in the headers
Q_RUNTIME_FILES = ("smfc_runtime.h", "smfc_enums.h", "smfc_fix.h", "smfc_fix.c",
                   "smfc_fuzzy_q.h", "smfc_fuzzy_q.c", "smfc_tr_shared.h", "smfc_tr_q.h", "smfc_tr_q.c",
                   "smfc_fzx_q.h", "smfc_fzx_q.c")
Q_RUNTIME_STRUCTS = """
typedef struct { const smfc_mf_q *mfs; unsigned n_mfs; } smfc_t1_input_q;
typedef struct { unsigned n_inputs; const smfc_t1_input_q *inputs; unsigned n_rules;
                 const signed char *antecedents; const smfc_q *consequents; smfc_tnorm tnorm;
                 smfc_q no_fire; } smfc_t1_system_q;
typedef struct { const smfc_q *rows; const uint8_t *sh; smfc_q lim; } smfc_tsk_q;
typedef smfc_mf_q smfc_it2_mf_q;
typedef smfc_t1_input_q smfc_it2_input_q;
typedef struct { smfc_q x; smfc_q f_lo; smfc_q f_hi; uint32_t lam; } smfc_tr_slot_q;
typedef struct { unsigned n_inputs; const smfc_it2_input_q *inputs; unsigned n_rules;
                 const signed char *antecedents; const smfc_q *c_lo; const smfc_q *c_hi;
                 smfc_tnorm tnorm; smfc_tr_method reducer; smfc_q q; smfc_q no_fire;
                 } smfc_it2_system_q;
typedef struct { smfc_q *g_lo; smfc_q *g_hi; smfc_q *f_lo; smfc_q *f_hi;
                 smfc_tr_slot_q *work; } smfc_it2_work_q;
"""


@pytest.fixture(scope="session")
def qrt():
    """The fixed-point runtime (Q_RUNTIME_FILES) as one cffi module, cached by content."""
    from smfc_fmi.build import cffi_build

    fix = ("floor_shr", "round_shr", "rescale", "ratio", "add", "sub", "mul", "cvt", "sat",
           "min", "max", "clip", "div", "sqrt")
    cdef = (cffi_build.fix_cdef(tuple(f"smfc_{n}_q" for n in fix)) + Q_RUNTIME_STRUCTS
            + cffi_build.prototypes("smfc_fuzzy_q.h", ["smfc_t1_wavg_q", "smfc_t1_tsk_q"])
            + cffi_build.prototypes("smfc_fzx_q.h", ["smfc_normalise_q", "smfc_it2_eval_q"])
            + cffi_build.prototypes("smfc_tr_q.h", ["smfc_tr_reduce_q", "smfc_tr_wm_bounds_q"]))
    return cffi_build.build_runtime_module("qrt", "q16.16", Q_RUNTIME_FILES, cdef,
                                           ["smfc_fzx_q.h"], build_root=cffi_build.cache_root())


@pytest.fixture(scope="session")
def pendulum():
    """The example module (controller(kind), EXPERIMENT, REFERENCES, PLANT, GAIN)."""
    return load_example()


@pytest.fixture(scope="session")
def pendulum_plans(pendulum):
    return {r.name: r.controller.lower() for r in pendulum.EXPERIMENT.runs}


@dataclass(frozen=True)
class ExampleRun:
    """The output of ``smfc run examples/pendulum_fuzzy_gain.py``."""

    out: Path
    stderr: str
    summary: dict


@pytest.fixture(scope="session")
def example_run(tmp_path_factory: pytest.TempPathFactory) -> ExampleRun:
    """``smfc run`` on the README's small example, once per test session: with pytest-xdist the
    workers share one run (the first one to get the lock runs it, the others read it)."""
    base = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        base = base.parent  # the session's folder, shared by the workers
    out = base / "example_run"
    with open(base / "example_run.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not (out / "summary.json").is_file():
            shutil.rmtree(out, ignore_errors=True)
            proc = subprocess.run([sys.executable, "-m", "smfc_fmi", "run", str(EXAMPLE),
                                   "--out", str(out)], cwd=ROOT, capture_output=True, text=True,
                                  timeout=900)
            assert proc.returncode == 0, proc.stderr[-4000:]
            (out / "stderr.txt").write_text(proc.stderr)
    return ExampleRun(out, (out / "stderr.txt").read_text(),
                      json.loads((out / "summary.json").read_text()))


def require_tool(name: str, *fallbacks: str | Path) -> str:
    """Path of an external tool (on PATH, else the first executable of ``fallbacks``); skips
    locally when missing, fails in CI (SMFC_REQUIRE_TOOLS=1)."""
    path = shutil.which(name) or next((str(f) for f in fallbacks if os.access(f, os.X_OK)), None)
    if path is None:
        msg = f"required tool {name!r} is not installed"
        if os.environ.get("SMFC_REQUIRE_TOOLS") or os.environ.get("CI"):
            pytest.fail(msg)
        pytest.skip(msg)
    return path


def require_unicorn() -> None:
    """The unicorn emulator (the LPC1768 target runs): skips locally when missing, fails in CI."""
    if importlib.util.find_spec("unicorn") is None:
        msg = "the unicorn emulator (pip install unicorn) is not installed"
        if os.environ.get("SMFC_REQUIRE_TOOLS") or os.environ.get("CI"):
            pytest.fail(msg)
        pytest.skip(msg)


EXAMPLES = sorted((ROOT / "examples").glob("*.py"))


def example_plans() -> dict:
    """``"<example>/<run>"`` -> plan of every run of every example (systems left out: their
    controllers are those of pendulum_fuzzy_gain)."""
    plans = {}
    for path in EXAMPLES:
        mod = load_example(path)
        for run in mod.EXPERIMENT.runs:
            if hasattr(run, "controller"):
                plans[f"{path.stem}/{run.name}"] = run.controller.lower()
    return plans


# -- markers -------------------------------------------------------------------------------------
#: modules where every test compiles C (FMUs, cffi builds, the fixed-point runtime, closed
#: loops, the wheel); a few pure-Python tests among them are marked c too, which is harmless
C_MODULES = frozenset({"test_cffi_build", "test_closed_loop", "test_fixed_point", "test_mamdani_c",
                       "test_fixed_point_it2", "test_fmu", "test_fmu_fixed", "test_fmu_fuzz",
                       "test_heli2dof", "test_it2_closed_loop", "test_wheel", "test_golden",
                       "test_runtime_api", "test_plants",
                       "test_platforms", "test_specialised", "test_cmaster",
                       "test_cmaster_systems"})
#: fixtures that build C: a test using one compiles C, whatever its module
C_FIXTURES = frozenset({"example_run", "rt", "pw", "bank", "c_reducers", "reports",
                        "it2_report", "qrt"})
#: programs a unit test must not start
_COMPILER = re.compile(r"^(.*-)?(cc|gcc|g\+\+|c\+\+|clang|clang\+\+|ld|as|cmake|make)(-[\d.]+)?$")
#: in the other modules the tests are pure Python except those whose function name matches
C_TESTS = {
    "test_api": re.compile(r"^test_(write_c_and_sil|sil_batch_equals_step_by_step|type_reducers_python_and_c|"
                           r"build_fmu)$"),
    "test_codegen": re.compile(r"^test_(strict_compile|directory_builds_on_its_own|"
                               r"odd_names_do_not_clash)$"),
    "test_it2_controllers": re.compile(r"^test_(first_order_tsk_and_type1_firings|"
                                       r"normalised_firings_and_interval_ends)$"),
    "test_target": re.compile(r"^test_(cli_target_json|cli_target_float32_it2_does_not_fit|"
                              r"skeleton_builds_without_rate_inputs)$"),
    "test_type_reducers": re.compile(r"^test_c_"),
}


def _kind(item: pytest.Item) -> str:
    """``c`` or ``unit`` for a test without an explicit marker (see the tables above)."""
    module = getattr(item, "module", None)
    name = module.__name__.rpartition(".")[2] if module is not None else ""
    func = getattr(item, "originalname", item.name)
    if (name in C_MODULES or C_FIXTURES.intersection(getattr(item, "fixturenames", ()))
            or (name in C_TESTS and C_TESTS[name].search(func))):
        return "c"
    return "unit"


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    for item in items:
        if item.get_closest_marker("unit") is None and item.get_closest_marker("c") is None:
            item.add_marker(_kind(item))


@functools.cache
def _import_every_module() -> None:
    """Import every module of smfc_fmi (a module imported during a unit test would otherwise
    bind the patched find_cc for good)."""
    import smfc_fmi

    for info in pkgutil.walk_packages(smfc_fmi.__path__, "smfc_fmi."):
        if info.name != "smfc_fmi.__main__":
            importlib.import_module(info.name)


@pytest.fixture(autouse=True)
def _unit_tests_compile_nothing(request: pytest.FixtureRequest,
                                monkeypatch: pytest.MonkeyPatch) -> None:
    """A ``unit`` test must not reach a C compiler: every module of smfc_fmi that looks one up
    (host or cross) gets a function that fails the test instead, and so does starting a
    compiler, linker, cmake or make as a subprocess."""
    if request.node.get_closest_marker("unit") is None:
        return
    _import_every_module()  # so that every module's own find_cc binding is patched

    message = f"{request.node.nodeid} is marked unit but compiles C: mark it c"

    def refuse(*_args: object, **_kw: object) -> str:
        raise AssertionError(message)

    for name, mod in list(sys.modules.items()):
        if name == "smfc_fmi" or name.startswith("smfc_fmi."):
            for attr in ("find_cc", "find_arm_cc", "find_zig_cc"):
                if callable(getattr(mod, attr, None)):
                    monkeypatch.setattr(mod, attr, refuse)

    class Popen(subprocess.Popen):  # type: ignore[type-arg]
        def __init__(self, args: object, *a: object, **kw: object) -> None:
            argv = [args] if isinstance(args, (str, bytes, os.PathLike)) else list(args)  # type: ignore[call-overload]
            if argv and _COMPILER.search(os.path.basename(os.fsdecode(argv[0]).split()[0])):
                raise AssertionError(message)
            super().__init__(args, *a, **kw)  # type: ignore[arg-type]

    monkeypatch.setattr(subprocess, "Popen", Popen)


def first_order_tie(fs: Any, u: Any) -> bool:
    """True when a consequent equals the upper-firing mean of (3.82) (to float64 rounding):
    first_order weighs that rule by sgn(c - mean) (3.83), which the exact integer mean (0 at
    a symmetric point) and float64's rounded one decide differently -- the method's own
    discontinuity. ``fs``: a reference IT2System, ``u``: its inputs."""
    f_hi = fs.firings(u)[1]
    for c in (fs.c_lo, [-v for v in fs.c_hi]):
        mean = sum(f * x for f, x in zip(f_hi, c)) / sum(f_hi)
        if any(abs(x - mean) < 1e-9 for x in c):
            return True
    return False


def lockstep(controller: Any, plan: Any, inputs: list) -> list:
    """``((outputs, flags), (reference outputs, flags))`` per step of a compiled controller
    (reset first) and the float64 reference of ``plan`` fed the same inputs."""
    from smfc_fmi.reference import ReferenceController
    controller.reset()
    ref = ReferenceController(plan)
    return [(controller.step(u), ref.step(u)) for u in inputs]


def float32_worst_relative(controller: Any, plan: Any, inputs: list) -> float:
    """The worst |y - y_ref| / max(1, |y_ref|) of a float32 build over ``inputs`` (rounded to
    float32 first, so that only the arithmetic differs); every step's flags equal the reference's."""
    import numpy as np
    ins = [[float(np.float32(v)) for v in u] for u in inputs]
    worst = 0.0
    for (y, f), (yr, fr) in lockstep(controller, plan, ins):
        assert f == fr
        worst = max(worst, *(abs(a - b) / max(1.0, abs(b)) for a, b in zip(y, yr)))
    return worst


def fixed_worst_lsb(controller: Any, plan: Any, inputs: list,
                    each: Any = None) -> dict[str, float]:
    """The worst |y - y_ref| of a q16.16 build per output, in LSB of the output's format, over
    ``inputs`` (quantised to the input formats first, so that only the arithmetic differs);
    every step's flags equal the reference's; ``each(outputs by name)`` sees every step."""
    from smfc_fmi.backends.fixed import formats, q_raw
    rep = formats(plan)
    fin = [rep["inputs"][n]["frac"] for n in plan.names("inputs")]
    fout = [rep["outputs"][n]["frac"] for n in plan.names("outputs")]
    ins = [[q_raw(v, f) / 2.0**f for v, f in zip(u, fin)] for u in inputs]
    names = plan.names("outputs")
    worst = dict.fromkeys(names, 0.0)
    for (y, f), (yr, fr) in lockstep(controller, plan, ins):
        assert f == fr
        for n, a, b, fo in zip(names, y, yr, fout):
            worst[n] = max(worst[n], abs(a - b) * 2.0**fo)
        if each is not None:
            each(dict(zip(names, y)))
    return worst


def numeric_builds(plan: Any, root: Any) -> dict:
    """The cffi builds of ``plan`` in float64, float32 and q16.16 under ``root``."""
    from smfc_fmi.build import cffi_build
    return {n: cffi_build.build_controller(plan, n, build_root=root)
            for n in ("float64", "float32", "q16.16")}


def asan_child(code: str) -> str:
    """Run Python ``code`` in a child with the compiler's ASan runtime preloaded (for the
    -fsanitize=undefined,address builds); its last line of stdout. Skips without libasan."""
    from smfc_fmi.build.cc import find_cc
    cc = find_cc()
    asan = subprocess.run([cc, "-print-file-name=libasan.so"], capture_output=True,
                          text=True).stdout.strip()
    if not os.path.isabs(asan):
        pytest.skip(f"{cc} has no libasan.so")
    env = {**os.environ, "LD_PRELOAD": asan, "ASAN_OPTIONS": "detect_leaks=0",
           "PYTHONPATH": str(ROOT)}
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=env, cwd=ROOT, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc.stdout.splitlines()[-1]


def boundary_flag(inputs: Any) -> int:
    """The flag a q16.16 host step adds for ``inputs``: FLAG_NONFINITE when one is NaN or inf
    (it enters as its saturated Q value, NaN as 0), else 0."""
    return 0 if all(math.isfinite(v) for v in inputs) else 2
