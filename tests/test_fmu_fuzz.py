"""Robustness of the FMU layers under the sanitizers: a property-based fuzzer of FMI call
sequences and argument values.

A C harness (tests/harness/fmu_harness.c) is linked statically with an FMU's own C sources
(the ones shipped in sources/) and built with gcc -fsanitize=address,undefined. Hypothesis
generates call scripts (instantiate with right / wrong / NULL tokens and odd resource
locations, the state machine in any order, set / get with NaN, infinities, huge values, bounds
and unknown value references, doStep with bad, jittered and multi-sample steps, FMU states:
get / set / free / serialize / corrupt / truncate / deserialize, unsupported functions, NULL
instances and arrays), each run in a child process: a crash, a sanitizer report, a leak, an
OK status with a NaN value or an undeclared log category fails the example.
"""

from __future__ import annotations

import math
import os
import subprocess
import zipfile
from pathlib import Path

import pytest
from conftest import require_tool
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from smfc_fmi.build import fmu as fmub
from smfc_fmi.build.cc import SANITIZE_FLAGS

HARNESS = Path(__file__).parent / "harness" / "fmu_harness.c"
#: sequences per (FMU, FMI version); 5 combinations run
EXAMPLES = int(os.environ.get("SMFC_FUZZ_EXAMPLES", "250"))
TIMEOUT = 60
SANITIZER_MARKS = ("AddressSanitizer", "LeakSanitizer", "runtime error", "UndefinedBehavior")


#: sanitized builds of five FMUs and hypothesis-driven call sequences
pytestmark = pytest.mark.slow


class Target:
    """A sanitized harness binary for one FMU and the variables a script can use."""

    def __init__(self, fmu: Path, version: int, workdir: Path) -> None:
        from fmpy import read_model_description

        self.version = version
        md = read_model_description(str(fmu))
        self.vars = [v for v in md.modelVariables if v.causality != "independent"]
        self.time_vr = next((v.valueReference for v in md.modelVariables
                             if v.causality == "independent"), None)
        #: the type most variables have (FMI 3 float32 controllers: Float32)
        self.typ = "f32" if sum(v.type == "Float32" for v in self.vars) * 2 > len(self.vars) \
            else "f64"
        src = workdir / "sources"
        with zipfile.ZipFile(fmu) as zf:
            for n in zf.namelist():
                if n.startswith("sources/"):
                    zf.extract(n, workdir)
        c_files = sorted(str(p) for p in src.glob("*.c"))
        self.exe = workdir / "harness"
        gcc = require_tool("gcc")
        cmd = [gcc, "-std=c99", "-g", "-O1", *SANITIZE_FLAGS, f"-DHARNESS_FMI={version}",
               f"-I{src}", str(HARNESS), *c_files, "-lm", "-o", str(self.exe)]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr

    def run(self, script: str) -> str:
        env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:exitcode=90",
                   UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:exitcode=91")
        proc = subprocess.run([str(self.exe)], input=script, capture_output=True, text=True,
                              timeout=TIMEOUT, env=env)
        report = f"--- script\n{script}\n--- stdout (tail)\n{proc.stdout[-3000:]}\n" \
                 f"--- stderr\n{proc.stderr[-4000:]}"
        assert proc.returncode == 0, f"harness exited with {proc.returncode}\n{report}"
        assert not any(m in proc.stderr for m in SANITIZER_MARKS), report
        assert proc.stdout.rstrip().endswith("END"), report
        check_statuses(script, proc.stdout, report)
        return proc.stdout


def check_statuses(script: str, stdout: str, report: str) -> None:
    """The documented statuses: NaN / inf in set and bad h are errors, unsupported functions
    and NULL instances are errors; never Fatal."""
    results = [ln for ln in stdout.splitlines() if not ln.startswith("LOG ")]
    cmds = [ln for ln in script.splitlines() if ln.strip()]
    assert len(results) == len(cmds) + 1, report  # + END
    for cmd, res in zip(cmds, results):
        words, out = cmd.split(), res.split()
        assert out[0] == words[0], report
        if out[1:2] == ["skipped"] or words[0] in ("inst", "free", "flip", "trunc"):
            continue
        n_status = {"get": 1, "set": 1, "step": 1, "ser": 1, "status": 1}.get(words[0])
        fields = out[1:] if n_status is None else out[1:1 + n_status]
        statuses = [int(x) for x in fields if x.lstrip("-").isdigit()]
        where = f"{cmd} -> {res}\n{report}"
        assert statuses and all(0 <= x <= 3 for x in statuses), where
        if words[0] == "set" and any(not math.isfinite(float(x)) for x in words[5::2]):
            assert statuses[0] == 3, where
        if words[0] == "step":
            h = float(words[3])
            if not (h > 0) or not math.isfinite(h):
                assert statuses[0] == 3, where
        if words[0] in ("unsup", "nullinst"):
            assert all(x == 3 for x in statuses), where
        if words[0] == "other":
            assert all(x == 3 for x in statuses[:-1]) and statuses[-1] == 0, where


# -- strategies -------------------------------------------------------------------------------
SPECIAL = [0.0, -0.0, 1.0, -1.0, 1e-3, 0.5, 1e308, -1e308, 5e-324, 3.5e38, -3.5e38, 1e30,
           math.nan, math.inf, -math.inf]
RESOURCES = ["file:///tmp/x/resources", "file:///tmp/x/resources/", "file://localhost/tmp/a%20b/",
             "file:/tmp/r", "/tmp/native/resources/", "file://remote/share/", "http://x/y",
             "file:///bad%zzescape", "file:///nul%00byte", "", "file:", "C:\\res\\",
             "\x01\x02garbage\x7f", "file:///" + "a" * 2000, "relative/path"]


def values_for(t: Target, draw: st.DrawFn, vr: int) -> float:
    v = next((x for x in t.vars if x.valueReference == vr), None)
    choices = list(SPECIAL)
    inside = st.floats(-10.0, 10.0)
    if v is not None:
        for b in (v.min, v.max, v.start):
            if b is not None:
                x = float(b)
                choices += [x, x * (1 + 1e-9) + 1e-9, x - 1.0]
        lo = -1e3 if v.min is None else float(v.min)
        hi = 1e3 if v.max is None else float(v.max)
        inside = st.floats(lo, hi)
    return draw(st.one_of(inside, inside, st.sampled_from(choices),
                          st.floats(allow_nan=True, allow_infinity=True, width=64)))


@st.composite
def command(draw: st.DrawFn, t: Target) -> str:
    s = draw(st.sampled_from([0, 0, 0, 1]))
    vrs = [v.valueReference for v in t.vars] + ([t.time_vr] if t.time_vr is not None else [])
    known = st.sampled_from(vrs)
    vr_st = st.one_of(known, known, known, known, known, known, st.integers(0, 40),
                      st.just(4294967295))
    kind = draw(st.sampled_from(
        ["inst", "free", "setup", "enter", "exit", "term", "reset", "log", "set", "set", "set",
         "get", "get", "step", "step", "step", "step", "step", "step", "status", "gst",
         "gstnew", "gstnew", "sst", "fst", "ser", "ser", "des", "des", "flip", "trunc",
         "unsup", "other", "nullinst", "setnull", "getnull", "shape"]))
    slot = st.sampled_from([0, 0, 0, 1, 7])  # FMU-state slots (7: mostly empty)
    blob = st.sampled_from([0, 0, 1])
    typ = t.typ if draw(st.integers(0, 9)) else ("f64" if t.typ == "f32" else "f32")
    if kind == "inst":
        mode = draw(st.sampled_from([0, 0, 0, 1, 2, 3, 4]))
        res = draw(st.one_of(st.just(None), st.sampled_from(RESOURCES),
                             st.text(max_size=30)))
        hexres = "-" if res is None else (res.encode("utf-8", "replace").hex() or "00")
        return f"inst {s} {mode} {draw(st.integers(0, 1))} {hexres}"
    if kind == "setup":
        t0 = draw(st.sampled_from([0.0, 0.0, 1.5, -2.0, math.nan, math.inf, 1e12]))
        return f"setup {s} {t0!r} {draw(st.integers(0, 1))} {draw(st.sampled_from(SPECIAL))!r}"
    if kind == "log":
        cats = draw(st.lists(st.sampled_from(["logEvents", "logStatusWarning", "logStatusDiscard",
                                              "logStatusError", "logAll", "NULL", "bogus"]),
                             max_size=4))
        return f"log {s} {draw(st.integers(0, 1))} {len(cats)} {' '.join(cats)}"
    if kind in ("set", "get"):
        chosen = draw(st.lists(vr_st, min_size=0, max_size=6))
        if kind == "get":
            return f"get {s} {typ} {len(chosen)} {' '.join(map(str, chosen))}"
        pairs = " ".join(f"{vr} {values_for(t, draw, vr)!r}" for vr in chosen)
        return f"set {s} {typ} {len(chosen)} {pairs}"
    if kind == "step":
        h = draw(st.one_of(
            st.sampled_from([1e-3, 1e-3, 2.5e-3, 5e-4, 1e-4, 0.01, 0.1, 0.0, -1e-3, math.nan,
                             math.inf, 1e-300, 2.0]),
            st.floats(1e-6, 0.05)))
        when = draw(st.sampled_from(["now", "now", "now", "now+3e-17", "now-2e-16", "now+0.5",
                                     "0.0", "nan"]))
        return f"step {s} {when} {h!r}"
    if kind in ("gst", "gstnew", "sst", "fst"):
        return f"{kind} {s} {draw(slot)}"
    if kind == "ser":
        return f"ser {s} {draw(slot)} {draw(blob)}"
    if kind == "des":
        return f"des {s} {draw(blob)} {draw(slot)}"
    if kind == "flip":
        return f"flip {draw(blob)} {draw(st.integers(0, 500))} {draw(st.integers(1, 255))}"
    if kind == "trunc":
        return f"trunc {draw(blob)} {draw(st.integers(0, 300))}"
    if kind == "nullinst":
        return "nullinst"
    if kind in ("setnull", "getnull"):
        return f"{kind} {s} {draw(st.integers(0, 3))}"
    if kind == "shape":
        return f"shape {s} {draw(st.integers(0, 5))} {draw(st.integers(0, 5))}"
    return f"{kind} {s}"


STEPPING = ["inst 0 0 0 -", "setup 0 0.0 0 0.0", "enter 0", "exit 0"]
PREFIXES = [[], ["inst 0 0 1 -"], STEPPING, STEPPING,
            STEPPING + ["step 0 now 0.001", "gstnew 0 0"],
            STEPPING + ["step 0 now 0.001", "gstnew 0 0", "ser 0 0 0", "step 0 now 0.001"],
            ["inst 0 0 0 -", "setup 0 0.0 0 0.0", "enter 0"],
            ["inst 0 0 1 -", "setup 0 0.0 1 10.0", "enter 0", "exit 0"],
            STEPPING + ["inst 1 0 0 -", "setup 1 0.0 0 0.0", "enter 1", "exit 1"]]


def scripts(t: Target) -> st.SearchStrategy[str]:
    return st.builds(lambda pre, body: "\n".join(pre + body) + "\n", st.sampled_from(PREFIXES),
                     st.lists(command(t), min_size=5, max_size=60))


# -- targets ------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def targets(tmp_path_factory: pytest.TempPathFactory, pendulum_plans: dict) -> dict:
    base = tmp_path_factory.mktemp("fuzz")
    out = {}
    for v in (2, 3):
        plant = fmub.build_plant_fmu("pendulum", base / f"p{v}", fmi_version=v)
        ctrl = fmub.build_controller_fmu(pendulum_plans["adaptive_gain"], base / f"c{v}.fmu",
                                         numeric="float32" if v == 3 else "float64",
                                         fmi_version=v)
        for key, fmu in (("plant", plant), ("controller", ctrl)):
            wd = base / f"{key}{v}"
            wd.mkdir()
            out[(key, v)] = Target(fmu, v, wd)
    q16 = fmub.build_controller_fmu(pendulum_plans["adaptive_gain"], base / "q2.fmu",
                                    numeric="q16.16", fmi_version=2)
    (base / "q16").mkdir()
    out[("controller-q16.16", 2)] = Target(q16, 2, base / "q16")
    return out


#: every target: the plant and the controller (FMI 2 float64, FMI 3 float32) and the FMI 2
#: q16.16 controller
KEYS = [("plant", 2), ("controller", 2), ("plant", 3), ("controller", 3),
        ("controller-q16.16", 2)]


FIXED = """\
nullinst
inst 0 1 1 -
inst 0 2 1 -
inst 0 3 1 -
inst 0 4 1 -
inst 0 0 1 {res0}
inst 1 0 1 {res1}
inst 2 0 1 {res2}
inst 3 0 1 {res3}
free 1
free 2
free 3
log 0 1 2 logEvents bogus
log 0 0 1 NULL
unsup 0
other 0
get 0 f64 1 1
step 0 now 0.001
setup 0 0.0 1 -1.0
setup 0 0.0 0 0.0
enter 0
get 0 f64 1 1
exit 0
set 0 f64 1 1 nan
set 0 f64 1 1 inf
set 0 f64 1 1 1e308
setnull 0 2
getnull 0 2
shape 0 2 3
step 0 now 0.0
step 0 now -0.001
step 0 now nan
step 0 now+0.5 0.001
step 0 now 0.001
step 0 now+3e-17 0.0025
gst 0 0
ser 0 0 0
step 0 now 0.001
des 0 0 1
sst 0 1
flip 0 40 1
des 0 0 2
trunc 0 10
des 0 0 2
fst 0 0
fst 0 0
sst 0 0
status 0
term 0
step 0 now 0.001
get 0 f64 1 1
reset 0
get 0 f64 1 1
gst 0 3
"""


def _fixed_script() -> str:
    res = ["file:///tmp/a%20b/resources", "file://localhost/tmp/r/", "/native/path/",
           "\x01garbage%zz"]
    return FIXED.format(**{f"res{i}": r.encode().hex() for i, r in enumerate(res)})


@pytest.mark.parametrize("key", KEYS, ids=lambda k: f"{k[0]}-fmi{k[1]}")
def test_fixed_script_under_sanitizers(targets: dict, key: tuple[str, int]) -> None:
    """Every bad call once, in a known order: statuses as documented, no sanitizer report."""
    out = targets[key].run(_fixed_script())
    lines = [ln for ln in out.splitlines() if not ln.startswith("LOG ")]
    assert lines[1:5] == ["inst NULL"] * 4  # wrong / NULL token, wrong type, no logger
    assert "resources: /tmp/a b/resources/" in out
    assert "resources: /tmp/r/" in out and "resources: /native/path/" in out
    assert "is not usable; ignored" in out
    steps = [ln for ln in lines if ln.startswith("step")]
    assert [int(s.split()[1]) for s in steps] == [3, 3, 3, 3, 3, 0, 0, 0, 3]
    des = [ln for ln in lines if ln.startswith("des")]
    assert [int(d.split()[1]) for d in des] == [0, 3, 3]  # intact, corrupted, truncated
    assert "discarded" not in out


@pytest.mark.parametrize("key", KEYS, ids=lambda k: f"{k[0]}-fmi{k[1]}")
def test_fuzz_call_sequences(targets: dict, key: tuple[str, int]) -> None:
    target = targets[key]

    @settings(max_examples=EXAMPLES, deadline=None, database=None, derandomize=True,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
    @given(scripts(target))
    def run(script: str) -> None:
        target.run(script)

    run()


def _restore_script(t: Target, size: int | None) -> str:
    """Save a state after three steps, restore it into a fresh instance (slot 1) and step on;
    then every single-byte change and every truncation of the serialized state (when the
    size is known) is deserialized into that instance."""
    out = next(v for v in t.vars if v.causality == "output")
    get = f"get 1 {t.typ} 1 {out.valueReference}"
    lines = [*STEPPING, "step 0 now 0.001", "step 0 now 0.001", "step 0 now 0.001",
             "gstnew 0 0", "ser 0 0 0", "inst 1 0 1 -", get, "des 1 0 1", "sst 1 1", get,
             "step 1 0.003 0.001"]
    for pos in range(size or 0):
        lines += [f"flip 0 {pos} 1", "des 1 0 2", f"flip 0 {pos} 1"]
    for n in range(size or 0):
        lines += ["ser 0 0 0", f"trunc 0 {n}", "des 1 0 2"]
    return "\n".join([*lines, "free 0", get, "step 1 0.004 0.001"]) + "\n"


@pytest.mark.parametrize("key", KEYS, ids=lambda k: f"{k[0]}-fmi{k[1]}")
def test_restore_and_corrupted_states_under_sanitizers(targets: dict,
                                                       key: tuple[str, int]) -> None:
    """A serialized state restored into a fresh instance steps on in Step Mode; each corrupted
    or truncated copy is refused with Error; no sanitizer report."""
    target = targets[key]
    first = target.run(_restore_script(target, None))
    size = int(next(ln for ln in first.splitlines() if ln.startswith("ser ")).split()[2])
    lines = [ln for ln in target.run(_restore_script(target, size)).splitlines()
             if not ln.startswith("LOG ")]
    gets = [int(ln.split()[1]) for ln in lines if ln.startswith("get")]
    assert gets == [3, 0, 0]  # Instantiated; restored to Step Mode; still after the first freed
    steps = [int(ln.split()[1]) for ln in lines if ln.startswith("step")]
    assert steps == [0, 0, 0, 0, 0]
    des = [int(ln.split()[1]) for ln in lines if ln.startswith("des")]
    assert des == [0] + [3] * (2 * size)
