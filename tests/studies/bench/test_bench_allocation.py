"""``jointdesign bench allocation`` runs and reports every solver side by side (no speed asserted here)."""

import json

from studies.cli.main import main


def test_bench_payload(capsys):
    code = main(["bench", "allocation", "--batch", "2000", "--small", "10", "--repeats", "1", "--json"])
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out["speedup_vs_cvxpy"]) == set(out["allocations_per_s"])
    assert out["speedup_vs_cvxpy"]["cvxpy re-solve m=2"] == 1.0
    # agreement with the reference: the tolerance of tests/allocation/cases.py
    assert max(out["worst_relative_disagreement_with_clarabel"].values()) < 1e-6


def test_bench_reports_the_public_path_over_the_solver(capsys):
    """The ratio is the two timings' quotient, as printed beside them (no speed asserted)."""
    main(["bench", "allocation", "--batch", "2000", "--small", "10", "--repeats", "1", "--json"])
    out = json.loads(capsys.readouterr().out)
    rates = out["allocations_per_s"]
    assert out["public_over_solver_m2"] == rates["nullspace m=2 (solver)"] / rates["allocate m=2 (validation+solver)"]
