"""Rewrite the golden CLI outputs: ``python -m tests.golden.regenerate [NAME ...]``."""

import contextlib
import io
import pathlib
import sys

from studies.cli.main import main
from tests.golden.cases import CASES

HERE = pathlib.Path(__file__).parent


def run_case(name: str) -> tuple[int, str]:
    """Exit status and stdout of the case's command with ``--json``."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        status = main([*CASES[name].split(), "--json"])
    return status, out.getvalue()


if __name__ == "__main__":
    for name in sys.argv[1:] or sorted(CASES):
        status, text = run_case(name)
        if status != 0:
            sys.exit(f"{name}: exit status {status}")
        (HERE / f"{name}.json").write_text(text)
        print(f"wrote {name}.json")
