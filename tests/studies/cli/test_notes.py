"""Notes on stderr: one line per kind of note with its count; --verbose prints every one."""

import json
import warnings

import pytest

from studies.cli import main as cli
from studies.cli.commands import analyze
from studies.cli.text import note_kind

# Fourteen notes of one kind (a synthesis residualising modes of each candidate) and one of another.
RESIDUALISED = [f"candidate 'explicit-{i}' of order {10 + i}: {i % 3 + 1} mode(s) beyond 1e+06 omega0 residualised"
                for i in range(14)]
OTHER = "H-infinity norm estimates disagree: Hamiltonian 1.5, grid 1.49"


@pytest.fixture
def noisy_command(monkeypatch):
    def handler(args):
        for message in (*RESIDUALISED, OTHER):
            warnings.warn(message, RuntimeWarning)
        return {"answer": 42}

    monkeypatch.setattr(analyze, "run", handler)


def test_notes_of_one_kind_are_one_line_with_their_count(noisy_command, capsys):
    assert cli.main(["analyze", "--controller", "1", "--json"]) == 0
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert lines == [f"jointdesign: note: {RESIDUALISED[0]} (14 notes of this kind; --verbose shows all)",
                     f"jointdesign: note: {OTHER}"]
    assert json.loads(captured.out)["notes"] == [*RESIDUALISED, OTHER]  # the JSON keeps every note


def test_verbose_prints_every_note(noisy_command, capsys):
    assert cli.main(["analyze", "--controller", "1", "--json", "--verbose"]) == 0
    lines = capsys.readouterr().err.strip().splitlines()
    assert lines == [f"jointdesign: note: {n}" for n in (*RESIDUALISED, OTHER)]


@pytest.mark.parametrize("first, second, same", [
    ("mode(s) beyond 1e+06 omega0 residualised", "mode(s) beyond 3.5e-2 omega0 residualised", True),
    ("candidate 'a b' failed", 'candidate "c" failed', True),
    ("candidate 'a' failed", "candidate 'a' succeeded", False),
])
def test_a_kind_is_the_text_without_its_numbers_and_quoted_names(first, second, same):
    assert (note_kind(first) == note_kind(second)) is same
