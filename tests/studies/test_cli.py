"""The command line as a whole: every listed subcommand exists, usage errors are one line with exit 2."""

import importlib

import pytest

from studies.bench_command import BENCHMARKS
from studies.cli import COMMAND_MODULES, main


@pytest.mark.parametrize("name", COMMAND_MODULES)
def test_every_command_module_imports_and_registers(name):
    module = importlib.import_module(name)
    assert callable(module.register)


@pytest.mark.parametrize("name", sorted(BENCHMARKS.values()))
def test_every_benchmark_module_imports(name):
    module = importlib.import_module(name)
    assert callable(module.run) and callable(module.add_arguments)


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
