"""Heading laws loaded by scenario files as "helpers.custom_laws:Class" (tests only)."""
from __future__ import annotations


class ConstantTorque:
    """A Controller: a constant heading torque ``value`` [N m]."""

    def __init__(self, value: float = 0.0) -> None:
        self.value = float(value)

    def reset(self) -> None:
        pass

    def command(self, t, outputs, step):
        from harness.control import TorqueCommand

        return TorqueCommand(self.value)


class NotAController:
    """Has neither reset() nor command()."""

    def __init__(self, **options) -> None:
        self.options = options


class BrokenInstance:
    """Looks like a Controller as a class, but its instances hide command (not a Controller)."""

    def reset(self) -> None:
        pass

    def command(self, t, outputs, step):  # replaced on the instance
        raise AssertionError

    def __init__(self) -> None:
        self.command = None
