"""Tests of ``jointdesign simulate`` (CLI contract, files, bad input exits 2 naming the argument)."""

import json

import pytest

from studies.cli.main import main

REQUIRED = ("rms_error_rad", "max_error_rad", "peak_forces_N", "saturated_fraction", "stable", "samples")


def _run(argv, capsys):
    status = main(argv)
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def test_json_payload_and_files(tmp_path, capsys):
    status, out, _ = _run(["simulate", "--controller", "pid", "--scenario", "underestimated", "--duration", "2",
                           "--out", str(tmp_path), "--json"], capsys)
    assert status == 0
    payload = json.loads(out)
    assert all(k in payload for k in REQUIRED)
    assert payload["samples"] == 2000 and payload["inertia_est"] == 0.2 and payload["inertia"] == 0.71
    assert "I_hat = 0.2" in payload["scenario"]["reading"]
    header = (tmp_path / "timeseries.csv").read_text().splitlines()[0]
    assert header.split(",")[:4] == ["time_s", "reference_rad", "angle_rad", "error_rad"]
    assert (tmp_path / "timeseries.png").stat().st_size > 10_000


def test_diverging_run_is_reported_not_nan(capsys):
    status, out, _ = _run(["simulate", "--controller", "pid", "--inertia", "8", "--inertia-est", "0.71",
                           "--actuator", "ideal", "--json"], capsys)
    payload = json.loads(out)  # strict JSON: inf is written as "inf", never NaN
    # I/I_hat = 11.3 is outside the PID's stable ratios (0, 7.84): the loop's poles say unstable, the run diverges
    assert status == 0 and payload["stable"] is False and payload["verdict"] == "unstable"
    assert payload["error_verdict"] == "diverged" and payload["sampled_loop_spectral_radius"] > 1
    assert payload["rms_error_rad"] == "inf" and payload["divergence_time_s"] > 0


@pytest.mark.parametrize("argv, name", [
    (["--scenario", "bogus"], "scenario"),
    (["--controller", "lqr"], "--controller"),
    (["--inertia", "-0.5"], "--inertia"),
    (["--duration", "-1"], "duration"),
    (["--trajectory", "sine", "--amplitude", "2.5"], "trajectory"),
    (["--rate", "40"], "rate"),
    (["--trajectory", "csv", "--csv", "/nonexistent.csv"], "csv"),
])
def test_bad_input_exits_2_naming_the_argument(argv, name, capsys):
    status, _, err = _run(["simulate", *argv, "--json"], capsys)
    assert status == 2
    assert name in err and len(err.strip().splitlines()) == 1
