"""Every CLI JSON output in ``tests/golden`` is reproduced: same keys, same numbers (1e-9 relative).

The files were recorded from the command line (``tests/golden/cases.py`` lists
the commands); this guards the promise that re-organising the code changes no
output. Timings and prose summaries are not compared.
"""

import json
import math
import pathlib

import pytest

from tests.golden.cases import CASES, IGNORED_KEYS
from tests.golden.regenerate import run_case

HERE = pathlib.Path(__file__).parent / "golden"
RTOL = 1e-9


def _differences(expected, actual, path=""):
    if isinstance(expected, dict) and isinstance(actual, dict):
        keys = (set(expected) | set(actual)) - IGNORED_KEYS
        for key in sorted(keys):
            if key not in actual or key not in expected:
                yield f"{path}.{key}: {'missing' if key not in actual else 'unexpected'}"
            else:
                yield from _differences(expected[key], actual[key], f"{path}.{key}")
    elif isinstance(expected, list) and isinstance(actual, list):
        if len(expected) != len(actual):
            yield f"{path}: length {len(expected)} != {len(actual)}"
        else:
            for i, (e, a) in enumerate(zip(expected, actual)):
                yield from _differences(e, a, f"{path}[{i}]")
    elif (isinstance(expected, (int, float)) and isinstance(actual, (int, float))
          and not isinstance(expected, bool) and not isinstance(actual, bool)):
        if not (expected == actual or math.isclose(expected, actual, rel_tol=RTOL, abs_tol=1e-300)):
            yield f"{path}: {expected!r} != {actual!r}"
    elif expected != actual:
        yield f"{path}: {expected!r} != {actual!r}"


@pytest.mark.parametrize("name", sorted(CASES))
def test_cli_json_output_matches_the_golden_file(name):
    status, text = run_case(name)
    assert status == 0
    expected = json.loads((HERE / f"{name}.json").read_text())
    assert list(_differences(expected, json.loads(text)))[:10] == []
