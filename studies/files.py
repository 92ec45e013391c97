"""Bounded reads of user-given files: a regular file, checked before it is opened, read up to a stated size.

A path the user hands over may name a FIFO (an ``open`` that never returns), a
device such as ``/dev/zero`` (a read that never ends), a directory, or a file
far larger than the data it is meant to hold. Every read of such a file goes
through :func:`read_bounded_text` (or :func:`read_bounded_bytes`): the path is
checked (a string or path without NUL bytes), ``stat`` must show a regular
file no larger than the cap, the file is opened without blocking
(``O_NONBLOCK``, so a FIFO swapped in after the check still cannot block) and
checked again on the open descriptor, and at most ``cap_bytes + 1`` bytes are
read, so a file that grows while it is read is refused as well. The cap is
stated in the message.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from hinfdesign.errors import InvalidArgumentError

__all__ = ["SMALL_FILE_MAX_BYTES", "checked_path", "read_bounded_bytes", "read_bounded_text", "format_bytes"]

#: Cap of a design file or a study file: far above any file the toolkit writes (an order-100 controller's
#: design file is about 0.3 MB) and small enough to parse at once.
SMALL_FILE_MAX_BYTES = 4 * 1024**2

#: Bytes read per call, so that memory grows with the file rather than with the cap.
_CHUNK_BYTES = 1024**2

_KINDS = ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


def format_bytes(n: float) -> str:
    """``n`` bytes as a short text in binary units ("4 MiB", "512 KiB", "17 B")."""
    for unit, size in (("GiB", 1024**3), ("MiB", 1024**2), ("KiB", 1024)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{int(n)} B"


def checked_path(path: object, *, name: str) -> Path:
    """``path`` as a :class:`~pathlib.Path`, if it is a non-empty string or path without a NUL byte.

    Parameters
    ----------
    path : str or os.PathLike
    name : str
        The argument or flag that gave it, for the message.

    Raises
    ------
    InvalidArgumentError
        For any other type, an empty path, or a NUL byte (which no file system allows in a name).
    """
    if isinstance(path, bytes) or not isinstance(path, (str, os.PathLike)):
        raise InvalidArgumentError(name, path, "a file path (str or os.PathLike)")
    text = os.fspath(path)
    if not isinstance(text, str):
        raise InvalidArgumentError(name, path, "a file path (str or os.PathLike)")
    if text == "":
        raise InvalidArgumentError(name, path, "a non-empty file path")
    if "\x00" in text:
        raise InvalidArgumentError(name, path, "a file path without a NUL byte")
    return Path(text)


def _refuse_kind(mode: int, size: int, *, name: str, path: Path, cap_bytes: int, what: str, cap_note: str) -> None:
    for test, kind in _KINDS:
        if test(mode):
            raise InvalidArgumentError(name, str(path), f"a regular file ({what}), not {kind}")
    if not stat.S_ISREG(mode):
        raise InvalidArgumentError(name, str(path), f"a regular file ({what})")
    if size > cap_bytes:
        raise InvalidArgumentError(name, str(path), f"{what} of at most {format_bytes(cap_bytes)} "
                                                    f"({cap_bytes} bytes{cap_note}; the file has {size})")


def read_bounded_bytes(path: object, *, cap_bytes: int, what: str, name: str = "path", cap_note: str = "") -> bytes:
    """The bytes of the regular file ``path``, refused beyond ``cap_bytes`` (module docstring).

    Parameters
    ----------
    path : str or os.PathLike
    cap_bytes : int
        Largest size accepted, stated in the message of a refusal.
    what : str
        What the file holds ("a design file"), for the message.
    name : str, optional
        The argument or flag that gave the path, for the message.
    cap_note : str, optional
        Why the cap is what it is (", half the available memory"), after the cap in the message.

    Raises
    ------
    InvalidArgumentError
        When the path is malformed, missing or unreadable, not a regular file, or larger than the cap.
    """
    path = checked_path(path, name=name)
    cap_bytes = int(cap_bytes)
    try:
        info = os.stat(path)
    except OSError as exc:
        raise InvalidArgumentError(name, str(path), f"a readable file ({what}: {exc.strerror})") from None
    _refuse_kind(info.st_mode, info.st_size, name=name, path=path, cap_bytes=cap_bytes, what=what,
                     cap_note=cap_note)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0))
    except OSError as exc:
        raise InvalidArgumentError(name, str(path), f"a readable file ({what}: {exc.strerror})") from None
    try:
        info = os.fstat(fd)
        _refuse_kind(info.st_mode, info.st_size, name=name, path=path, cap_bytes=cap_bytes, what=what,
                     cap_note=cap_note)
        chunks, total = [], 0
        while total <= cap_bytes:
            chunk = os.read(fd, min(_CHUNK_BYTES, cap_bytes + 1 - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
    except OSError as exc:
        raise InvalidArgumentError(name, str(path), f"a readable file ({what}: {exc.strerror})") from None
    finally:
        os.close(fd)
    if total > cap_bytes:
        raise InvalidArgumentError(name, str(path), f"{what} of at most {format_bytes(cap_bytes)} "
                                                    f"(the file grew past it while read)")
    return b"".join(chunks)


def read_bounded_text(path: object, *, cap_bytes: int, what: str, name: str = "path", cap_note: str = "") -> str:
    """The UTF-8 text of the regular file ``path``, refused beyond ``cap_bytes`` (module docstring).

    A leading UTF-8 byte-order mark is dropped; a NUL byte or bytes that are not
    UTF-8 are refused with their offset, since no text format the toolkit reads
    holds them.

    Parameters
    ----------
    path, cap_bytes, what, name, cap_note
        As :func:`read_bounded_bytes`.

    Returns
    -------
    str

    Raises
    ------
    InvalidArgumentError
        As :func:`read_bounded_bytes`, and for a NUL byte or invalid UTF-8.
    """
    data = read_bounded_bytes(path, cap_bytes=cap_bytes, what=what, name=name, cap_note=cap_note)
    nul = data.find(b"\x00")
    if nul >= 0:
        raise InvalidArgumentError(name, str(path), f"a text file ({what}), without NUL bytes "
                                                    f"(the first is at byte {nul})")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InvalidArgumentError(name, str(path), f"UTF-8 text ({what}; invalid byte at {exc.start})") from None
