"""binfmt.exports keeps exactly the exported functions of a symbol table.

Synthetic ELF64 ``.dynsym`` and Mach-O ``LC_SYMTAB`` tables (built here, no toolchain), one
symbol per rule of the filter: ELF keeps defined (shndx != 0) FUNC symbols of GLOBAL or WEAK
binding and default visibility (st_other & 3 == 0, whatever the other bits of st_other);
Mach-O keeps external (N_EXT) non-debug symbols defined in a section (N_SECT), not private
externs (N_PEXT), without the leading underscore.
"""

from __future__ import annotations

import struct

import pytest

from smfc_fmi.build import binfmt
from smfc_fmi.errors import BuildError

#: name -> (st_info = bind << 4 | type, st_other, st_shndx); True: exported
ELF_SYMS = {
    "f_global": ((1 << 4) | 2, 0, 7, True),
    "f_weak": ((2 << 4) | 2, 0, 7, True),
    "f_other_bits": ((1 << 4) | 2, 4, 7, True),    # bits above the visibility: ignored
    "f_local": ((0 << 4) | 2, 0, 7, False),
    "f_unique": ((10 << 4) | 2, 0, 7, False),      # STB_GNU_UNIQUE
    "f_undefined": ((1 << 4) | 2, 0, 0, False),
    "f_internal": ((1 << 4) | 2, 1, 7, False),
    "f_hidden": ((1 << 4) | 2, 2, 7, False),
    "f_protected": ((1 << 4) | 2, 3, 7, False),
    "d_object": ((1 << 4) | 1, 0, 7, False),
    "f_ifunc": ((1 << 4) | 10, 0, 7, False),       # type 10 (GNU_IFUNC): low nibble 0xA
}


def _elf(machine: int, syms: dict[str, tuple[int, int, int, bool]]) -> bytes:
    strtab = b"\0"
    entries = [bytes(24)]  # symbol 0 is the null symbol
    for name, (info, other, shndx, _) in syms.items():
        entries.append(struct.pack("<IBBHQQ", len(strtab), info, other, shndx, 0, 0))
        strtab += name.encode() + b"\0"
    dynsym = b"".join(entries)
    head = 64
    shoff = head + len(strtab) + len(dynsym)
    ident = b"\x7fELF" + bytes([2, 1, 1]) + bytes(9)
    header = ident + struct.pack("<HHIQQQIHHHHHH", 3, machine, 1, 0, 0, shoff, 0, 64, 0, 0,
                                 64, 3, 0)
    sections = [bytes(64),
                struct.pack("<IIQQQQIIQQ", 0, 3, 0, 0, head, len(strtab), 0, 0, 1, 0),
                struct.pack("<IIQQQQIIQQ", 0, 11, 0, 0, head + len(strtab), len(dynsym), 1, 1,
                            8, 24)]
    assert len(header) == head
    return header + strtab + dynsym + b"".join(sections)


@pytest.mark.unit
@pytest.mark.parametrize(("machine", "arch"), [(62, "x86_64"), (183, "aarch64"), (40, "elf-40")])
def test_elf_dynsym_filter(machine: int, arch: str) -> None:
    want = {n for n, (*_, keep) in ELF_SYMS.items() if keep}
    assert binfmt.exports(_elf(machine, ELF_SYMS)) == {arch: want}


@pytest.mark.unit
def test_elf_32_bit_or_big_endian_is_refused() -> None:
    data = bytearray(_elf(62, ELF_SYMS))
    for k, v in ((4, 1), (5, 2)):
        bad = bytearray(data)
        bad[k] = v
        with pytest.raises(BuildError, match="64-bit little-endian ELF"):
            binfmt.exports(bytes(bad))


#: name -> (n_type, exported); N_STAB 0xE0, N_PEXT 0x10, N_TYPE 0x0E (N_SECT = 0x0E), N_EXT 1
MACHO_SYMS = {
    "_fmi2DoStep": (0x0F, True),
    "_fmi2Reset": (0x0F, True),
    "_local": (0x0E, False),
    "_private_extern": (0x1F, False),
    "_undefined": (0x01, False),
    "_absolute": (0x03, False),
    "_indirect": (0x0B, False),
    "_debug": (0x2F, False),
    "_debug_high": (0x8F, False),
}


def _macho(cpu: int, syms: dict[str, tuple[int, bool]], signed: bool = True) -> bytes:
    strtab = b"\0"
    nlist = b""
    for name, (ntype, _) in syms.items():
        nlist += struct.pack("<IBBHQ", len(strtab), ntype, 1, 0, 0)
        strtab += name.encode() + b"\0"
    ncmds = 2 if signed else 1
    symoff = 32 + 24 + (16 if signed else 0)
    cmds = struct.pack("<IIIIII", 0x2, 24, symoff, len(syms), symoff + len(nlist), len(strtab))
    if signed:
        cmds += struct.pack("<IIII", 0x1D, 16, 0, 0)
    header = struct.pack("<IiiIIIII", 0xFEEDFACF, cpu, 0, 6, ncmds, len(cmds), 0, 0)
    return header + cmds + nlist + strtab


@pytest.mark.unit
def test_macho_symtab_filter() -> None:
    want = {n.removeprefix("_") for n, (_, keep) in MACHO_SYMS.items() if keep}
    thin = {"x86_64": _macho(0x01000007, MACHO_SYMS), "aarch64": _macho(0x0100000C, MACHO_SYMS)}
    assert binfmt.exports(thin["x86_64"]) == {"x86_64": want}
    assert binfmt.exports(binfmt.universal(thin)) == {"x86_64": want, "aarch64": want}
    unsigned = _macho(0x0100000C, MACHO_SYMS, signed=False)
    assert binfmt.exports(_macho(0x01000007, MACHO_SYMS, signed=False)) == {"x86_64": want}
    with pytest.raises(BuildError, match="arm64 Mach-O slice without a code signature"):
        binfmt.exports(unsigned)
