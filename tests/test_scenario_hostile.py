"""Hostile scenario files: names that cannot be file names, a [regression] reference outside
the scenario's folder, an interval that would allocate without bound, schedules over the
cap, and custom laws that try to end the process.  Each is one line naming the file and the
key, exit status 2, refused when the file is loaded (nothing written, nothing run)."""
from __future__ import annotations

import os
import subprocess

import pytest

from harness import defaults
from harness.cli.main import main
from helpers.scenario_texts import GOOD, replaced
from helpers.paths import ROOT
from helpers.processes import SLEIGH, environment



def _run_refused(tmp_path, capsys, text: str, file_name: str = "bad.toml") -> str:
    bad = tmp_path / file_name
    bad.write_text(text)
    out = tmp_path / "out"
    status = main(["run", str(bad), "--out", str(out)])
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert status == 2 and len(lines) == 1, captured.err
    shown = str(bad).replace("\n", "\\n")
    assert lines[0].startswith(f"sleigh run: error: {shown}: "), lines[0]
    assert not out.exists()
    return lines[0]


# -- names -------------------------------------------------------------------------------------

#: Longest name whose longest file (NAME.json through its temporary) fits 255 bytes.
LONGEST = defaults.MAX_FILE_NAME_BYTES - len(".json") - len("..") - 8 - len(".tmp")


@pytest.mark.parametrize("name, shown", [
    ("a\\u0000b", "holds '\\x00'"),
    ("two\\nlines", "holds '\\n'"),
    ("red\\u001b[31m", "holds '\\x1b'"),
    ("tab\\tbed", "holds '\\t'"),
    ("del\\u007f", "holds '\\x7f'"),
    ("bidi\\u202eevil", "holds '\\u202e'"),
    ("sub/dir", "holds '/'"),
    (" padded", "surrounding blanks"),
    (".hidden", "no leading dot"),
    ("x" * (LONGEST + 1), "makes the file name 'xxxx"),
    ("é" * 120, "more than 255"),
], ids=["NUL", "newline", "escape", "tab", "DEL", "bidi override", "slash", "blank", "dot",
        "one byte too long", "multibyte too long"])
def test_bad_name_is_refused_at_load(tmp_path, capsys, name, shown):
    line = _run_refused(tmp_path, capsys, replaced('name = "ok"', f'name = "{name}"'))
    assert "scenario.name: " in line and shown in line, line


def test_bad_default_name_from_the_file_name_is_refused(tmp_path, capsys):
    line = _run_refused(tmp_path, capsys, GOOD.replace('name = "ok"\n', ""),
                        file_name="two\nlines.toml")
    assert "scenario.name: must be usable as a file name" in line and "\\n" in line


def test_longest_name_is_written(tmp_path, capsys):
    name = "n" * LONGEST
    toml = tmp_path / "long.toml"
    toml.write_text(replaced('name = "ok"', f'name = "{name}"'))
    assert main(["run", str(toml), "--out", str(tmp_path / "out"), "--json"]) == 0
    capsys.readouterr()
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == sorted(
        ["index.html"] + [name + s for s in (".csv", ".json", ".png")])


# -- the [regression] reference stays in the scenario's folder ------------------------------------

def _update_refused(tmp_path, capsys, reference: str) -> str:
    folder = tmp_path / "scenarios"
    folder.mkdir(exist_ok=True)
    toml = folder / "bad.toml"
    toml.write_text(GOOD + f'\n[regression]\nreference = "{reference}"\n')
    status = main(["regression", "--update", "--scenarios", str(folder),
                   "--dir", str(tmp_path / "packaged")])
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert status == 2 and len(lines) == 1, captured.err
    assert lines[0].startswith(f"sleigh regression: error: {toml}: regression.reference: "), lines[0]
    assert not (tmp_path / "packaged").exists()
    return lines[0]


@pytest.mark.parametrize("where", ["parent", "absolute", "symlink"])
def test_reference_outside_the_folder_is_refused(tmp_path, capsys, where):
    precious = tmp_path / "precious.txt"
    precious.write_text("keep me\n")
    if where == "parent":
        reference = "../precious.txt"
    elif where == "absolute":
        reference = str(precious)
    else:
        (tmp_path / "scenarios").mkdir()
        os.symlink(precious, tmp_path / "scenarios" / "inside.csv")
        reference = "inside.csv"
    line = _update_refused(tmp_path, capsys, reference)
    assert "leaves the scenario's folder" in line and str(precious) in line
    assert precious.read_text() == "keep me\n"


def test_reference_that_is_the_scenario_file_is_refused(tmp_path, capsys):
    line = _update_refused(tmp_path, capsys, "bad.toml")
    assert "is the scenario file itself" in line
    assert "[regression]" in (tmp_path / "scenarios" / "bad.toml").read_text()


def test_reference_in_a_subfolder_is_accepted(tmp_path):
    from harness.scenarios.spec import load_scenario

    toml = tmp_path / "ok.toml"
    toml.write_text(GOOD + '\n[regression]\nreference = "refs/../refs/ok.csv"\n')
    assert load_scenario(toml).regression.reference == (tmp_path / "refs" / "ok.csv").resolve()


# -- bounded work ----------------------------------------------------------------------------------

@pytest.mark.parametrize("text, expected", [
    (GOOD + "\n[regression]\nreference = \"ok.csv\"\ninterval = 1e-9\n",
     "regression.interval: must be >= scenario.step = 0.05 s (each sample is a communication "
     "point), got 1e-09"),
    (replaced("duration = 20.0\nstep = 0.05", "duration = 200.0\nstep = 0.001")
     + "\n[regression]\nreference = \"ok.csv\"\ninterval = 0.001\n",
     f"regression.interval: duration 200.0 s / interval 0.001 s is 2e+05 samples, more than the "
     f"cap {defaults.MAX_REGRESSION_SAMPLES}"),
    (replaced("[[0.0, 0.0], [10.0, 1.0]]", "[" + ", ".join(
        f"[{k * 1e-3!r}, 0.0]" for k in range(defaults.MAX_SCHEDULE_POINTS + 1)) + "]"),
     f"heading.reference: has {defaults.MAX_SCHEDULE_POINTS + 1} entries, more than the cap "
     f"{defaults.MAX_SCHEDULE_POINTS}"),
    (replaced("duration = 20.0", "duration = 1e6"),
     f"duration 1000000.0 s / step 0.05 s is 2e+07 steps, more than the cap "
     f"{defaults.MAX_LOOP_STEPS}"),
], ids=["interval floor", "interval cap", "schedule cap", "step cap"])
def test_unbounded_work_is_refused_naming_the_file(tmp_path, capsys, text, expected):
    line = _run_refused(tmp_path, capsys, text)
    assert expected in line, line


def test_unreachable_vnet_names_the_file(tmp_path, capsys):
    line = _run_refused(tmp_path, capsys, replaced("vnet = 0.2", "vnet = 50.0"))
    assert "|v_net| = 50 m/s is not reached" in line


def test_non_finite_torque_names_the_file(tmp_path, capsys):
    line = _run_refused(tmp_path, capsys, replaced(
        'law = "integral"\nreference = [[0.0, 0.0], [10.0, 1.0]]',
        'law = "helpers.custom_laws:ConstantTorque"\noptions = {value = inf}'))
    assert "commanded a non-finite torque" in line


# -- custom laws cannot end the process -------------------------------------------------------------

@pytest.mark.parametrize("law, expected", [
    ("helpers.custom_laws:ExitsInCommand",
     "heading.law 'helpers.custom_laws:ExitsInCommand' raised SystemExit: 0"),
    ("helpers.custom_laws:ExitsOnInit",
     "heading.law: helpers.custom_laws:ExitsOnInit(**options) failed (SystemExit: 0)"),
    ("helpers.exiting_module:Law",
     "heading.law: cannot import 'helpers.exiting_module' (SystemExit: 0)"),
], ids=["in command", "in the constructor", "at import"])
def test_custom_law_exiting_is_a_one_line_error(tmp_path, law, expected):
    bad = tmp_path / "bad.toml"
    bad.write_text(replaced('law = "integral"\nreference = [[0.0, 0.0], [10.0, 1.0]]',
                         f'law = "{law}"'))
    env = environment(tmp_path, PYTHONPATH=f"{ROOT}{os.pathsep}{ROOT / 'tests'}")
    run = subprocess.run([*SLEIGH, "run", str(bad), "--out", str(tmp_path / "out")], cwd=tmp_path,
                         env=env, text=True, capture_output=True, timeout=120)
    assert run.returncode == 2, (run.returncode, run.stderr)
    lines = run.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"sleigh run: error: {bad}: "), run.stderr
    assert expected in lines[0], lines[0]
    assert not (tmp_path / "out").exists()
