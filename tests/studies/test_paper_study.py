"""The paper study end to end (``jointdesign paper --quick``) and user study files.

The claims are evaluated by the study from computed numbers; this test checks
that every claim of the issue is present with a verdict and a reason, that the
analytic claims hold (each is a closed form or an exact computation checked
elsewhere in the suite), and that the report files are complete and valid.
"""

import base64
import json
import re

import matplotlib.image
import pytest

from studies.cli.main import main
from studies.study.config import parse_study
from studies.study.runner import run_study

REQUIRED_CLAIMS = ("kinematics", "two_norm_no_internal_force", "inf_norm_equal_forces", "preload_nullspace",
                   "pid_margins", "hinf_margins", "figure4_ordering", "synthesis_matches_lead",
                   "hinf_robust_to_inertia", "pid_underestimated_deteriorates", "figure5_tracking",
                   "figure6_tracking")
# Claims that follow from the paper's formulas (closed forms, exact margins, certified synthesis):
# they must hold. The experimental ones are judged by simulation and may go either way.
ANALYTIC_CLAIMS = REQUIRED_CLAIMS[:9]
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    status = main(["paper", "--quick", "--out", str(out), "--no-progress", "--json"])
    return status, out


def test_paper_quick_succeeds_and_states_every_claim(paper_run):
    status, out = paper_run
    assert status == 0
    results = json.loads((out / "results.json").read_text())
    claims = {c["id"]: c for c in results["claims"]}
    assert set(REQUIRED_CLAIMS) <= set(claims)
    for claim in claims.values():
        assert isinstance(claim["holds"], bool) and claim["reason"] and claim["source"] and claim["statement"]
        assert re.search(r"\d", claim["reason"]), claim["id"]  # the reason is given in numbers
    for name in ANALYTIC_CLAIMS:
        assert claims[name]["holds"], (name, claims[name]["reason"])


def test_report_records_readings_versions_and_seed(paper_run):
    _, out = paper_run
    results = json.loads((out / "results.json").read_text())
    assert results["seed"] == 1 and "numpy" in results["versions"] and results["study_text"]
    markdown = (out / "report.md").read_text()
    assert "I_hat = 0.36 with I = 0.71" in markdown and "I = 0.36 with I_hat = 0.71" in markdown


def test_html_is_self_contained_and_figures_are_valid_png(paper_run):
    _, out = paper_run
    html = (out / "report.html").read_text()
    sources = re.findall(r"src='([^']*)'", html)
    assert sources and all(s.startswith("data:image/png;base64,") for s in sources)
    for source in sources:
        assert base64.b64decode(source.split(",", 1)[1])[:8] == PNG_SIGNATURE
    markdown = (out / "report.md").read_text()
    pngs = re.findall(r"\]\((figures/[^)]+\.png)\)", markdown)
    assert len(pngs) >= 8
    for png in pngs:
        image = matplotlib.image.imread(out / png)
        assert image.shape[0] > 100 and image.shape[1] > 100
        assert (out / png.replace("figures/", "data/").replace(".png", ".csv")).stat().st_size > 0


SMALL_STUDY = """
[study]
title = "A user's study"
seed = 7
sections = ["loops", "montecarlo"]
[[controllers]]
name = "lead"
kind = "analytic"
omega_a = 20.0
[[controllers]]
name = "pid-fast"
kind = "pid"
pole_scale_rad_s = 20.0
zeta = 0.9
[montecarlo]
samples = 6
executor = "serial"
"""


def test_results_are_deterministic_for_a_seed(tmp_path):
    config = parse_study(SMALL_STUDY, source="small.toml")
    first = run_study(config, tmp_path / "a", progress=False)
    second = run_study(config, tmp_path / "b", progress=False)
    assert (tmp_path / "a" / "results.json").read_bytes() == (tmp_path / "b" / "results.json").read_bytes()
    # The user's controllers are the ones analysed: Eq. 22 at omega_a = 20 has crossover 20 rad/s.
    loops = first.results["sections"]["loops"]
    assert loops["lead"]["crossover_rad_s"] == pytest.approx(20.0, rel=1e-9)
    assert second.results["seed"] == 7


def test_run_command_reports_bad_study_files_in_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[study]\nsections = ['loops']\n[sweep]\npoints = 0\n")
    assert main(["run", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "line 4" in err and "sweep.points" in err


def test_compare_puts_designs_side_by_side(capsys):
    assert main(["compare", "--controllers", "hinf,pid", "--scenarios", "overestimated", "--json"]) == 0
    payload = json.loads(capsys.readouterr().out)
    hinf, pid = payload["designs"]["hinf"], payload["designs"]["pid"]
    assert hinf["stable_inertia_ratios"] == [[0.0, "inf"]]
    assert pid["stable_inertia_ratios"][0][1] == pytest.approx(7.84)  # Routh: Kt_d Kt_p / Kt_i
    assert set(hinf["tracking"]) == {"overestimated"}


def test_compare_rejects_unknown_controller(capsys):
    assert main(["compare", "--controllers", "hinf,nope"]) == 2
    assert "controllers=" in capsys.readouterr().err
