"""docs/robustness.md's tables from this pytest session's own reports.

docs/make_robustness.py builds the tables from the ROBUSTNESS lines that the bad-input tests
(its ``TEST_FILES``) print when they pass, by running those tests in a pytest of its own.
When this session has already run every one of them (the whole suite, in file order, before
tests/test_robustness_doc.py), :class:`SessionRows` holds the same lines from the same tests'
reports, gathered by the same ``Collector``, so the check needs no second run. It answers
None (and the test runs make_robustness.py as before) unless every test of every one of those
files was collected (whole files or folders on the command line, nothing deselected), ran to
its teardown and none failed, with output captured."""
from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType

from .paths import ROOT


def make_robustness() -> ModuleType:
    """docs/make_robustness.py as a module (docs/ is no package)."""
    spec = importlib.util.spec_from_file_location("make_robustness",
                                                  ROOT / "docs" / "make_robustness.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class SessionRows:
    """A pytest plugin (tests/conftest.py registers it): the make_robustness Collector fed
    with this session's reports of the tests of make_robustness.TEST_FILES."""

    def __init__(self, config) -> None:
        self.module = make_robustness()
        self.files = {(ROOT / f).resolve() for f in self.module.TEST_FILES}
        self.collector = self.module.Collector()
        self.config = config
        self.items: set[str] = set()
        self.finished: set[str] = set()
        self.failed = False
        self.deselected = False

    def _ours(self, nodeid: str) -> bool:
        return (self.config.rootpath / nodeid.split("::", 1)[0]).resolve() in self.files

    def _whole_files_asked(self) -> bool:
        asked = [Path(a) for a in self.config.args]
        if any("::" in str(a) for a in asked):
            return False
        asked = [(a if a.is_absolute() else self.config.invocation_params.dir / a).resolve()
                 for a in asked]
        return all(any(f == a or a in f.parents for a in asked) for f in self.files)

    def pytest_deselected(self, items) -> None:
        if any(self._ours(item.nodeid) for item in items):
            self.deselected = True

    def pytest_collection_finish(self, session) -> None:
        self.items = {item.nodeid for item in session.items if self._ours(item.nodeid)}

    def pytest_runtest_logreport(self, report) -> None:
        if not self._ours(report.nodeid):
            return
        if report.failed:
            self.failed = True
        self.collector.pytest_runtest_logreport(report)
        if report.when == "teardown":
            self.finished.add(report.nodeid)

    def collector_if_complete(self):
        """The Collector when this session ran all those tests and they passed, else None."""
        files = {(self.config.rootpath / n.split("::", 1)[0]).resolve() for n in self.items}
        complete = (files == self.files and self.finished == self.items and not self.failed
                    and not self.deselected and self.config.getoption("capture") != "no"
                    and self._whole_files_asked())
        return self.collector if complete else None
