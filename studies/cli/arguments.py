"""argparse types and flags shared by the subcommands (one line of error each, named by argparse)."""

from __future__ import annotations

import argparse

__all__ = ["finite_float", "positive_float", "positive_int", "add_json_flag", "inertia_range"]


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


def inertia_range(text: str):
    """argparse type: ``A:B`` with 0 < A <= B, as an :class:`~hinfdesign.robust.inertia_range.InertiaRange`."""
    from hinfdesign.errors import InvalidArgumentError
    from hinfdesign.robust.inertia_range import InertiaRange

    try:
        return InertiaRange.from_text(text)
    except InvalidArgumentError:
        raise argparse.ArgumentTypeError(f"{text!r} is invalid: must be 'A:B' with 0 < A <= B") from None
