"""The shape of the C runtime API (c_runtime/): one enums header in a regular form, the naming
rule, extern "C" guards, the runtime version that generated code checks with #error, and
contraction pinned off so that float32 results are the same bits under every compiler flag
set a user is likely to pick (the float32 IT2 example, gcc and clang, -march=native on an FMA
host)."""

from __future__ import annotations

import re
import shutil
import struct
import subprocess
from pathlib import Path

import pytest
from conftest import ROOT, load_example, require_tool

from smfc_fmi.backends.fixed import q_raw
from smfc_fmi.build.cc import STRICT_FLAGS
from smfc_fmi.codegen.jinja import environment
from smfc_fmi.codegen.render import render_config, render_controller, write_controller
from smfc_fmi.codegen.runtime_version import RUNTIME_VERSION
from smfc_fmi.fuzzy import type_reduce
from smfc_fmi.paths import runtime_dir
from smfc_fmi.sim.record import record
from smfc_fmi.target.build import TARGET_NUMERICS, render_skeleton

PENDULUM = load_example()
IT2 = load_example(ROOT / "examples" / "it2_pendulum.py")
PRAGMA = "#pragma STDC FP_CONTRACT OFF"
#: the headers of each arithmetic (every one is includable in a float build)
FLOAT_HEADERS = ("smfc_fuzzy.h", "smfc_fzx.h", "smfc_mam.h", "smfc_tr.h")
FIXED_HEADERS = ("smfc_fix.h", "smfc_fix_host.h", "smfc_fuzzy_q.h", "smfc_fzx_q.h", "smfc_mam_q.h",
                 "smfc_tr_q.h")
#: the enumerations of the rule layer (catalog.SNORMS, IMPLICATIONS, AGGREGATIONS, DEFUZZ)
RULE_ENUMS = {"smfc_snorm": ["MAX", "PROBOR"], "smfc_implication": ["MIN", "PROD"],
              "smfc_aggregation": ["MAX", "SUM", "PROBOR"],
              "smfc_defuzz": ["CENTROID", "BISECTOR", "MOM", "SOM", "LOM"]}
NEUTRAL_HEADERS = ("smfc_runtime.h", "smfc_enums.h", "smfc_math.h", "smfc_lpc1768.h")
#: included by the runtime's own .c files only (no API, no extern "C" block)
PRIVATE_HEADERS = ("smfc_tr_shared.h", "smfc_mam_shared.h")


def _headers() -> list[Path]:
    """The runtime's public headers."""
    return sorted(p for p in runtime_dir().glob("*.h") if p.name not in PRIVATE_HEADERS)


# -- one enums header ----------------------------------------------------------------------------
ENUM_LINE = re.compile(r"^    (SMFC_[A-Z0-9_]+) = (-?\d+),? +/\* .+ \*/$")
DEFINE_LINE = re.compile(r"^#define (SMFC_[A-Z0-9_]+) (\(?-?\d+u?\)?) +/\* .+ \*/$")


def _enums() -> dict[str, dict[str, int]]:
    """type name -> enumerator -> value, parsed from the regular form of smfc_enums.h (every
    line of an enum body is one enumerator with an explicit value and a comment)."""
    text = (runtime_dir() / "smfc_enums.h").read_text()
    out = {}
    for body, name in re.findall(r"typedef enum \{\n(.*?)\n\} (\w+);", text, flags=re.S):
        vals = {}
        for line in body.split("\n"):
            m = ENUM_LINE.match(line)
            assert m, f"{name}: not one enumerator with a value and a comment: {line!r}"
            vals[m.group(1)] = int(m.group(2))
        out[name] = vals
    return out


def test_one_enums_header_three_concepts() -> None:
    enums = _enums()
    assert set(enums) == {"smfc_mf_kind", "smfc_tnorm", "smfc_tr_method", *RULE_ENUMS}
    for name, items in RULE_ENUMS.items():
        assert [k.split("_", 2)[2] for k in enums[name]] == items, name
    assert [k[8:] for k in enums["smfc_mf_kind"]] == [
        "TRAP", "LSHOULDER", "RSHOULDER", "GAUSS", "BELL", "SIGMOID", "IT2_GMEAN", "IT2_GSIGMA",
        "IT2_TWIDTH", "IT2_TCENTRE", "IT2_ELLIP"]
    assert list(enums["smfc_tnorm"]) == ["SMFC_TNORM_PROD", "SMFC_TNORM_MIN"]
    assert [k[8:] for k in enums["smfc_tr_method"]] == [
        "KM", "EKM", "IASC", "EIASC", "SORTFREE", "NT", "BMM", "FIRST_ORDER", "WM"]
    for vals in enums.values():
        assert len(set(vals.values())) == len(vals)
    text = (runtime_dir() / "smfc_enums.h").read_text()
    defines = {m.group(1): m.group(2) for line in text.split("\n") if (m := DEFINE_LINE.match(line))}
    assert defines == {"SMFC_TR_OK": "0", "SMFC_TR_NO_FIRE": "1", "SMFC_TR_INVALID": "(-1)",
                       "SMFC_FLAG_NO_FIRE": "1u", "SMFC_FLAG_NONFINITE": "2u", "SMFC_FLAG_DOMAIN": "4u",
                       "SMFC_MAX_INPUTS": "4", "SMFC_MAX_MFS_PER_INPUT": "16"}
    # no other runtime file declares an enumeration
    for p in runtime_dir().glob("*.[ch]"):
        if p.name != "smfc_enums.h":
            assert "typedef enum" not in p.read_text(), p.name


def test_codegen_prints_enumerator_names_only() -> None:
    """The renderers name enumerators and never write their values: every SMFC_ name the
    Python code generator prints is an enumerator of smfc_enums.h or a runtime macro, and no
    codegen source pairs an enumerator with a number."""
    names = {k for vals in _enums().values() for k in vals}
    gen = [*(ROOT / "smfc_fmi" / "codegen").glob("*.py"), *(ROOT / "smfc_fmi" / "backends").glob("*.py")]
    src = "\n".join(p.read_text() for p in gen)
    # every enumerator the generator prints comes from the catalogue (which writes the header)
    assert not re.findall(r'"(SMFC_(?:MF|TNORM|TR|SNORM|IMP|AGG|DEFUZZ)_[A-Z0-9_]+)"', src)
    assert not re.search(r"SMFC_(MF|TNORM|TR|SNORM|IMP|AGG|DEFUZZ)_[A-Z0-9_]+\"?\s*[:=]\s*-?\d", src)
    for numeric in ("float64", "q16.16"):
        c = render_controller(IT2.EXPERIMENT.runs[0].controller.lower(), numeric)
        used = set(re.findall(r"\bSMFC_(?:MF|TNORM|TR|SNORM|IMP|AGG|DEFUZZ)_[A-Z0-9_]+", "".join(c.values())))
        assert used - {"SMFC_TR_WORK"} <= names and "SMFC_TR_SORTFREE" in used


# -- names ---------------------------------------------------------------------------------------
def _external_names(text: str) -> set[str]:
    """Function and type names a header declares (prototypes, typedefs, static inlines)."""
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    funcs = re.findall(r"^(?!return\b)\w[\w ]*?[ *](smfc_\w+)\(", text, flags=re.M)
    types = re.findall(r"^\} (smfc_\w+);", text, flags=re.M)
    types += re.findall(r"^typedef [\w ]+ (smfc_\w+);", text, flags=re.M)
    return set(funcs) | set(types)


def test_naming_rule() -> None:
    """_f on smfc_real, _q on smfc_q, _f32 on float (smfc_math.h), no suffix: neutral."""
    neutral = {"smfc_real", "smfc_q", "smfc_mf_kind", "smfc_tnorm", "smfc_tr_method", *RULE_ENUMS}
    every = set().union(*(_external_names(h.read_text()) for h in _headers()))
    assert {"smfc_tr_reduce_f", "smfc_tr_reduce_q", "smfc_t1_eval_f", "smfc_t1_eval_q",
            "smfc_mf_eval_f", "smfc_mf_eval_q", "smfc_it2_eval_f", "smfc_it2_eval_q",
            "smfc_exp_f32", "smfc_abs_f", "smfc_add_q", "smfc_tr_slot_f", "smfc_tr_slot_q",
            "smfc_it2_mf_f", "smfc_it2_mf_q"} <= every
    for h in _headers():
        names = _external_names(h.read_text())
        if h.name in FLOAT_HEADERS:
            want = "_f"
        elif h.name in FIXED_HEADERS:
            want = "_q"
        elif h.name == "smfc_math.h":
            want = "_f32"
        elif h.name == "smfc_runtime.h":
            want = "_f"
        else:
            assert not names - neutral, (h.name, names)
            continue
        bad = {n for n in names - neutral if not n.endswith(want)}
        assert not bad, (h.name, bad)
    rt = (runtime_dir() / "smfc_runtime.h").read_text()
    assert "_f    smfc_real" in rt and "_q    smfc_q" in rt  # the rule, stated at the top


def test_extern_c_guards() -> None:
    for h in _headers():
        text = h.read_text()
        assert text.count('#ifdef __cplusplus\nextern "C" {\n#endif') == 1, h.name
        assert text.count("#ifdef __cplusplus\n}\n#endif") == 1, h.name


def test_work_size_and_types_per_arithmetic(tmp_path: Path) -> None:
    """SMFC_TR_WORK is 2n slots in float builds and n in fixed builds; smfc_real exists only in
    float builds."""
    cc = require_tool("gcc")
    for numeric, work in (("float64", 10), ("float32", 10), ("q16.16", 5)):
        d = tmp_path / numeric
        d.mkdir()
        for p in runtime_dir().glob("*.h"):
            shutil.copyfile(p, d / p.name)
        (d / "smfc_config.h").write_text(render_config(numeric))
        hdr = "smfc_tr_q.h" if numeric == "q16.16" else "smfc_tr.h"
        (d / "w.c").write_text(f'#include "{hdr}"\ntypedef char check[SMFC_TR_WORK(5) == {work} ? 1 : -1];\n')
        subprocess.run([cc, *STRICT_FLAGS, "-c", str(d / "w.c"), "-o", str(d / "w.o")], check=True)
        for decl, ok in (("smfc_real r;", numeric != "q16.16"), ("smfc_q q;", numeric == "q16.16")):
            (d / "r.c").write_text(f'#include "smfc_runtime.h"\n{decl}\n')
            proc = subprocess.run([cc, *STRICT_FLAGS, "-c", str(d / "r.c"), "-o", str(d / "r.o")],
                                  capture_output=True, text=True)
            assert (proc.returncode == 0) == ok, (numeric, decl, proc.stderr)


# -- C++ ------------------------------------------------------------------------------------------
CPP_MAIN = r"""
#include <cstdio>
%(includes)s

static_assert(SMFC_RUNTIME_VERSION == %(version)d, "version");
static_assert(SMFC_TR_WORK(4) == %(work)d, "work size");

int main()
{
    static const smfc_q c[2] = {-65536, 65536}, f_lo[2] = {1 << 29, 1 << 28};
    static const smfc_q f_hi[2] = {1 << 30, 1 << 29};
    smfc_tr_slot_q work[SMFC_TR_WORK_Q(2)];
    smfc_q y_l = 0, y_r = 0;
    int rc = smfc_tr_reduce_q(SMFC_TR_KM, c, c, f_lo, f_hi, 2u, 0, 0, 0, work, &y_l, &y_r);
    smfc_q e = smfc_exp_q(0, 16u, 16u);
%(float_part)s
    std::printf("%%d %%d %%d %%d\n", rc, (int)y_l, (int)y_r, (int)e);
    return 0;
}
"""
CPP_FLOAT = r"""
    {
        static const smfc_real cf[2] = {SMFC_R(-1.0), SMFC_R(1.0)};
        static const smfc_real lo[2] = {SMFC_R(0.5), SMFC_R(0.25)}, hi[2] = {SMFC_R(1.0), SMFC_R(0.5)};
        smfc_tr_slot_f wf[SMFC_TR_WORK_F(2)];
        smfc_real a = SMFC_R(0.0), b = SMFC_R(0.0);
        rc += 10 * smfc_tr_reduce_f(SMFC_TR_KM, cf, cf, lo, hi, 2u, SMFC_R(0.5), SMFC_R(0.0),
                                    SMFC_R(0.0), wf, &a, &b);
        std::printf("%.6f %.6f\n", (double)a, (double)b);
    }
"""


@pytest.mark.parametrize("cxx", ["clang++", "g++"])
@pytest.mark.parametrize("numeric", ["float64", "float32", "q16.16"])
def test_cpp_translation_unit_includes_every_header(cxx: str, numeric: str, tmp_path: Path) -> None:
    """A C++11 file including every runtime header compiles warning-free and links against the
    C-compiled runtime (extern "C": no mangled names)."""
    if cxx == "g++" and shutil.which("g++") is None:
        pytest.skip("g++ not installed (Debian package g++)")
    cxx = require_tool(cxx) if cxx == "clang++" else cxx
    cc = require_tool("gcc")
    fixed = numeric == "q16.16"
    for p in runtime_dir().glob("*.[ch]"):
        shutil.copyfile(p, tmp_path / p.name)
    (tmp_path / "smfc_config.h").write_text(render_config(numeric))
    headers = NEUTRAL_HEADERS + FIXED_HEADERS + (() if fixed else FLOAT_HEADERS)
    assert set(headers) == {p.name for p in _headers()} - (set(FLOAT_HEADERS) if fixed else set())
    (tmp_path / "main.cpp").write_text(CPP_MAIN % {
        "includes": "\n".join(f'#include "{h}"' for h in headers), "version": RUNTIME_VERSION,
        "work": 4 if fixed else 8, "float_part": "" if fixed else CPP_FLOAT})
    srcs = ["smfc_fix.c", "smfc_fuzzy_q.c", "smfc_fzx_q.c", "smfc_tr_q.c"]
    srcs += [] if fixed else ["smfc_tr.c", "smfc_fuzzy.c", "smfc_fzx.c"]
    objs = []
    for s in srcs:
        o = tmp_path / (s + ".o")
        subprocess.run([cc, *STRICT_FLAGS, "-ffp-contract=off", "-O1", f"-I{tmp_path}", "-c",
                        str(tmp_path / s), "-o", str(o)], check=True)
        objs.append(str(o))
    exe = tmp_path / "main"
    proc = subprocess.run([cxx, "-std=c++11", "-Wall", "-Wextra", "-Wpedantic", "-Werror",
                           f"-I{tmp_path}", str(tmp_path / "main.cpp"), *objs, "-lm", "-o",
                           str(exe)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split()
    y_l, y_r = type_reduce("km", [-1.0, 1.0], [-1.0, 1.0], [0.5, 0.25], [1.0, 0.5])
    assert out[-4:] == ["0", str(q_raw(y_l, 16)), str(q_raw(y_r, 16)), "65536"], out
    if not fixed:  # rc, KM [y_l, y_r] of the float reducer
        assert [float(v) for v in out[:2]] == pytest.approx([y_l, y_r], abs=1e-6)


# -- the runtime version ------------------------------------------------------------------------
def test_runtime_version_constant_matches_header() -> None:
    text = (runtime_dir() / "smfc_runtime.h").read_text()
    m = re.search(r"^#define SMFC_RUNTIME_VERSION (\d+)$", text, flags=re.M)
    assert m is not None and int(m.group(1)) == RUNTIME_VERSION


def _generated_c(plan, numeric: str) -> dict[str, str]:
    """Every C file smfc_fmi generates for ``plan`` (controller, drivers, host boundary and
    the LPC1768 harness and skeleton)."""
    files = {k: v for k, v in render_controller(plan, numeric).items() if k.endswith((".c", ".h"))}
    if numeric in TARGET_NUMERICS:
        files["main_lpc1768.c"] = render_skeleton(plan, numeric)
        files[f"bench_{plan.name}.c"] = environment().get_template(
            "lpc1768/bench_lpc1768.c.j2").render(name=plan.name, runtime_version=RUNTIME_VERSION,
                                                 fixed=numeric == "q16.16")
    return {k: v for k, v in files.items() if k != "smfc_config.h"}


@pytest.mark.parametrize("numeric", ["float64", "float32", "q16.16"])
def test_every_generated_file_checks_the_version(numeric: str) -> None:
    check = (f"#if !defined(SMFC_RUNTIME_VERSION) || SMFC_RUNTIME_VERSION != {RUNTIME_VERSION}\n"
             "#error ")
    for plan in (PENDULUM.controller("fuzzy_gain").lower(), IT2.EXPERIMENT.runs[0].controller.lower()):
        for name, text in _generated_c(plan, numeric).items():
            assert check in text, name


def test_mismatched_runtime_fails_to_compile(tmp_path: Path) -> None:
    cc = require_tool("gcc")
    plan = PENDULUM.controller("fuzzy_gain").lower()
    write_controller(plan, "float64", tmp_path)
    rt = tmp_path / "smfc_runtime.h"
    good = rt.read_text()
    cmd = [cc, *STRICT_FLAGS, f"-I{tmp_path}", "-c", str(tmp_path / f"{plan.name}.c"), "-o",
           str(tmp_path / "x.o")]
    assert subprocess.run(cmd, capture_output=True).returncode == 0
    for bad in (good.replace(f"#define SMFC_RUNTIME_VERSION {RUNTIME_VERSION}",
                             f"#define SMFC_RUNTIME_VERSION {RUNTIME_VERSION + 1}"),
                good.replace(f"#define SMFC_RUNTIME_VERSION {RUNTIME_VERSION}\n", "")):
        assert bad != good
        rt.write_text(bad)
        proc = subprocess.run(cmd, capture_output=True, text=True)
        assert proc.returncode != 0
        assert f"generated for the smfc runtime version {RUNTIME_VERSION}" in proc.stderr


# -- contraction --------------------------------------------------------------------------------
def test_contraction_pinned_off_in_every_c_file() -> None:
    """Every runtime and generated .c file starts with the guarded STDC pragma (before any
    #include, so the inline functions of the headers are covered too); the documented build
    line carries -ffp-contract=off."""
    guard = "#if defined(__clang__) || !defined(__GNUC__)\n" + PRAGMA
    texts = {p.name: p.read_text() for p in runtime_dir().glob("*.c")}
    for plan in (PENDULUM.controller("fuzzy_gain").lower(), IT2.EXPERIMENT.runs[0].controller.lower()):
        for numeric in ("float64", "float32", "q16.16"):
            texts.update({f"{numeric}/{k}": v for k, v in _generated_c(plan, numeric).items()
                          if k.endswith(".c")})
    texts["model.c"] = environment().get_template("fmu/fmu_controller_model.c.j2").render(
        name="m", digest="", numeric="float64", fmi_version=2, T="0.001", inputs=[], outputs=[],
        params=[], states=[], host_note="", flags_output=None)
    for name, text in texts.items():
        assert guard in text, name
        assert text.index(guard) < text.index("#include"), name
    for name, text in texts.items():
        if name.split("/")[-1].startswith("main_") and "lpc1768" not in name:
            assert "cc -std=c99 -ffp-contract=off *.c -lm" in text, name
    readme = (ROOT / "README.md").read_text()
    assert "cc -std=c99 -ffp-contract=off *.c -lm" in readme
    assert "cc -std=c99 *.c" not in readme


HARNESS = r"""
#include "%(name)s.h"

#include <stdio.h>
#include <string.h>

static float from_bits(unsigned long u)
{
    float f;
    unsigned int w = (unsigned int)u;
    memcpy(&f, &w, sizeof f);
    return f;
}

static unsigned long to_bits(float f)
{
    unsigned int w;
    memcpy(&w, &f, sizeof w);
    return (unsigned long)w;
}

int main(int argc, char **argv)
{
    %(name)s_t ctl;
    smfc_real in[%(name)s_N_INPUTS], out[%(name)s_N_OUTPUTS];
    FILE *f = argc > 1 ? fopen(argv[1], "r") : NULL;
    if (f == NULL) {
        return 2;
    }
    %(name)s_init(&ctl);
    for (;;) {
        int j;
        unsigned flags;
        for (j = 0; j < %(name)s_N_INPUTS; ++j) {
            unsigned long u;
            if (fscanf(f, "%%lx", &u) != 1) {
                break;
            }
            in[j] = from_bits(u);
        }
        if (j < %(name)s_N_INPUTS) {
            break;
        }
        flags = %(name)s_step_v(&ctl, in, out);
        for (j = 0; j < %(name)s_N_OUTPUTS; ++j) {
            printf("%%08lx ", to_bits(out[j]));
        }
        printf("%%u\n", flags);
    }
    fclose(f);
    return 0;
}
"""
#: steps of the recorded closed loop of the IT2 example compared bit for bit
CONTRACTION_STEPS = 3000


def _host_has_fma() -> bool:
    try:
        return re.search(r"^flags\s*:.*\bfma\b", Path("/proc/cpuinfo").read_text(), re.M) is not None
    except OSError:
        return False


def test_float32_bit_exact_under_every_compiler_and_flags(tmp_path: Path) -> None:
    """The float32 IT2 controller built as users would build it gives the bits of the cffi
    SIL build on a recorded closed loop: gcc -std=c99 / -std=gnu99 (with the documented
    -ffp-contract=off), clang -march=native with and without the flag (the pragma alone keeps
    clang exact). On an FMA host two controls show the check has teeth: gcc -std=gnu99
    -march=native without the flag, and clang -march=native on the sources with the pragma
    removed, both fuse a*b+c and differ."""
    gcc, clang = require_tool("gcc"), require_tool("clang")
    run = IT2.EXPERIMENT.runs[0]
    plan = run.controller.lower()
    rec = record(plan, "float32", run=run, steps=CONTRACTION_STEPS)
    assert len(rec.inputs) == CONTRACTION_STEPS and "closed loop" in rec.source
    pack = [struct.unpack("<I", struct.pack("<f", v))[0] for v in (x for r in rec.inputs for x in r)]
    n_in = len(plan.inputs)
    lines = [" ".join(f"{u:08x}" for u in pack[k:k + n_in]) for k in range(0, len(pack), n_in)]
    (tmp_path / "inputs.txt").write_text("\n".join(lines) + "\n")
    want = [" ".join(f"{struct.unpack('<I', struct.pack('<f', y))[0]:08x}" for y in row) + f" {f}"
            for row, f in zip(rec.outputs, rec.flags)]

    def build(tag: str, cc: str, flags: list[str], strip_pragma: bool = False) -> list[str]:
        d = tmp_path / tag
        write_controller(plan, "float32", d)
        (d / "harness.c").write_text(HARNESS % {"name": plan.name})
        (d / f"main_{plan.name}.c").unlink()
        if strip_pragma:
            for c in d.glob("*.c"):
                c.write_text(c.read_text().replace(PRAGMA, ""))
        exe = d / "harness"
        subprocess.run([cc, *flags, f"-I{d}", *map(str, sorted(d.glob("*.c"))), "-lm", "-o",
                        str(exe)], check=True, capture_output=True)
        out = subprocess.run([str(exe), str(tmp_path / "inputs.txt")], capture_output=True,
                             text=True, check=True).stdout
        return [line.strip() for line in out.splitlines()]

    exact = {
        "gcc_c99": (gcc, ["-std=c99", "-ffp-contract=off", "-O2"]),  # the documented line, -O2
        "gcc_c99_native": (gcc, ["-std=c99", "-O2", "-march=native"]),  # ISO C: gcc does not fuse
        "gcc_gnu99": (gcc, ["-std=gnu99", "-O2"]),
        "gcc_gnu99_native": (gcc, ["-std=gnu99", "-ffp-contract=off", "-O2", "-march=native"]),
        "clang_native_flag": (clang, ["-std=c99", "-O2", "-march=native", "-ffp-contract=off"]),
        "clang_native": (clang, ["-O2", "-march=native"]),  # the pragma alone
    }
    for tag, (cc, flags) in exact.items():
        got = build(tag, cc, flags)
        assert got == want, (tag, next(k for k, (a, b) in enumerate(zip(got, want)) if a != b))
    if _host_has_fma():
        fused = build("gcc_gnu99_native_fused", gcc, ["-std=gnu99", "-O2", "-march=native"])
        assert fused != want  # without -ffp-contract=off gcc -std=gnu99 fuses on this host
        fused = build("clang_native_no_pragma", clang, ["-O2", "-march=native"], strip_pragma=True)
        assert fused != want  # and clang does without the pragma
