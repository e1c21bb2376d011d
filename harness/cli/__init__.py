"""The ``sleigh`` command line (``python -m harness`` is the same program)."""
from .main import main

__all__ = ["main"]
