"""Text output and help of every command: aligned, short lines, no Python repr; the formatting helpers by hand."""

import argparse
import re

import pytest

from studies.cli import text
from studies.cli.main import build_parser, main
from tests.golden.cases import CASES

# Marks of a Python repr or of a dumped series in text output.
REPR = re.compile(r"\{'|\[\{|\bNone\b|array\(|np\.float|\[\[|<[a-z_.]+ object")


def _text(capsys, argv):
    status = main(argv)
    out = capsys.readouterr().out
    assert status == 0
    return out


# One case per text form; these two repeat the text of robust_youla and synth_youla at a few seconds each.
TEXT_CASES = sorted(set(CASES) - {"robust_structured", "synth_riccati"})


@pytest.mark.parametrize("name", TEXT_CASES)
def test_every_golden_case_prints_readable_text(capsys, name):
    out = _text(capsys, CASES[name].split())
    lines = out.splitlines()
    assert lines and max(len(line) for line in lines) <= text.MAX_WIDTH
    assert not REPR.search(out), REPR.search(out)


def test_design_prints_the_triple_pole_and_infinite_margin(capsys):
    """Eq. 22's loop has chi = (s + omega_a)^3 (Sec. 4): -15 (x3); no upper gain limit: inf."""
    out = _text(capsys, ["design"])
    assert "-15 (x3)" in out and "inf dB up" in out


def test_trajectory_allocation_without_out_says_where_the_forces_go(tmp_path, capsys):
    src = tmp_path / "traj.csv"
    src.write_text("angle,torque\n0.1,10\n0.2,20\n")
    out = _text(capsys, ["allocate", "--angles", str(src)])
    assert "--out FILE.csv" in out and "None" not in out


def test_paper_summary_counts_the_claims():
    payload = {"claims": [{"id": "a", "holds": True, "verdict": "holds", "reason": "x"},
                          {"id": "b", "holds": False, "verdict": "does not hold", "reason": "y"},
                          {"id": "c", "holds": None, "verdict": "not evaluated", "reason": "no servo PID"}],
               "seconds": 1.0, "report_html": "r/report.html", "report_md": "r/report.md",
               "results_json": "r/results.json"}
    from studies.cli.commands.study import text as study_text
    out = study_text(payload, None)
    assert out.splitlines()[0].startswith("1 of 3 claims hold (1 do not, 1 not evaluated)")


@pytest.mark.parametrize("values, expected", [
    ([-15.00006 + 1e-4j, -15.00006 - 1e-4j, -15.0001], "-15 (x3)"),  # a triple pole spread by round-off
    ([-1.2 + 3.4j, -1.2 - 3.4j], "-1.2 +- 3.4j"),
    ([{"re": -2.0, "im": 0.0}, {"re": -0.5, "im": 0.0}], "-0.5, -2"),
])
def test_poles_are_grouped(values, expected):
    assert text.poles(values) == expected


def test_numbers_and_transfer_functions():
    assert text.number(float("inf")) == "inf" and text.number("-inf") == "-inf" and text.number(None) == "-"
    assert text.number(3.3e-15) == "3.3e-15" and text.number(0.0133333333) == "0.01333"
    assert text.transfer_function([10.65, 53.25], [0.0222222, 1.0]) == "(10.65 s + 53.25) / (0.02222 s + 1)"
    assert text.transfer_function([1.0], [1.0, 2.0, 0.0]) == "1 / (s^2 + 2 s)"
    assert text.value(list(range(100))) == "100 values in [0, 99]"


def _subparsers(parser):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield name, sub
                yield from _subparsers(sub)


def test_every_command_has_a_description_examples_and_helped_options():
    parser = build_parser()
    assert "issue" not in parser.format_help()
    for name, sub in _subparsers(parser):
        assert sub.description, name
        if name != "bench":
            assert "examples:" in (sub.epilog or ""), name
        for action in sub._actions:
            if action.option_strings:
                assert action.help, f"{name} {action.option_strings}"


def test_run_and_paper_write_to_different_folders():
    parser = build_parser()
    assert parser.parse_args(["paper"]).out != parser.parse_args(["run", "x.toml"]).out


def test_help_and_version_load_no_numerical_library():
    """--help and --version must answer at once: building the parser imports no numpy, scipy, control, cvxpy."""
    import subprocess
    import sys
    code = ("import sys; from studies.cli.main import build_parser; build_parser().format_help(); "
            "print(sorted(m for m in ('numpy', 'scipy', 'control', 'cvxpy', 'matplotlib') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
