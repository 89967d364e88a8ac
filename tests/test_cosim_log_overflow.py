"""The compiled master's log of a component (c_runtime/cosim/smfc_cosim.c log_append) when the
FMU logs more than it holds (SMFC_CM_MSG - 1 = 479 characters): a message that does not fit
after the older ones replaces them, so the failed run's message ends with the newest one, and
nothing is written past the buffer (the run and the messages are checked again in the master
built with -fsanitize=address,undefined).

The FMU is a stub FMI 2.0 binary compiled here: start value vr 0 is the number of messages,
vr 1 their length; its fmi2DoStep logs "m<i>:xxx..." (i = 1 .. count, each `length`
characters) and returns fmi2Error."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, asan_child

from smfc_fmi.build.cc import find_cc
from smfc_fmi.build.cosim_build import build_cosim
from smfc_fmi.build.fmu import fmi_headers_dir

pytestmark = pytest.mark.c

ROOM = 479  # SMFC_CM_MSG - 1

STUB = r"""
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fmi2Functions.h"

typedef struct {
    const fmi2CallbackFunctions *cb;
    fmi2String name;
    double count;
    double length;
} stub;

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                              fmi2String resources, const fmi2CallbackFunctions *cb,
                              fmi2Boolean visible, fmi2Boolean logging)
{
    stub *s = calloc(1, sizeof *s);
    (void)type; (void)guid; (void)resources; (void)visible; (void)logging;
    if (s != NULL) {
        s->cb = cb;
        s->name = name;
    }
    return s;
}
fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean a, fmi2Real b, fmi2Real t0,
                               fmi2Boolean d, fmi2Real e)
{
    (void)c; (void)a; (void)b; (void)t0; (void)d; (void)e;
    return fmi2OK;
}
fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }
void fmi2FreeInstance(fmi2Component c) { free(c); }
fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real v[])
{
    size_t i;
    (void)c; (void)vr;
    for (i = 0; i < n; i++) {
        v[i] = 0.0;
    }
    return fmi2OK;
}
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                       const fmi2Real v[])
{
    stub *s = c;
    size_t i;
    for (i = 0; i < n; i++) {
        if (vr[i] == 0) {
            s->count = v[i];
        } else {
            s->length = v[i];
        }
    }
    return fmi2OK;
}
fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_set)
{
    stub *s = c;
    char text[2000];
    int i;
    (void)t; (void)h; (void)no_set;
    for (i = 1; i <= (int)s->count; i++) {
        int k = snprintf(text, sizeof text, "m%d:", i);
        while (k < (int)s->length && k < (int)sizeof text - 1) {
            text[k++] = 'x';
        }
        text[k] = '\0';
        s->cb->logger(s->cb->componentEnvironment, s->name, fmi2Error, "logError", "%s", text);
    }
    return fmi2Error;
}
"""


def stub_library(out: Path) -> Path:
    """The stub FMU binary, compiled into `out`."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "stub.c").write_text(STUB, encoding="utf-8")
    so = out / "stub.so"
    subprocess.run([find_cc(), "-std=c99", "-shared", "-fPIC", "-O1", f"-I{fmi_headers_dir()}",
                    str(out / "stub.c"), "-o", str(so)], check=True, capture_output=True,
                   text=True)
    return so


def message(i: int, length: int) -> str:
    head = f"m{i}:"
    return head + "x" * max(0, min(length, 1999) - len(head))


#: (count, length) -> the log the failed run reports
CASES = {
    (2, 300): message(2, 300),  # the second does not fit after the first: it replaces it
    (3, 200): message(3, 200),  # 200 + 2 + 200 fit, + 2 + 200 do not
    (10, 200): f"{message(9, 200)}; {message(10, 200)}",
    (39, 150): f"{message(37, 150)}; {message(38, 150)}; {message(39, 150)}",  # 3 fit: 454
    (40, 150): message(40, 150),  # the fourth of a group: 454 + 2 + 150 > 479
    (4, 230): f"{message(3, 230)}; {message(4, 230)}",
    (1, 1000): message(1, 1000)[:ROOM],  # longer than the buffer alone: cut (vsnprintf)
    (3, 1000): message(3, 1000)[:ROOM],
    (5, 10): "; ".join(message(i, 10) for i in range(1, 6)),
}


def run_cases(mod, so: str, cases: list[tuple[int, int]]) -> list[tuple[int, int, int, str, str]]:
    """(status, fmi_status, step, call, message) of one run per case, all on one load."""
    ffi, lib = mod.ffi, mod.lib
    keep = [ffi.new("char[]", s) for s in (b"stub", b"{guid}", b"file:///nowhere")]
    err = ffi.new("char[]", 256)
    fmu = lib.smfc_cm_load(so.encode(), 2, *keep, err, 256)
    assert fmu != ffi.NULL, ffi.string(err)
    fmus = ffi.new("smfc_cm_fmu *[]", [fmu])
    ops = ffi.new("smfc_cm_op[]", [(lib.SMFC_CM_RECORD, 0, 0, 0), (lib.SMFC_CM_STEP, 0, 0, 0)])
    zero = ffi.new("unsigned[]", [0, 0])
    sys_ = ffi.new("smfc_cm_system *", {
        "n_components": 1, "fmus": fmus, "n_ops": 2, "ops": ops, "n_entries": 2, "vr": zero,
        "slot": zero, "n_slots": 1, "n_record": 1, "record": zero, "n_check": 0, "check": zero,
        "n_sources": 0, "sources": ffi.NULL, "steps": 3, "h": 0.5})
    n = len(cases)
    comp = ffi.new("unsigned[]", [0, 0] * n)
    vr = ffi.new("unsigned[]", [0, 1] * n)
    value = ffi.new("double[]", [float(v) for case in cases for v in case])
    starts = ffi.new("smfc_cm_start[]", [(2, comp + 2 * r, vr + 2 * r, value + 2 * r)
                                         for r in range(n)])
    rows = np.zeros(n * 4)
    res = ffi.new("smfc_cm_result[]", n)
    ok = lib.smfc_cm_run(sys_, n, starts, ffi.from_buffer("double[]", rows), res)
    lib.smfc_cm_unload(fmu)
    assert ok == 0
    return [(r.status, r.fmi_status, r.step, ffi.string(r.call).decode(),
             ffi.string(r.message).decode()) for r in res]


def test_the_log_keeps_the_newest_messages(tmp_path: Path) -> None:
    so = stub_library(tmp_path)
    mod = build_cosim()
    for case, want in CASES.items():  # one call each: the first wrong one fails, nothing after
        got, = run_cases(mod, str(so), [case])
        assert got[:4] == (mod.lib.SMFC_CM_FMI_ERROR, 3, 0, "fmi2DoStep"), case
        assert got[4] == want, (case, got[4][:80], len(got[4]))


_ASAN_CHILD = """
import json, sys
sys.path.insert(0, {tests!r})
from smfc_fmi.build.cosim_build import build_cosim
from test_cosim_log_overflow import CASES, run_cases
print(json.dumps([r[4] for r in run_cases(build_cosim(sanitize=True), {so!r}, list(CASES))]))
"""


def test_the_log_is_clean_under_the_sanitizers(tmp_path: Path) -> None:
    so = stub_library(tmp_path)
    got = json.loads(asan_child(_ASAN_CHILD.format(tests=str(ROOT / "tests"), so=str(so))))
    assert got == list(CASES.values())
