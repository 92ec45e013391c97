"""Every path flag at an unwritable place, an existing file, a file as parent, a directory; every file input
empty, binary, undecodable, truncated, missing and huge.

Outputs are checked before any computing (``studies.cli.arguments.output_directory``
and ``output_file``), so each refusal here is immediate; the Monte Carlo row
would otherwise simulate every sample first.
"""

from __future__ import annotations

import os
import time

import pytest

from studies.study.config import MAX_STUDY_BYTES, PAPER_STUDY_PATH, StudyConfig, load_study
from tests.reliability.harness import UNWRITABLE, assert_refused, run

# Commands writing into an --out DIR, with arguments that keep a successful run tiny.
DIR_COMMANDS = {
    "simulate": ["simulate", "--duration", "0.01"],
    "sweep": ["sweep", "--points", "2", "--frequencies", "10"],
    "montecarlo": ["montecarlo", "--samples", "1000", "--duration", "5"],
    "run": ["run", str(PAPER_STUDY_PATH)],
    "paper": ["paper"],
}


@pytest.fixture
def places(tmp_path):
    afile = tmp_path / "afile"
    afile.write_text("keep me\n")
    return {"unwritable": UNWRITABLE, "existing file": str(afile), "file as parent": str(afile / "sub"),
            "afile": afile}


@pytest.mark.parametrize("command", sorted(DIR_COMMANDS))
@pytest.mark.parametrize("place", ["unwritable", "existing file", "file as parent"])
def test_out_directory_that_cannot_be_written_is_refused_before_computing(command, place, places, capsys):
    started = time.perf_counter()
    answer = run([*DIR_COMMANDS[command], "--out", places[place]], capsys)
    assert_refused(answer, "--out")
    assert time.perf_counter() - started < 5.0  # montecarlo's 1000 x 5 s runs would take minutes
    assert places["afile"].read_text() == "keep me\n"


def _angles(tmp_path, text: str | bytes, name="angles.csv"):
    path = tmp_path / name
    (path.write_bytes if isinstance(text, bytes) else path.write_text)(text)
    return str(path)


@pytest.mark.parametrize("place", ["unwritable", "file as parent", "directory", "the input"])
def test_allocate_out_file_that_cannot_be_written_is_refused(place, places, tmp_path, capsys):
    angles = _angles(tmp_path, "angle,torque\n0.1,1\n0.2,2\n")
    target = {"directory": str(tmp_path), "the input": angles}.get(place) or places[place]
    answer = run(["allocate", "--angles", angles, "--out", target], capsys)
    assert_refused(answer, "--out")
    assert open(angles).read() == "angle,torque\n0.1,1\n0.2,2\n"


FILE_INPUTS = {
    "empty": "",
    "header only": "angle,torque\n",
    "binary": bytes(range(256)) * 4,
    "not UTF-8": b"\xff\xfeangle,torque\n0.1,1\n",
    "truncated row": "angle,torque\n0.1,1\n0.2,",
    "wrong columns": "a,b\n1,2\n",
    "NaN value": "angle,torque\n0.1,nan\n",
    "text value": "angle,torque\n0.1,one\n",
}


@pytest.mark.parametrize("kind", sorted(FILE_INPUTS))
def test_bad_angles_csv_is_refused(kind, tmp_path, capsys):
    assert_refused(run(["allocate", "--angles", _angles(tmp_path, FILE_INPUTS[kind])], capsys), "--angles")


@pytest.mark.parametrize("kind", ["missing", "directory"])
def test_angles_csv_that_is_not_a_file_is_refused(kind, tmp_path, capsys):
    path = tmp_path / "nothing.csv" if kind == "missing" else tmp_path
    assert_refused(run(["allocate", "--angles", str(path)], capsys), "--angles")


TRAJECTORY_INPUTS = {
    "empty": "",
    "binary": bytes(range(256)) * 4,
    "not UTF-8": b"\xff\xfetime,angle\n0,0\n1,0.1\n",
    "truncated row": "time,angle\n0,0\n0.5,",
    "header only": "time,angle\n",
    "time not increasing": "time,angle\n0,0\n0,0.1\n",
}


@pytest.mark.parametrize("kind", sorted(TRAJECTORY_INPUTS) + ["missing"])
def test_bad_trajectory_csv_is_refused(kind, tmp_path, capsys):
    path = tmp_path / "missing.csv" if kind == "missing" else _angles(tmp_path, TRAJECTORY_INPUTS[kind], "t.csv")
    answer = run(["simulate", "--trajectory", "csv", "--csv", str(path), "--duration", "0.01"], capsys)
    assert_refused(answer, "--csv")


def _study(tmp_path, content: str | bytes) -> str:
    path = tmp_path / "study.toml"
    (path.write_bytes if isinstance(content, bytes) else path.write_text)(content)
    return str(path)


STUDY_INPUTS = {
    "binary": bytes(range(256)) * 4,
    "not UTF-8": b"\xff\xfe[study]\n",
    "truncated": PAPER_STUDY_PATH.read_text()[:700].rsplit("=", 1)[0] + "= [1,",
    "huge": "# padding\n" * (MAX_STUDY_BYTES // 10 + 1),
    "duplicate sections": "[study]\nsections = [" + ", ".join(['"kinematics"'] * 2000) + "]\n",
    "2000 controllers": "".join(f'[[controllers]]\nname = "c{i}"\n' for i in range(2000)),
    "unknown table": "[bogus]\nx = 1\n",
    "unknown key": "[sweep]\nbogus = 1\n",
    "wrong type": "[sweep]\npoints = \"many\"\n",
    "negative size": "[sweep]\npoints = -5\n",
    "psi of 180 degrees": "[geometry]\npsi_deg = 180\n",
    "blend above 1": "[allocation]\nblend = 2\n",
    "ratios reversed": "[sweep]\nratio_min = 5\nratio_max = 1\n",
    "malformed weight": '[[controllers]]\nname = "x"\nkind = "synthesis"\nweight = "1.2.3"\n',
    "basis above the limit": '[[controllers]]\nname = "x"\nkind = "synthesis"\nbasis = 100000\n',
}


@pytest.mark.parametrize("kind", sorted(STUDY_INPUTS))
@pytest.mark.parametrize("command", ["run", "compare"])
def test_bad_study_file_is_refused_naming_the_file(kind, command, tmp_path, capsys):
    path = _study(tmp_path, STUDY_INPUTS[kind])
    argv = ["run", path, "--out", str(tmp_path / "out")] if command == "run" else ["compare", path]
    answer = run(argv, capsys)
    assert_refused(answer, path)
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("kind, line, key", [
    ("unknown key", 2, "sweep.bogus"), ("wrong type", 2, "sweep.points"), ("negative size", 2, "sweep.points"),
    ("psi of 180 degrees", 2, "geometry.psi_deg"), ("blend above 1", 2, "allocation.blend"),
    ("ratios reversed", 3, "sweep.ratio_max"), ("malformed weight", 4, "controllers.weight"),
    ("basis above the limit", 4, "controllers.basis"),
])
def test_study_value_errors_give_key_and_line(kind, line, key, tmp_path, capsys):
    answer = run(["compare", _study(tmp_path, STUDY_INPUTS[kind])], capsys)
    line_text = answer.err_lines[0]
    assert f"line {line}: " in line_text and key in line_text.split(f"line {line}: ", 1)[1]


def test_missing_study_file_is_refused(tmp_path, capsys):
    assert_refused(run(["compare", str(tmp_path / "none.toml")], capsys), "none.toml")


def test_empty_study_file_is_the_default_study(tmp_path):
    # An empty TOML document is a valid study: every table at its dataclass defaults.
    assert load_study(_study(tmp_path, "")) == StudyConfig()


@pytest.mark.skipif(os.geteuid() != 0, reason="as root, a chmod-ed directory is still writable: /proc is used")
def test_unwritable_place_is_unwritable_even_for_root():
    with pytest.raises(OSError):
        os.makedirs(UNWRITABLE)


ODD_PATHS = {"NUL byte": "bad\x00name", "name too long": "a" * 5000}
PATH_FLAGS = {
    "simulate --out": (["simulate", "--duration", "0.01", "--out"], "--out"),
    "sweep --out": (["sweep", "--points", "2", "--frequencies", "10", "--out"], "--out"),
    "allocate --out": (["allocate", "--angles", str(PAPER_STUDY_PATH), "--out"], "--out"),
    "allocate --angles": (["allocate", "--angles"], "--angles"),
    "simulate --csv": (["simulate", "--trajectory", "csv", "--duration", "0.01", "--csv"], "--csv"),
    "run STUDY": (["run"], "study file"),
    "compare STUDY": (["compare"], "study file"),
}


@pytest.mark.parametrize("odd", sorted(ODD_PATHS))
@pytest.mark.parametrize("where", sorted(PATH_FLAGS))
def test_path_the_system_cannot_take_is_refused(where, odd, capsys):
    argv, name = PATH_FLAGS[where]
    assert_refused(run([*argv, ODD_PATHS[odd]], capsys), name)


@pytest.mark.parametrize("content, line, key", [
    ('[study]\nsections = ["montecarlo"]\n\n[montecarlo]\nsamples = 10000000\nexecutor = "serial"\n', 5,
     "montecarlo.samples"),
    ('[study]\nsections = ["sweep"]\n\n[sweep]\npoints = 100000000\n', 5, "sweep.points"),
])
def test_study_size_beyond_the_machine_is_refused_with_key_and_line(content, line, key, tmp_path, capsys):
    # Valid TOML and values, refused by the section's own estimate (studies.resources), named as the study key.
    path = _study(tmp_path, content)
    answer = run(["run", path, "--out", str(tmp_path / "out"), "--no-progress"], capsys)
    assert_refused(answer, f"{path}, line {line}: {key}")


def test_out_to_an_existing_directory_writes_into_it(tmp_path, capsys):
    answer = run(["simulate", "--duration", "0.01", "--out", str(tmp_path), "--json"], capsys)
    assert answer.status == 0, answer.err
    rows = (tmp_path / "timeseries.csv").read_text().splitlines()
    assert len(rows) == 1 + 10  # a header and duration x rate = 0.01 s x 1000 Hz samples
