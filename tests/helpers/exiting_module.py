"""A module that ends the interpreter when imported (``sys.exit(0)`` at module level), loaded
by a scenario as ``law = "helpers.exiting_module:Law"`` (tests only)."""
import sys

sys.exit(0)
