"""The C type reducers (c_runtime/smfc_tr.c) as a cffi module, with the API of
:func:`smfc_fmi.fuzzy.type_reduce`.

Built by :func:`smfc_fmi.build.cffi_build.build_runtime_module`: the runtime sources are
compiled with the strict flags into objects that cffi links into its module, cached under
``$SMFC_CACHE`` (default ``~/.cache/smfc_fmi``) by a hash of their content. Every method goes
through the one entry point ``smfc_tr_reduce_f`` (the method is a ``smfc_tr_method``
enumerator, whose value cffi takes from c_runtime/smfc_enums.h).
"""

from __future__ import annotations

import shutil
from collections.abc import Callable, Sequence
from functools import cache
from pathlib import Path
from types import ModuleType
from typing import Any

from .. import catalog
from ..backends import FLOAT_NUMERICS, get
from ..build.cffi_build import ENUMS_CDEF, build_runtime_module, cache_root
from ..codegen.render import render_config
from ..fuzzy.reducers import parse_options, validate
from ..paths import runtime_dir


def source_files() -> list[Path]:
    """The runtime files the reducers are built from: smfc_tr.c and every runtime header
    (smfc_runtime.h pulls in others depending on the numeric)."""
    root = runtime_dir()
    return [root / "smfc_tr.c", *sorted(root.glob("*.h"))]


#: the smfc_tr_method enumerator of each method
C_METHODS = {m: r.enum for m, r in catalog.REDUCERS.items()}

_ARGS = "const smfc_real *, const smfc_real *, const smfc_real *, const smfc_real *, size_t"
CDEF = "\n".join([
    "typedef {ctype} smfc_real;",
    ENUMS_CDEF.replace("{", "{{").replace("}", "}}"),
    "typedef struct {{ smfc_real x; smfc_real f_lo; smfc_real f_hi; unsigned lam; }} smfc_tr_slot_f;",
    f"int smfc_tr_check_f({_ARGS});",
    f"int smfc_tr_reduce_f(smfc_tr_method, {_ARGS}, smfc_real, smfc_real, smfc_real, "
    "smfc_tr_slot_f *, smfc_real *, smfc_real *);",
    f"int smfc_tr_wm_bounds_f({_ARGS}, smfc_real, smfc_real, smfc_real *);",
])


def _check(numeric: str) -> str:
    if numeric not in FLOAT_NUMERICS:
        raise ValueError(f"numeric = {numeric!r}: expected one of {sorted(FLOAT_NUMERICS)}")
    return numeric


def write_sources(dest: Path, numeric: str) -> Path:
    """Copy the reducer sources and a ``smfc_config.h`` into ``dest``; return ``dest``."""
    dest.mkdir(parents=True, exist_ok=True)
    for src in source_files():
        shutil.copyfile(src, dest / src.name)
    (dest / "smfc_config.h").write_text(render_config(_check(numeric)), encoding="utf-8")
    return dest


@cache
def load_module(numeric: str = "float64", cc: str | None = None) -> ModuleType:
    """The cffi module (``.ffi``, ``.lib``) of the reducers in ``numeric``, built on first use."""
    ctype = get(_check(numeric)).value_type
    return build_runtime_module(f"tr_{numeric}", numeric, [p.name for p in source_files()],
                                CDEF.format(ctype=ctype), ["smfc_tr.h"], cc, cache_root())


def c_type_reducer(method: str, numeric: str = "float64") -> Callable[..., tuple[float, float]]:
    """``f(c_lo, c_hi, f_lo, f_hi, **options) -> (y_l, y_r)`` running the C reducer.

    Same signature, options and ValueErrors as :func:`smfc_fmi.fuzzy.type_reduce` (the inputs
    are validated in Python first, then by the C function); returns Python floats.
    """
    parse_options(method, {})
    mod = load_module(numeric)
    ffi, lib = mod.ffi, mod.lib
    enum = getattr(lib, C_METHODS[method])

    def reduce(c_lo: Sequence[float], c_hi: Sequence[float], f_lo: Sequence[float],
               f_hi: Sequence[float], **options: Any) -> tuple[float, float]:
        (nl, nr), q = parse_options(method, options)
        arrays = validate(c_lo, c_hi, f_lo, f_hi)
        n = len(arrays[0])
        buf = [ffi.new("smfc_real[]", a) for a in arrays]
        work = ffi.new("smfc_tr_slot_f[]", 2 * n)
        yl = ffi.new("smfc_real *")
        yr = ffi.new("smfc_real *")
        rc = lib.smfc_tr_reduce_f(enum, *buf, n, q if method == "bmm" else 0.5, nl, nr, work,
                                  yl, yr)
        if rc < 0:
            raise ValueError(f"smfc_tr_reduce_f({C_METHODS[method]}) rejected the inputs "
                             f"({numeric}: a value is out of range after conversion)")
        return float(yl[0]), float(yr[0])

    reduce.__name__ = f"c_{method}_{numeric}"
    reduce.__doc__ = f"smfc_tr_reduce_f({C_METHODS[method]}) ({numeric}) via cffi."
    return reduce


def c_wm_bounds(numeric: str = "float64") -> Callable[..., tuple[float, float, float, float]]:
    """``f(c_lo, c_hi, f_lo, f_hi, no_fire=0.0)`` running ``smfc_tr_wm_bounds_f``."""
    mod = load_module(numeric)
    ffi, lib = mod.ffi, mod.lib

    def bounds(c_lo: Sequence[float], c_hi: Sequence[float], f_lo: Sequence[float],
               f_hi: Sequence[float], no_fire: Any = 0.0) -> tuple[float, float, float, float]:
        (nl, nr), _ = parse_options("wm", {"no_fire": no_fire})
        arrays = validate(c_lo, c_hi, f_lo, f_hi)
        out = ffi.new("smfc_real[4]")
        if lib.smfc_tr_wm_bounds_f(*(ffi.new("smfc_real[]", a) for a in arrays), len(arrays[0]),
                                   nl, nr, out) < 0:
            raise ValueError(f"smfc_tr_wm_bounds_f rejected the inputs ({numeric})")
        return float(out[0]), float(out[1]), float(out[2]), float(out[3])

    return bounds
