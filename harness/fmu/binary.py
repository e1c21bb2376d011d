"""A shared library checked before it is loaded.

``dlopen`` maps a library's segments from the file; a segment that reaches past the end of
a truncated file is mapped all the same, and the first access to its missing pages is a
SIGBUS that kills the process (exit status 135) before any Python handler runs.
:func:`check_library` reads the file's headers first and refuses one whose parts lie
outside it:

- ELF (Linux): the program header table, every ``PT_LOAD`` segment's file range and the
  section header table must lie within the file, and the class (32/64-bit), byte order and
  machine must be the running interpreter's (an ELF itself);
- PE (Windows ``.dll``): the headers and every section's raw data must lie within the file;
- any other format is left to the loader (which refuses it with an error, not a signal).

:func:`fmu_library_path` is the library fmpy loads from an unpacked FMU.
"""
from __future__ import annotations

import functools
import os
import struct
import sys
from pathlib import Path

__all__ = ["check_library", "check_fmu_library", "fmu_library_path"]

_ELF_MAGIC = b"\x7fELF"
_PT_LOAD = 1
#: Bytes read from the start of a file: the ELF or PE headers (the tables may lie anywhere
#: and are read where they are).
_HEAD = 4096


def fmu_library_path(unzip_dir: str | Path, model_identifier: str, fmi_version: str) -> Path:
    """The shared library fmpy loads from the FMU unpacked in ``unzip_dir``."""
    from fmpy import platform, platform_tuple, sharedLibraryExtension

    folder = platform_tuple if str(fmi_version).startswith("3") else platform
    return Path(unzip_dir) / "binaries" / folder / (model_identifier + sharedLibraryExtension)


def check_fmu_library(unzip_dir: str | Path, model_identifier: str, fmi_version: str,
                      fmu_path: str | Path, error: type[Exception]) -> None:
    """:func:`check_library` of the library fmpy loads from the FMU ``fmu_path`` unpacked
    in ``unzip_dir`` (named as ``FMU (binaries/PLATFORM/NAME)``)."""
    library = fmu_library_path(unzip_dir, model_identifier, fmi_version)
    check_library(library, error, f"{fmu_path} ({library.relative_to(unzip_dir).as_posix()})")


def check_library(path: str | Path, error: type[Exception], name: str | None = None) -> None:
    """Raise ``error`` (one line naming ``name``, default ``path``) if the library at
    ``path`` is truncated, damaged, or an ELF of another class or machine than this
    process; a missing file or an unknown format is left to the loader."""
    path = Path(path)
    shown = name or str(path)
    try:
        with open(path, "rb") as stream:
            size = os.fstat(stream.fileno()).st_size
            head = stream.read(_HEAD)
            if head.startswith(_ELF_MAGIC):
                problem = _elf_problem(stream, head, size)
            elif head.startswith(b"MZ"):
                problem = _pe_problem(stream, head, size)
            else:
                problem = None
    except FileNotFoundError:
        return
    except OSError as exc:
        raise error(f"cannot read the shared library {shown}: {exc.strerror or exc}") from None
    if problem is not None:
        raise error(f"the shared library {shown} is {problem}; refusing to load it")


def _read(stream, offset: int, length: int) -> bytes:
    stream.seek(offset)
    return stream.read(length)


@functools.lru_cache(maxsize=1)
def _host_elf() -> tuple[int, int, int] | None:
    """(class, byte order, machine) of this interpreter's ELF, or None if it is not one."""
    try:
        with open(sys.executable, "rb") as stream:
            head = stream.read(20)
    except OSError:
        return None
    if not head.startswith(_ELF_MAGIC) or len(head) < 20:
        return None
    order = "<" if head[5] == 1 else ">"
    return head[4], head[5], struct.unpack(order + "H", head[18:20])[0]


def _elf_problem(stream, head: bytes, size: int) -> str | None:
    if len(head) < 16 or head[4] not in (1, 2) or head[5] not in (1, 2):
        return "not a valid ELF file (bad class or byte order)"
    wide, order = head[4] == 2, "<" if head[5] == 1 else ">"
    header = struct.Struct(order + ("HHIQQQIHHHHHH" if wide else "HHIIIIIHHHHHH"))
    if len(head) < 16 + header.size:
        return f"truncated ({size} bytes, shorter than its ELF header)"
    (_, machine, _, _, phoff, shoff, _, _, phentsize, phnum, shentsize, shnum,
     _) = header.unpack_from(head, 16)
    host = _host_elf()
    if host is not None and (head[4], head[5], machine) != host:
        return (f"built for another machine (ELF class {head[4]}, byte order {head[5]}, "
                f"machine {machine}; this process: class {host[0]}, byte order {host[1]}, "
                f"machine {host[2]})")
    entry = struct.Struct(order + ("IIQQQQQQ" if wide else "IIIIIIII"))
    if phnum == 0 or phentsize != entry.size:
        return "not a loadable ELF file (no program header table)"
    if phoff + phnum * phentsize > size:
        return (f"truncated ({size} bytes; its program header table ends at byte "
                f"{phoff + phnum * phentsize})")
    table = _read(stream, phoff, phnum * phentsize)
    for number in range(phnum):
        fields = entry.unpack_from(table, number * phentsize)
        # Elf64_Phdr: type, flags, offset, vaddr, paddr, filesz, ...; Elf32: type, offset,
        # vaddr, paddr, filesz, ...
        kind, offset, filesz = (fields[0], fields[2], fields[5]) if wide else \
            (fields[0], fields[1], fields[4])
        if kind == _PT_LOAD and offset + filesz > size:
            return (f"truncated ({size} bytes; its loadable segment {number} ends at byte "
                    f"{offset + filesz})")
    if shoff and shoff + max(shnum, 1) * shentsize > size:
        return (f"truncated ({size} bytes; its section header table ends at byte "
                f"{shoff + max(shnum, 1) * shentsize})")
    return None


def _pe_problem(stream, head: bytes, size: int) -> str | None:
    if len(head) < 0x40:
        return f"truncated ({size} bytes, shorter than its DOS header)"
    pe = struct.unpack_from("<I", head, 0x3C)[0]
    coff = _read(stream, pe, 24)
    if len(coff) < 24:
        return f"truncated ({size} bytes; its PE header is at byte {pe})"
    if coff[:4] != b"PE\0\0":
        return None  # a DOS program: the loader refuses it
    sections, optional = struct.unpack_from("<H", coff, 6)[0], struct.unpack_from("<H", coff, 20)[0]
    start = pe + 24 + optional
    end = start + 40 * sections
    if end > size:
        return f"truncated ({size} bytes; its section table ends at byte {end})"
    table = _read(stream, start, 40 * sections)
    for number in range(sections):
        raw_size, raw_offset = struct.unpack_from("<II", table, 40 * number + 16)
        if raw_size and raw_offset + raw_size > size:
            return (f"truncated ({size} bytes; its section {number} ends at byte "
                    f"{raw_offset + raw_size})")
    return None
