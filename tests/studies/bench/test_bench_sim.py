"""Smoke test of ``jointdesign bench sim``: the payload's structure (no timing is asserted)."""

import json

from studies.cli.main import main


def test_sweep_case_payload(capsys):
    assert main(["bench", "sim", "--cases", "sweep", "--ratios", "50", "--reference-ratios", "3",
                 "--repeats", "1", "--json"]) == 0
    case = json.loads(capsys.readouterr().out)["cases"]["sweep"]
    assert set(case["timings"]) == {"vectorised", "python-control"}
    assert case["reference_extrapolated"] is True and case["target_s"] == 1.0
