"""``studies.files``: every user-given file is a regular file, checked first, read up to a stated cap.

Each case is refused without blocking or reading past the cap: a FIFO (an ``open`` that would wait for a
writer forever), ``/dev/zero`` (a read that never ends), a directory, a file one byte over the cap, a NUL
byte in the path or in the text.
"""

from __future__ import annotations

import os

import pytest

from hinfdesign.errors import InvalidArgumentError
from studies.files import checked_path, format_bytes, read_bounded_bytes, read_bounded_text


def _refused(path, *, cap=1024, name="--thing", match=None):
    with pytest.raises(InvalidArgumentError) as info:
        read_bounded_text(path, cap_bytes=cap, what="a test file", name=name)
    assert info.value.name == name
    if match:
        assert match in str(info.value), str(info.value)
    return str(info.value)


def test_fifo_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    _refused(fifo, match="FIFO")


def test_dev_zero_is_refused_as_a_device():
    _refused("/dev/zero", match="character device")


def test_directory_is_refused(tmp_path):
    _refused(tmp_path, match="directory")


def test_missing_file_is_refused_with_the_reason(tmp_path):
    _refused(tmp_path / "absent", match="No such file")


def test_file_over_the_cap_is_refused_naming_the_cap(tmp_path):
    path = tmp_path / "big"
    path.write_bytes(b"x" * 1025)
    _refused(path, cap=1024, match="at most 1 KiB (1024 bytes; the file has 1025)")
    # exactly at the cap is accepted
    path.write_bytes(b"x" * 1024)
    assert read_bounded_text(path, cap_bytes=1024, what="a test file") == "x" * 1024


def test_nul_byte_in_the_text_is_refused_with_its_offset(tmp_path):
    path = tmp_path / "nul"
    path.write_bytes(b"ab\x00cd")
    _refused(path, match="at byte 2")


def test_invalid_utf8_is_refused(tmp_path):
    path = tmp_path / "latin"
    path.write_bytes(b"caf\xe9")
    _refused(path, match="invalid byte at 3")


def test_utf8_byte_order_mark_is_dropped(tmp_path):
    path = tmp_path / "bom"
    path.write_bytes(b"\xef\xbb\xbfangle\n")
    assert read_bounded_text(path, cap_bytes=100, what="a test file") == "angle\n"


def test_bytes_are_read_whole(tmp_path):
    path = tmp_path / "data"
    payload = bytes(range(256)) * 5000  # 1.28 MB: more than one read chunk
    path.write_bytes(payload)
    assert read_bounded_bytes(path, cap_bytes=len(payload), what="a test file") == payload


@pytest.mark.parametrize("value, fragment", [("a\x00b", "NUL"), ("", "non-empty"), (None, "file path"),
                                             (b"x.json", "file path"), (3, "file path")])
def test_malformed_paths_are_refused(value, fragment):
    with pytest.raises(InvalidArgumentError, match=fragment):
        checked_path(value, name="--out")


@pytest.mark.parametrize("n, text", [(17, "17 B"), (4 * 1024**2, "4 MiB"), (1536, "1.5 KiB"), (2 * 1024**3, "2 GiB")])
def test_format_bytes(n, text):
    assert format_bytes(n) == text
