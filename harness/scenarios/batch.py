"""Several scenario files run one after another, or side by side on a local process pool.

``sleigh run FILE...`` runs its files here.  With one job, every file is prepared
(validated, its feedforward solved, its path planned) before any runs, and each run's files
are made as it ends.  With more, each scenario is prepared, run and its files made (the
figure, the CSV text: most of a shipped scenario's time) in a worker process
(:func:`harness.workers.run_pool`), and every scenario ends before any is returned: a
failure of one writes nothing.  Either way the results come back in the order of the files.
"""
from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator, Sequence

from ..errors import ScenarioError
from ..workers import default_workers, run_pool
from .output import RenderedOutputs, metrics_line, render_outputs, write_outputs
from .run import ScenarioResult, prepare, run_scenario
from .spec import Scenario

__all__ = ["FinishedRun", "ScenarioOutcome", "run_scenarios", "default_jobs"]


@dataclass(frozen=True)
class FinishedRun:
    """A run of this process, its files not made yet: :meth:`commit` writes them straight
    into their temporaries (:func:`~harness.scenarios.output.write_outputs`)."""

    result: ScenarioResult
    animate: bool

    @property
    def name(self) -> str:
        return self.result.scenario.name

    @property
    def line(self) -> str:
        return metrics_line(self.result.metrics)

    def commit(self, directory: Path) -> list[Path]:
        return write_outputs(directory, self.result, animate=self.animate)


@dataclass(frozen=True)
class ScenarioOutcome:
    """One scenario's run, ready to write: its warnings (from :func:`prepare`) and files."""

    warnings: tuple[str, ...]
    outputs: RenderedOutputs


def default_jobs(files: int) -> int:
    """One job per core available to this process, and no more than there are files."""
    return max(1, min(default_workers(), files))


def _prepare_run_render(scenario: Scenario, engine: str | None, animate: bool) -> ScenarioOutcome:
    setup = prepare(scenario)
    result = run_scenario(scenario, setup, engine=engine)
    return ScenarioOutcome(tuple(setup.warnings), render_outputs(result, animate=animate))


def run_scenarios(scenarios: Sequence[Scenario], *, engine: str | None = None,
                  animate: bool = False, jobs: int = 1,
                  on_warning: Callable[[str], None] = lambda message: None,
                  progress: Callable[[int, int, str, float], None] | None = None
                  ) -> Iterator[FinishedRun | RenderedOutputs]:
    """Each scenario's run, in the order of ``scenarios``, as something with a ``name``, a
    metrics ``line`` and ``commit(directory)`` that writes its files: a :class:`FinishedRun`
    with one job (the files written straight to disk), the files made in the worker
    (:class:`~harness.scenarios.output.RenderedOutputs`) with more.

    ``jobs`` processes run them (1: this process).  ``on_warning`` gets every warning of the
    preparation (with one job, all of them before the first run); ``progress(done, total,
    name, seconds)`` is called as each scenario ends on the pool.
    """
    if jobs < 1:
        raise ScenarioError(f"jobs: {jobs} is not a positive number of processes")
    if jobs == 1 or len(scenarios) < 2:
        setups = [prepare(scenario) for scenario in scenarios]
        for setup in setups:
            for warning in setup.warnings:
                on_warning(warning)
        for scenario, setup in zip(scenarios, setups):
            yield FinishedRun(run_scenario(scenario, setup, engine=engine), animate)
        return
    started = time.monotonic()
    finished: dict[int, ScenarioOutcome] = {}
    for k, outcome in run_pool(
            _prepare_run_render, ((s, engine, animate) for s in scenarios),
            min(jobs, len(scenarios)), preload=["harness.scenarios"],
            broken=lambda: ScenarioError("a worker process of the run died (killed, or out of "
                                         "memory?); nothing was written")):
        finished[k] = outcome
        if progress is not None:
            progress(len(finished), len(scenarios), outcome.outputs.name,
                     time.monotonic() - started)
    for k in range(len(scenarios)):
        for warning in finished[k].warnings:
            on_warning(warning)
    for k in range(len(scenarios)):
        yield finished[k].outputs


def stderr_progress(done: int, total: int, name: str, seconds: float) -> None:
    """A progress line on standard error when it is a terminal (``sleigh run``'s)."""
    if sys.stderr.isatty():
        sys.stderr.write(f"sleigh run: {done}/{total} {name} ({seconds:.1f} s)\n")
        sys.stderr.flush()
