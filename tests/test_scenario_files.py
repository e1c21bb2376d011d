"""Bad scenario files (issue 10): each gives one line on stderr naming the file, the key and
the problem, exit status 2, and nothing is written (for any file of the command)."""
from __future__ import annotations

import pytest

from harness.cli.main import main
from helpers.scenario_texts import GOOD, replaced



CASES = {
    "unknown key": (replaced("omega = 1.0", "omgea = 1.0"),
                    "forcing.omgea: unknown key (did you mean omega?)"),
    "unknown key, heading": (replaced('law = "integral"', 'law = "integral"\nkpp = 0.1'),
                             "heading.kpp: unknown key (did you mean kp?)"),
    "unknown section": (GOOD + "[plnat]\nm = 1.0\n", "[plnat]: unknown section (did you mean plant?)"),
    "wrong type": (replaced("vnet = 0.2", 'vnet = "fast"'),
                   "forcing.vnet: must be a number, got str 'fast'"),
    "wrong type, waypoints": (replaced("reference = [[0.0, 0.0], [10.0, 1.0]]",
                                       'reference = [[0.0, "north"]]'),
                              "heading.reference: entry 0 must be a pair of numbers"),
    "both vnet and amplitude": (replaced("vnet = 0.2", "vnet = 0.2\namplitude = -1.14"),
                                "forcing.vnet: give exactly one of vnet and amplitude, not both"),
    "neither vnet nor amplitude": (replaced("vnet = 0.2", ""),
                                   "forcing.vnet: missing: give exactly one of vnet (m/s) and amplitude (N m)"),
    "both reference and waypoints": (
        replaced('law = "integral"', 'law = "pd"\nwaypoints = [[10.0, 0.0]]'),
        "heading.waypoints: give at most one of reference and waypoints, not both"),
    "non-increasing reference times": (
        replaced("[[0.0, 0.0], [10.0, 1.0]]", "[[0.0, 0.0], [10.0, 1.0], [10.0, 2.0]]"),
        "heading.reference: times must increase: 10 after 10"),
    "non-finite number": (replaced("duration = 20.0", "duration = inf"),
                          "scenario.duration: must be a finite number, got inf"),
    "non-finite number, nan": (replaced("vnet = 0.2", "vnet = nan"),
                               "forcing.vnet: must be a finite number, got nan"),
    "non-finite in reference": (replaced("[10.0, 1.0]", "[10.0, nan]"),
                                "heading.reference: entry 1 must be finite numbers"),
    "unimportable module": (replaced('law = "integral"', 'law = "no_such_package.laws:Law"'),
                            "heading.law: cannot import 'no_such_package.laws' (ModuleNotFoundError"),
    "missing class": (replaced('law = "integral"', 'law = "helpers.custom_laws:Missing"'),
                      "heading.law: module 'helpers.custom_laws' has no 'Missing'"),
    "class that is not a Controller": (
        replaced('law = "integral"', 'law = "helpers.custom_laws:NotAController"'),
        "heading.law: helpers.custom_laws:NotAController is not a Controller (needs reset() and "
        "command(t, outputs, step))"),
    "instance that is not a Controller": (
        replaced('law = "integral"', 'law = "helpers.custom_laws:BrokenInstance"'),
        "heading.law: helpers.custom_laws:BrokenInstance is not a Controller"),
    "unknown law": (replaced('law = "integral"', 'law = "integrall"'),
                    "heading.law: unknown law 'integrall'"),
    "invalid TOML": ("[scenario\nname = 1\n", "invalid TOML"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_file_one_line_exit_2_nothing_written(case, tmp_path, capsys, monkeypatch):
    text, expected = CASES[case]
    monkeypatch.chdir(tmp_path)
    good = tmp_path / "good.toml"
    good.write_text(GOOD.replace('name = "ok"', 'name = "good"'))
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    out = tmp_path / "out"
    status = main(["run", str(good), str(bad), "--out", str(out), "--json"])
    captured = capsys.readouterr()
    assert status == 2
    lines = captured.err.splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith(f"sleigh run: error: {bad}: "), lines[0]
    assert expected in lines[0], lines[0]
    assert captured.out == ""
    assert not out.exists()        # not even the good file's outputs


def test_unreachable_vnet_is_one_line_exit_2(tmp_path, capsys):
    bad = tmp_path / "fast.toml"
    bad.write_text(replaced("vnet = 0.2", "vnet = 50.0"))
    status = main(["run", str(bad), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.splitlines()
    assert status == 2 and len(err) == 1
    assert "|v_net| = 50 m/s is not reached for |A| <= 1000 N m" in err[0]
    assert not (tmp_path / "out").exists()


def test_duplicate_names_are_refused(tmp_path, capsys):
    first, second = tmp_path / "a.toml", tmp_path / "b.toml"
    first.write_text(GOOD)
    second.write_text(GOOD)
    status = main(["run", str(first), str(second), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.splitlines()
    assert status == 2 and len(err) == 1 and "scenario.name: 'ok' is also the name of" in err[0]
    assert not (tmp_path / "out").exists()


def test_missing_file_is_one_line_exit_2(tmp_path, capsys):
    status = main(["run", str(tmp_path / "nope.toml")])
    err = capsys.readouterr().err.splitlines()
    assert status == 2 and len(err) == 1 and "nope.toml: cannot read" in err[0]
