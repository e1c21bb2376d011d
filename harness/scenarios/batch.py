"""Several scenario files run one after another, or side by side on a local process pool.

``sleigh run FILE...`` runs its files here.  With one job, every file is prepared
(validated, its feedforward solved, its path planned) before any runs, and each run's files
are made as it ends.  With more, each scenario is prepared, run and its files made (the
figure, the CSV text: most of a shipped scenario's time) in a worker process
(:func:`harness.workers.run_pool`); where pools fork, the long runs of the Python engine
are made ahead by a serial worker while this process loads matplotlib for the pool to
inherit (:func:`run_scenarios`).  Every scenario ends before any is returned: a failure of
one writes nothing.  Either way the results come back in the order of the files.
"""
from __future__ import annotations

import contextlib
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator, Sequence

from ..errors import ScenarioError
from ..workers import PENDING, SerialWorker, default_workers, fork_pools, run_pool
from .output import RenderedOutputs, load_plotting, metrics_line, render_outputs, write_outputs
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


def _runs_long(scenario: Scenario, engine: str | None) -> bool:
    """Whether ``scenario`` likely runs on the Python engine (see :func:`expected_cost`) with
    a built-in law (its result then pickles with nothing but the harness's classes)."""
    law = str(scenario.heading.law)
    return ":" not in law and (engine == "python" or scenario.reference_path is not None
                               or scenario.plan is not None)


def _prepare_run(scenario: Scenario, engine: str | None) -> tuple[tuple[str, ...], ScenarioResult]:
    setup = prepare(scenario)
    return tuple(setup.warnings), run_scenario(scenario, setup, engine=engine)


def _outcome(scenario: Scenario, engine: str | None, animate: bool,
             ran: tuple[tuple[str, ...], ScenarioResult] | None = None) -> ScenarioOutcome:
    """A pool's task: one scenario prepared, run and its files made, or (``ran``: its
    warnings and result) only its files made."""
    warnings, result = ran if ran is not None else _prepare_run(scenario, engine)
    return ScenarioOutcome(warnings, render_outputs(result, animate=animate))


def _serial_share(scenarios: Sequence[Scenario], engine: str | None, jobs: int) -> list[int]:
    """The scenarios the serial worker runs ahead of the pool (see :func:`run_scenarios`), in
    its order: the long runs (:func:`_runs_long`), dearest first, while the cost of their
    runs stays within a (jobs + 1)-th of all (at least one, if any)."""
    costs = [expected_cost(scenario, engine) for scenario in scenarios]
    budget, taken, share = sum(costs) / (jobs + 1), 0.0, []
    for k in sorted(range(len(scenarios)), key=lambda k: -costs[k]):
        if _runs_long(scenarios[k], engine) and (not share
                                                  or taken + costs[k] - COST_FILES <= budget):
            share.append(k)
            taken += costs[k] - COST_FILES
    return share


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

    With more jobs, where pools fork (Linux) and some scenarios run long on the Python
    engine: a serial worker (:class:`~harness.workers.SerialWorker`) starts their runs at
    once, this process meanwhile loads matplotlib, and only then is the pool forked, its
    workers starting with matplotlib imported (its import, ~0.7 s, was paid by every
    worker); the pool makes every other scenario and the files of the serial worker's runs.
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

    def end(k: int, outcome: ScenarioOutcome) -> None:
        finished[k] = outcome
        if progress is not None:
            progress(len(finished), len(scenarios), outcome.outputs.name,
                     time.monotonic() - started)

    def died() -> ScenarioError:
        return ScenarioError("a worker process of the run died (killed, or out of memory?); "
                             "nothing was written")

    serial = _serial_share(scenarios, engine, jobs) if fork_pools() else []
    # The dearest first (longest processing time first): each worker's last run is then a
    # cheap one, so the workers end close together (in file order, the shipped files' last
    # runs left one worker idle for ~15 % of the wall time).
    order = sorted((k for k in range(len(scenarios)) if k not in serial),
                   key=lambda k: -expected_cost(scenarios[k], engine))
    tasks: list[int] = []   # the scenario of each pool task, in the pool's numbering
    with SerialWorker(_prepare_run, [(scenarios[k], engine) for k in serial],
                      broken=died) if serial else contextlib.nullcontext() as worker:
        ran: list[tuple[int, tuple]] = []   # (scenario, its run) from the serial worker

        def take() -> None:
            ran.extend((serial[j], value) for j, value in worker.results())

        if worker is not None:
            load_plotting()

        def arguments() -> Iterator:
            left = list(order)
            while left or (worker is not None and (ran or not worker.finished)):
                if worker is not None:
                    take()
                if ran:   # the files of a serial worker's run first, as soon as it is in
                    k, value = ran.pop(0)
                elif left:
                    k, value = left.pop(0), None
                else:
                    yield PENDING
                    continue
                tasks.append(k)
                yield scenarios[k], engine, animate, value

        for j, outcome in run_pool(_outcome, arguments(), min(jobs, len(scenarios)),
                                   preload=["harness.scenarios"], broken=died):
            end(tasks[j], outcome)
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
