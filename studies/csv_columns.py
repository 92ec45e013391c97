"""Numeric columns of a user-given CSV file, read within the memory a run may use.

The file is read by :func:`studies.files.read_bounded_text` (a regular UTF-8
text file without NUL bytes, a leading byte-order mark dropped) up to the size
whose parse fits the memory budget of :mod:`studies.resources`: parsing holds
the file's bytes, its text, the csv module's copy of it and 8 bytes per value
kept, at most :data:`PARSE_BYTES_PER_FILE_BYTE` bytes per byte of file for the
densest file of one-character numbers. The header must name each wanted column
once (names are stripped); every other row must give a finite number in each.
Fields longer than the csv module's limit (131,072 characters) are refused
with their line, as is every malformed row.
"""

from __future__ import annotations

import array
import csv
import io
import math

import numpy as np

from hinfdesign.errors import InvalidArgumentError

from studies.files import checked_path, read_bounded_text

__all__ = ["PARSE_BYTES_PER_FILE_BYTE", "csv_cap_bytes", "read_numeric_columns"]

#: Bytes held while parsing per byte of CSV: 1 (the bytes read) + 1 (the text) + 4 (the csv reader's buffer, which
#: may hold 4 bytes per character) + 8 for each value kept, of which a dense file of one-digit numbers ("1,2\n") has
#: one per 2 bytes: 1 + 1 + 4 + 4 = 10, doubled for the interpreter's transient copies.
PARSE_BYTES_PER_FILE_BYTE = 20


def csv_cap_bytes() -> int:
    """The largest CSV whose parse fits the memory budget a run may use (:mod:`studies.resources`)."""
    from studies.resources import MEMORY_FRACTION, available_memory

    return int(MEMORY_FRACTION * available_memory() / PARSE_BYTES_PER_FILE_BYTE)


def read_numeric_columns(path: object, columns: tuple[str, ...], *, name: str) -> dict[str, np.ndarray]:
    """The ``columns`` of the CSV file ``path`` as float arrays (module docstring).

    Parameters
    ----------
    path : str or os.PathLike
    columns : tuple of str
        The header names wanted; other columns are ignored.
    name : str
        The argument or flag that gave the path, named in every refusal.

    Returns
    -------
    dict of str to ndarray
        One 1-D array per column, of the same length (at least 1).

    Raises
    ------
    InvalidArgumentError
        When the file cannot be read within its cap (:func:`studies.files.read_bounded_text`), or its header,
        a row or a value is not as above; the message gives the line.
    """
    path = checked_path(path, name=name)
    text = read_bounded_text(path, cap_bytes=csv_cap_bytes(), what="a CSV file", name=name,
                             cap_note=f", what half the available memory parses at {PARSE_BYTES_PER_FILE_BYTE} "
                                      f"bytes per byte")
    value = str(path)
    reader = csv.reader(io.StringIO(text, newline=""))
    try:
        header = [h.strip() for h in next(reader, [])]
        wanted = _column_indices(header, columns, name=name, value=value)
        values = {c: array.array("d") for c in columns}
        end = reader.line_num
        for row in reader:
            start, end = end + 1, reader.line_num  # a quoted field may span lines: name the row's first
            if not row or all(not field.strip() for field in row):
                continue
            for column, index in wanted.items():
                values[column].append(_number(row, index, column, line=start, name=name, value=value))
    except csv.Error as exc:
        raise InvalidArgumentError(name, value, f"a CSV file (line {reader.line_num}: {exc})") from None
    if not len(values[columns[0]]):
        raise InvalidArgumentError(name, value, f"a CSV file with at least one row of {', '.join(columns)}")
    return {c: np.frombuffer(v, dtype=float).copy() for c, v in values.items()}


def _column_indices(header: list[str], columns: tuple[str, ...], *, name: str, value: str) -> dict[str, int]:
    seen: dict[str, int] = {}
    for index, column in enumerate(header):
        if column in seen and column in columns:
            raise InvalidArgumentError(name, value, f"a CSV header naming each column once (column {column!r} "
                                                    f"appears twice)")
        seen.setdefault(column, index)
    missing = [c for c in columns if c not in seen]
    if missing:
        raise InvalidArgumentError(name, value, f"a CSV header with columns {', '.join(map(repr, columns))} "
                                                f"(missing: {', '.join(missing)})")
    return {c: seen[c] for c in columns}


def _number(row: list[str], index: int, column: str, *, line: int, name: str, value: str) -> float:
    if index >= len(row):
        raise InvalidArgumentError(name, value, f"a CSV file whose rows give every column (line {line} has no "
                                                f"{column!r})")
    field = row[index]
    try:
        number = float(field)
    except ValueError:
        number = math.nan
    if not math.isfinite(number):
        shown = field if len(field) <= 20 else field[:17] + "..."
        raise InvalidArgumentError(name, value, f"a CSV file of finite numbers (line {line}, column {column!r}: "
                                                f"{shown!r})")
    return number
