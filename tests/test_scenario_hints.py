"""Scenario mistakes a newcomer makes, each one line naming the file and the key, exit 2,
nothing written: arithmetic in TOML (``3*pi/4``: the number to write), a heading reference
in degrees (|theta_r| > 4 pi), an FMU that is not there (the key and the resolved path).
Real files, real ``sleigh run`` processes."""
from __future__ import annotations

import math
from pathlib import Path

import pytest

from harness.errors import ScenarioError
from harness.scenarios import load_scenario
from helpers.processes import sleigh

HEAD = '[scenario]\nduration = 300.0\n\n[forcing]\nvnet = 0.2\n\n'


def _refused(tmp_path: Path, text: str) -> tuple[Path, str]:
    path = tmp_path / "s.toml"
    path.write_text(text)
    done = sleigh("run", str(path), "--out", str(tmp_path / "out"), cwd=tmp_path, timeout=60)
    assert done.returncode == 2 and done.stdout == "", done.stderr
    lines = done.stderr.splitlines()
    assert len(lines) == 1, done.stderr
    assert lines[0].startswith(f"sleigh run: error: {path}: "), lines[0]
    assert not (tmp_path / "out").exists()
    return path, lines[0]


@pytest.mark.parametrize("value, number", [
    ("3*pi/4", 3 * math.pi / 4), ("pi", math.pi), ("-π/2", -math.pi / 2),
    ("math.pi / 3", math.pi / 3), ("2*3.14", 6.28)])
def test_arithmetic_in_toml_names_the_number_to_write(tmp_path, value, number):
    _, line = _refused(tmp_path, HEAD + f'[heading]\nreference = [[0.0, 0.0], [150.0, {value}]]\n')
    assert "invalid TOML" in line and "line 8" in line
    assert f"write the number, {number!r} for {value}" in line


def test_a_heading_reference_in_degrees_is_refused(tmp_path):
    path, line = _refused(tmp_path, HEAD + '[heading]\nreference = [[0.0, 0.0], [150.0, 135.0]]\n')
    assert "heading.reference: entry 1 heading 135.0 rad is beyond +-4 pi" in line
    assert "radians" in line and repr(math.radians(135.0)) in line


@pytest.mark.parametrize("heading, accepted", [
    (4 * math.pi, True), (-4 * math.pi, True), (math.nextafter(4 * math.pi, 99.0), False),
    (-13.0, False), (3 * math.pi / 4, True)])
def test_the_bound_is_four_pi(tmp_path, heading, accepted):
    path = tmp_path / "s.toml"
    path.write_text(HEAD + f'[heading]\nreference = [[0.0, 0.0], [150.0, {heading!r}]]\n')
    if accepted:
        assert load_scenario(path).heading.reference[-1][1] == heading
    else:
        with pytest.raises(ScenarioError, match="heading.reference: entry 1"):
            load_scenario(path)


def test_a_missing_fmu_names_the_file_the_key_and_the_resolved_path(tmp_path):
    path, line = _refused(tmp_path, '[scenario]\nduration = 300.0\nfmu = "nope.fmu"\n\n'
                                    '[forcing]\nvnet = 0.2\n')
    resolved = (tmp_path / "nope.fmu").resolve()
    assert f"{path}: scenario.fmu: 'nope.fmu' is {resolved} " in line
    assert "does not exist" in line and "build.sh" not in line
    (tmp_path / "folder.fmu").mkdir()
    path, line = _refused(tmp_path, '[scenario]\nduration = 300.0\nfmu = "folder.fmu"\n\n'
                                    '[forcing]\nvnet = 0.2\n')
    assert "scenario.fmu: 'folder.fmu'" in line and "is not a file" in line


def test_the_documented_defaults_are_the_defaults(tmp_path):
    """docs/scenarios.md's block of every key at its default loads to the same scenario as
    a file with only the required keys (same values)."""
    from dataclasses import replace

    from helpers.paths import ROOT

    page = (ROOT / "docs" / "scenarios.md").read_text()
    block = page.split("<!-- scenario-defaults -->\n```toml\n", 1)[1].split("```", 1)[0]
    (tmp_path / "documented").mkdir()
    (tmp_path / "minimal").mkdir()
    documented = tmp_path / "documented" / "s.toml"
    documented.write_text(block)
    minimal = tmp_path / "minimal" / "s.toml"
    minimal.write_text(HEAD)
    ours, theirs = load_scenario(documented), load_scenario(minimal)
    assert replace(ours, path=minimal) == theirs
    # and the paper's example turn is not the default: the default holds heading 0
    assert theirs.heading.reference == ((0.0, 0.0),)
