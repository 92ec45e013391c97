"""Tests of ``jointdesign sweep`` (JSON contract, files, exact intervals, bad input)."""

import json

import pytest

from studies.cli.main import main


def test_linear_and_simulated_sweep(tmp_path, capsys):
    status = main(["sweep", "--controllers", "hinf,pid", "--points", "101", "--simulate", "--sim-points", "3",
                   "--ratio-min", "0.5", "--ratio-max", "12", "--duration", "8", "--actuator", "ideal",
                   "--out", str(tmp_path), "--json"])
    payload = json.loads(capsys.readouterr().out)
    assert status == 0
    pid = payload["controllers"]["pid"]
    assert len(pid["ratios"]) == 101 and len(pid["phase_margin_deg"]) == 101
    assert pid["stable_inertia_ratios"][0][1] == pytest.approx(7.84)  # 1/(1 + 2 zeta)^2 inverted, zeta = 0.9
    assert all(s == (r < 7.84) for r, s in zip(pid["ratios"], pid["stable"]))
    # simulated at 0.5, sqrt(6) and 12: the last is beyond the PID's interval
    assert pid["simulated_stable"] == [True, True, False] and pid["rms_error_rad"][2] == "inf"
    assert all(payload["controllers"]["hinf"]["simulated_stable"])
    assert {p.name for p in tmp_path.iterdir()} == {"sweep.csv", "sweep.png", "simulated.csv"}


@pytest.mark.parametrize("argv, name", [(["--controllers", "hinf,lqr"], "--controllers"),
                                        (["--ratio-min", "5", "--ratio-max", "2"], "ratio-max"),
                                        (["--ratio-min", "-1"], "--ratio-min")])
def test_bad_input(argv, name, capsys):
    assert main(["sweep", *argv, "--json"]) == 2
    assert name in capsys.readouterr().err
