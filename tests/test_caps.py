"""Issue 9, item 6: every size-like argument has a documented cap (harness.defaults),
checked up front: one line naming the value, exit 2, at once (was: unbounded memory or
time, MemoryError or a traceback)."""
from __future__ import annotations

import time

import pytest

from harness import defaults
from harness.cli import main

CASES = [
    (["turn", "--duration", "1e300"], "1e+300"),
    (["turn", "--step", "1e-300"], "1e-300"),
    (["limit-cycle", "--amplitude", "1", "--omega", "1", "--samples", "100000000"], "100000000"),
    (["limit-cycle", "--amplitude", "1", "--omega", "1", "--transient-periods", "100000000"], "100000000"),
    (["sweep", "--amplitude", "0:40:100000", "--omega", "0.5:20:100000", "--out", "OUT"], "10000000000"),
    (["sweep", "--amplitude", "0:40:100000000000000000000", "--omega", "1", "--out", "OUT"],
     "100000000000000000000"),
    (["sweep", "--amplitude", "0:40:1e20", "--omega", "1", "--out", "OUT"], "1e20"),
    (["sweep", "--amplitude", "1", "--omega", "1", "--out", "OUT", "--workers", "100000"], "100000"),
    (["sweep", "--amplitude", "1", "--omega", "1", "--out", "OUT", "--scheduler", "tcp://127.0.0.1:1",
      "--scheduler-timeout", "1e300"], "1e300"),
    (["sweep", "--amplitude", "1", "--omega", "1", "--out", "OUT", "--worker-timeout", "1e300"], "1e300"),
    (["hb", "--amplitude", "1", "--omega", "1", "--harmonics", "100000"], "100000"),
    (["feedforward", "--vnet", "0.2", "--omega", "1", "--harmonics", "100000"], "100000"),
    (["paths", "--omega", "1", "--amplitude", "1", "--out", "OUT", "--periods", "100000000"], "100000000"),
    (["closed-paths", "--omega", "1", "--max-amplitude", "1e300"], "1e+300"),
    (["closed-paths", "--omega", "1", "--grid-points", "100000000"], "100000000"),
    (["bench", "--repeats", "100000000"], "100000000"),
]


@pytest.mark.parametrize("argv, value", CASES, ids=[" ".join(c[0][:1] + c[0][-2:]) for c in CASES])
def test_size_arguments_are_capped_up_front(tmp_path, capsys, argv, value):
    argv = [str(tmp_path / "out") if a == "OUT" else a for a in argv]
    start = time.perf_counter()
    with _returns() as status:
        status.value = main(argv)
    elapsed = time.perf_counter() - start
    err = capsys.readouterr().err.strip().splitlines()
    assert status.value == 2 and len(err) == 1, err
    assert value in err[0] and ("cap" in err[0] or "<=" in err[0] or "integer" in err[0]), err
    # A guard, not a speed test: refused up front takes milliseconds; the unbounded runs the
    # caps prevent took minutes or exhausted memory.
    assert elapsed < 10.0
    assert not (tmp_path / "out").exists()


class _returns:
    """``with _returns() as s: s.value = main(...)``, also for argparse's SystemExit(2)."""

    def __enter__(self):
        self.value = None
        return self

    def __exit__(self, kind, exc, tb):
        if isinstance(exc, SystemExit):
            self.value = exc.code
            return True
        return False


def test_caps_are_documented_in_defaults():
    text = open(defaults.__file__).read()
    for name in ("MAX_GRID_POINTS", "MAX_SPEC_VALUES", "MAX_WORKERS", "MAX_TIMEOUT", "MAX_LOOP_STEPS",
                 "MAX_SAMPLES_PER_PERIOD", "MAX_TRANSIENT_PERIODS", "MAX_PATH_PERIODS",
                 "MAX_HARMONICS", "MAX_CLOSED_PATH_GRID", "MAX_BENCH_REPEATS"):
        assert "#: " in text.split(f"\n{name} =")[0].rsplit("\n\n", 1)[-1], name
