"""The README's libcosim snippet (the block after ``<!-- libcosim-snippet -->``), as text:
the turn's SSP archive in OSP libcosim, quiet (log level WARNING: no FMI Library debug
lines), printing theta_mean at 300 s.  tests/test_libcosim_snippet.py runs it and holds
the README's block to it."""

MARKER = "<!-- libcosim-snippet -->"

SNIPPET = '''\
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver

log_output_level(CosimLogLevel.WARNING)  # no debug lines from libcosim and the FMI Library
execution = CosimExecution.from_ssp_file("dist/SleighTurn.ssp", step_size=50_000_000)  # 0.05 s, in ns
observer = CosimObserver.create_last_value()
execution.add_observer(observer)
controller = execution.slave_index_from_instance_name("controller")
theta_mean = next(v.reference for v in execution.slave_variables(controller) if v.name == b"theta_mean")
execution.simulate_until(300_000_000_000)  # the whole 300 s turn
print(f"theta_mean at 300 s: {observer.last_real_values(controller, [theta_mean])[0]:.9f} rad")
'''


def block_after_marker(text: str) -> str | None:
    """The ```python block that follows MARKER in ``text`` (None without the marker)."""
    if MARKER not in text:
        return None
    after = text[text.index(MARKER):]
    return after.split("```python\n", 1)[1].split("```", 1)[0]
