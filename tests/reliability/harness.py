"""Running the command line in-process and judging its answer to bad input.

The contract (``studies.cli.main``): bad input exits 2 with exactly one line on
stderr, ``jointdesign: error: ...``, naming the flag (or the file and key) at
fault; never a traceback, never ``internal error``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass

from studies.cli.main import main

#: A path no process can create, even as root (/proc accepts no new entries).
UNWRITABLE = "/proc/jointdesign-reliability/out"


@dataclass(frozen=True)
class Answer:
    status: int
    out: str
    err: str

    @property
    def err_lines(self) -> list[str]:
        return [line for line in self.err.splitlines() if line.strip()]

    def json(self) -> dict:
        return json.loads(self.out)


def run(argv: list[str], capsys) -> Answer:
    """``main(argv)`` with its stdout and stderr."""
    capsys.readouterr()
    status = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return Answer(status, captured.out, captured.err)


def assert_refused(answer: Answer, names: str | tuple[str, ...], *, status: int = 2) -> None:
    """Exit ``status`` (2: bad input), one stderr line, naming one of ``names``, no traceback."""
    names = (names,) if isinstance(names, str) else names
    assert answer.status == status, (answer.status, answer.err)
    assert len(answer.err_lines) == 1, answer.err
    line = answer.err_lines[0]
    assert line.startswith("jointdesign: error: "), line
    assert "internal error" not in line and "Traceback" not in answer.err, line
    assert any(name in line for name in names), (names, line)
