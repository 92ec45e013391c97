"""The ``jointdesign`` command line.

Each subcommand lives in its own module that exposes ``register(subparsers)``;
the subparser it adds sets ``handler``, a function ``args -> dict`` returning
the JSON payload, or a result object with ``to_dict()`` (JSON) and ``__str__`` (text).

Exit status: 0 on success, 1 when a design or a solve fails, 2 on bad input,
always with one line on stderr and never a traceback (``--traceback`` shows it
for debugging).
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from importlib import metadata

from hinfdesign.errors import InfeasibleDesignError, InvalidArgumentError, JointDesignError, SolverError

from .jsonio import dumps, to_jsonable

__all__ = ["main", "build_parser", "CommandLineError", "add_json_flag", "finite_float", "positive_float",
           "positive_int"]

# Modules that add one subcommand each; see their ``register`` functions.
COMMAND_MODULES = (
    "studies.design_command",
    "studies.allocate_command",
    "studies.bench_command",
    "studies.study_command",
    "studies.compare_command",
    "studies.simulate_command",
    "studies.sweep_command",
    "studies.montecarlo_command",
    "studies.synth_command",
    "studies.robust_command",
)


class CommandLineError(InvalidArgumentError):
    """Bad command-line usage (unknown option, unparsable value)."""

    def __init__(self, message: str):
        JointDesignError.__init__(self, message)
        self.name, self.value, self.allowed = "", None, ""


class _Parser(argparse.ArgumentParser):
    """ArgumentParser that raises instead of printing usage and exiting."""

    def error(self, message: str):  # noqa: D401 - argparse API
        raise CommandLineError(f"{self.prog}: {message}")


def _version() -> str:
    try:
        return metadata.version("jointdesign")
    except metadata.PackageNotFoundError:  # running from a source tree
        return "0+unknown"


def build_parser() -> argparse.ArgumentParser:
    """Return the top-level parser with every registered subcommand."""
    parser = _Parser(prog="jointdesign",
                     description="Robust control and force allocation for a redundantly actuated joint "
                                 "(Boulet and Hayward).")
    parser.add_argument("--version", action="version", version=f"jointdesign {_version()}")
    parser.add_argument("--traceback", action="store_true", help="show Python tracebacks on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMAND_MODULES:
        module = import_listed_module(name)
        if module is not None:
            module.register(sub)
    return parser


def import_listed_module(name: str):
    """Import a command or benchmark module, or return None if its file does not exist.

    Only the listed module's own absence is tolerated (a command being written); any
    other import error propagates. tests/studies/test_cli.py checks that every listed
    module imports, so a missing file cannot ship.
    """
    try:
        return importlib.import_module(name)
    except ModuleNotFoundError as exc:
        if exc.name == name:
            return None
        raise


def finite_float(text: str) -> float:
    """argparse type: a finite real number (rejects nan and inf)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if value != value or value in (float("inf"), float("-inf")):
        raise argparse.ArgumentTypeError(f"{text!r} is invalid: must be a finite number")
    return value


def positive_float(text: str) -> float:
    """argparse type: a finite number > 0."""
    value = finite_float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"{text!r} is invalid: must be a finite number > 0")
    return value


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is invalid: must be an integer >= 1")
    return value


def add_json_flag(parser: argparse.ArgumentParser) -> None:
    """Add the ``--json`` flag every subcommand shares."""
    parser.add_argument("--json", action="store_true", help="print one strict JSON object on stdout")


def _print_text(payload: dict, stream) -> None:
    for key, value in to_jsonable(payload).items():
        print(f"{key}: {value}", file=stream)


def main(argv: list[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    show_traceback = "--traceback" in (sys.argv[1:] if argv is None else argv)
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help(sys.stderr)
            return 2
        payload = args.handler(args)
        if getattr(args, "json", False):
            print(dumps(payload))
        elif isinstance(payload, dict):
            _print_text(payload, sys.stdout)
        else:  # a result object: its own readable form
            print(str(payload))
        return 0
    except SystemExit as exc:  # --help and --version
        return int(exc.code or 0)
    except InvalidArgumentError as exc:
        return _fail(exc, 2, show_traceback)
    except (InfeasibleDesignError, SolverError, JointDesignError) as exc:
        return _fail(exc, 1, show_traceback)
    except BrokenPipeError:  # e.g. piped into head: the reader left, nothing more to say
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        print("jointdesign: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # an internal error: still one line, exit 1
        return _fail(exc, 1, show_traceback, prefix="internal error: ")


def _fail(exc: BaseException, status: int, show_traceback: bool, prefix: str = "") -> int:
    if show_traceback:
        import traceback
        traceback.print_exception(exc)
    message = " ".join(str(exc).split()) or type(exc).__name__
    print(f"jointdesign: error: {prefix}{message}", file=sys.stderr)
    return status
