"""Tests of ``jointdesign montecarlo`` (JSON, files, bad input)."""

import json

from studies.cli.main import main


def test_json_and_files(tmp_path, capsys):
    status = main(["montecarlo", "--samples", "6", "--duration", "2", "--executor", "serial", "--chunk-size", "3",
                   "--no-progress", "--out", str(tmp_path), "--json"])
    payload = json.loads(capsys.readouterr().out)
    assert status == 0 and payload["samples"] == 6
    assert set(payload["summary"]) == {"hinf", "pid"}
    assert (tmp_path / "samples.csv").read_text().count("\n") == 7
    assert (tmp_path / "montecarlo.png").exists()


def test_bad_executor_and_scheduler(capsys):
    assert main(["montecarlo", "--samples", "2", "--executor", "mpi"]) == 2
    assert "--executor" in capsys.readouterr().err
    assert main(["montecarlo", "--samples", "2", "--executor", "serial", "--scheduler", "tcp://x:1"]) == 2
    assert "scheduler" in capsys.readouterr().err
