"""Generated C takes user text only through ``c_comment_text``; no command writes over its own input; ``export``
refuses rates its controller cannot run at, with the numbers, and notes the poles Tustin moves.

The escaping is judged against the C99 standard's translation phases (trigraphs,
backslash-newline splices, comments; ISO/IEC 9899:1999 5.1.1.2 and 5.2.1.1), by
Python's own ``unicode_escape`` codec (which must read the escaped text back to
the original: nothing is lost) and by a C compiler in its strictest mode.
"""

from __future__ import annotations

import codecs
import os
import shutil
import subprocess

import control
import numpy as np
import pytest

from studies.c_header import c_comment_text, c_header
from studies.export import tustin
from tests.reliability.harness import assert_refused, run

HOSTILE = ["*/", "/*", "??/", "\\\n", "a??/\nb", "*/ int injected(void){return 42;} /*", "??=define x", "*", "/",
           "?", "??", "\\", "\x00", "e*/", "/*/", "**//", "?\\?/"]
EVERY_BYTE = "".join(chr(code) for code in range(256))
SURROGATES = bytes(range(128, 256)).decode("utf-8", errors="surrogateescape")
CC = shutil.which("cc")


@pytest.mark.parametrize("text", [EVERY_BYTE, SURROGATES, "\U0001f600 \u2603", *HOSTILE,
                                  *(chr(code) for code in range(256))])
def test_escaped_text_cannot_leave_or_splice_a_comment_and_reads_back(text):
    escaped = c_comment_text(text)
    assert all(0x20 <= ord(ch) < 0x7F for ch in escaped)  # printable ASCII: no newline, NUL or high byte
    assert "*/" not in escaped and "/*" not in escaped and "??" not in escaped
    assert not escaped.endswith(("*", "?"))  # nothing left to join with a closing "*/" or a following "?"
    decoded = codecs.decode(escaped, "unicode_escape")
    assert decoded == text


@pytest.mark.skipif(CC is None, reason="no C compiler")
def test_every_hostile_text_in_a_comment_compiles_cleanly(tmp_path):
    """All the texts above, each in the header's comment, under -std=c99 (trigraphs on) -Wall -Wcomment -Werror."""
    discrete = tustin(control.tf([1.0, 2.0], [1.0, 5.0]), 1000.0, name="k")
    header = c_header(discrete, source=EVERY_BYTE + SURROGATES, notes=[*HOSTILE, EVERY_BYTE])
    (tmp_path / "k.h").write_text(header, encoding="ascii")
    (tmp_path / "main.c").write_text('#include "k.h"\nint main(void)\n{\n    k_state s;\n    k_reset(&s);\n'
                                     "    return k_step(&s, 0.0) == 0.0 ? 0 : 1;\n}\n")
    subprocess.run([CC, "-std=c99", "-Wall", "-Wextra", "-Wcomment", "-Wtrigraphs", "-Werror", "-pedantic",
                    "-o", str(tmp_path / "drv"), str(tmp_path / "main.c")], check=True, capture_output=True)
    assert subprocess.run([str(tmp_path / "drv")]).returncode == 0


@pytest.fixture(scope="module")
def lead(tmp_path_factory):
    path = tmp_path_factory.mktemp("lead") / "lead.json"
    assert run_quiet(["synth", "--method", "analytic", "--save", str(path)]) == 0
    return path


def run_quiet(argv):
    from studies.cli.main import main
    import contextlib
    import io

    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        return main([str(a) for a in argv])


@pytest.mark.skipif(CC is None, reason="no C compiler")
def test_directory_name_injection_defines_nothing(lead, tmp_path, capsys):
    """A design under the directory ``e*/ int injected(void){return 42;} /*``: the header compiles beside a
    driver that defines ``injected`` itself (a second definition would be a compile error) and returns 0."""
    folder = tmp_path / "e*" / " int injected(void){return 42;} " / "*"
    folder.mkdir(parents=True)
    design = folder / "lead.json"
    shutil.copy(lead, design)
    header = tmp_path / "lead.h"
    answer = run(["export", str(design), "--rate", "1000", "--format", "c", "--out", str(header)], capsys)
    assert answer.status == 0, answer.err
    assert "injected(void){return 42;}" in header.read_text()  # the path is there, as text inside the comment
    (tmp_path / "main.c").write_text('#include "lead.h"\nint injected(void) { return 0; }\n'
                                     "int main(void)\n{\n    lead_state s;\n    lead_reset(&s);\n"
                                     "    return injected() + (lead_step(&s, 0.0) == 0.0 ? 0 : 1);\n}\n")
    subprocess.run([CC, "-std=c99", "-Wall", "-Werror", "-o", str(tmp_path / "drv"), str(tmp_path / "main.c")],
                   check=True, capture_output=True)
    assert subprocess.run([str(tmp_path / "drv")]).returncode == 0


def _alias(kind: str, target, link):
    (os.symlink if kind == "symlink" else os.link)(target, link)
    return link


@pytest.mark.parametrize("kind", ["same path", "symlink", "hard link", "relative with .."])
def test_export_out_equal_to_its_design_is_refused(kind, lead, tmp_path, capsys):
    design = tmp_path / "d.json"
    shutil.copy(lead, design)
    before = design.read_bytes()
    out = {"same path": design, "relative with ..": tmp_path / "x" / ".." / "d.json"}.get(kind)
    if out is None:
        out = _alias("symlink" if kind == "symlink" else "hard", design, tmp_path / "alias.json")
    (tmp_path / "x").mkdir(exist_ok=True)
    answer = run(["export", str(design), "--rate", "1000", "--format", "json", "--out", str(out)], capsys)
    assert_refused(answer, "--out")
    assert design.read_bytes() == before


@pytest.mark.parametrize("kind", ["symlink", "hard link"])
def test_allocate_out_aliasing_its_angles_is_refused(kind, tmp_path, capsys):
    angles = tmp_path / "angles.csv"
    angles.write_text("angle,torque\n0.1,1\n0.2,2\n")
    out = _alias("symlink" if kind == "symlink" else "hard", angles, tmp_path / "forces.csv")
    answer = run(["allocate", "--angles", str(angles), "--out", str(out)], capsys)
    assert_refused(answer, "--out")
    assert angles.read_text() == "angle,torque\n0.1,1\n0.2,2\n"


def test_simulate_out_folder_holding_its_reference_csv_is_refused(tmp_path, capsys):
    """``--csv run/timeseries.csv --out run`` would write the time series over the reference it reads."""
    folder = tmp_path / "run"
    folder.mkdir()
    reference = folder / "timeseries.csv"
    reference.write_text("time,angle\n0,0\n1,0.1\n")
    answer = run(["simulate", "--trajectory", "csv", "--csv", str(reference), "--duration", "0.01",
                  "--out", str(folder)], capsys)
    assert_refused(answer, "--out")
    assert reference.read_text() == "time,angle\n0,0\n1,0.1\n"


def test_run_out_folder_holding_the_study_file_as_a_report_name_is_refused(tmp_path, capsys):
    from studies.study.config import PAPER_STUDY_PATH

    study = tmp_path / "report.md"
    study.write_bytes(PAPER_STUDY_PATH.read_bytes())
    answer = run(["run", str(study), "--out", str(tmp_path)], capsys)
    assert_refused(answer, "--out")
    assert study.read_bytes() == PAPER_STUDY_PATH.read_bytes()


def test_export_rate_below_the_nyquist_bound_is_refused_with_the_numbers(lead, capsys):
    """Eq. 22's pole at -45 rad/s needs pi rate > 45, rate > 14.32 Hz; --rate 1 (the issue's case) is refused."""
    answer = run(["export", str(lead), "--rate", "1"], capsys)
    assert_refused(answer, "--rate")
    assert "3.142 rad/s" in answer.err and "-45 rad/s" in answer.err and "14.32 Hz" in answer.err


@pytest.fixture(scope="module")
def high_gain(tmp_path_factory):
    """A design whose controller stabilises 1/(s + 1) in continuous time with a high loop gain."""
    path = tmp_path_factory.mktemp("gain") / "gain.json"
    assert run_quiet(["synth", "--plant", "1/(s+1)", "--w1", "(s/2+100)/(s+0.1)", "--w2", "0.01",
                      "--method", "riccati", "--save", str(path)]) == 0
    return path


def _independent_spectral_radius(design_path, rate):
    """ZOH plant and Tustin controller by control.c2d, closed by control.feedback: max |pole|."""
    import json

    record = json.loads(design_path.read_text())
    plant = control.tf(record["plant"]["num"], record["plant"]["den"])
    k = record["controller"]
    controller = control.ss(*(np.asarray(k[key], dtype=float) for key in ("A", "B", "C", "D")))
    t = 1.0 / rate
    loop = control.feedback(control.c2d(control.ss(plant), t, "zoh") * control.c2d(controller, t, "tustin"), 1)
    return float(np.max(np.abs(loop.poles())))


def test_export_refuses_a_controller_that_does_not_stabilise_the_sampled_loop(high_gain, capsys):
    fastest = float(np.max(np.abs(np.linalg.eigvals(np.atleast_2d(
        np.asarray(__import__("json").loads(high_gain.read_text())["controller"]["A"], dtype=float))))))
    rates = [r for r in (0.05, 0.1, 0.2, 0.5) if np.pi * r > fastest and _independent_spectral_radius(high_gain, r) > 1]
    assert rates, "the construction must give a rate inside Nyquist at which the sampled loop is unstable"
    rate = rates[0]
    answer = run(["export", str(high_gain), "--rate", rate], capsys)
    assert_refused(answer, "--rate")
    radius = float(answer.err.split("spectral radius ")[1].split()[0])
    assert radius == pytest.approx(_independent_spectral_radius(high_gain, rate), rel=1e-5)
    assert _independent_spectral_radius(high_gain, 1000.0) < 1
    assert run(["export", str(high_gain), "--rate", "1000", "--json"], capsys).status == 0


def test_export_notes_a_pole_moved_by_more_than_one_percent(lead, capsys):
    """At 100 Hz Tustin sends -45 to -2 rate atanh(45 / (2 rate)) = -45.78 rad/s (1.7 %): one note line."""
    answer = run(["export", str(lead), "--rate", "100", "--json"], capsys)
    assert answer.status == 0, answer.err
    expected = -200 * np.arctanh(45 / 200)
    assert f"{expected:.4g}" in answer.err and "1 %" in answer.err
    quiet = run(["export", str(lead), "--rate", "1000", "--json"], capsys)
    assert quiet.status == 0 and quiet.err == ""


@pytest.mark.parametrize("relative, refused", [("out/data/angles.csv", True), ("out/figures", True),
                                               ("out/results.json", True), ("out", True),
                                               ("out/my_study.toml", False), ("elsewhere.json", False)])
def test_folder_output_refuses_inputs_at_or_under_what_it_writes(relative, refused, tmp_path):
    """A folder output clashes with an input that is the folder, or is or lies under one of the names it writes."""
    from hinfdesign.errors import InvalidArgumentError
    from studies.cli.arguments import refuse_overwriting_inputs

    (tmp_path / "out" / "data").mkdir(parents=True)
    (tmp_path / "out" / "figures").mkdir()
    target = tmp_path / relative
    if not target.exists():
        target.write_text("x")
    link = tmp_path / "link"
    link.symlink_to(target)  # the input named through a symbolic link: the same verdict
    for given in (target, link):
        try:
            refuse_overwriting_inputs("--out", tmp_path / "out", {"INPUT": given},
                                      writes=("results.json", "figures", "data"))
        except InvalidArgumentError as exc:
            assert refused and "--out" in str(exc), exc
        else:
            assert not refused, given


@pytest.mark.skipif(CC is None, reason="no C compiler")
def test_name_injection_becomes_an_identifier(lead, tmp_path, capsys):
    """--name goes through c_identifier: '*/ int injected(void){return 42;} /*' is the prefix
    '___int_injected_void__return_42_____' (every character outside [A-Za-z0-9_] an underscore)."""
    header = tmp_path / "named.h"
    answer = run(["export", str(lead), "--rate", "1000", "--name", "*/ int injected(void){return 42;} /*",
                  "--out", str(header)], capsys)
    assert answer.status == 0, answer.err
    prefix = "___int_injected_void__return_42_____"
    (tmp_path / "main.c").write_text(f'#include "named.h"\nint injected(void) {{ return 0; }}\n'
                                     f"int main(void)\n{{\n    {prefix}_state s;\n    {prefix}_reset(&s);\n"
                                     f"    return injected() + ({prefix}_step(&s, 0.0) == 0.0 ? 0 : 1);\n}}\n")
    subprocess.run([CC, "-std=c99", "-Wall", "-Werror", "-o", str(tmp_path / "drv"), str(tmp_path / "main.c")],
                   check=True, capture_output=True)
    assert subprocess.run([str(tmp_path / "drv")]).returncode == 0
