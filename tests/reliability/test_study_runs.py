"""Study files as untrusted input: sizes checked at load, claims resting on what ran, reports written whole.

Each case is a study file (or a run of one) and the answer the command line must give: exit 2 with one
line naming the key and its line, or a report whose claims say "not evaluated" where their evidence
diverged, or a report folder that is either the old one or the new one, never a mixture.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from tests.reliability.harness import assert_refused, run

from studies.study.claims import PAPER_CLAIMS
from studies.study.config import parse_study
from studies.study.output import ReportFolder
from studies.study.runner import run_study

KINEMATICS_ONLY = '[study]\ntitle = "{title}"\nsections = ["kinematics"]\n'


def _study(tmp_path, text: str) -> str:
    path = tmp_path / "study.toml"
    path.write_text(text)
    return str(path)


# (study text, line, key): refused before any section runs, naming the key and its line.
REFUSED_AT_LOAD = {
    "allocation.angles of a billion": ('[study]\nsections = ["allocation"]\n\n[allocation]\nangles = 1000000000\n',
                                       5, "allocation.angles"),
    "crank of 1e300 m": ("[geometry]\ncrank_m = 1e300\n", 2, "geometry.crank_m"),
    "zeta of 1e300": ('[[controllers]]\nname = "p"\nkind = "pid"\nzeta = 1e300\n', 4, "controllers.zeta"),
    "zeta above 1": ('[[controllers]]\nname = "p"\nkind = "pid"\nzeta = 2.0\n', 4, "controllers.zeta"),
    "negative seed": ("[study]\nseed = -1\n", 2, "study.seed"),
    "seed of 2**63": ("[study]\nseed = 9223372036854775808\n", 2, "study.seed"),
    "two servo roles": ('[[controllers]]\nname = "a"\nkind = "pid"\nrole = "servo"\n[[controllers]]\nname = "b"\n'
                        'kind = "pid"\nrole = "servo"\n', 4, "controllers.role"),
    "unknown role": ('[[controllers]]\nname = "a"\nrole = "boss"\n', 3, "controllers.role"),
    "weight on a pid": ('[[controllers]]\nname = "a"\nkind = "pid"\nw2 = "0.1"\n', 4, "controllers.w2"),
    "bad w3": ('[[controllers]]\nname = "a"\nkind = "synthesis"\nw3 = "s+"\n', 4, "controllers.w3"),
    "bad own plant": ('[[controllers]]\nname = "a"\nkind = "synthesis"\nplant = "1/(s"\n', 4, "controllers.plant"),
    "file kind without a file": ('[[controllers]]\nname = "a"\nkind = "file"\n', 3, "controllers.file missing"),
    "weight and w1 both": ('[[controllers]]\nname = "a"\nkind = "synthesis"\nweight = "1"\nw1 = "1"\n', 4,
                           "controllers.weight and controllers.w1"),
    "montecarlo of an unknown controller": ('[montecarlo]\ncontrollers = ["nobody"]\n', 2, "montecarlo.controllers"),
    "a study file that is a directory": (None, 0, "study"),
}


@pytest.mark.parametrize("kind", sorted(REFUSED_AT_LOAD))
def test_a_study_value_that_cannot_be_used_is_refused_in_one_line(kind, tmp_path, capsys):
    text, line, key = REFUSED_AT_LOAD[kind]
    path = str(tmp_path) if text is None else _study(tmp_path, text)
    answer = run(["run", path, "--out", str(tmp_path / "out"), "--no-progress"], capsys)
    assert_refused(answer, f"line {line}: {key}" if line else key)
    assert not (tmp_path / "out").exists()


RATE_TOO_LOW = """
[study]
sections = ["kinematics", "allocation", "sweep"]
[simulation]
rate_hz = 20.0
[allocation]
angles = 11
"""


def test_a_rate_too_low_for_a_controller_is_refused_before_the_first_section(tmp_path, capsys):
    # The sweep simulates at simulation.rate_hz: 20 Hz cannot sample the paper's 15 rad/s lead (the bound of
    # studies.simulation.discretize), so the study is refused before kinematics runs, naming the key's line.
    path = _study(tmp_path, RATE_TOO_LOW)
    answer = run(["run", path, "--out", str(tmp_path / "out"), "--no-progress"], capsys)
    assert_refused(answer, f"{path}, line 5: simulation.rate_hz=20.0 cannot be used at 20 Hz in section sweep")
    assert not (tmp_path / "out").exists()


def test_a_name_with_mathtext_is_drawn_as_text(tmp_path):
    text = '[study]\nsections = ["loops"]\n[[controllers]]\nname = "$\\\\frobnicate$"\nkind = "pd"\n'
    config = parse_study(text, source="names.toml")
    assert config.controllers[0].name == "$\\frobnicate$"
    run_study(config, tmp_path / "report", progress=False)
    markdown = (tmp_path / "report" / "report.md").read_text()
    assert "$\\frobnicate$" in markdown
    assert (tmp_path / "report" / "figures" / "figure4_sensitivity.png").stat().st_size > 0


def test_a_script_title_stays_text_in_the_markdown(tmp_path):
    config = parse_study(KINEMATICS_ONLY.format(title="<script>alert(1)</script>"), source="title.toml")
    run_study(config, tmp_path / "report", progress=False)
    markdown = (tmp_path / "report" / "report.md").read_text()
    assert markdown.startswith("# &lt;script&gt;alert(1)&lt;/script&gt;\n")
    assert "<script>" not in (tmp_path / "report" / "report.html").read_text()


class _View:
    """A simulated run as the simulation section keeps it (only its metrics matter to the claims)."""

    def __init__(self, rms: float, verdict: str = "stable"):
        self.metrics = {"rms_error_rad": rms, "max_error_rad": rms, "verdict": verdict}


@pytest.mark.parametrize("bad", ["diverged", "nan", "inf"])
def test_a_claim_resting_on_a_diverged_or_non_finite_run_is_not_evaluated(bad):
    from studies.simulation.scenarios import study_scenario
    from studies.study.sections.simulation import _claims

    roles = {"h-infinity": "lead", "servo": "servo"}
    names = ("overestimated", "underestimated", "nominal")
    runs = {(s, c): _View(1e-3 if c == "lead" else 5e-4) for s in names for c in ("lead", "servo", "servo-no-ff")}
    broken = _View(math.nan) if bad == "nan" else _View(math.inf) if bad == "inf" else _View(3.0, "diverged")
    runs[("overestimated", "lead")] = broken
    runs[("underestimated", "servo")] = broken
    scenarios = {n: study_scenario(n, 1.0) for n in names}
    claims = {c.id: c for c in _claims(("overestimated", "underestimated"), runs, (), scenarios, roles,
                                       "servo-no-ff")}
    for claim_id in ("figure5_tracking", "figure6_tracking", "pid_underestimated_deteriorates"):
        assert claims[claim_id].holds is None, claims[claim_id]
        assert claims[claim_id].reason.startswith("not evaluated: the runs it rests on")
    assert "overestimated/lead" in claims["figure6_tracking"].reason


def test_claims_with_finite_stable_evidence_are_judged():
    # The same claims with every run stable and finite: judged, with the servo PID's smaller error winning.
    from studies.simulation.scenarios import study_scenario
    from studies.study.sections.simulation import _claims

    names = ("overestimated", "underestimated", "nominal")
    runs = {(s, c): _View(1e-3 if c == "lead" else 5e-4) for s in names for c in ("lead", "servo", "servo-no-ff")}
    claims = _claims(("overestimated", "underestimated"), runs, (), {n: study_scenario(n, 1.0) for n in names},
                     {"h-infinity": "lead", "servo": "servo"}, "servo-no-ff")
    assert [c.holds for c in claims] == [False, False, False]  # 5e-4 < 1e-3; deterioration 1x < 10x


def _write_old_report(folder) -> None:
    folder.mkdir()
    for name in ("report.md", "report.html", "results.json"):
        (folder / name).write_text("old " + name)


def test_an_interrupted_run_leaves_the_old_report_whole(tmp_path, monkeypatch):
    import studies.study.sections.kinematics as kinematics

    out = tmp_path / "report"
    _write_old_report(out)

    def interrupted(config, context):
        (context.out_dir / "figures").mkdir()
        (context.out_dir / "figures" / "half.png").write_bytes(b"")
        raise KeyboardInterrupt

    monkeypatch.setattr(kinematics, "run", interrupted)
    with pytest.raises(KeyboardInterrupt):
        run_study(parse_study(KINEMATICS_ONLY.format(title="t")), out, progress=False)
    assert sorted(p.name for p in out.iterdir()) == ["report.html", "report.md", "results.json"]
    assert (out / "report.md").read_text() == "old report.md"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]  # no partial folder, no lock


def test_a_finished_run_replaces_the_old_report_whole(tmp_path):
    out = tmp_path / "report"
    _write_old_report(out)
    (out / "figures").mkdir()
    (out / "figures" / "stale.png").write_bytes(b"")
    run_study(parse_study(KINEMATICS_ONLY.format(title="t")), out, progress=False)
    assert not (out / "figures" / "stale.png").exists()
    assert json.loads((out / "results.json").read_text())["claims"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]


def test_a_second_run_into_the_same_folder_is_refused(tmp_path, capsys):
    path = _study(tmp_path, KINEMATICS_ONLY.format(title="t"))
    out = tmp_path / "report"
    with ReportFolder(out):
        answer = run(["run", path, "--out", str(out), "--no-progress"], capsys)
    assert_refused(answer, "--out")
    assert "another study holds" in answer.err


def test_a_folder_of_other_files_is_not_replaced(tmp_path, capsys):
    path = _study(tmp_path, KINEMATICS_ONLY.format(title="t"))
    out = tmp_path / "mine"
    out.mkdir()
    (out / "thesis.tex").write_text("precious")
    answer = run(["run", path, "--out", str(out), "--no-progress"], capsys)
    assert_refused(answer, "--out")
    assert (out / "thesis.tex").read_text() == "precious"


def test_a_failing_section_leaves_the_report_of_the_others(tmp_path, capsys, monkeypatch):
    import studies.study.sections.allocation as allocation

    def broken(config, context):
        raise np.linalg.LinAlgError("SVD did not converge")

    monkeypatch.setattr(allocation, "run", broken)
    path = _study(tmp_path, '[study]\nsections = ["kinematics", "allocation"]\n[allocation]\nangles = 11\n')
    answer = run(["run", path, "--out", str(tmp_path / "out"), "--no-progress"], capsys)
    assert answer.status == 1 and len(answer.err_lines) == 1, answer.err
    assert "section allocation failed: SVD did not converge" in answer.err
    results = json.loads((tmp_path / "out" / "results.json").read_text())
    claims = {c["id"]: c for c in results["claims"]}
    assert set(claims) == set(PAPER_CLAIMS)
    assert claims["kinematics"]["holds"] is True
    assert claims["two_norm_no_internal_force"]["reason"] == ("not evaluated: section allocation failed: SVD did "
                                                              "not converge")
    markdown = (tmp_path / "out" / "report.md").read_text()
    assert "## Force allocation (Section 3) (FAILED)" in markdown and "Failed sections: allocation" in markdown


def test_a_missing_design_file_is_answered_before_the_numerical_stack_loads():
    # Checked through the import graph, not by timing: after the refusal none of the numerical libraries
    # has been imported by the process.
    code = ("import sys\nfrom studies.cli.main import main\n"
            "status = main(['analyze', '--controller-file', 'missing-design.json'])\n"
            "loaded = [m for m in ('numpy', 'scipy', 'control', 'cvxpy', 'matplotlib') if m in sys.modules]\n"
            "print(status, loaded)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.stdout.strip() == "2 []", (done.stdout, done.stderr)
    assert "--controller-file" in done.stderr


@pytest.mark.parametrize("argv", [["analyze", "--plant"], ["run", "nope.toml"], ["export", "nope.json", "--rate", "1"],
                                  ["sweep", "--points", "zero"]])
def test_a_bad_argument_is_refused_before_the_numerical_stack_loads(argv):
    code = ("import sys\nfrom studies.cli.main import main\n"
            f"status = main({argv!r})\n"
            "loaded = [m for m in ('numpy', 'scipy', 'control', 'cvxpy') if m in sys.modules]\n"
            "print(status, loaded)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.stdout.strip() == "2 []", (done.stdout, done.stderr)


def test_a_study_file_error_is_refused_before_the_numerical_stack_loads(tmp_path):
    path = _study(tmp_path, "[sweep]\npoints = 0\n")
    code = ("import sys\nfrom studies.cli.main import main\n"
            f"status = main(['run', {path!r}, '--out', {str(tmp_path / 'o')!r}])\n"
            "loaded = [m for m in ('numpy', 'scipy', 'control', 'cvxpy') if m in sys.modules]\n"
            "print(status, loaded)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.stdout.strip() == "2 []", (done.stdout, done.stderr)



def test_no_command_imports_the_numerical_stack_to_parse_its_arguments():
    # Every command's parser is built, and a bad option refused, with none of the numerical libraries loaded.
    code = ("import sys\nfrom studies.cli.main import COMMANDS, build_parser, main\n"
            "parser = build_parser()\n"
            "statuses = [main([c.__name__.rsplit('.', 1)[-1] if c.__name__.rsplit('.', 1)[-1] != 'study' else 'run',"
            " '--no-such-option']) for c in COMMANDS]\n"
            "loaded = [m for m in ('numpy', 'scipy', 'control', 'cvxpy') if m in sys.modules]\n"
            "print(sorted(set(statuses)), loaded)\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.stdout.strip() == "[2] []", (done.stdout, done.stderr)
