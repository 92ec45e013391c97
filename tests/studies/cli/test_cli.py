"""The command line as a whole: every subcommand registers, usage errors are one line with exit 2."""

import importlib
import inspect

import pytest

from studies.cli.commands.bench import BENCHMARKS
from studies.cli.main import COMMANDS, build_parser, main


def test_every_command_registers_a_subcommand():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    assert len(sub.choices) >= len(COMMANDS)
    for command in COMMANDS:
        assert callable(command.register)


@pytest.mark.parametrize("target", sorted(BENCHMARKS))
def test_every_benchmark_takes_its_declared_options_by_keyword(target):
    module_name, add_arguments, _ = BENCHMARKS[target]
    run = importlib.import_module(module_name).run
    import argparse
    probe = argparse.ArgumentParser(add_help=False)
    add_arguments(probe)
    options = {a.dest for a in probe._actions}
    parameters = inspect.signature(run).parameters
    assert options == set(parameters)
    assert all(p.kind is p.KEYWORD_ONLY for p in parameters.values())


def test_no_command_prints_help_and_exits_2(capsys):
    assert main([]) == 2
    assert "COMMAND" in capsys.readouterr().err


def test_unknown_command_is_one_line(capsys):
    assert main(["frobnicate"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "frobnicate" in err


def test_help_exits_0(capsys):
    assert main(["--help"]) == 0
    assert "design" in capsys.readouterr().out
