"""Every command of the README works as written, from a fresh clone and from the installed wheel.

The README marks each fenced ``sh`` or ``python`` block with the place it runs from:

* ``<!-- commands: ci -->``: ``./build.sh reproduce`` and ``./build.sh test``, which ``.ci/run``
  itself runs on a clean clone (stages "reproduce" and "test"); not repeated here;
* ``<!-- commands: clone -->`` (and the ``<!-- libcosim-snippet -->``): run here in a fresh
  ``git clone`` of HEAD (committed files only), after ``./build.sh`` there: each ``sh`` line as
  a shell command in the clone's root, each ``python`` block saved to a file and run with
  ``.venv/bin/python FILE``, as the README says;
* ``<!-- commands: wheel -->``: run here as one shell script from the clone, ``~`` a fresh home.

Two set-up steps are made without the network, the rest runs as written: the clone's ``.venv``
is a fresh venv whose path holds the clone itself (as ``pip install -e .`` does) and, for the
dependencies (numpy, fmpy, ...), this tree's ``.venv`` site-packages; the wheel block's
``python3 -m venv`` + ``pip install`` lines become the same kind of venv with the wheel
installed by pip with ``--no-deps``.  Skipped under ./build.sh sanitize (packaging, not memory).
"""
from __future__ import annotations

import os
import re
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

import pytest

from helpers.paths import ROOT

pytestmark = pytest.mark.skipif(os.environ.get("SLEIGH_SANITIZED") == "1",
                                reason="packaging, not memory: not under ./build.sh sanitize")

README = ROOT / "README.md"
MARKER = re.compile(r"<!-- (?:commands: (?P<kind>[a-z]+)|(?P<snippet>libcosim-snippet)) -->\n"
                    r"```(?P<lang>[a-z]+)\n(?P<body>.*?)```", re.S)
FENCE = re.compile(r"^```(sh|python)$", re.M)
KINDS = ("ci", "clone", "wheel")


def readme_blocks() -> list[tuple[str, str, str]]:
    """(kind, language, body) of every marked block of the README, in order."""
    text = README.read_text()
    return [(match["kind"] or "clone", match["lang"], match["body"])
            for match in MARKER.finditer(text)]


def shell_lines(body: str) -> list[str]:
    """The commands of an ``sh`` block: its non-empty lines, comments kept (bash drops them)."""
    return [line for line in body.splitlines() if line.strip() and not line.startswith("#")]


def environment(**extra: str) -> dict[str, str]:
    """This process's environment without what points into this tree (a new user's shell)."""
    env = {key: value for key, value in os.environ.items()
           if not key.startswith("SLEIGH_") and key not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env.update(extra)
    return env


def _venv_over_our_packages(folder: Path, first: Path | None = None) -> Path:
    """A fresh venv (no pip) that sees ``first`` (a source tree) and then this tree's
    .venv site-packages through a .pth file; its bin/ folder."""
    venv.create(folder, with_pip=False, symlinks=True)
    python = folder / "bin" / "python"
    purelib = subprocess.run([str(python), "-c", "import sysconfig; "
                              "print(sysconfig.get_paths()['purelib'])"],
                             capture_output=True, text=True, check=True).stdout.strip()
    ours = sysconfig.get_paths()["purelib"]
    lines = ([str(first)] if first is not None else []) + [ours]
    (Path(purelib) / "sleigh-test-dependencies.pth").write_text("\n".join(lines) + "\n")
    return folder / "bin"


def _run(command: str, cwd: Path, env: dict[str, str], timeout: float = 300) \
        -> subprocess.CompletedProcess:
    return subprocess.run(["bash", "-c", command], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=timeout, stdin=subprocess.DEVNULL)


@pytest.fixture(scope="module")
def clone(tmp_path_factory) -> Path:
    """A fresh clone of HEAD with its .venv and ``./build.sh`` run in it."""
    folder = tmp_path_factory.mktemp("readme") / "clone"
    subprocess.run(["git", "clone", "--quiet", str(ROOT), str(folder)], check=True,
                   capture_output=True)
    bin_dir = _venv_over_our_packages(folder / ".venv", first=folder)
    script = (ROOT / ".venv" / "bin" / "sleigh").read_text().splitlines()
    (bin_dir / "sleigh").write_text("\n".join([f"#!{bin_dir / 'python'}"] + script[1:]) + "\n")
    (bin_dir / "sleigh").chmod(0o755)
    (folder / ".venv" / ".installed").touch()  # the project is installed: build.sh skips pip
    built = _run("./build.sh", folder, environment(), timeout=600)
    assert built.returncode == 0, built.stderr[-3000:]
    return folder


def test_every_command_block_of_the_readme_is_marked():
    """A block without a marker would be run by nobody: every sh/python block has one."""
    text = README.read_text()
    blocks = readme_blocks()
    assert len(blocks) == len(FENCE.findall(text)), "a ```sh or ```python block has no marker"
    assert {kind for kind, _, _ in blocks} == set(KINDS)
    ci = [line for kind, _, body in blocks if kind == "ci" for line in shell_lines(body)]
    assert [line.split("#")[0].strip() for line in ci] == ["./build.sh reproduce",
                                                           "./build.sh test"]
    stages = (ROOT / ".ci" / "run").read_text()
    for command in ("./build.sh reproduce", "./build.sh test"):
        assert re.search(rf'^stage "[a-z]+" {re.escape(command)}\b', stages, re.M), command


def test_the_tour_runs_as_written_in_a_fresh_clone(clone):
    """Every clone command of the README, in the clone's root, exits 0 and prints something;
    the python blocks run with .venv/bin/python as the README says."""
    env = environment()
    ran = 0
    for number, (kind, lang, body) in enumerate(readme_blocks()):
        if kind != "clone":
            continue
        if lang == "sh":
            for line in shell_lines(body):
                done = _run(line, clone, env)
                assert done.returncode == 0, f"{line}\n{done.stderr[-2000:]}"
                assert done.stdout.strip(), line
                ran += 1
        else:
            script = clone / f"readme_block_{number}.py"
            script.write_text(body)
            done = _run(f".venv/bin/python {script.name}", clone, env)
            assert done.returncode == 0, f"{body}\n{done.stderr[-2000:]}"
            ran += 1
    assert ran >= 6
    assert (clone / "runs" / "index.html").is_file()


def test_the_wheel_commands_run_as_written_outside_the_tree(clone, tmp_path):
    """The wheel block: ./build.sh wheel in the clone, then the installed ``sleigh`` from the
    home folder (no source tree there), each command exiting 0."""
    home = tmp_path / "home"
    home.mkdir()
    # pip's cache stays the user's (build.sh's wheel build fetches setuptools into an isolated
    # build environment from it); everything else sees the fresh home.
    env = environment(HOME=str(home), PIP_CACHE_DIR=str(Path.home() / ".cache" / "pip"))
    lines = []
    for kind, _, body in readme_blocks():
        if kind == "wheel":
            lines += shell_lines(body)
    assert lines, "the README has no wheel commands"
    script = ["set -euo pipefail"]
    for line in lines:
        command = line.split("#")[0].strip()
        venv_line = re.fullmatch(r"python3 -m venv (\S+)", command)
        pip_line = re.fullmatch(r"(\S+)/bin/pip install (\S+\.whl)", command)
        if venv_line:  # the venv, seeing our packages for the dependencies (no download)
            folder = Path(venv_line[1].replace("~", str(home), 1))
            _venv_over_our_packages(folder)
        elif pip_line:  # the wheel itself, installed by pip without its dependencies
            target = pip_line[1].replace("~", str(home), 1)
            script.append(f"{sys.executable} -m pip --python {target}/bin/python install "
                          f"--quiet --no-deps {pip_line[2]}")
        else:
            script.append(line)
    done = _run("\n".join(script), clone, env, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    sleigh = [line for line in lines if re.search(r"/bin/sleigh ", line)]
    assert len(sleigh) >= 3
    bin_dir = Path(re.match(r"(\S+)/bin/sleigh", sleigh[0])[1].replace("~", str(home), 1)) / "bin"
    where = _run(f"{bin_dir / 'python'} -c 'import harness; print(harness.__file__)'", home, env)
    assert where.stdout.startswith(str(bin_dir.parent)), where.stdout + where.stderr
    assert sorted(p.name for p in home.iterdir() if not p.name.startswith(".")) == [
        bin_dir.parent.name], "a command wrote into ~"
    assert "heading_final" in done.stdout or "period-mean heading" in done.stdout


def test_the_readme_is_for_users():
    """The README cites the paper by its DOI (a clone has no copy of it), names no issue and no
    internals (those are in docs/), and every local file it links to exists."""
    text = README.read_text()
    assert "10.1007/s11071-018-4230-1" in text and "Nonlinear Dynamics (2018)" in text
    for internal in ("shared/paper", "glue", "mask table"):
        assert internal not in text, internal
    assert not re.search(r"\bissues? #?\d+", text, re.I)
    assert len(text) < 12_000, len(text)
    # The tutorial notebook and the Gymnasium page come with their own features: linked
    # already, checked here as soon as they are in the tree.
    coming = {"docs/tutorial.ipynb", "docs/gym.md"}
    for target in re.findall(r"\]\(([^)#:]+)(?:#[^)]*)?\)", text):
        assert (ROOT / target).exists() or target in coming, target
