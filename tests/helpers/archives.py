"""Hostile archives, as an attacker would craft them: SSP archives with entries or component
sources that leave their folder, symlink entries, zip bombs (honest and lying headers), and
SSDs with edited experiment times and bindings.  Every archive is built from the real FMUs
(``dist/``), so that a master that does not refuse it really runs it."""
from __future__ import annotations

import functools
import re
import stat
import struct
import zipfile
import zlib
from pathlib import Path
from typing import Callable

from harness.system.ssp import ssd_bytes
from harness.system.turn import CONTROLLER_SOURCE, PLANT_SOURCE, turn_system
from helpers.paths import CONTROLLER_FMU_PATH, FMU_PATH

SSD_NAME = "SystemStructure.ssd"
#: One MiB of zeros: the unit of the bombs (deflates to ~1 kB).
MIB = 1 << 20


def turn_ssd(edit: Callable[[str], str] | None = None) -> bytes:
    """The turn's SSD, optionally edited as text."""
    text = ssd_bytes(turn_system()).decode()
    return (edit(text) if edit is not None else text).encode()


def write_zip(path: Path, entries: list[tuple[str | zipfile.ZipInfo, bytes]]) -> Path:
    """A zip of ``entries`` in that order (names as given: nothing is normalised)."""
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, data in entries:
            archive.writestr(name, data)
    return path


def turn_ssp(path: Path, *, ssd: bytes | None = None,
             extra: list[tuple[str | zipfile.ZipInfo, bytes]] = (),
             plant_fmu: Path = FMU_PATH, controller_fmu: Path = CONTROLLER_FMU_PATH) -> Path:
    """The turn's SSP archive (real FMUs) with another SSD and extra entries."""
    return write_zip(path, [(SSD_NAME, ssd if ssd is not None else turn_ssd()),
                            (PLANT_SOURCE, plant_fmu.read_bytes()),
                            (CONTROLLER_SOURCE, controller_fmu.read_bytes()), *extra])


def with_source(ssd: str, component_source: str, new_source: str) -> str:
    return ssd.replace(f'source="{component_source}"', f'source="{new_source}"')


def climbing_entry_ssp(path: Path, climb: str) -> Path:
    """The plant FMU stored under ``climb`` (e.g. ``../../escaped.fmu``), the plant's
    ``source`` naming it: a run that does not refuse it writes the FMU outside."""
    ssd = turn_ssd(lambda text: with_source(text, PLANT_SOURCE, climb))
    return write_zip(path, [(SSD_NAME, ssd), (climb, FMU_PATH.read_bytes()),
                            (CONTROLLER_SOURCE, CONTROLLER_FMU_PATH.read_bytes())])


def absolute_source_ssp(path: Path, target: Path) -> Path:
    """The plant's ``source`` an absolute path, an entry of that name holding the FMU
    (zipfile keeps the name as given)."""
    name = str(target)
    ssd = turn_ssd(lambda text: with_source(text, PLANT_SOURCE, name))
    return write_zip(path, [(SSD_NAME, ssd), (name, FMU_PATH.read_bytes()),
                            (CONTROLLER_SOURCE, CONTROLLER_FMU_PATH.read_bytes())])


def symlink_entry_ssp(path: Path, link_name: str, target: str) -> Path:
    """The turn's archive plus a symlink entry ``link_name -> target`` (an unzip that
    honours symlinks then writes through it)."""
    info = zipfile.ZipInfo(link_name)
    info.create_system = 3  # Unix: the mode bits below are read
    info.external_attr = (stat.S_IFLNK | 0o777) << 16
    return turn_ssp(path, extra=[(info, target.encode())])


@functools.lru_cache(maxsize=None)
def _deflated_zeros(size: int) -> tuple[bytes, int]:
    """(raw deflate stream of ``size`` zero bytes (whole MiB), its CRC-32): one MiB
    compressed with a full flush (byte-aligned, no back references across it), repeated,
    then a final empty block; cheap to build at any size."""
    compressor = zlib.compressobj(9, zlib.DEFLATED, -15)
    block = compressor.compress(bytes(MIB)) + compressor.flush(zlib.Z_FULL_FLUSH)
    end = zlib.compressobj(9, zlib.DEFLATED, -15).flush()
    crc, chunk = 0, bytes(MIB)
    for _ in range(size // MIB):
        crc = zlib.crc32(chunk, crc)
    return block * (size // MIB) + end, crc


def _raw_entry(archive: zipfile.ZipFile, name: str, stream: bytes, crc: int, size: int,
               declared_size: int | None = None) -> None:
    """Append an already deflated entry (``declared_size``: what the headers claim)."""
    info = zipfile.ZipInfo(name, date_time=(2020, 1, 1, 0, 0, 0))
    info.compress_type = zipfile.ZIP_DEFLATED
    info.external_attr = 0o644 << 16
    info.CRC = crc
    info.compress_size = len(stream)
    info.file_size = size if declared_size is None else declared_size
    info.header_offset = archive.fp.tell()
    archive.fp.write(info.FileHeader(zip64=False))
    archive.fp.write(stream)
    archive.filelist.append(info)
    archive.NameToInfo[name] = info
    archive.start_dir = archive.fp.tell()
    archive._didModify = True


def bomb_fmu(path: Path, size: int, *, declared_size: int | None = None,
             entry: str = "binaries/linux64/ChaplyginSleigh.so") -> Path:
    """The plant FMU with ``entry`` replaced by ``size`` zero bytes, deflated (1 MiB of
    zeros is ~1 kB); ``declared_size``: what the headers claim instead (a lying header)."""
    stream, crc = _deflated_zeros(size)
    with zipfile.ZipFile(FMU_PATH) as source, zipfile.ZipFile(path, "w") as archive:
        for item in source.infolist():
            if item.filename != entry:
                archive.writestr(item, source.read(item.filename))
        _raw_entry(archive, entry, stream, crc, size, declared_size)
    return path


def bomb_ssd_ssp(path: Path, size: int, *, declared_size: int | None = None) -> Path:
    """The turn's archive whose ``SystemStructure.ssd`` inflates to ``size`` bytes (the
    real SSD, then zeros: what a reader that trusts it holds in memory)."""
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
        stream, crc = _deflated_zeros(size)
        _raw_entry(archive, SSD_NAME, stream, crc, size, declared_size)
        archive.writestr(PLANT_SOURCE, FMU_PATH.read_bytes())
        archive.writestr(CONTROLLER_SOURCE, CONTROLLER_FMU_PATH.read_bytes())
    return path


def ssp_with_bomb_component(path: Path, bomb: Path) -> Path:
    """The turn's archive whose plant FMU is ``bomb``."""
    return turn_ssp(path, plant_fmu=bomb)


def set_experiment(ssd: str, **attributes: str) -> str:
    """The SSD with DefaultExperiment's (startTime, stopTime) or the OSP baseStepSize
    attributes replaced by the given texts."""
    for name, value in attributes.items():
        ssd, count = re.subn(rf'{name}="[^"]*"', f'{name}="{value}"', ssd)
        assert count == 1, name
    return ssd


def set_binding(ssd: str, component: str, parameter: str, kind: str, value: str) -> str:
    """The SSD with ``component.parameter`` bound to ``<ssv:KIND value="VALUE"/>``."""
    start = ssd.index(f'<ssd:Component name="{component}"')
    end = ssd.index("</ssd:Component>", start)
    block = ssd[start:end]
    edited, count = re.subn(
        rf'(<ssv:Parameter name="{re.escape(parameter)}">\s*)<ssv:\w+\b[^>]*/>',
        rf'\g<1><ssv:{kind} value="{value}" />', block)
    assert count == 1, (component, parameter)
    return ssd[:start] + edited + ssd[end:]


def central_directory_sizes(path: Path) -> list[tuple[str, int]]:
    """(name, uncompressed size) of every entry as the central directory states it."""
    data = path.read_bytes()
    out, offset = [], data.find(b"PK\x01\x02")
    while offset >= 0:
        size, = struct.unpack_from("<I", data, offset + 24)
        name_length, = struct.unpack_from("<H", data, offset + 28)
        out.append((data[offset + 46:offset + 46 + name_length].decode(), size))
        offset = data.find(b"PK\x01\x02", offset + 46)
    return out
