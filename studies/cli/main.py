"""The ``jointdesign`` command line.

Each subcommand lives in its own module of :mod:`studies.cli.commands` that exposes ``register(subparsers)``;
the subparser it adds sets ``handler``, a function ``args -> dict`` returning
the JSON payload, or a result object with ``to_dict()`` (JSON) and ``__str__`` (text),
and may set ``text``, a function ``(payload, args) -> str`` giving the readable form
(built from :mod:`studies.cli.text`); without it a payload is shown by
:func:`studies.cli.text.render`.

Exit status: 0 on success, 1 when a design or a solve fails, 2 on bad input,
always with one line on stderr and never a traceback (``--traceback`` shows it
for debugging). Warnings the library raises on the way become the result's
``notes`` (for a dict payload) and one ``note:`` line on stderr per kind of note
(notes that differ only in their numbers and quoted names), with its count;
``--verbose`` prints every note.

Start-up: the parser and the commands' modules import no numerical library; the
input files a command names (:data:`INPUT_FILES`) are checked (a regular file,
within the size cap of :mod:`studies.files`) before the handler runs, so a bad
argument or a missing file is refused before numpy, scipy, control or cvxpy load.
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings

from hinfdesign.errors import InfeasibleDesignError, InvalidArgumentError, JointDesignError, SolverError

from studies.cli.arguments import allow_negative_numbers
from studies.cli.help import HelpFormatter, examples
from studies.cli.commands import (allocate, analyze, bench, compare, design, export, montecarlo, robust, simulate,
                                  study, sweep, synth)

__all__ = ["main", "build_parser", "CommandLineError", "COMMANDS", "INPUT_FILES", "check_input_files"]

# The subcommands, in the order of --help; each module's ``register`` adds its parser.
COMMANDS = (design, synth, analyze, export, allocate, simulate, sweep, montecarlo, compare, robust, study, bench)


#: Argument destination -> (flag in messages, what the file holds) for the files commands read: checked by
#: :func:`check_input_files` before any handler imports the numerical stack.
#: (Study files are read by the study commands themselves before their numerical imports.)
INPUT_FILES = {"controller_file": ("--controller-file", "a design file"), "design": ("DESIGN.json", "a design file")}


class CommandLineError(InvalidArgumentError):
    """Bad command-line usage (unknown option, unparsable value)."""

    def __init__(self, message: str):
        JointDesignError.__init__(self, message)
        self.name, self.value, self.allowed = "", None, ""


class _Parser(argparse.ArgumentParser):
    """ArgumentParser that raises instead of printing usage and exiting, and shows every option's default."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)
        allow_negative_numbers(self)

    def error(self, message: str):  # noqa: D401 - argparse API
        raise CommandLineError(f"{self.prog}: {message}")


def _version() -> str:
    from hinfdesign._version import __version__
    return __version__


def build_parser() -> argparse.ArgumentParser:
    """Return the top-level parser with every registered subcommand."""
    parser = _Parser(prog="jointdesign",
                     description="Robust control and force allocation for a redundantly actuated joint "
                                 "(Boulet and Hayward). Every command prints a readable summary, or one strict "
                                 "JSON object with --json; 'jointdesign COMMAND --help' shows its options.",
                     epilog=examples("jointdesign paper --out report",
                                     "jointdesign design --controller pid --inertia 0.36",
                                     'jointdesign synth --plant "1/(s*(s+2))" --w1 "(s/2+5)/(s+0.05)" --save design.json',
                                     "jointdesign export design.json --rate 1000 --format c > controller.h"))
    parser.add_argument("--version", action="version", version=f"jointdesign {_version()}")
    parser.add_argument("--traceback", action="store_true", help="show Python tracebacks on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for command in COMMANDS:
        command.register(sub)
    for subparser in dict.fromkeys(sub.choices.values()):
        subparser.add_argument("--verbose", action="store_true",
                               help="print every note on stderr (default: one line per kind of note, counted)")
    return parser


def check_input_files(args) -> None:
    """Refuse, before any numerical import, an input file of :data:`INPUT_FILES` that is missing, not a
    regular file, or larger than :data:`studies.files.SMALL_FILE_MAX_BYTES`.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line.
    """
    from studies.files import SMALL_FILE_MAX_BYTES, read_bounded_bytes

    for dest, (flag, what) in INPUT_FILES.items():
        path = getattr(args, dest, None)
        if isinstance(path, str):
            read_bounded_bytes(path, cap_bytes=SMALL_FILE_MAX_BYTES, what=what, name=flag)


def _text(payload, args) -> str:
    """The readable form of a payload: the command's own ``text``, a result's ``__str__`` or a generic render."""
    from studies.cli.text import render
    from studies.jsonio import to_jsonable

    formatter = getattr(args, "text", None)
    if formatter is not None:
        return formatter(to_jsonable(payload), args)
    if isinstance(payload, dict):
        return "\n".join(render(to_jsonable(payload)))
    return str(payload)


def main(argv: list[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    show_traceback = "--traceback" in (sys.argv[1:] if argv is None else argv)
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help(sys.stderr)
            return 2
        check_input_files(args)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            payload = args.handler(args)
        payload = _with_notes(payload, _notes(caught), verbose=getattr(args, "verbose", False))
        if getattr(args, "json", False):
            from studies.jsonio import dumps
            print(dumps(payload))
        else:
            print(_text(payload, args))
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
    except MemoryError:  # an allocation no estimate foresaw: the sizes asked for, not the program
        return _fail(MemoryError("out of memory: the sizes asked for do not fit this machine; use smaller ones"), 2,
                     show_traceback)
    except KeyboardInterrupt:
        print("jointdesign: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # an internal error: still one line, exit 1
        return _fail(exc, 1, show_traceback, prefix="internal error: ")


_QUIET = (DeprecationWarning, PendingDeprecationWarning, ImportWarning, ResourceWarning)


def _notes(caught) -> list[str]:
    """The distinct messages of the warnings a command raised (no source lines), in order."""
    messages = [" ".join(str(w.message).split()) for w in caught if not issubclass(w.category, _QUIET)]
    return list(dict.fromkeys(m for m in messages if m))


def _with_notes(payload, notes: list[str], *, verbose: bool = False):
    """Add the warnings to a dict payload's ``notes``; on stderr, one line per kind of note with its count
    (every note with ``verbose``)."""
    if not notes:
        return payload
    if isinstance(payload, dict):
        existing = payload.get("notes")
        existing = existing if isinstance(existing, list) else []
        payload = {**payload, "notes": [*existing, *(n for n in notes if n not in existing)]}
    if verbose:
        for note in notes:
            print(f"jointdesign: note: {note}", file=sys.stderr)
        return payload
    from studies.cli.text import note_lines

    for line in note_lines(notes):
        print(f"jointdesign: note: {line}", file=sys.stderr)
    return payload


def _fail(exc: BaseException, status: int, show_traceback: bool, prefix: str = "") -> int:
    if show_traceback:
        import traceback
        traceback.print_exception(exc)
    message = " ".join(str(exc).split()) or type(exc).__name__
    print(f"jointdesign: error: {prefix}{message}", file=sys.stderr)
    return status
