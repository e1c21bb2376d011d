"""Archive safety for every zip the harness opens (FMUs, SSP archives): entry names that
stay inside their folder, no symlinks, and capped uncompressed sizes.

* :func:`check_archive`: refuse, from the central directory, an archive with an absolute
  entry name, a drive letter, a backslash, a ``..`` component, a NUL, a symlink entry, a
  duplicate name, too many entries, or an entry (or a total) larger than the caps of
  :mod:`harness.defaults`; with ``verify``, also inflate every entry once, a chunk at a
  time, and refuse one that inflates past its declared size or the caps (a lying header)
  or fails its CRC.  Call it before handing the archive to any reader or unzipper.
* :func:`read_member`: one entry into memory, capped (the SSD, a model description).
* :func:`safe_extract`: unpack (all entries or some) into a folder, each path resolved and
  refused if it leaves the folder, the sizes enforced while streaming; on a refusal the
  files written are removed again.
* :func:`unpack_fmu`: :func:`safe_extract` of an FMU, then the check of the shared library
  fmpy will load (:func:`harness.fmu.binary.check_fmu_library`): what every FMU opener does
  before ``dlopen``.

``error`` is the caller's exception class (:class:`~harness.errors.SspError`,
:class:`~harness.errors.PlantError`, ...); every message is one line naming the archive
and the entry.
"""
from __future__ import annotations

import os
import re
import stat
import zipfile
import zlib
from pathlib import Path, PurePosixPath
from typing import IO, Iterable

from .. import defaults

__all__ = ["check_archive", "check_member_name", "read_member", "safe_extract", "unpack_fmu"]

#: Bytes inflated at a time.
CHUNK = 1 << 20
#: Entries read into memory as XML (capped at MAX_ARCHIVE_XML_BYTES).
XML_SUFFIXES = (".xml", ".ssd", ".ssv", ".ssm", ".ssb")
_DRIVE = re.compile(r"^[A-Za-z]:")


def _mib(size: int) -> str:
    return f"{size / 2**20:.3g} MiB"


def check_member_name(name: str, archive: object, error: type[Exception],
                      what: str = "entry") -> None:
    """Refuse an entry name (or an SSP component's ``source``) that is absolute, has a
    drive letter, a backslash, a NUL or a ``..`` component, i.e. one that an unzip could
    write outside its folder."""
    reason = None
    if not name or name in (".", "/"):
        reason = "an empty path"
    elif "\x00" in name:
        reason = "a NUL in the path"
    elif "\\" in name:
        reason = "a backslash in the path"
    elif name.startswith("/"):
        reason = "an absolute path"
    elif _DRIVE.match(name) or ":" in PurePosixPath(name).parts[0]:
        reason = "a drive letter or URI scheme"
    elif ".." in PurePosixPath(name).parts:
        reason = "a '..' component (leaves the archive's folder)"
    if reason is not None:
        raise error(f"{archive}: refused {what} {name!r}: {reason}")


def _is_symlink(info: zipfile.ZipInfo) -> bool:
    return stat.S_ISLNK(info.external_attr >> 16)


def _limit(info: zipfile.ZipInfo) -> int:
    if info.filename.lower().endswith(XML_SUFFIXES):
        return min(defaults.MAX_ARCHIVE_XML_BYTES, defaults.MAX_ARCHIVE_ENTRY_BYTES)
    return defaults.MAX_ARCHIVE_ENTRY_BYTES


def _check_infos(infos: list[zipfile.ZipInfo], label: object, error: type[Exception]) -> None:
    if len(infos) > defaults.MAX_ARCHIVE_ENTRIES:
        raise error(f"{label}: {len(infos)} entries, more than the cap "
                    f"{defaults.MAX_ARCHIVE_ENTRIES}")
    seen: set[str] = set()
    total = 0
    for info in infos:
        name = info.filename
        check_member_name(name, label, error)
        if _is_symlink(info):
            raise error(f"{label}: refused entry {name!r}: a symbolic link")
        if name in seen:
            raise error(f"{label}: refused entry {name!r}: it appears twice")
        seen.add(name)
        if info.file_size > _limit(info):
            raise error(f"{label}: entry {name!r} inflates to {_mib(info.file_size)}, more "
                        f"than the cap {_mib(_limit(info))}")
        total += info.file_size
        if total > defaults.MAX_ARCHIVE_BYTES:
            raise error(f"{label}: the entries inflate to more than the cap "
                        f"{_mib(defaults.MAX_ARCHIVE_BYTES)}")


def _stream(archive: zipfile.ZipFile, info: zipfile.ZipInfo, label: object,
            error: type[Exception], budget: list[int], sink: IO[bytes] | None = None) -> int:
    """Inflate ``info`` a chunk at a time into ``sink`` (or nowhere), refusing more bytes
    than declared, than the entry cap or than the archive's remaining ``budget``."""
    limit = min(info.file_size, _limit(info))
    count = 0
    try:
        with archive.open(info) as stream:
            while True:
                chunk = stream.read(CHUNK)
                if not chunk:
                    break
                count += len(chunk)
                budget[0] -= len(chunk)
                if count > limit or budget[0] < 0:
                    raise error(f"{label}: entry {info.filename!r} inflates past its "
                                f"declared {info.file_size} bytes or the caps")
                if sink is not None:
                    sink.write(chunk)
    except (zipfile.BadZipFile, zlib.error, EOFError, NotImplementedError,
            RuntimeError) as exc:
        raise error(f"{label}: entry {info.filename!r} is corrupt or inflates past its "
                    f"declared size ({exc})") from None
    return count


def _open(source: str | os.PathLike | IO[bytes], label: object,
          error: type[Exception]) -> zipfile.ZipFile:
    try:
        return zipfile.ZipFile(source)
    except (OSError, zipfile.BadZipFile, ValueError, EOFError) as exc:
        detail = getattr(exc, "strerror", None) or str(exc) or type(exc).__name__
        raise error(f"{label}: not a readable zip archive ({detail})") from None


def check_archive(source: str | os.PathLike | IO[bytes], error: type[Exception], *,
                  verify: bool = True, label: object = None) -> list[zipfile.ZipInfo]:
    """The entries of the zip ``source`` (a path or a seekable binary file), checked (see
    the module docstring); ``label`` names it in messages (default: the path)."""
    label = source if label is None else label
    with _open(source, label, error) as archive:
        infos = archive.infolist()
        _check_infos(infos, label, error)
        if verify:
            budget = [defaults.MAX_ARCHIVE_BYTES]
            for info in infos:
                if not info.is_dir():
                    _stream(archive, info, label, error, budget)
    return infos


def read_member(path: str | os.PathLike, name: str, error: type[Exception]) -> bytes:
    """The bytes of entry ``name`` of the archive ``path`` (checked first, then read with
    the caps enforced while inflating)."""
    check_archive(path, error, verify=False)
    with _open(path, path, error) as archive:
        try:
            info = archive.getinfo(name)
        except KeyError:
            raise error(f"{path}: no entry {name!r}") from None
        import io

        buffer = io.BytesIO()
        _stream(archive, info, path, error, [defaults.MAX_ARCHIVE_BYTES], buffer)
        return buffer.getvalue()


def safe_extract(path: str | os.PathLike, into: str | os.PathLike, error: type[Exception],
                 members: Iterable[str] | None = None) -> Path:
    """Unpack the archive ``path`` (or only ``members``) into the folder ``into``; returns
    ``into``.  Nothing is written outside it; on a refusal the files written are removed."""
    root = Path(into).resolve()
    infos = check_archive(path, error, verify=False)
    wanted = None if members is None else set(members)
    written: list[Path] = []
    budget = [defaults.MAX_ARCHIVE_BYTES]
    try:
        with _open(path, path, error) as archive:
            by_name = {info.filename: info for info in infos}
            if wanted is not None:
                missing = sorted(wanted - set(by_name))
                if missing:
                    raise error(f"{path}: no entry {missing[0]!r}")
            for info in infos:
                if wanted is not None and info.filename not in wanted:
                    continue
                target = (root / info.filename).resolve()
                if target != root and root not in target.parents:
                    raise error(f"{path}: refused entry {info.filename!r}: it resolves "
                                f"outside {root}")
                if info.is_dir():
                    target.mkdir(parents=True, exist_ok=True)
                    continue
                target.parent.mkdir(parents=True, exist_ok=True)
                # O_EXCL and no symlink followed: a file planted in the folder is not reused.
                descriptor = os.open(target, os.O_WRONLY | os.O_CREAT | os.O_EXCL
                                     | getattr(os, "O_NOFOLLOW", 0), 0o644)
                written.append(target)
                with os.fdopen(descriptor, "wb") as sink:
                    _stream(archive, info, path, error, budget, sink)
    except BaseException:
        for file in written:
            try:
                file.unlink()
            except OSError:
                pass
        raise
    return root


def unpack_fmu(path: str | os.PathLike, into: str | os.PathLike, description: object,
               error: type[Exception], fmi_version: str = "2.0", label: object = None) -> Path:
    """Unpack the FMU ``path`` into ``into`` (:func:`safe_extract`) and check the shared
    library of ``description``'s co-simulation interface before anything loads it (a
    truncated library would be a SIGBUS in ``dlopen``); returns ``into``.  Messages name
    the FMU as ``label`` (default ``path``)."""
    from .binary import check_fmu_library

    root = safe_extract(path, into, error)
    check_fmu_library(root, description.coSimulation.modelIdentifier, fmi_version,
                      path if label is None else label, error)
    return root
