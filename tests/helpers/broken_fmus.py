"""Broken-but-valid-zip copies of the sleigh FMU, as a user might hand them to the harness."""
from __future__ import annotations

import re
import zipfile
from pathlib import Path
from typing import Callable

XML = "modelDescription.xml"


def _rewrite(source: Path, target: Path, edit_xml: Callable[[str], str] | None = None,
             keep: Callable[[str], bool] = lambda name: True) -> Path:
    with zipfile.ZipFile(source) as zin, zipfile.ZipFile(target, "w") as zout:
        for item in zin.infolist():
            if not keep(item.filename):
                continue
            data = zin.read(item.filename)
            if item.filename == XML and edit_xml is not None:
                data = edit_xml(data.decode()).encode()
            zout.writestr(item, data)
    return target


def renamed_variable(fmu: Path, folder: Path) -> Path:
    """The input ``tau`` renamed ``torque``."""
    return _rewrite(fmu, folder / "renamed.fmu",
                    lambda xml: xml.replace('name="tau"', 'name="torque"'))


def changed_guid(fmu: Path, folder: Path) -> Path:
    """Another GUID in the XML than the binary's (fmiInstantiate refuses it)."""
    return _rewrite(fmu, folder / "guid.fmu",
                    lambda xml: re.sub(r'(guid|instantiationToken)="\{[^"]*\}"',
                                       r'\1="{12345678-1234-1234-1234-123456789abc}"', xml))


def fmi3_labelled_fmi2(fmu3: Path, folder: Path) -> Path:
    """The FMI 3.0 FMU with fmiVersion="2.0": an FMI 3.0 archive where FMI 2.0 is required."""
    return _rewrite(fmu3, folder / "fmi3as2.fmu",
                    lambda xml: xml.replace('fmiVersion="3.0"', 'fmiVersion="2.0"'))


def no_binaries(fmu: Path, folder: Path) -> Path:
    """The archive without its binaries/ folder."""
    return _rewrite(fmu, folder / "nobinaries.fmu", keep=lambda name: not name.startswith("binaries/"))


def truncated_binaries(fmu: Path, target: Path) -> Path:
    """The archive with every shared library under binaries/ cut to half its size (a
    download or a copy cut short)."""
    with zipfile.ZipFile(fmu) as zin, zipfile.ZipFile(target, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename.startswith("binaries/") and not item.is_dir():
                data = data[:len(data) // 2]
            zout.writestr(item, data)
    return target


def ssp_with(ssp: Path, target: Path, entry: str, fmu: Path) -> Path:
    """The SSP archive with its entry ``entry`` (e.g. ``resources/SleighController.fmu``)
    replaced by the file ``fmu``."""
    with zipfile.ZipFile(ssp) as zin, zipfile.ZipFile(target, "w") as zout:
        for item in zin.infolist():
            zout.writestr(item, fmu.read_bytes() if item.filename == entry else zin.read(item.filename))
    return target
