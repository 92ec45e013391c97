"""Every numeric flag of every command at NaN, +-inf, 1e-320 and 1e308 (and 0, negative for sizes).

The flags are read from the parser itself, so a flag added later is covered
without editing this table. Each value is outside what the flag's type
accepts (``studies.cli.arguments``: finite numbers, magnitudes within
[1e-150, 1e150], positive where positive, integers >= 1 for counts and at most
the maximum of a bounded count, seeds in [0, 2**63)), so each must be refused at parse time, naming the flag.
"""

from __future__ import annotations

import pytest

from studies.cli import arguments
from studies.cli.main import build_parser
from tests.reliability.harness import assert_refused, run

_BAD = {
    arguments.finite_float: ("nan", "inf", "-inf", "1e-320", "1e308", "-1e308", "abc"),
    arguments.positive_float: ("nan", "inf", "-inf", "0", "-1", "1e-320", "1e308"),
    arguments.positive_int: ("0", "-1", "1.5", "nan", "1e308"),
    arguments.seed: ("-1", "9223372036854775808", "1.5"),
}


def _bad_values(kind) -> tuple[str, ...]:
    name = getattr(kind, "__name__", "")
    if name.startswith("count("):  # arguments.count(maximum): an integer in [1, maximum]
        return ("0", "-1", "1.5", "nan", str(int(name[6:-1]) + 1))
    return _BAD.get(kind, ())


def _subparsers(parser, prefix=()):
    for action in parser._actions:
        if action.__class__.__name__ == "_SubParsersAction":
            for name, sub in action.choices.items():
                yield prefix + (name,), sub
                yield from _subparsers(sub, prefix + (name,))


def _cases():
    cases = []
    for command, sub in _subparsers(build_parser()):
        for action in sub._actions:
            for value in _bad_values(action.type):
                flag = max(action.option_strings, key=len)
                cases.append(pytest.param(command, flag, value, id=f"{' '.join(command)} {flag}={value}"))
    return cases


CASES = _cases()


def test_the_table_covers_every_command_with_numeric_flags():
    commands = {c.values[0] for c in CASES}
    assert {("design",), ("allocate",), ("simulate",), ("sweep",), ("montecarlo",), ("synth",), ("robust",),
            ("bench", "sim"), ("bench", "allocation"), ("bench", "synth"), ("bench", "robust")} <= commands
    assert len(CASES) >= 100


@pytest.mark.parametrize("command, flag, value", CASES)
def test_numeric_flag_out_of_range_is_refused_by_name(command, flag, value, capsys):
    answer = run([*command, f"{flag}={value}"], capsys)
    assert_refused(answer, flag)
