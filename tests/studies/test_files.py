"""Atomic writes (studies.files.atomic_output): a file is replaced whole or not at all."""

import os

import pytest

from hinfdesign.errors import InvalidArgumentError
from studies.files import atomic_output


def test_a_completed_write_replaces_the_file_and_leaves_no_partial(tmp_path):
    target = tmp_path / "design.json"
    target.write_text("old")
    with atomic_output(target, name="--save") as partial:
        assert partial.parent == tmp_path and partial != target
        partial.write_text("new")
        assert target.read_text() == "old"  # the old file stays whole until the rename
    assert target.read_text() == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["design.json"]


def test_an_interrupted_write_keeps_the_old_file_whole(tmp_path):
    target = tmp_path / "controller.h"
    target.write_text("old header")
    with pytest.raises(KeyboardInterrupt):
        with atomic_output(target, name="--out") as partial:
            partial.write_text("half a hea")
            raise KeyboardInterrupt
    assert target.read_text() == "old header"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["controller.h"]


def test_the_written_file_has_the_umask_permissions_of_a_plain_open(tmp_path):
    # mkstemp creates 0600; a design file written by open() gets 0666 & ~umask, and so must this one
    with atomic_output(tmp_path / "a.csv", name="--out") as partial:
        partial.write_text("x")
    with open(tmp_path / "b.csv", "w") as handle:
        handle.write("x")
    assert os.stat(tmp_path / "a.csv").st_mode == os.stat(tmp_path / "b.csv").st_mode


def test_a_folder_that_does_not_exist_is_named_in_the_error(tmp_path):
    with pytest.raises(InvalidArgumentError, match="--out"):
        with atomic_output(tmp_path / "missing" / "x.h", name="--out"):
            pass
