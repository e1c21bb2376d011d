"""Hostile SSP archives against every master of `sleigh system` (harness, fmpy, libcosim,
all): entries and component sources that leave their folder, symlink entries, experiment
times and bindings that used to crash or wrap.  Each is refused with one line naming the
file, exit 2, before any master sees the archive, and nothing is written outside.

The archives are real: the turn's SSP with the real FMUs (tests/helpers/archives.py), so
that a master that did not refuse them would run them (as each did before)."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest

from harness.cli import main
from helpers import archives
from helpers.paths import FMU_PATH

MASTERS = ["harness", "fmpy", "libcosim", "all"]
SANITIZED = bool(os.environ.get("SLEIGH_SANITIZED"))


def _system(ssp: Path, master: str, capsys, *extra: str) -> tuple[int, list[str]]:
    status = main(["system", "--ssp", str(ssp), "--master", master, *extra])
    return status, capsys.readouterr().err.strip().splitlines()


@pytest.fixture
def scratch(tmp_path, monkeypatch) -> Path:
    """The temporary folder of the run, two levels below tmp_path, so that a ``../../``
    entry unpacked in one of its folders lands in tmp_path (where the test looks)."""
    folder = tmp_path / "deep" / "scratch"
    folder.mkdir(parents=True)
    monkeypatch.setattr(tempfile, "tempdir", str(folder))
    monkeypatch.setenv("TMPDIR", str(folder))
    return folder


def _written(root: Path) -> list[Path]:
    return sorted(p for p in root.rglob("*") if p.is_file())


@pytest.mark.parametrize("master", MASTERS)
def test_a_climbing_entry_holding_a_real_fmu_is_refused(master, tmp_path, scratch, capsys):
    ssp = archives.climbing_entry_ssp(tmp_path / "climb.ssp", "../../escaped.fmu")
    status, err = _system(ssp, master, capsys)
    assert status == 2
    assert err == [f"sleigh system: error: {ssp}: refused entry '../../escaped.fmu': a '..' "
                   "component (leaves the archive's folder)"]
    assert _written(tmp_path) == [ssp], "a file was written beside the archive"
    assert list(scratch.iterdir()) == []


@pytest.mark.parametrize("master", MASTERS)
def test_an_absolute_component_source_is_refused(master, tmp_path, scratch, capsys):
    target = tmp_path / "outside" / "planted.fmu"
    ssp = archives.absolute_source_ssp(tmp_path / "absolute.ssp", target)
    status, err = _system(ssp, master, capsys)
    assert status == 2
    assert err == [f"sleigh system: error: {ssp}: refused entry '{target}': an absolute path"]
    assert not target.exists() and not target.parent.exists()
    assert list(scratch.iterdir()) == []


@pytest.mark.parametrize("source, reason", [
    ("resources/../../x.fmu", "a '..' component (leaves the archive's folder)"),
    ("C:/x.fmu", "a drive letter or URI scheme"),
    ("resources\\..\\..\\x.fmu", "a backslash in the path"),
    ("file:///tmp/x.fmu", "a drive letter or URI scheme"),
])
def test_a_component_source_leaving_the_archive_is_refused(source, reason, tmp_path, scratch,
                                                           capsys):
    """Only the SSD's ``source`` is hostile: the entries are the real ones."""
    ssd = archives.turn_ssd(lambda text: archives.with_source(
        text, "resources/ChaplyginSleigh.fmu", source))
    ssp = archives.turn_ssp(tmp_path / "source.ssp", ssd=ssd)
    status, err = _system(ssp, "harness", capsys)
    assert status == 2
    assert err == [f"sleigh system: error: {ssp}: refused component 'plant' source "
                   f"{source!r}: {reason}"]
    assert _written(tmp_path) == [ssp]


@pytest.mark.parametrize("master", MASTERS)
def test_a_symlink_entry_is_refused(master, tmp_path, scratch, capsys):
    ssp = archives.symlink_entry_ssp(tmp_path / "link.ssp", "resources/link",
                                     str(tmp_path / "through-the-link"))
    status, err = _system(ssp, master, capsys)
    assert status == 2
    assert err == [f"sleigh system: error: {ssp}: refused entry 'resources/link': "
                   "a symbolic link"]
    assert _written(tmp_path) == [ssp]


def _experiment(**attributes):
    return lambda text: archives.set_experiment(text, **attributes)


def _binding(component, parameter, kind, value):
    return lambda text: archives.set_binding(text, component, parameter, kind, value)


# (case, SSD edit, the message after "ARCHIVE: ")
READER_CASES = [
    ("stopTime abc", _experiment(stopTime="abc"),
     "DefaultExperiment stopTime: cannot read 'abc' as a number of seconds"),
    ("startTime empty", _experiment(startTime=""),
     "DefaultExperiment startTime: cannot read '' as a number of seconds"),
    ("baseStepSize x", _experiment(baseStepSize="x"),
     "baseStepSize: cannot read 'x' as a number of seconds"),
    ("baseStepSize 0", _experiment(baseStepSize="0"), "baseStepSize must be > 0 s, got '0'"),
    ("stopTime before startTime", _experiment(stopTime="-10.0"),
     "DefaultExperiment stopTime -10.0 s is not after startTime 0.0 s"),
    ("stopTime nan", _experiment(stopTime="nan"),
     "DefaultExperiment stopTime must be finite, got 'nan'"),
    ("stopTime inf", _experiment(stopTime="INF"),
     "DefaultExperiment stopTime must be finite, got 'INF'"),
    ("steps over the cap", _experiment(stopTime="1e9"),
     "1000000000.0 s in steps of 0.05 s is 2e+10 steps, more than the cap 2000000"),
    ("forcing_frequency 0", _binding("controller", "forcing_frequency", "Real", "0"),
     "binding controller.forcing_frequency = 0.0: below the declared min 1e-06 of "
     "resources/SleighController.fmu"),
    ("law 2**32 + 2", _binding("controller", "law", "Integer", "4294967298"),
     "controller.law: Integer value '4294967298' is outside the 32-bit range "
     "[-2147483648, 2147483647]"),
    ("law -2**31 - 1", _binding("controller", "law", "Integer", "-2147483649"),
     "controller.law: Integer value '-2147483649' is outside the 32-bit range "
     "[-2147483648, 2147483647]"),
    ("law 3 above max", _binding("controller", "law", "Integer", "3"),
     "binding controller.law = 3: above the declared max 2 of resources/SleighController.fmu"),
    ("law as Real", _binding("controller", "law", "Real", "1.5"),
     "binding controller.law = 1.5: the variable is Integer"),
    ("m -1", _binding("plant", "m", "Real", "-1"),
     "binding plant.m = -1.0: below the declared min 5e-324 of resources/ChaplyginSleigh.fmu"),
    ("m nan", _binding("plant", "m", "Real", "NaN"), "binding plant.m = nan: not a number"),
]


@pytest.mark.parametrize("master", MASTERS)
@pytest.mark.parametrize("case, edit, message", READER_CASES, ids=[c[0] for c in READER_CASES])
def test_bad_times_and_bindings_are_one_line_for_every_master(case, edit, message, master,
                                                              tmp_path, scratch, capsys):
    """Each used to be a traceback (ValueError, IndexError, ZeroDivisionError), a run with
    a wrapped integer (law 4294967298 ran as law 2), a libcosim SIGABRT (m = -1) or an
    unbounded libcosim run (stopTime < startTime, 11.8 GB)."""
    ssp = archives.turn_ssp(tmp_path / "bad.ssp", ssd=archives.turn_ssd(edit))
    status, err = _system(ssp, master, capsys)
    assert status == 2
    assert err == [f"sleigh system: error: {ssp}: {message}"]
    assert list(scratch.iterdir()) == []


@pytest.mark.parametrize("master", ["harness", "fmpy", "libcosim"])
def test_a_step_over_the_cap_is_refused_by_every_master(master, tmp_path, scratch, capsys):
    ssp = archives.turn_ssp(tmp_path / "turn.ssp")
    status, err = _system(ssp, master, capsys, "--step", "1e-6")
    assert status == 2
    assert err == [f"sleigh system: error: {ssp}: 300.0 s in steps of 1e-06 s is 3e+08 "
                   "steps, more than the cap 2000000"]


def test_the_checks_accept_the_shipped_turn(tmp_path):
    """The turn's own archive passes every check (no false refusal)."""
    from harness.system.masters import load_system

    system, step = load_system(archives.turn_ssp(tmp_path / "turn.ssp"), None)
    assert step == 0.05 and system.stop_time == 300.0
    assert system.component("controller").parameters["law"] == 1
    assert FMU_PATH.is_file()


@pytest.mark.parametrize("name, reason", [
    ("../escaped.fmu", "a '..' component (leaves the archive's folder)"),
    ("resources/../../escaped.fmu", "a '..' component (leaves the archive's folder)"),
    ("/tmp/escaped.fmu", "an absolute path"),
    ("C:/escaped.fmu", "a drive letter or URI scheme"),
    ("C:escaped.fmu", "a drive letter or URI scheme"),
    ("..\\escaped.fmu", "a backslash in the path"),
])
@pytest.mark.parametrize("master", ["harness", "libcosim"])
def test_an_extra_hostile_entry_is_refused_even_if_no_component_names_it(name, reason, master,
                                                                         tmp_path, scratch,
                                                                         capsys):
    """libcosim unzips the whole archive, so every entry is checked, not only the sources."""
    ssp = archives.turn_ssp(tmp_path / "extra.ssp", extra=[(name, b"#!/bin/sh\necho owned\n")])
    status, err = _system(ssp, master, capsys)
    assert status == 2
    assert err == [f"sleigh system: error: {ssp}: refused entry {name!r}: {reason}"]
    assert _written(tmp_path) == [ssp]
