"""CLI tests of ``jointdesign robust``: strict JSON, the required fields, baselines, exit statuses."""

import json
import math

import pytest

from studies.cli.main import main
from studies.robust_study import controller_record

# The paper lead's exact worst case on [0.2, 1.5] (closed form, tests/hinfdesign/test_robustness.py).
LEAD_BASELINE_WORST = 0.0479756995


def _run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def _strict(out):
    return json.loads(out, parse_constant=lambda c: pytest.fail(f"non-strict JSON constant {c}"))


def test_structured_lead_json(capsys, tmp_path):
    saved = tmp_path / "robust.json"
    status, out, err = _run(capsys, "robust", "--inertia-range", "0.2:1.5", "--method", "structured",
                            "--structure", "lead", "--starts", "1", "--simulate-points", "0", "--save", str(saved),
                            "--json")
    assert status == 0, err
    payload = _strict(out)
    _check_saved(capsys, saved, payload)
    controller = payload["controller"]
    for key in ("num", "den", "A", "B", "C", "D"):
        assert controller[key] is not None
    assert len(controller["A"]) == 1 and len(controller["den"]) == 2  # a first-order lead
    for key in ("gamma_nominal", "worst_case_gamma", "worst_case_inertia", "stable_inertia_ratios"):
        assert key in payload
    assert 0.2 <= payload["worst_case_inertia"] <= 1.5
    assert payload["worst_case_gamma"] < LEAD_BASELINE_WORST
    lead = payload["baselines"]["lead"]
    assert lead["inertia_est"] == pytest.approx(math.sqrt(0.3))
    assert lead["worst_case_gamma"] == pytest.approx(LEAD_BASELINE_WORST, rel=1e-8)
    assert lead["gamma_nominal"] == pytest.approx(3 / 15**2, rel=1e-9)  # Eq. (21)
    pid = payload["baselines"]["pid"]
    assert pid["A"] is None and "improper" in pid["note"]  # the ideal PID of Eqs. 16-17
    assert pid["stable_inertia_ratios"][0][1] == pytest.approx(7.84)  # Routh bound (servo.py)


def _check_saved(capsys, saved, payload):
    """The saved design loads wherever --controller-file is taken; its gamma, certified on the paper's problem
    at the design's I_hat, is the study's nominal gamma (computed by robustness_analysis, another method)."""
    assert payload["saved"] == str(saved)
    record = json.loads(saved.read_text())
    assert record["gamma"] == pytest.approx(payload["gamma_nominal"], rel=1e-8)
    assert record["inertia_est"] == pytest.approx(payload["controller"]["inertia_est"], rel=1e-12)
    status, out, err = _run(capsys, "analyze", "--controller-file", str(saved), "--json")
    assert status == 0, err
    analysis = _strict(out)
    assert analysis["stable"] is True and analysis["step"] is not None
    for argv in (["design", "--controller-file", str(saved)],
                 ["simulate", "--controller-file", str(saved), "--duration", "0.5", "--actuator", "ideal"],
                 ["sweep", "--controllers", "hinf", "--controller-file", str(saved), "--points", "10"],
                 ["export", str(saved), "--rate", "1000", "--format", "json"]):
        status, _, err = _run(capsys, *argv)
        assert status == 0, (argv, err)


def test_youla_json(capsys):
    status, out, err = _run(capsys, "robust", "--inertia-range", "0.2:1.5", "--basis-size", "12",
                            "--simulate-points", "0", "--json")
    assert status == 0, err
    payload = _strict(out)
    assert payload["method"] == "youla" and payload["robustly_stable"] is True
    assert payload["worst_case_gamma"] < payload["baselines"]["lead"]["worst_case_gamma"]
    details = payload["design_details"]
    assert details["bound"] >= payload["worst_case_gamma"] * (1 - 1e-4)  # the condition is sufficient
    assert details["conservatism"] >= 1 - 1e-4


def test_tracking_record_of_a_baseline():
    from hinfdesign.paper.controllers import paper_controller

    record = controller_record(paper_controller("hinf", inertia_est=math.sqrt(0.3)), (0.2, 1.5), simulate_points=1)
    tracking = record["tracking"]
    assert tracking["inertias"] == pytest.approx([math.sqrt(0.3)])
    assert tracking["verdict"] == ["stable"] and tracking["rms_error_rad"][0] > 0


@pytest.mark.parametrize("argv,needle", [
    (["robust", "--inertia-range", "1.5:0.2"], "--inertia-range"),
    (["robust", "--inertia-range", "x"], "--inertia-range"),
    (["robust", "--inertia-range", "0.2:1.5", "--method", "mu"], "--method"),
    (["robust", "--inertia-range", "0.2:1.5", "--simulate-points", "-1"], "--simulate-points"),
    (["robust"], "--inertia-range"),
])
def test_bad_input_exits_2_with_one_line(capsys, argv, needle):
    status, out, err = _run(capsys, *argv)
    assert status == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and needle in err
