"""The ``sleigh`` command line: a thin layer over the library.

Each command module exposes ``add_commands(subparsers)``; a command's handler takes the
parsed arguments and returns a dict (printed as one JSON line with ``--json``) or None.
Every error the library raises on purpose is a :class:`~harness.errors.HarnessError`,
printed as one line on standard error with exit status 2, never as a traceback.
Option defaults come from :mod:`harness.defaults`, as the library's do.
"""
from __future__ import annotations

import argparse
import importlib
import json
import logging
import re
import sys
from typing import Any, Callable

from .. import defaults, validation
from ..errors import HarnessError, InputError, Terminated
from ..interrupts import handlers_installed, raise_pending
from ..validation import finite_json, json_default

COMMAND_MODULES = (
    "harness.cli.analysis",   # hb, feedforward
    "harness.cli.control",    # turn
    "harness.cli.scenario",   # run
    "harness.cli.sweeps",     # limit-cycle, sweep, closed-paths, paths
    "harness.cli.report",     # reproduce
    "harness.cli.tools",      # regression, bench
    "harness.cli.system",     # system (SSP masters)
    "harness.cli.motion",     # turning (the averaged model of issue 19)
    "harness.cli.continuation",  # continue (pseudo-arclength continuation)
)


# -- argument types: the library's validation, each naming the bad value ---------------

def _argument_type(check: Callable[[object], Any], parse: Callable[[str], Any] = float,
                   what: str = "a number") -> Callable[[str], Any]:
    """An argparse type: ``parse`` the text, then the library's ``check`` (which raises
    InputError); both failures become one-line argparse errors."""

    def convert(text: str) -> Any:
        try:
            value = parse(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {what}") from None
        try:
            return check(value)
        except InputError as exc:
            raise argparse.ArgumentTypeError(f"{text!r}: {exc}") from None

    return convert


finite_float = _argument_type(lambda v: validation.finite(v, "value", InputError))
positive_float = _argument_type(lambda v: validation.positive(v, "value", InputError))
non_negative_float = _argument_type(lambda v: validation.non_negative(v, "value", InputError))
positive_int = _argument_type(lambda v: validation.integer(v, "value", InputError), int,
                              "an integer")


def _timeout(value: float) -> float:
    value = validation.positive(value, "value", InputError, " s")
    if value > defaults.MAX_TIMEOUT:
        raise InputError(f"must be <= {defaults.MAX_TIMEOUT:g} s (one day)")
    return value


timeout_float = _argument_type(_timeout)
timeout_float.cap = defaults.MAX_TIMEOUT  # type: ignore[attr-defined]


def capped_int(cap: int, minimum: int = 1) -> Callable[[str], int]:
    """An argparse type: an integer in ``[minimum, cap]`` (a documented cap of defaults)."""

    def check(value: int) -> int:
        value = validation.integer(value, "value", InputError, minimum)
        if value > cap:
            raise InputError(f"must be <= {cap}")
        return value

    convert = _argument_type(check, int, "an integer")
    convert.cap = cap  # type: ignore[attr-defined]  (shown by --help)
    return convert


def add_fmu_option(parser: argparse.ArgumentParser) -> None:
    """``--fmu PATH``, the same for every command that loads the FMU."""
    parser.add_argument("--fmu", default=None, metavar="PATH",
                        help="the FMU, FMI 2.0 or 3.0 (default: $SLEIGH_FMU, else the FMU "
                             "packaged with the harness)")


def add_json_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="one JSON line on stdout")


_NEGATIVE_VALUE = re.compile(r"^-\.?\d")


class _HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """``--help`` with every option's default (unless its help already says it, or it has
    none) and the documented cap of every size-like option (``harness.defaults.MAX_*``)."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if (action.option_strings and "%(default)" not in text and "default" not in text
                and action.default not in (None, False, argparse.SUPPRESS)):
            text += " (default: %(default)s)"
        cap = getattr(action.type, "cap", None)
        if cap is not None:
            text += f" (at most {cap:g})" if isinstance(cap, float) else f" (at most {cap})"
        return text


class _Parser(argparse.ArgumentParser):
    """argparse that reports errors in one line with exit status 2 and shows defaults."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", _HelpFormatter)
        super().__init__(*args, **kwargs)
        # A value that starts with "-" and a digit is a value, not an option: so that
        # ``--amplitude -2:2:3`` (a SPEC) works like ``--amplitude=-2:2:3`` and ``-2``.
        self._negative_number_matcher = _NEGATIVE_VALUE

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(2)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="sleigh", description="The Chaplygin-sleigh co-simulation harness: "
                     "the paper's analyses, the closed loop, sweeps and regression.")
    from .. import __version__

    parser.add_argument("--version", action="version", version=f"sleigh {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name in COMMAND_MODULES:
        importlib.import_module(name).add_commands(sub)
    return parser


def emit(result: dict[str, Any] | None, as_json: bool,
         text: Callable[[dict[str, Any]], str] | None = None) -> None:
    """Print a result: one JSON line, or readable text."""
    if result is None:
        return
    if as_json:
        print(json.dumps(finite_json(result), separators=(",", ":"), allow_nan=False,
                         default=json_default))
    elif text is not None:
        print(text(result))
    else:
        width = max(len(k) for k in result)
        for key, value in result.items():
            print(f"{key:<{width}}  {value}")


def _configure_logging() -> None:
    """The library's notes (logger ``harness``) as one line each on standard error."""
    logger = logging.getLogger("harness")
    if not logger.handlers:
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("sleigh: note: %(message)s"))
        logger.addHandler(handler)
        logger.setLevel(logging.INFO)
        logger.propagate = False


class ExitStatus(HarnessError):
    """A handler's request to print its result and exit with ``status`` (e.g. a limit cycle
    that did not converge: the JSON is printed, the exit status is 2)."""

    def __init__(self, message: str, result: dict[str, Any], status: int = 2) -> None:
        super().__init__(message)
        self.result = result
        self.status = status


def main(argv: list[str] | None = None) -> int:
    """The ``sleigh`` program (also ``python -m harness``); returns the exit status.

    Exit status: 0 success; 2 an error (one line on standard error); 130 interrupted
    (SIGINT); 143 terminated (SIGTERM).  An interrupted sweep saves its finished rows.
    """
    _configure_logging()
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        with handlers_installed():
            result = args.handler(args)
            raise_pending()  # a Ctrl-C that a finaliser swallowed: not a success
            emit(result, getattr(args, "json", False), getattr(args, "text", None))
    except ExitStatus as exc:
        emit(exc.result, getattr(args, "json", False), getattr(args, "text", None))
        sys.stderr.write(f"sleigh {args.command}: error: {exc}\n")
        return exc.status
    except HarnessError as exc:
        message = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        sys.stderr.write(f"sleigh {args.command}: error: {message}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write(f"sleigh {args.command}: interrupted\n")
        return 130
    except Terminated:
        sys.stderr.write(f"sleigh {args.command}: terminated\n")
        return 143
    return 0

