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


class ExitsInCommand:
    """A Controller whose command() raises SystemExit(0) (as a script's sys.exit() would)."""

    def reset(self) -> None:
        pass

    def command(self, t, outputs, step):
        raise SystemExit(0)


class ExitsOnInit:
    """A Controller class whose constructor raises SystemExit(0)."""

    def __init__(self) -> None:
        raise SystemExit(0)

    def reset(self) -> None:
        pass

    def command(self, t, outputs, step):
        raise AssertionError
