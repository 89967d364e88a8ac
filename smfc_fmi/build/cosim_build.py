"""The compiled co-simulation master (``c_runtime/cosim/``) as a cffi module.

``smfc_cosim.c`` is compiled with the strict flags against fmpy's FMI 2.0 and 3.0 headers
(copied next to it); the cdef is ``smfc_cosim.h`` itself without its preprocessor lines, so
the structures and constants are written once. Built once per content (sources, headers,
compiler, sanitizer switch) into the build cache.
"""

from __future__ import annotations

import hashlib
import json
import re
import sys
from pathlib import Path
from typing import Any

from ..paths import runtime_dir
from .cc import FP_FLAGS, STRICT_FLAGS, find_cc
from .cffi_build import _check_sanitize, _cffi_module, _root, cached_module, compiler_id
from .fmu import fmi_headers_dir

#: the master's files in c_runtime/cosim/ and the FMI headers it includes
SOURCES = ("smfc_cosim.h", "smfc_cosim.c")
FMI_HEADERS = ("fmi2TypesPlatform.h", "fmi2FunctionTypes.h", "fmi3PlatformTypes.h",
               "fmi3FunctionTypes.h")


def cosim_dir() -> Path:
    return runtime_dir() / "cosim"


def cosim_cdef() -> str:
    """``smfc_cosim.h`` for cffi: comments and preprocessor lines dropped except the
    ``#define NAME number`` constants."""
    text = (cosim_dir() / "smfc_cosim.h").read_text(encoding="utf-8")
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    keep = [line for line in text.splitlines()
            if not line.startswith("#") or re.match(r"#define SMFC_CM_\w+ \d+$", line)]
    return "\n".join(keep) + "\n"


def build_cosim(cc: str | None = None, sanitize: bool = False,
                build_root: str | Path | None = None) -> Any:
    """The master's cffi module (``.ffi``, ``.lib.smfc_cm_load`` ...), built when missing.
    ``sanitize=True`` needs the ASan runtime in the process (see
    :func:`~smfc_fmi.build.cffi_build.build_controller`)."""
    compiler = find_cc(cc)
    _check_sanitize(sanitize)
    files = {n: (cosim_dir() / n).read_text(encoding="utf-8") for n in SOURCES}
    files.update({n: (fmi_headers_dir() / n).read_text(encoding="utf-8") for n in FMI_HEADERS})
    meta = json.dumps({"cc": compiler_id(compiler), "python": sys.implementation.cache_tag,
                       "sanitize": bool(sanitize), "flags": [*STRICT_FLAGS, *FP_FLAGS],
                       "files": files}, sort_keys=True)
    modname = f"_smfc_cosim_{hashlib.sha256(meta.encode()).hexdigest()[:16]}"

    def build(work: Path) -> None:
        src = work / "src"
        src.mkdir()
        for n, text in files.items():
            (src / n).write_text(text, encoding="utf-8")
        _cffi_module(modname, cosim_cdef(), "smfc_cosim.h", src, [src / "smfc_cosim.c"],
                     compiler, sanitize, work)

    return cached_module(_root(build_root), modname, build)[0]


__all__ = ["FMI_HEADERS", "SOURCES", "build_cosim", "cosim_cdef", "cosim_dir"]
