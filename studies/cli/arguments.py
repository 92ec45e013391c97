"""argparse types, shared flags and call-site helpers of the subcommands (one line of error each).

The numeric types refuse magnitudes whose products underflow or overflow a
double (outside [``MIN_MAGNITUDE``, ``MAX_MAGNITUDE``], zero excepted where
zero is allowed): no physical quantity of this toolkit needs them, and the
arithmetic on them is what turns into NaN, inf or a hung solver.
:func:`flags` renames a library error after the command-line flag it came
from; :func:`output_directory` and :func:`output_file` check an ``--out`` or
``--save`` path before any computing starts, refusing through :func:`refuse_overwriting_inputs`
an output that is one of the command's input files (compared after resolving
symbolic links, and by device and inode, so a hard link counts too).
:data:`NEGATIVE_NUMBER` lets an option take a negative number in e-notation
(``--fmin -5e2``), which argparse's own pattern reads as an unknown option.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import os
import re
import tempfile
from pathlib import Path

from hinfdesign.errors import InvalidArgumentError

from studies.files import checked_path
from studies.magnitudes import MAX_MAGNITUDE, MIN_MAGNITUDE

__all__ = ["finite_float", "positive_float", "positive_int", "count", "seed", "add_json_flag", "inertia_range", "flags",
           "output_directory", "output_file", "same_file", "refuse_overwriting_inputs", "allow_negative_numbers",
           "MIN_MAGNITUDE", "MAX_MAGNITUDE", "NEGATIVE_NUMBER", "check_expressions"]

_SEED_LIMIT = 2**63
#: A negative decimal number, with or without a fraction and an exponent ("-5", "-0.5", "-.5", "-5e2", "-5.E-3"):
#: an argument argparse must read as a value, never as an option.
NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")


def allow_negative_numbers(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """Make ``parser`` read every :data:`NEGATIVE_NUMBER` as a value (argparse's own pattern has no exponent).

    argparse treats an argument that starts with "-" as an option unless it matches the parser's
    ``_negative_number_matcher`` (and no option looks like a negative number); none of this toolkit's does.
    """
    parser._negative_number_matcher = NEGATIVE_NUMBER
    return parser


def finite_float(text: str) -> float:
    """argparse type: a finite real number, 0 or of a magnitude in [MIN_MAGNITUDE, MAX_MAGNITUDE]."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r} is invalid: must be a finite number")
    if value != 0.0 and not MIN_MAGNITUDE <= abs(value) <= MAX_MAGNITUDE:
        raise argparse.ArgumentTypeError(f"{text!r} is invalid: must be 0 or of a magnitude in "
                                         f"[{MIN_MAGNITUDE:g}, {MAX_MAGNITUDE:g}]")
    return value


def positive_float(text: str) -> float:
    """argparse type: a number in [MIN_MAGNITUDE, MAX_MAGNITUDE]."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not MIN_MAGNITUDE <= value <= MAX_MAGNITUDE:
        raise argparse.ArgumentTypeError(f"{text!r} is invalid: must be a finite number > 0 in "
                                         f"[{MIN_MAGNITUDE:g}, {MAX_MAGNITUDE:g}]")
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


def count(maximum: int):
    """argparse type factory: an integer in [1, maximum] (a size whose cost is known to grow past use)."""
    def parse(text: str) -> int:
        value = positive_int(text)
        if value > maximum:
            raise argparse.ArgumentTypeError(f"{text!r} is invalid: must be an integer in [1, {maximum}]")
        return value
    parse.__name__ = f"count({maximum})"
    return parse


def seed(text: str) -> int:
    """argparse type: a random seed, an integer in [0, 2**63)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if not 0 <= value < _SEED_LIMIT:
        raise argparse.ArgumentTypeError(f"{text!r} is invalid: must be an integer in [0, 2**63)")
    return value


def add_json_flag(parser: argparse.ArgumentParser) -> None:
    """Add the ``--json`` flag every subcommand shares."""
    parser.add_argument("--json", action="store_true", help="print one strict JSON object on stdout")


def inertia_range(text: str):
    """argparse type: ``A:B`` with 0 < A <= B, as an :class:`~hinfdesign.robust.inertia_range.InertiaRange`."""
    from hinfdesign.robust.inertia_range import InertiaRange

    try:
        low, high = (float(part) for part in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is invalid: must be 'A:B' with 0 < A <= B") from None
    if not (MIN_MAGNITUDE <= low <= high <= MAX_MAGNITUDE):
        raise argparse.ArgumentTypeError(f"{text!r} is invalid: must be 'A:B' with {MIN_MAGNITUDE:g} <= A <= B <= "
                                         f"{MAX_MAGNITUDE:g}")
    try:
        return InertiaRange.from_text(text)
    except InvalidArgumentError:
        raise argparse.ArgumentTypeError(f"{text!r} is invalid: must be 'A:B' with 0 < A <= B") from None


@contextlib.contextmanager
def flags(typed: dict | None = None, **names: str):
    """Re-raise an :class:`InvalidArgumentError` about library argument ``name`` as one about its flag.

    ``with flags(gamma="--angle", weight="--blend"): ...`` at the call site where the
    command passes the flag's value to the library. ``typed`` maps a library argument to the
    text the user typed for it (an expression the library saw parsed): the message then quotes
    that text, with what the library found in it ("it has poles at s = 1 rad/s").
    """
    try:
        yield
    except InvalidArgumentError as exc:
        flag = names.get(getattr(exc, "name", ""))
        if flag is None or type(exc) is not InvalidArgumentError:
            raise
        text = (typed or {}).get(exc.name)
        if text is not None and _plain(exc.value) != text:
            raise InvalidArgumentError(flag, text, f"{exc.allowed} (it has {_plain(exc.value)})") from None
        raise InvalidArgumentError(flag, _plain(exc.value), exc.allowed) from None


def _plain(value):
    """A 0-d or one-element array as its number, so a message shows ``5.0``, not ``array(5.)``."""
    if getattr(value, "size", None) == 1 and hasattr(value, "reshape"):  # a numpy array, without importing numpy
        return value.reshape(()).item()
    return value


def same_file(first, second) -> bool:
    """Whether two paths name one file: equal once symbolic links are resolved, or the same device and inode."""
    try:
        if Path(first).resolve() == Path(second).resolve():
            return True
        return os.path.exists(first) and os.path.exists(second) and os.path.samefile(first, second)
    except (OSError, ValueError, RuntimeError):  # ValueError: a NUL byte; RuntimeError: a symlink loop
        return False


def _within(path, folder) -> bool:
    try:
        inner, outer = Path(path).resolve(), Path(folder).resolve()
    except (OSError, ValueError, RuntimeError):
        return False
    return inner == outer or outer in inner.parents or same_file(path, folder)


def refuse_overwriting_inputs(flag: str, path, inputs: dict | None, *, writes=None) -> None:
    """Raise when the output ``path`` would overwrite one of ``inputs`` (input flag -> path or None).

    ``path`` is a file, or with ``writes`` (the names the command writes in it) a
    folder: then an input refused is the folder itself or anything at or under
    one of those names.
    """
    for input_flag, input_path in (inputs or {}).items():
        if input_path is None:
            continue
        if writes is None:
            clash = same_file(path, input_path)
        else:
            clash = _within(path, input_path) or any(_within(input_path, Path(path) / name) for name in writes)
        if clash:
            raise InvalidArgumentError(flag, str(path), f"an output that does not overwrite the input {input_flag} "
                                                        f"{str(input_path)!r}")


def output_directory(flag: str, path, *, inputs: dict | None = None, writes=()) -> Path:
    """Create the output directory ``path`` (and its parents) now and check that files can be written in it.

    ``inputs`` (flag -> path) are refused when they are the folder or one of the
    ``writes`` (names of the files and subfolders the command writes there).
    """
    out = checked_path(path, name=flag)
    try:
        refuse_overwriting_inputs(flag, path, inputs, writes=tuple(writes))
        if out.exists() and not out.is_dir():
            raise InvalidArgumentError(flag, str(path), "a directory (a file of that name exists)")
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=out):
            pass
    except OSError as exc:
        raise InvalidArgumentError(flag, str(path), f"a directory that can be created and written "
                                                    f"({getattr(exc, 'strerror', None) or exc})") from None
    return out


def output_file(flag: str, path, *, inputs: dict | None = None, create_parents: bool = False) -> Path | None:
    """Check that the file ``path`` can be written (its folder exists and is writable, it is not an input).

    Parameters
    ----------
    flag : str
        The flag that gave the path, for the message.
    path : str, os.PathLike or None
        The file; None (the flag not given) is nothing to check.
    inputs : dict of str to path, optional
        The command's input files by flag: the output must be none of them.
    create_parents : bool, optional
        The writer creates missing folders (``synth --save``): then the nearest existing folder above the file
        must be writable instead of its own.
    """
    if path is None:
        return None
    out = checked_path(path, name=flag)
    try:
        if out.is_dir():
            raise InvalidArgumentError(flag, str(path), "a file name (a directory of that name exists)")
        refuse_overwriting_inputs(flag, path, inputs)
        folder = _nearest_existing(out.parent) if create_parents else out.parent
        if not folder.is_dir():
            raise InvalidArgumentError(flag, str(path), f"a file in a directory ({folder} is not one)" if
                                       create_parents else "a file in an existing directory")
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        raise InvalidArgumentError(flag, str(path), f"a file in a writable directory "
                                                    f"({getattr(exc, 'strerror', None) or exc})") from None
    return out


def _nearest_existing(folder: Path) -> Path:
    """``folder`` or its nearest ancestor that exists (as a file or a directory)."""
    folder = Path(os.path.abspath(folder))
    while not folder.exists() and folder.parent != folder:
        folder = folder.parent
    return folder


def check_expressions(**expressions) -> None:
    """Parse each given expression in s (flag -> text or None) before the numerical stack loads.

    A malformed plant, weight or controller is refused at once (one line naming the flag); only numpy is
    imported, not python-control or cvxpy.
    """
    from hinfdesign.synthesis.tf_expression import parse_rational

    for flag, text in expressions.items():
        if text is not None:
            parse_rational(text, name=flag)
