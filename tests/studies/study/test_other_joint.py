"""A study of someone else's joint: its report is computed from the study alone.

The study changes the geometry (psi 75 deg, r 0.04 m, k 0.25 m), the estimate (I_hat 1.2), the motion
(0.8 s moves) and names its controllers lead10, pid8 (poles of modulus 8 rad/s, zeta 0.8), syn10 and a
saved design. The report must not show any setting or name of the paper study that this study did not
set (the paper study's values are read from studies/paper.toml), and its headline must count every claim
of the catalogue, the ones the study cannot evaluate included.
"""

import json
import re

import pytest

from studies.study.claims import PAPER_CLAIMS
from studies.study.config import StudyFileError, parse_study
from studies.study.runner import run_study

OTHER_JOINT = """
[study]
title = "Another joint <script>alert(1)</script>"
seed = 3
sections = ["kinematics", "allocation", "loops", "synthesis", "sweep", "simulation", "montecarlo", "robust"]
[geometry]
psi_deg = 75.0
crank_m = 0.04
min_length_m = 0.25
[inertia]
estimate = 1.2
nominal = 1.3
[[controllers]]
name = "lead10"
kind = "analytic"
role = "h-infinity"
omega_a = 10.0
[[controllers]]
name = "pid8"
kind = "pid"
role = "servo"
pole_scale_rad_s = 8.0
zeta = 0.8
[[controllers]]
name = "syn10"
kind = "synthesis"
omega_a = 10.0
basis = 8
[[controllers]]
name = "saved"
kind = "file"
file = "{design}"
[allocation]
angles = 41
[synthesis]
omega_a = 10.0
basis_sizes = [4, 8]
epsilons = [0.1]
riccati = false
[sweep]
points = 60
frequencies = 120
simulate_points = 3
[simulation]
amplitude_rad = 0.4
move_time_s = 0.8
rate_hz = 2000.0
scenarios = ["overestimated", "underestimated"]
effects = ["ideal"]
[montecarlo]
samples = 4
executor = "serial"
controllers = ["lead10", "pid8"]
[robust]
inertia_min = 0.6
inertia_max = 2.4
methods = ["structured"]
simulate_points = 2
"""

# Settings of the paper study (studies/paper.toml and the scenarios of Section 5 at its estimate 0.71) that
# this study does not share, as they would be written in a report, and the paper study's controller names.
PAPER_VALUES = (r"\b0\.71\b", r"\b0\.36\b", r"psi = 90\b", r"\br = 0\.05\b", r"\bk = 0\.2\b", r"zeta = 0\.9\b",
                r"modulus 10 rad/s", r"\b10\.5 s\b", r"omega_a = 15\b", r"\b0\.0133333?\b", r"\b15 rad/s\b")
PAPER_NAMES = (r"(?<![\w-])hinf(?![\w-])", r"(?<![\w-])pid(?![\w-])", r"(?<![\w-])pd(?![\w-])", r"pid-no-ff",
               r"RMS hinf(?![\w-])", r"RMS pid(?![\w-])")


@pytest.fixture(scope="module")
def other_joint(tmp_path_factory):
    from hinfdesign.paper.weights import sensitivity_weight
    from hinfdesign.synthesis.problem import mixed_sensitivity_problem
    from hinfdesign.synthesis.registry import synthesize
    from studies.design_file import save_design

    folder = tmp_path_factory.mktemp("other")
    problem = mixed_sensitivity_problem("1/(1.2*s^2)", w1=sensitivity_weight(8.0))
    design = save_design(synthesize(problem, method="youla", basis_size=8), folder / "saved.json")
    config = parse_study(OTHER_JOINT.replace("{design}", str(design)), source="other.toml")
    run = run_study(config, folder / "report", progress=False)
    return config, run, folder / "report"


def test_the_report_shows_no_setting_or_name_of_the_paper_study(other_joint):
    _, _, out = other_joint
    for name in ("report.md", "report.html"):
        text = (out / name).read_text()
        text = text.split("base64,")[0] + "".join(p.split("'", 1)[-1] for p in text.split("base64,")[1:])
        for pattern in (*PAPER_VALUES, *PAPER_NAMES):
            found = [text[max(m.start() - 60, 0):m.end() + 60] for m in re.finditer(pattern, text)]
            assert not found, (name, pattern, found[:3])


def test_the_report_names_the_study_controllers_and_values(other_joint):
    _, run, out = other_joint
    markdown = (out / "report.md").read_text()
    for text in ("lead10", "pid8", "syn10", "saved", "psi = 75 deg", "r = 0.04 m", "k = 0.25 m", "zeta = 0.8",
                 "modulus 8 rad/s", "RMS lead10", "RMS pid8", "pid8-no-ff"):
        assert text in markdown, text
    montecarlo = run.results["sections"]["montecarlo"]["summary"]
    assert set(montecarlo) == {"lead10", "pid8"}
    # The sweep's simulations run at the study's rate on the study's motion, not at 1 kHz on the paper's.
    for name in ("lead10", "pid8", "syn10", "saved"):
        description = run.results["sections"]["sweep"][name]["simulated"]["description"]
        assert "Tustin at 2000 Hz" in description and "0.8 s each" in description, description


def test_the_headline_counts_every_claim(other_joint):
    _, run, out = other_joint
    claims = json.loads((out / "results.json").read_text())["claims"]
    assert {c["id"] for c in claims} == set(PAPER_CLAIMS)
    skipped = {c["id"]: c["reason"] for c in claims if c["holds"] is None}
    # The study has no controller of role "baseline": Figure 4's ordering of three designs cannot be judged.
    assert "role = \"baseline\"" in skipped["figure4_ordering"]
    held = sum(c["holds"] is True for c in claims)
    markdown = (out / "report.md").read_text()
    headline = next(line for line in markdown.splitlines()[1:] if line.strip())
    assert headline.startswith(f"**{held} of {len(PAPER_CLAIMS)} claims hold**")
    assert "not evaluated: figure4_ordering" in headline


def test_a_raw_title_stays_text_in_both_reports(other_joint):
    _, _, out = other_joint
    assert "<script>" not in (out / "report.md").read_text()
    assert "<script>" not in (out / "report.html").read_text()
    assert "&lt;script&gt;" in (out / "report.md").read_text()


def test_a_study_whose_last_section_must_fail_is_refused_before_the_first(other_joint, tmp_path):
    # The robust section simulates every controller at simulation.rate_hz; 40 Hz is below what Eq. 22 at
    # omega_a = 10 rad/s needs (the discretisation's bound), so the study is refused at the check.
    config, _, _ = other_joint
    text = config.source_text.replace('sections = ["kinematics", "allocation", "loops", "synthesis", "sweep", '
                                      '"simulation", "montecarlo", "robust"]',
                                      'sections = ["kinematics", "robust"]').replace("rate_hz = 2000.0",
                                                                                     "rate_hz = 40.0")
    bad = parse_study(text, source="bad.toml")
    with pytest.raises(StudyFileError, match=r"bad.toml, line \d+: simulation.rate_hz=40.0 cannot be used at 40 Hz "
                                             r"in section robust"):
        run_study(bad, tmp_path / "report", progress=False)
    assert not (tmp_path / "report").exists()
    assert not list(tmp_path.iterdir())  # no partial folder or lock left beside it
