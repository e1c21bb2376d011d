"""Make docs/robustness.md from the tests: every row of its tables is a line
"ROBUSTNESS | case | status | category | message" that a passing test
printed after checking exactly that status and message.

    .venv/bin/python docs/make_robustness.py          rewrite docs/robustness.md
    .venv/bin/python docs/make_robustness.py --check  exit 1 if it is out of date

tests/test_robustness_doc.py runs the --check form, so the document cannot
drift from what the FMUs do.  The text outside the generated block (between
the BEGIN/END markers) is kept as written."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "robustness.md"
TEST_FILES = ["tests/test_bad_input.py", "tests/test_fmi3.py", "tests/test_fuzz_findings.py",
              "tests/test_importer_findings.py", "tests/test_controller_bad_input.py",
              "tests/test_controller_fmi3.py", "tests/test_instance_registry.py",
              "tests/test_controller_state_checksum.py", "tests/test_controller_finite_outputs.py",
              "tests/test_declared_ranges.py"]
#: A case that starts with this names the controller FMU (issue 12): its own tables.
CONTROLLER = "SleighController "
BEGIN = "<!-- BEGIN GENERATED TABLES (docs/make_robustness.py) -->"
END = "<!-- END GENERATED TABLES -->"
STATUS = {"0": "OK", "1": "Warning", "2": "Discard", "3": "Error", "4": "Fatal"}


class Collector:
    """A pytest plugin: the ROBUSTNESS lines of every passing test."""

    def __init__(self) -> None:
        self.rows: dict[tuple[str, str, str, str], set[str]] = {}
        self.failed: list[str] = []

    def pytest_runtest_logreport(self, report) -> None:
        if report.when == "call" and report.failed:
            self.failed.append(report.nodeid)
        if report.when != "call" or not report.passed:
            return
        for line in report.capstdout.splitlines():
            if not line.startswith("ROBUSTNESS | "):
                continue
            parts = [p.strip() for p in line.split(" | ", 4)]
            if len(parts) != 5:
                continue
            _, case, status, category, message = parts
            test = report.nodeid.split("[")[0]
            self.rows.setdefault((case, status, category, message), set()).add(test)


def collect() -> Collector:
    collector = Collector()
    code = pytest.main(["-q", "-p", "no:cacheprovider", "--no-header", "-o", "addopts=",
                        *[str(ROOT / f) for f in TEST_FILES]], plugins=[collector])
    if code != 0 or collector.failed:
        raise SystemExit(f"make_robustness: the tests failed ({collector.failed or code})")
    return collector


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _status(function: str, status: str) -> str:
    if status == "NULL":
        return "NULL instance"
    prefix = "fmi3" if function.startswith("fmi3") else "fmi2"
    return prefix + STATUS.get(status, status)


def tables(collector: Collector) -> str:
    by_version: dict[str, list] = {"FMI 2.0": [], "FMI 3.0": []}
    for (case, status, category, message), tests in collector.rows.items():
        controller = case.startswith(CONTROLLER)
        function = case[len(CONTROLLER):].split(" ")[0] if controller else case.split(" ")[0]
        version = "FMI 3.0" if function.startswith("fmi3") else "FMI 2.0"
        if controller:
            version = f"SleighController, {version}"
        by_version.setdefault(version, []).append((case, status, category, message, sorted(tests)))
    out = []
    for version, rows in by_version.items():
        rows.sort(key=lambda r: (r[0].split(" ")[0], r[0]))
        out.append(f"### {version} ({len(rows)} cases)\n")
        out.append("| Function and bad input | Status | Category | Message logged | Test |")
        out.append("|---|---|---|---|---|")
        for case, status, category, message, tests in rows:
            function = case[len(CONTROLLER):] if case.startswith(CONTROLLER) else case
            names = "<br>".join(f"`{t.split('::')[0].split('/')[-1]}::{t.split('::')[1]}`"
                                for t in tests)
            out.append(f"| {_cell(case)} | {_status(function, status)} | {_cell(category)} | "
                       f"{_cell(message)} | {names} |")
        out.append("")
    return "\n".join(out)


def render(current: str, generated: str) -> str:
    if BEGIN not in current or END not in current:
        raise SystemExit(f"make_robustness: {DOC} lacks the {BEGIN} / {END} markers")
    head, rest = current.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    return f"{head}{BEGIN}\n\n{generated}\n{END}{tail}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--check", action="store_true")
    args = parser.parse_args(argv)
    sys.path[:0] = [str(ROOT), str(ROOT / "tests")]
    generated = tables(collect())
    current = DOC.read_text()
    wanted = render(current, generated)
    if args.check:
        if wanted != current:
            import difflib
            sys.stdout.writelines(difflib.unified_diff(current.splitlines(True),
                                                       wanted.splitlines(True), "docs/robustness.md",
                                                       "generated"))
            print("\ndocs/robustness.md is out of date: run .venv/bin/python docs/make_robustness.py")
            return 1
        print("docs/robustness.md is up to date")
        return 0
    DOC.write_text(wanted)
    print(f"wrote {DOC}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
