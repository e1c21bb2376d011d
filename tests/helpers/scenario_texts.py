"""A small valid scenario file (a 20 s integral turn at v_net 0.2) and edits of it, for the
tests of the scenario format, of hostile scenario files and of what `sleigh run` writes."""
from __future__ import annotations

GOOD = """\
[scenario]
name = "ok"
duration = 20.0
step = 0.05

[forcing]
omega = 1.0
vnet = 0.2

[heading]
law = "integral"
reference = [[0.0, 0.0], [10.0, 1.0]]
"""


def replaced(old: str, new: str, text: str = GOOD) -> str:
    """``text`` with ``old`` (which must be in it) replaced by ``new``."""
    assert old in text, old
    return text.replace(old, new)


def scenario(name: str = "ok", duration: float = 20.0) -> str:
    """:data:`GOOD` with another name and duration [s]."""
    return replaced("duration = 20.0", f"duration = {duration}",
                    replaced('name = "ok"', f'name = "{name}"'))
