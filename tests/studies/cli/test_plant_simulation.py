"""``simulate`` on a design's own plant, ``analyze``'s step metrics, and ``--save`` on the commands that design."""

import json
import math

import control
import numpy as np
import pytest

from studies.cli.main import main

PLANT = "1/(s*(s+2))"


def _run(capsys, *argv):
    status = main(list(argv))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def _json(capsys, *argv):
    status, out, err = _run(capsys, *argv, "--json")
    assert status == 0, err
    return json.loads(out)


@pytest.fixture(scope="module")
def lead_design(tmp_path_factory):
    """A design file for G = 1/(s (s + 2)) with the lead C = 10 (s + 1)/(s/20 + 1), certified on W1 alone."""
    from hinfdesign.synthesis.problem import mixed_sensitivity_problem
    from hinfdesign.synthesis.tf_expression import parse_tf
    from studies.design_file import save_controller

    problem = mixed_sensitivity_problem(parse_tf(PLANT), w1=parse_tf("(s/2+5)/(s+0.05)"))
    path = tmp_path_factory.mktemp("lead") / "lead.json"
    return save_controller(path, problem, parse_tf("10*(s+1)/(s/20+1)"), method="hand")


def test_a_design_runs_on_its_own_plant_with_step_metrics(capsys, lead_design, tmp_path):
    out = _json(capsys, "simulate", "--controller-file", str(lead_design), "--out", str(tmp_path))
    assert out["plant"] == {"num": [1.0], "den": [1.0, 2.0, 0.0]} and out["verdict"] == "stable"
    # The sampled step's metrics come near the continuous loop's (1 kHz, crossover 9 rad/s: within 2 %).
    for key in ("rise_time_s", "settling_time_s"):
        assert out["step"][key] == pytest.approx(out["continuous_step"][key], rel=2e-2)
    assert out["step"]["final_value"] == pytest.approx(1.0, rel=1e-9)  # type-1 loop
    header = (tmp_path / "timeseries.csv").read_text().splitlines()[0]
    assert header == "time_s,reference,output,control,error"
    assert (tmp_path / "timeseries.png").stat().st_size > 10_000


def test_saturation_bounds_the_control(capsys, lead_design):
    out = _json(capsys, "simulate", "--controller-file", str(lead_design), "--u-max", "5", "--duration", "3")
    assert out["peak_control"] == pytest.approx(5.0) and out["saturated_fraction"] > 0


@pytest.mark.parametrize("trajectory", ["ramp", "sine"])
def test_other_references_run(capsys, lead_design, trajectory):
    out = _json(capsys, "simulate", "--controller-file", str(lead_design), "--trajectory", trajectory,
                "--duration", "2", "--noise", "1e-3", "--disturbance", "0.1")
    assert out["verdict"] == "stable" and out["step"] is None and math.isfinite(out["rms_error"])


def test_another_plant_is_said_in_one_note(capsys, lead_design):
    status, _, err = _run(capsys, "simulate", "--controller-file", str(lead_design), "--plant", "1/(s*(s+3))",
                          "--duration", "1")
    assert status == 0
    notes = [line for line in err.splitlines() if "designed for" in line]
    assert len(notes) == 1 and "1 / (s^2 + 2 s)" in notes[0] and "1/(s*(s+3))" in notes[0]


def test_unstable_plant_loop_at_rest_is_called_unstable(capsys):
    """The lead of Eq. 22 on -1/(0.71 s^2) (the sign flipped): an independent check by python-control finds the
    c2d loop's poles outside the unit circle; with the reference at rest every signal is 0."""
    from hinfdesign.paper.controllers import paper_controller

    lead = paper_controller("hinf").feedback
    plant = control.tf([-1.0], [0.71, 0.0, 0.0])
    loop = control.feedback(control.c2d(control.ss(plant), 1e-3, "zoh") * control.c2d(control.ss(lead), 1e-3,
                                                                                      "tustin"), 1)
    assert np.max(np.abs(control.poles(loop))) > 1
    out = _json(capsys, "simulate", "--controller", "hinf", "--plant=-1/(0.71*s^2)", "--amplitude", "0",
                "--duration", "1")
    assert out["verdict"] == "unstable" and out["stable"] is False and out["rms_error"] == 0.0


def test_unstable_joint_at_rest_is_called_unstable(capsys):
    """PID at I/I_hat = 8/0.71 = 11.3, outside its stable ratios (0, 7.84) (Routh, hinfdesign/paper/servo.py);
    the reference at rest leaves the error at 0, so only the loop can tell."""
    out = _json(capsys, "simulate", "--controller", "pid", "--inertia", "8", "--actuator", "ideal",
                "--trajectory", "step", "--amplitude", "0", "--duration", "1")
    assert out["linear_stable"] is False
    assert out["verdict"] == "unstable" and out["stable"] is False and out["error_verdict"] == "stable"


def test_analyze_step_metrics_match_the_second_order_closed_form(capsys):
    """G = 4/(s (s + 1.2)), C = 1: wn = 2, zeta = 0.3, overshoot exp(-pi zeta/sqrt(1 - zeta^2)) at pi/wd."""
    out = _json(capsys, "analyze", "--plant", "4/(s*(s+1.2))", "--controller", "1")
    zeta, wn = 0.3, 2.0
    assert out["step"]["overshoot_percent"] == pytest.approx(100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2)),
                                                             rel=1e-8)
    assert out["step"]["peak_time_s"] == pytest.approx(math.pi / (wn * math.sqrt(1 - zeta**2)), rel=1e-8)


def test_design_save_then_analyze(capsys, tmp_path):
    path = tmp_path / "lead.json"
    saved = _json(capsys, "design", "--controller", "hinf", "--inertia-est", "0.5", "--save", str(path))
    assert saved["saved"] == str(path)
    out = _json(capsys, "analyze", "--controller-file", str(path))
    assert out["plant"]["den"] == [0.5, 0.0, 0.0]
    assert json.loads(path.read_text())["gamma"] == pytest.approx(3 / 15**2, rel=1e-7)   # gamma* of Eq. 21
    assert out["phase_margin_deg"] == pytest.approx(math.degrees(math.atan(4 / 3)), rel=1e-9)   # Sec. 4
    run = _json(capsys, "simulate", "--controller-file", str(path), "--duration", "0.5", "--actuator", "ideal")
    assert run["plant"] == "joint" and run["inertia"] == 0.5 and run["inertia_est"] == 0.5  # its own joint


@pytest.mark.parametrize("argv, flag", [
    (["design", "--controller", "pid", "--save", "{tmp}/x.json"], "--save"),
    (["design", "--save", "/nonexistent-dir/x.json"], "--save"),
    (["robust", "--inertia-range", "0.2:1.5", "--save", "/nonexistent-dir/x.json"], "--save"),
    (["simulate", "--plant", PLANT, "--controller", "pid"], "--controller"),
    (["simulate", "--plant", PLANT, "--scenario", "nominal"], "--scenario"),
    (["simulate", "--plant", PLANT, "--joint"], "--joint"),
    (["simulate", "--controller", "pid", "--u-max", "3"], "--u-max"),
    (["simulate", "--plant", "s^2/(s+1)"], "--plant"),
])
def test_bad_input_exits_2_before_computing(capsys, tmp_path, argv, flag):
    status, _, err = _run(capsys, *(a.replace("{tmp}", str(tmp_path)) for a in argv))
    assert status == 2 and flag in err and len(err.strip().splitlines()) == 1


def test_csv_reference_is_the_tabulated_signal(capsys, lead_design, tmp_path):
    """A CSV of a constant 0.5 from t = 0: the type-1 loop settles at 0.5 (its DC gain is 1; its slowest
    closed-loop pole -0.905 leaves e^(-0.905 * 30) ~ 1e-12 of the step after 30 s)."""
    path = tmp_path / "ref.csv"
    path.write_text("time,angle\n" + "".join(f"{t},0.5\n" for t in (0.0, 5.0, 10.0, 20.0, 30.0)))
    out = _json(capsys, "simulate", "--controller-file", str(lead_design), "--trajectory", "csv", "--csv", str(path),
                "--out", str(tmp_path / "run"))
    rows = (tmp_path / "run" / "timeseries.csv").read_text().splitlines()
    last = [float(v) for v in rows[-1].split(",")]
    assert out["duration_s"] == 30.0 and last[1] == 0.5 and last[2] == pytest.approx(0.5, rel=1e-6)


def test_a_design_made_for_a_rate_runs_at_it(capsys, lead_design, tmp_path):
    record = json.loads(lead_design.read_text())
    record["rate_hz"] = 2000.0
    path = tmp_path / "at2k.json"
    path.write_text(json.dumps(record))
    out = _json(capsys, "simulate", "--controller-file", str(path), "--duration", "0.5")
    assert out["rate_hz"] == 2000.0 and out["samples"] == 1000
    assert _json(capsys, "simulate", "--controller-file", str(path), "--duration", "0.5", "--rate", "500")[
        "samples"] == 250
