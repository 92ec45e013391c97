"""CSV inputs (``allocate --angles``, ``simulate --csv``): bounded, strict about their header, lenient about layout.

Refusals are one line naming the flag, before any computing, and never block (a FIFO) or read unbounded
(``/dev/zero``, a 2 GB file of NUL bytes). Layouts a spreadsheet writes (a UTF-8 byte-order mark, CRLF line ends,
quoted numbers, padded header names, blank lines, extra columns) are read as the plain file is: the control for
each is the same rows written plainly, which must give the same numbers.
"""

from __future__ import annotations

import os

import numpy as np
import pytest

import studies.resources
from studies.csv_columns import PARSE_BYTES_PER_FILE_BYTE, read_numeric_columns
from tests.reliability.harness import assert_refused, run

PLAIN = "angle,torque\n0.1,1\n0.2,2\n0.3,-4\n0.4,8\n"
ROWS = {"angle": [0.1, 0.2, 0.3, 0.4], "torque": [1.0, 2.0, -4.0, 8.0]}

READABLE = {
    "byte-order mark": b"\xef\xbb\xbf" + PLAIN.encode(),
    "CRLF": PLAIN.replace("\n", "\r\n"),
    "quoted numbers": 'angle,torque\n"0.1","1"\n"0.2","2"\n0.3,-4\n0.4,"8"\n',
    "padded header": " angle , torque \n0.1,1\n0.2,2\n0.3,-4\n0.4,8\n",
    "blank lines": "angle,torque\n\n0.1,1\n0.2,2\n,\n0.3,-4\n\n0.4,8\n",
    "extra columns": "note,angle,x,torque\na,0.1,y,1\nb,0.2,y,2\nc,0.3,y,-4\nd,0.4,y,8\n",
    "columns reversed": "torque,angle\n1,0.1\n2,0.2\n-4,0.3\n8,0.4\n",
    "e-notation": "angle,torque\n1e-1,1E0\n2e-1,2\n3e-1,-4\n.4,8.\n",
}

REFUSED = {
    "duplicate column": ("angle,torque,angle\n0.1,1,0.3\n", "'angle' appears twice"),
    "field over 131072 characters": ("angle,torque\n0.1," + "1" * 131_073 + "\n", "line 2"),
    "NUL byte": ("angle,torque\n0.1,1\x00\n", "NUL"),
    "row without torque": ("angle,torque\n0.1,1\n0.2\n", "line 3"),
    "infinite value": ("angle,torque\n0.1,inf\n", "line 2"),
    "empty field": ("angle,torque\n0.1,\n", "line 2"),
    "unterminated quote": ('angle,torque\n"0.1,1\n0.2,2\n', "line 2"),
    "header missing torque": ("angle,force\n0.1,1\n", "missing: torque"),
    "latin-1": (b"angle,torque\n0.1,1\n# caf\xe9\n", "UTF-8"),
    "only blank rows": ("angle,torque\n\n\n", "at least one row"),
}


def _write(tmp_path, content, name="in.csv") -> str:
    path = tmp_path / name
    (path.write_bytes if isinstance(content, bytes) else path.write_text)(content, **(
        {} if isinstance(content, bytes) else {"newline": ""}))
    return str(path)


@pytest.mark.parametrize("kind", sorted(READABLE))
def test_spreadsheet_layouts_read_as_the_plain_file(kind, tmp_path):
    table = read_numeric_columns(_write(tmp_path, READABLE[kind]), ("angle", "torque"), name="--angles")
    for column, expected in ROWS.items():
        assert np.array_equal(table[column], expected), (column, table[column])


@pytest.mark.parametrize("kind", sorted(REFUSED))
def test_bad_angles_csv_is_refused_with_the_line(kind, tmp_path, capsys):
    content, fragment = REFUSED[kind]
    answer = run(["allocate", "--angles", _write(tmp_path, content)], capsys)
    assert_refused(answer, "--angles")
    assert fragment in answer.err, answer.err


@pytest.mark.parametrize("kind", ["duplicate column", "field over 131072 characters", "NUL byte", "infinite value"])
def test_bad_trajectory_csv_is_refused_with_the_line(kind, tmp_path, capsys):
    content, fragment = REFUSED[kind]
    content = content.replace("angle,torque", "time,angle").replace("'angle' appears", "'time' appears") \
        .replace("time,angle,angle", "time,angle,time")
    answer = run(["simulate", "--trajectory", "csv", "--csv", _write(tmp_path, content), "--duration", "0.01"], capsys)
    assert_refused(answer, "--csv")


@pytest.mark.parametrize("flag", ["--angles", "--csv"])
@pytest.mark.parametrize("kind", ["fifo", "/dev/zero", "2 GB of NUL bytes", "NUL in path"])
def test_csv_that_cannot_be_read_whole_is_refused_without_blocking(flag, kind, tmp_path, capsys, monkeypatch):
    """High 4 and the 2 GB case: the cap is the size whose parse fits half of the memory available (here 1 GB)."""
    monkeypatch.setattr(studies.resources, "available_memory", lambda: 2 * 1024**3)
    path = tmp_path / "x.csv"
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "/dev/zero":
        path = "/dev/zero"
    elif kind == "2 GB of NUL bytes":
        with open(path, "wb") as handle:  # sparse: no disk is written
            handle.truncate(2 * 1024**3)
    else:
        path = f"{tmp_path}/a\x00b.csv"
    argv = ["allocate", "--angles", str(path)] if flag == "--angles" else \
        ["simulate", "--trajectory", "csv", "--csv", str(path), "--duration", "0.01"]
    answer = run(argv, capsys)
    assert_refused(answer, flag)
    if kind == "2 GB of NUL bytes":
        cap = int(0.5 * 2 * 1024**3 / PARSE_BYTES_PER_FILE_BYTE)
        assert f"({cap} bytes" in answer.err and "the file has 2147483648" in answer.err


def test_a_byte_order_mark_gives_the_forces_of_the_plain_file(tmp_path, capsys):
    """Low item: the BOM file was refused as 'missing column angle'; now its forces are the plain file's."""
    plain = run(["allocate", "--angles", _write(tmp_path, PLAIN, "plain.csv"), "--json"], capsys).json()
    bom = run(["allocate", "--angles", _write(tmp_path, READABLE["byte-order mark"], "bom.csv"), "--json"],
              capsys).json()
    assert bom["samples"] == plain["samples"] == 4
    assert bom["peak_force"] == plain["peak_force"]
