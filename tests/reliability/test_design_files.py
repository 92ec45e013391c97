"""Design files are untrusted: each malformed, inconsistent or lying file is refused on load with the key named.

The base file is the paper's design (Eq. 22, certified gamma 3/omega_a^2 = 0.0133333 at omega_a = 15,
Eq. 21), written by ``save_design``. Each row edits one thing and states the fragment the one error line must
contain: the key at fault, or for a stored gamma that is not the certified one, both numbers.
"""

from __future__ import annotations

import json
import os

import pytest

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.synthesis.problem import paper_problem
from hinfdesign.synthesis.registry import synthesize
from studies.design_file import DESIGN_FILE_MAX_BYTES, load_design, save_design
from tests.reliability.harness import assert_refused, run

GAMMA_STAR = 3 / 15**2  # Eq. 21 at omega_a = 15


@pytest.fixture(scope="module")
def paper_record(tmp_path_factory):
    path = save_design(synthesize(paper_problem(), method="analytic"), tmp_path_factory.mktemp("d") / "paper.json")
    return json.loads(path.read_text())


def _set(key_path: str, value):
    """An edit setting ``key_path`` ("controller.A") to ``value``; ``...`` deletes it."""
    def edit(record):
        *parents, last = key_path.split(".")
        node = record
        for part in parents:
            node = node[part]
        if value is ...:
            del node[last]
        else:
            node[last] = value
        return record
    return edit


def _text(old: str, new: str):
    """An edit of the file's text (for what JSON values cannot express: NaN, a repeated key)."""
    return lambda record: json.dumps(record).replace(old, new, 1)


def _negated_controller(record):
    """u = -C e: the lead's loop with the sign flipped is unstable (gain margin factor 0 on the lower side)."""
    ctrl = record["controller"]
    ctrl["C"] = [[-x for x in row] for row in ctrl["C"]]
    ctrl["D"] = [[-x for x in row] for row in ctrl["D"]]
    return record


def _scaled_controller(record):
    """A gain 1.05 x C: still stabilising, but no longer the optimum, so its certified gamma moves off 3/omega_a^2."""
    ctrl = record["controller"]
    ctrl["C"] = [[1.05 * x for x in row] for row in ctrl["C"]]
    ctrl["D"] = [[1.05 * x for x in row] for row in ctrl["D"]]
    return record


BIG_A = [[0.0] * 3 for _ in range(3)]

EDITS = {
    # a stored gamma that is not the certified one (high 1): both numbers in the line
    "gamma lies low": (_set("gamma", 1e-9), ("1e-09", "0.01333333333")),
    "gamma lies high": (_set("gamma", 0.02), ("0.02", "0.01333333333")),
    "controller changed under its gamma": (_scaled_controller, ("0.01333333333",)),
    "controller destabilises": (_negated_controller, ("unstable",)),
    "lower bound above gamma": (_set("gamma_lower", 1.0), ("gamma_lower",)),
    # gamma of the wrong type
    "gamma true": (_set("gamma", True), ("'gamma'",)),
    "gamma string NaN": (_set("gamma", "NaN"), ("'gamma'",)),
    "gamma string number": (_set("gamma", "0.0133"), ("'gamma'",)),
    "gamma negative": (_set("gamma", -0.0133), ("'gamma'",)),
    "gamma zero": (_set("gamma", 0), ("'gamma'",)),
    "gamma null": (_set("gamma", None), ("'gamma'",)),
    "gamma missing": (_set("gamma", ...), ("'gamma'",)),
    "gamma literal NaN": (_text('"gamma": 0.0133', '"gamma": NaN, "x": 0.0133'), ("NaN", "'gamma'")),
    "gamma literal Infinity": (_text('"gamma": 0.0133', '"gamma": Infinity, "x": 0.0133'), ("Infinity", "'gamma'")),
    # the plant
    "plant improper": (_set("plant.num", [1.0, 0.0, 0.0, 0.0]), ("'plant'", "proper")),
    "plant order 64": (_set("plant.den", [1.0] + [0.0] * 64), ("'plant'", "order at most 20")),
    "plant den leading zero": (_set("plant.den", [0.0, 0.71, 0.0, 0.0]), ("'plant.den'",)),
    "plant den empty": (_set("plant.den", []), ("'plant.den'",)),
    "plant den zero": (_set("plant.den", [0.0]), ("'plant.den'",)),
    "plant num string": (_set("plant.num", ["1"]), ("'plant.num'",)),
    "plant num null entry": (_set("plant.num", [None]), ("'plant.num'",)),
    "plant num bool": (_set("plant.num", [True]), ("'plant.num'",)),
    "plant num zero": (_set("plant.num", [0.0]), ("'plant.num'",)),
    "plant num missing": (_set("plant.num", ...), ("'plant.num'",)),
    "plant not an object": (_set("plant", "1/s^2"), ("'plant'",)),
    "plant missing": (_set("plant", ...), ("'plant'",)),
    "plant NaN coefficient": (_text('"num": [1.0]', '"num": [NaN]'), ("NaN", "'plant.num[0]'")),
    # the weights
    "unknown weight key": (_set("weights.w4", {"num": [1.0], "den": [1.0]}), ("'weights.w4'",)),
    "weights empty": (_set("weights", {}), ("'weights'",)),
    "weights a list": (_set("weights", [1, 2]), ("'weights'",)),
    "weight improper": (_set("weights.w1.num", [1.0, 0.0, 0.0, 0.0, 0.0]), ("'weights.w1'", "proper")),
    "weight den missing": (_set("weights.w1.den", ...), ("'weights.w1.den'",)),
    "weights missing": (_set("weights", ...), ("'weights'",)),
    # the controller: NaN/Infinity, shapes, order (the order-1500 file is in its own test below)
    "controller A NaN": (_text('"A": [[', '"A": [[NaN, '), ("NaN", "'controller.A[0][0]'")),
    "controller D Infinity": (_text('"D": [[', '"D": [[-Infinity, '), ("-Infinity", "'controller.D[0][0]'")),
    "controller A wrong shape": (_set("controller.A", BIG_A), ("'controller.A'",)),
    "controller A ragged": (_set("controller.A", [[1.0, 2.0]]), ("'controller.A'",)),
    "controller B string": (_set("controller.B", "[[1.0]]"), ("'controller.B'",)),
    "controller C strings": (_set("controller.C", [["1.0"]]), ("'controller.C'",)),
    "controller D 2 x 2": (_set("controller.D", [[1.0, 0.0], [0.0, 1.0]]), ("'controller.D'",)),
    "controller order 1500": (_set("controller.order", 1500), ("'controller.order'", "200")),
    "controller order true": (_set("controller.order", True), ("'controller.order'",)),
    "controller order float": (_set("controller.order", 1.0), ("'controller.order'",)),
    "controller order negative": (_set("controller.order", -1), ("'controller.order'",)),
    "controller missing": (_set("controller", ...), ("'controller'",)),
    # the other keys the toolkit reads
    "inertia_est text": (_set("inertia_est", "heavy"), ("'inertia_est'",)),
    "inertia_est negative": (_set("inertia_est", -0.71), ("'inertia_est'",)),
    "inertia_est not the plant's": (_set("inertia_est", 2.0), ("'inertia_est'", "0.71")),
    "inertia_est list": (_set("inertia_est", [0.71]), ("'inertia_est'",)),
    "omega0 zero": (_set("omega0", 0.0), ("'omega0'",)),
    "name a number": (_set("name", 42), ("'name'",)),
    "method a list": (_set("method", ["analytic"]), ("'method'",)),
    "format other": (_set("format", "jointdesign-design/0"), ("'format'",)),
    # the JSON itself
    "top level a list": (lambda record: "[1, 2]", ("design file",)),
    "repeated key": (_text('"gamma":', '"gamma": 1e-9, "gamma":'), ("'gamma' appears twice",)),
    "nested 100k deep": (lambda record: "[" * 100_000 + "]" * 100_000, ("nested",)),
    "nested 40 deep in options": (_set("options", json.loads("[" * 40 + "]" * 40)), ("nested",)),
    "truncated": (lambda record: json.dumps(record)[:-20], ("JSON",)),
    "empty": (lambda record: "", ("JSON",)),
}


def _write(tmp_path, record, edit) -> str:
    path = tmp_path / "design.json"
    edited = edit(json.loads(json.dumps(record)))
    path.write_text(edited if isinstance(edited, str) else json.dumps(edited))
    return str(path)


@pytest.mark.parametrize("kind", sorted(EDITS))
def test_bad_design_file_is_refused_naming_the_key(kind, paper_record, tmp_path, capsys, monkeypatch):
    edit, fragments = EDITS[kind]
    _write(tmp_path, paper_record, edit)
    monkeypatch.chdir(tmp_path)  # a short path, shown whole in the message
    answer = run(["analyze", "--controller-file", "design.json"], capsys)
    assert_refused(answer, "--controller-file")
    for fragment in (*fragments, "'design.json'"):
        assert fragment in answer.err, (fragment, answer.err)


def test_the_unedited_file_loads_with_gamma_star(paper_record, tmp_path):
    """The control for every row above: the same file, unedited, loads and certifies 3/omega_a^2 (Eq. 21)."""
    design = load_design(_write(tmp_path, paper_record, lambda record: record))
    assert design.gamma == pytest.approx(GAMMA_STAR, rel=1e-9)


def test_a_byte_order_mark_is_accepted(paper_record, tmp_path):
    path = tmp_path / "bom.json"
    path.write_bytes(b"\xef\xbb\xbf" + json.dumps(paper_record).encode())
    assert load_design(path).gamma == pytest.approx(GAMMA_STAR, rel=1e-9)


@pytest.mark.parametrize("command", [["analyze"], ["design"], ["simulate", "--duration", "0.01"],
                                     ["sweep", "--points", "2", "--frequencies", "10"]])
def test_every_command_taking_a_design_file_refuses_the_lie(command, paper_record, tmp_path, capsys):
    """High 1: `gamma: 1e-9` is never printed as certified, whichever command reads the file."""
    path = _write(tmp_path, paper_record, _set("gamma", 1e-9))
    answer = run([*command, "--controller-file", path, "--out" if command[0] in ("simulate", "sweep") else "--json",
                  *([str(tmp_path / "out")] if command[0] in ("simulate", "sweep") else [])], capsys)
    assert_refused(answer, "--controller-file")
    assert "1e-09" in answer.err and "0.01333333333" in answer.err


def test_export_refuses_the_lie(paper_record, tmp_path, capsys):
    path = _write(tmp_path, paper_record, _set("gamma", 1e-9))
    answer = run(["export", path, "--rate", "1000"], capsys)
    assert answer.status == 2 and "1e-09" in answer.err and "0.01333333333" in answer.err


def test_an_order_1500_controller_file_is_refused_by_its_size(paper_record, tmp_path, capsys):
    """A real order-1500 realisation (2.25 M entries in A, about 12 MB of JSON) is over the design-file cap."""
    record = json.loads(json.dumps(paper_record))
    n = 1500
    record["controller"].update(order=n, A=[[-1.0 if i == j else 0.0 for j in range(n)] for i in range(n)],
                                B=[[1.0]] * n, C=[[0.0] * n])
    path = tmp_path / "big.json"
    path.write_text(json.dumps(record))
    assert path.stat().st_size > DESIGN_FILE_MAX_BYTES
    answer = run(["analyze", "--controller-file", str(path)], capsys)
    assert_refused(answer, "--controller-file")
    assert "at most 4 MiB" in answer.err


@pytest.mark.parametrize("kind", ["fifo", "/dev/zero", "directory", "missing", "NUL in path", "NUL byte",
                                  "latin-1", "over the cap"])
def test_design_file_that_is_not_a_small_regular_text_file_is_refused_without_blocking(kind, tmp_path, capsys):
    """High 4: no read blocks (a FIFO) or runs unbounded (/dev/zero); the cap is in the message."""
    path = tmp_path / "x.json"
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "/dev/zero":
        path = "/dev/zero"
    elif kind == "directory":
        path = tmp_path
    elif kind == "NUL in path":
        path = f"{tmp_path}/a\x00b.json"
    elif kind == "NUL byte":
        path.write_bytes(b'{"format": "\x00"}')
    elif kind == "latin-1":
        path.write_bytes(b'{"name": "caf\xe9"}')
    elif kind == "over the cap":
        path.write_bytes(b" " * (DESIGN_FILE_MAX_BYTES + 1) + b"{}")
    answer = run(["analyze", "--controller-file", str(path)], capsys)
    assert_refused(answer, "--controller-file")
    if kind == "over the cap":
        assert "at most 4 MiB" in answer.err


@pytest.mark.parametrize("value", [None, 3, b"design.json", ""])
def test_load_design_refuses_a_path_that_is_not_one(value):
    with pytest.raises(InvalidArgumentError, match="--controller-file"):
        load_design(value)
