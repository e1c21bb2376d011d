"""A "module:Class" heading law in a file beside the scenario: found without PYTHONPATH
(the scenario's folder is searched first, whatever the working folder), the same module
name in two folders gives each scenario its own, a name that shadows another module is
refused, and a command() that does not return a TorqueCommand is one ControllerError line.
Real TOML and module files in tmp, real ``sleigh run`` processes (the installed console
script, as a user runs it)."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from harness import TorqueCommand, open_plant, run_closed_loop
from harness.errors import ControllerError
from harness.simulation import communication_grid
from helpers.paths import FMU_PATH

SLEIGH = Path(sys.executable).with_name("sleigh")
LAW = '''\
from harness import TorqueCommand
from {sibling} import VALUE


class PLaw:
    """A constant heading torque VALUE (N m) from a sibling module."""

    def reset(self):
        pass

    def command(self, t, outputs, step):
        return TorqueCommand(VALUE)


class FloatLaw(PLaw):
    def command(self, t, outputs, step):
        return 0.5 * VALUE
'''


def _scenario(folder: Path, name: str, law: str) -> Path:
    path = folder / f"{name}.toml"
    path.write_text(f'[scenario]\nname = "{name}"\nduration = 7.0\n\n[forcing]\nvnet = 0.2\n\n'
                    f'[heading]\nlaw = "{law}"\n')
    return path


def _law_folder(folder: Path, value: float, module: str = "mylaw") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / f"{module}.py").write_text(LAW.format(sibling=f"{module}_value"))
    (folder / f"{module}_value.py").write_text(f"VALUE = {value!r}\n")
    return folder


def _run(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    if not SLEIGH.is_file():
        pytest.fail(f"{SLEIGH} is missing (the console script of the installed harness)")
    return subprocess.run([str(SLEIGH), "run", *args, "--fmu", str(FMU_PATH), "--json"],
                          cwd=cwd, env=env, capture_output=True, text=True, timeout=120)


def test_laws_beside_their_scenarios_load_without_pythonpath_each_its_own(tmp_path):
    """Two folders, each with its mylaw.py (and the sibling module it imports) holding a
    different torque, run in one command from a third folder, without PYTHONPATH."""
    a = _scenario(_law_folder(tmp_path / "a", 0.003), "a", "mylaw:PLaw")
    b = _scenario(_law_folder(tmp_path / "b", 0.005), "b", "mylaw:PLaw")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    done = _run(str(a), str(b), "--out", str(tmp_path / "out"), cwd=elsewhere)
    assert done.returncode == 0, done.stderr
    peaks = {m["name"]: m["peak_heading_torque"] for m in map(json.loads, done.stdout.splitlines())}
    assert peaks == {"a": 0.003, "b": 0.005}   # each law's torque, from its own sibling


@pytest.mark.parametrize("module", ["json", "math"])
def test_a_law_module_named_like_another_module_is_refused(tmp_path, module):
    """json (the standard library's, imported by the harness) and math (built in): which
    one a run would get would depend on import order, so the file is refused."""
    folder = _law_folder(tmp_path / "laws", 0.004, module=module)
    path = _scenario(folder, "s", f"{module}:PLaw")
    done = _run(str(path), "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert done.returncode == 2 and done.stdout == ""
    lines = done.stderr.splitlines()
    assert len(lines) == 1, done.stderr
    assert lines[0].startswith(f"sleigh run: error: {path}: heading.law: ")
    assert f"{module}.py" in lines[0] and "rename the file" in lines[0]
    assert not (tmp_path / "out").exists()


def test_a_command_returning_a_float_is_one_controller_error_line(tmp_path):
    folder = _law_folder(tmp_path / "laws", 0.004)
    path = _scenario(folder, "f", "mylaw:FloatLaw")
    done = _run(str(path), "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert done.returncode == 2 and done.stdout == ""
    lines = done.stderr.splitlines()
    assert len(lines) == 1, done.stderr
    assert lines[0].startswith(f"sleigh run: error: {path}: heading.law 'mylaw:FloatLaw': "
                               "command() returned float 0.002, not a TorqueCommand"), lines[0]
    assert "Traceback" not in done.stderr and "AttributeError" not in done.stderr


class _ReturnsTuple:
    def reset(self):
        pass

    def command(self, t, outputs, step):
        return (1.0, 0.0, 0.0)


def test_run_closed_loop_names_the_controller_and_the_type():
    """The library's loop too: a ControllerError (the documented one), not AttributeError."""
    with open_plant(FMU_PATH) as plant:
        with pytest.raises(ControllerError, match=r"^_ReturnsTuple: command\(\) returned tuple "
                                                  r"\(1\.0, 0\.0, 0\.0\), not a TorqueCommand"):
            run_closed_loop(plant, _ReturnsTuple(), communication_grid(1.0, 0.05))
        from harness.control import SumOfControllers

        with pytest.raises(ControllerError, match=r"^_ReturnsTuple: command\(\) returned tuple"):
            run_closed_loop(plant, SumOfControllers([_ReturnsTuple()]),
                            communication_grid(1.0, 0.05))
    assert TorqueCommand(1.0).rate == 0.0
