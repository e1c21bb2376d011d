"""The package's shape (issue 8): no import cycle, no module over ~400 lines without a reason,
``python -m harness`` and ``sleigh`` the same program, every command's answer to a broken FMU
(one line, exit 2, no leftover temporary folder), and a Plant that raises only HarnessError."""
from __future__ import annotations

import ast
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import harness
from harness import HarnessError, PlantError, open_plant
from harness.cli import main
from helpers import broken_fmus
from helpers.paths import ROOT

PACKAGE = ROOT / "harness"
LONG_MODULE_LINES = 400
LONG_MODULE_REASON = "Why this module is long:"


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _import_graph() -> dict[str, set[str]]:
    """harness module -> the harness modules it imports (at any depth in its code)."""
    modules = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
        for node in ast.walk(ast.parse(path.read_text())):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    anchor = package.split(".")
                    anchor = anchor[:len(anchor) - (node.level - 1)]
                    base = ".".join(anchor + ([base] if base else []))
                targets = [base] + [f"{base}.{alias.name}" for alias in node.names]
            for target in targets:
                if target in modules and target != name:
                    graph[name].add(target)
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for child in sorted(graph[node]):
            if state.get(child) == 1:
                return stack[stack.index(child):] + [child]
            if child not in state:
                found = visit(child)
                if found:
                    return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(graph):
        if node not in state:
            found = visit(node)
            if found:
                return found
    return None


def test_the_import_graph_has_no_cycle():
    graph = _import_graph()
    assert len(graph) > 30
    # a package's __init__ re-exporting its modules is not a cycle of the modules themselves
    modules_only = {k: {t for t in v if not (PACKAGE / Path(*t.split(".")[1:]) / "__init__.py")
                        .exists() or t == "harness"} for k, v in graph.items()}
    assert _cycle(modules_only) is None, " -> ".join(_cycle(modules_only) or [])


def test_the_cycle_finder_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


def test_long_modules_say_why():
    for path in sorted(PACKAGE.rglob("*.py")):
        lines = len(path.read_text().splitlines())
        if lines > LONG_MODULE_LINES:
            doc = ast.get_docstring(ast.parse(path.read_text())) or ""
            assert LONG_MODULE_REASON in doc, f"{path.relative_to(ROOT)}: {lines} lines"


def test_the_public_api_is_exported():
    for name in harness.__all__:
        assert getattr(harness, name) is not None, name
    for name in ("Controller", "TorqueCommand", "run_closed_loop", "open_plant"):
        assert name in harness.__all__


def test_library_errors_derive_from_harness_error():
    from harness import errors

    for name in errors.__all__:
        value = getattr(errors, name)
        if isinstance(value, type):
            assert issubclass(value, errors.HarnessError), name


def test_version_is_one_number_everywhere():
    """`sleigh --version`, harness.__version__, the installed distribution's metadata, the
    sweeps' provenance, CITATION.cff and the newest CHANGELOG entry say the same version."""
    import re
    from importlib import metadata

    import harness
    from harness.sweeps.storage import harness_version

    sleigh = Path(sys.executable).with_name("sleigh")
    printed = subprocess.run([str(sleigh), "--version"], capture_output=True, text=True, check=True)
    assert printed.stdout == f"sleigh {harness.__version__}\n"
    assert re.fullmatch(r"\d+\.\d+\.\d+", harness.__version__)
    assert metadata.version("chaplygin-sleigh") == harness.__version__ == harness_version()
    assert f'version: "{harness.__version__}"' in (ROOT / "CITATION.cff").read_text()
    newest = re.search(r"^## (\S+)", (ROOT / "CHANGELOG.md").read_text(), re.M)
    assert newest and newest.group(1) == harness.__version__


def test_python_m_harness_is_sleigh():
    sleigh = Path(sys.executable).with_name("sleigh")
    outputs = [subprocess.run(command, capture_output=True, text=True, check=True).stdout
               for command in ([str(sleigh), "--help"], [sys.executable, "-m", "harness", "--help"],
                               [sys.executable, "-m", "harness.cli", "--help"])]
    assert outputs[0] == outputs[1] == outputs[2]
    assert outputs[0].startswith("usage: sleigh")


def test_help_shows_defaults(capsys):
    with pytest.raises(SystemExit):
        main(["turn", "--help"])
    out = capsys.readouterr().out
    assert "(default: 0.003)" in out and "(default: 0.05)" in out


# -- broken FMUs, every command that loads one ----------------------------------------------

COMMANDS = {
    "turn": ["turn", "--duration", "20", "--turn-time", "10"],
    "limit-cycle": ["limit-cycle", "--amplitude", "2", "--omega", "1"],
    "feedforward": ["feedforward", "--vnet", "0.2", "--omega", "1"],
    "sweep": ["sweep", "--amplitude", "1,2", "--omega", "1", "--workers", "1", "--out", "{out}"],
    "closed-paths": ["closed-paths", "--omega", "1", "--max-amplitude", "20"],
    "continue": ["continue", "--parameter", "amplitude", "--from", "2", "--to", "2.5", "--omega", "1",
                 "--out", "{out}"],
    "paths": ["paths", "--omega", "1", "--amplitude", "5", "--out", "{out}"],
    "regression": ["regression", "--scenario", "open_loop_A2"],
    "bench": ["bench", "--repeats", "1", "--no-sweep"],
    "reproduce": ["reproduce", "--no-sweeps", "--quiet", "--out", "{out}"],
    "run": ["run", str(ROOT / "scenarios" / "paper-turn.toml"), "--out", "{out}"],
}
BROKEN = ("renamed_variable", "changed_guid", "fmi3_labelled_fmi2", "no_binaries")


@pytest.fixture(scope="module")
def broken(fmu_path, fmu3_path, tmp_path_factory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("broken")
    return {"renamed_variable": broken_fmus.renamed_variable(fmu_path, folder),
            "changed_guid": broken_fmus.changed_guid(fmu_path, folder),
            "fmi3_labelled_fmi2": broken_fmus.fmi3_labelled_fmi2(fmu3_path, folder),
            "no_binaries": broken_fmus.no_binaries(fmu_path, folder)}


@pytest.mark.parametrize("kind", BROKEN)
@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_every_command_refuses_a_broken_fmu_in_one_line(command, kind, broken, tmp_path,
                                                         monkeypatch, capsys):
    import tempfile

    scratch = tmp_path / "tmp"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    monkeypatch.setenv("TMPDIR", str(scratch))
    argv = [a.replace("{out}", str(tmp_path / "out")) for a in COMMANDS[command]]
    status = main(argv + ["--fmu", str(broken[kind])])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2
    assert len(err) == 1 and err[0].startswith(f"sleigh {command}: error:"), err
    assert str(broken[kind]) in err[0] or "FMU" in err[0], err
    assert list(scratch.iterdir()) == [], "a temporary folder was left behind"


def test_a_broken_fmu_in_a_real_process_leaves_no_temporary_folder(broken, tmp_path):
    env = dict(os.environ, TMPDIR=str(tmp_path))
    done = subprocess.run([sys.executable, "-m", "harness", "turn", "--fmu",
                           str(broken["changed_guid"])], capture_output=True, text=True, env=env)
    assert done.returncode == 2 and len(done.stderr.strip().splitlines()) == 1, done.stderr
    assert "fmi2Instantiate" in done.stderr
    assert list(tmp_path.iterdir()) == []


def test_open_plant_names_the_version_required(fmu3_path):
    with pytest.raises(PlantError, match="FMI 2.0 is required"):
        open_plant(fmu3_path, fmi_version="2.0")


# -- the Plant raises only HarnessError ------------------------------------------------------

@pytest.mark.parametrize("which", ["fmu_path", "fmu3_path"])
def test_every_plant_method_raises_only_harness_errors(which, request):
    path = request.getfixturevalue(which)
    with open_plant(path) as plant:
        plant.reset()
        calls = {
            "reset(bad initial_state)": lambda: plant.reset(initial_state=list(range(9))),
            "reset(strings)": lambda: plant.reset(initial_state=["a"]),
            "advance(-1)": lambda: plant.advance(-1.0),
            "advance(nan)": lambda: plant.advance(math.nan),
            "step(torque inf)": lambda: plant.step(0.1, math.inf),
            "sample(decreasing)": lambda: plant.sample([plant.time, plant.time - 1.0]),
            "restore(garbage)": lambda: plant.restore((None, 0.0)),
            "directional_derivatives(unknown)": lambda: plant.directional_derivatives(
                ["nope"], ["u"], [1.0]),
        }
        for label, call in calls.items():
            plant.reset()
            with pytest.raises(HarnessError):
                call()
        plant.reset()
        saved = plant.save()
        plant.advance(0.5)
        plant.restore(saved)
        assert plant.time == 0.0
        plant.discard(saved)
        assert np.all(plant.state() == 0.0)
    with pytest.raises(PlantError, match="closed"):
        plant.reset()
    with pytest.raises(PlantError):
        plant.outputs()


@pytest.mark.parametrize("which", ["fmu_path", "fmu3_path"])
def test_a_closed_plant_refuses_every_call(which, request):
    """Reading a freed instance crashed the interpreter (SIGSEGV) before the check."""
    with open_plant(request.getfixturevalue(which)) as plant:
        plant.reset()
        saved = plant.save()
    for call in (plant.outputs, plant.state, lambda: plant.advance(0.1),
                 lambda: plant.step(0.1, 1.0), lambda: plant.sample([0.0, 0.1]), plant.save,
                 lambda: plant.restore(saved), lambda: plant.discard(saved),
                 lambda: plant.directional_derivatives(["u"], ["u"], [1.0])):
        with pytest.raises(PlantError, match="closed"):
            call()


def test_the_layout_table_matches_the_tree():
    """Every path the layout table of docs/architecture.md names exists, and every harness
    module or subpackage is named there."""
    import re

    readme = (ROOT / "docs" / "architecture.md").read_text()
    table = readme.split("## Layout", 1)[1].split("\n## ", 1)[0]
    named = set()
    for cell in re.findall(r"^\| ([^|]+) \|", table, flags=re.M):
        for path in re.findall(r"`([^`]+)`", cell):
            named.add(path)
            for expanded in re.sub(r"\[([a-z]+)\]", r"{\1}", path).split(","):
                expanded = expanded.strip()
                if "{" in expanded:  # sleigh_model.[ch] -> .c and .h
                    stem, letters = expanded.split("{")
                    candidates = [stem + letter for letter in letters.rstrip("}")]
                else:
                    candidates = [expanded]
                for candidate in candidates:
                    assert (ROOT / candidate).exists(), f"docs/architecture.md names {candidate}, not in the tree"
    for item in sorted(PACKAGE.iterdir()):
        if item.name.startswith("__") or item.suffix not in ("", ".py") or item.name == "data":
            continue
        label = f"harness/{item.name}/" if item.is_dir() else f"harness/{item.name}"
        assert any(label in path for path in named), f"docs/architecture.md's layout does not name {label}"


def test_no_link_in_the_tree_leads_back_up():
    """setuptools' file discovery (pip install -e ., pip wheel .) follows links: one to an
    ancestor of the repository (wine's dosdevices/z: -> /, once under build/) made it walk
    the whole disk and hang."""
    for folder, dirs, files in os.walk(ROOT):
        if Path(folder) == ROOT:
            dirs[:] = [d for d in dirs if d not in (".venv", ".git")]
        for name in dirs + files:
            path = Path(folder) / name
            if path.is_symlink():
                target = path.resolve()
                assert not (ROOT == target or ROOT.is_relative_to(target)), f"{path} -> {target}"


def test_no_unused_import_or_undefined_name():
    """pyflakes over the harness and the tests: an unused import is a dependency nobody
    needs (and slows start-up); an undefined name is a crash waiting for its branch."""
    done = subprocess.run([sys.executable, "-m", "pyflakes", "harness", "tests"], cwd=ROOT,
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
