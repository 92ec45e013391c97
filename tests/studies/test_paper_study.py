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


def _cells(row: str) -> int:
    """Cells of a Markdown table row: the pipes that are not escaped, less one."""
    return len(re.findall(r"(?<!\\)\|", row)) - 1


def test_markdown_tables_have_as_many_cells_in_every_row_as_in_the_header(paper_run):
    _, out = paper_run
    lines = (out / "report.md").read_text().splitlines()
    tables, current = [], []
    for line in lines + [""]:
        if line.startswith("|"):
            current.append(line)
        elif current:
            tables.append(current)
            current = []
    assert len(tables) >= 5
    for table in tables:
        assert {_cells(row) for row in table} == {_cells(table[0])}, table[0]


def test_report_opens_with_the_claim_count(paper_run):
    _, out = paper_run
    claims = json.loads((out / "results.json").read_text())["claims"]
    held = sum(c["holds"] for c in claims)
    markdown = (out / "report.md").read_text()
    first = next(line for line in markdown.splitlines()[1:] if line.strip())
    assert first.startswith(f"**{held} of {len(claims)} claims hold**")
    assert "JointGeometry(" not in markdown


CUSTOM_STUDY = """
[study]
sections = ["loops", "simulation"]
[inertia]
estimate = 0.5
nominal = 0.71
[[controllers]]
name = "hinf"
kind = "analytic"
role = "h-infinity"
[[controllers]]
name = "pid"
kind = "pid"
role = "servo"
[[controllers]]
name = "lead20"
kind = "analytic"
omega_a = 20.0
[simulation]
scenarios = ["overestimated", "underestimated"]
effects = ["ideal"]
"""


def _lead_phase_margin_deg(omega_a: float, gain: float) -> float:
    """Eq. 22 is C = I_hat omega_a (s + omega_a/3) / (s/(3 omega_a) + 1); on the true inertia I the loop is
    g omega_a (s + omega_a/3) / (s^2 (s/(3 omega_a) + 1)) with g = I_hat/I. Its crossover solves
    g omega_a |jw + omega_a/3| = w^2 |jw/(3 omega_a) + 1| and PM = atan(3 w/omega_a) - atan(w/(3 omega_a))."""
    import math

    from scipy.optimize import brentq

    def gap(w):
        return gain * omega_a * math.hypot(w, omega_a / 3) - w**2 * math.hypot(w / (3 * omega_a), 1.0)

    w = brentq(gap, 1e-3 * omega_a, 1e3 * omega_a, xtol=1e-14, rtol=1e-15)
    return math.degrees(math.atan(3 * w / omega_a) - math.atan(w / (3 * omega_a)))


def test_claims_of_a_custom_study_are_computed_from_it(tmp_path):
    run = run_study(parse_study(CUSTOM_STUDY, source="custom.toml"), tmp_path, progress=False)
    claims = {c.id: c for c in run.claims}
    margin = claims["hinf_margins"]
    assert margin.measured["phase_margin_deg"] == pytest.approx(_lead_phase_margin_deg(15.0, 0.5 / 0.71), rel=1e-9)
    assert "= atan(4/3)" not in margin.reason and "I_hat = 0.5" in margin.reason
    simulation = run.results["sections"]["simulation"]
    over = simulation["scenarios"]["overestimated"]
    assert over["inertia_est"] == 0.5 and over["inertia"] == pytest.approx(0.36 * 0.5 / 0.71, rel=1e-12)
    assert {"overestimated/lead20", "overestimated/pid-no-ff"} <= set(simulation["runs"])
    assert f"I_hat = {0.2 * 0.5 / 0.71:.3g}" in claims["pid_underestimated_deteriorates"].statement


PLANT_STUDY = """
[study]
sections = ["loops"]
[plant]
expression = "1/(s*(s+2))"
[[controllers]]
name = "own"
kind = "synthesis"
method = "youla"
weight = "(s/2+5)/(s+0.05)"
basis = 8
"""


def test_a_plant_table_is_what_synthesis_controllers_are_designed_for(tmp_path):
    from studies.study.runner import build_controllers

    config = parse_study(PLANT_STUDY, source="plant.toml")
    design = build_controllers(config)["own"].design
    assert list(design.problem.plant.den[0][0]) == [1.0, 2.0, 0.0]
    assert design.gamma >= design.gamma_lower == pytest.approx(0.5)  # |W1(inf)|, S(inf) = 1
    run = run_study(config, tmp_path, progress=False)
    loops = run.results["sections"]["loops"]
    assert loops["study_plant"]["expression"] == "1/(s*(s+2))"
    own = loops["study_plant"]["loops"]["own"]
    assert own["stable"]
    markdown = (tmp_path / "report.md").read_text()
    assert "Exact loop margins on the study's plant G(s) = 1/(s*(s+2))" in markdown


def test_a_bad_plant_expression_names_its_key_and_line():
    from studies.study.config import StudyFileError
    with pytest.raises(StudyFileError, match=r"line 2: plant.expression"):
        parse_study("[plant]\nexpression = \"1/(s*(s+2)\"\n")
