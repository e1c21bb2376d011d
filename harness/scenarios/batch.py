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
from ..interrupts import raise_pending
from ..workers import default_workers, run_pool
from .output import RenderedOutputs, metrics_line, render_outputs, write_outputs
from .run import ScenarioResult, prepare, run_scenario
from .spec import Scenario

__all__ = ["FinishedRun", "ScenarioOutcome", "run_scenarios", "default_jobs", "expected_cost"]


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


#: Rough seconds of one scenario on the pool (only their order matters): its figure and
#: files, a control step of the Python engine / of the native master, and a [plan]'s search.
COST_FILES, COST_PYTHON_STEP, COST_NATIVE_STEP, COST_PLAN = 0.5, 60e-6, 5e-6, 1.0


def expected_cost(scenario: Scenario, engine: str | None = None) -> float:
    """The rough cost of running ``scenario`` (see :data:`COST_FILES`): its steps on the
    engine it will likely run on (Python for a [path], a [plan] or a ``module:Class`` law),
    its files, its plan."""
    python = (engine == "python" or scenario.reference_path is not None
              or scenario.plan is not None or ":" in str(scenario.heading.law))
    steps = scenario.duration / scenario.step
    return (COST_FILES + steps * (COST_PYTHON_STEP if python else COST_NATIVE_STEP)
            + (COST_PLAN if scenario.plan is not None else 0.0))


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
            raise_pending()  # a Ctrl-C a finaliser swallowed: no further scenario
            yield FinishedRun(run_scenario(scenario, setup, engine=engine), animate)
        return
    started = time.monotonic()
    finished: dict[int, ScenarioOutcome] = {}
    # The dearest first (longest processing time first): each worker's last run is then a
    # cheap one, so the workers end close together (in file order, the shipped files' last
    # runs left one worker idle for ~15 % of the wall time).
    order = sorted(range(len(scenarios)), key=lambda k: -expected_cost(scenarios[k], engine))
    for j, outcome in run_pool(
            _prepare_run_render, ((scenarios[k], engine, animate) for k in order),
            min(jobs, len(scenarios)), preload=["harness.scenarios"],
            broken=lambda: ScenarioError("a worker process of the run died (killed, or out of "
                                         "memory?); nothing was written")):
        k = order[j]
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
