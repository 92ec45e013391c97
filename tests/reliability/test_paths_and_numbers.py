"""Paths with a NUL byte, --save checked before synthesis, negative numbers in e-notation, a zero controller.

A NUL byte cannot be in a file name on any system: every path flag refuses it at once, by name. ``--save``
is checked before the synthesis runs (a write that would fail must not cost the design). A negative
number in e-notation (``-5e2``) is a value, not an unknown option. ``analyze --controller 0`` has an exact
answer: with C = 0 the loop is open, chi = p (the plant's denominator), S = 1 and T = 0.
"""

from __future__ import annotations

import pytest

from studies.study.config import PAPER_STUDY_PATH
from tests.reliability.harness import assert_refused, run

NUL = "a\x00b"

NUL_PATHS = {
    "synth --save": ["synth", "--save", NUL],
    "analyze --controller-file": ["analyze", "--controller-file", NUL],
    "design --controller-file": ["design", "--controller-file", NUL],
    "simulate --controller-file": ["simulate", "--controller-file", NUL, "--duration", "0.01"],
    "sweep --controller-file": ["sweep", "--controller-file", NUL, "--points", "2", "--frequencies", "10"],
    "simulate --out": ["simulate", "--duration", "0.01", "--out", NUL],
    "sweep --out": ["sweep", "--points", "2", "--frequencies", "10", "--out", NUL],
    "run --out": ["run", str(PAPER_STUDY_PATH), "--out", NUL],
    "allocate --angles": ["allocate", "--angles", NUL],
    "simulate --csv": ["simulate", "--trajectory", "csv", "--csv", NUL, "--duration", "0.01"],
}


@pytest.mark.parametrize("kind", sorted(NUL_PATHS))
def test_nul_byte_in_a_path_is_refused_by_its_flag(kind, capsys):
    flag = kind.split()[1]
    answer = run(NUL_PATHS[kind], capsys)
    assert_refused(answer, flag)
    assert "NUL" in answer.err


def test_allocate_out_with_a_nul_byte_is_refused(tmp_path, capsys):
    angles = tmp_path / "a.csv"
    angles.write_text("angle,torque\n0.1,1\n")
    assert_refused(run(["allocate", "--angles", str(angles), "--out", f"{tmp_path}/{NUL}"], capsys), "--out")


@pytest.mark.parametrize("place", ["NUL", "file as parent", "directory", "unwritable"])
def test_save_is_checked_before_the_synthesis_runs(place, tmp_path, capsys, monkeypatch):
    """The synthesis is replaced by a failure: a refusal naming --save shows it never started."""
    from hinfdesign.synthesis import registry
    from tests.reliability.harness import UNWRITABLE

    def must_not_run(*args, **kwargs):
        raise AssertionError("synthesis ran before --save was checked")

    monkeypatch.setattr(registry, "synthesize", must_not_run)
    afile = tmp_path / "afile"
    afile.write_text("")
    target = {"NUL": f"{tmp_path}/{NUL}", "file as parent": str(afile / "d.json"), "directory": str(tmp_path),
              "unwritable": UNWRITABLE}[place]
    assert_refused(run(["synth", "--save", target], capsys), "--save")


def test_save_into_folders_yet_to_be_made_is_accepted(tmp_path, capsys):
    """save_design creates missing folders, so the check accepts them (the nearest existing one is writable)."""
    target = tmp_path / "new" / "deeper" / "d.json"
    answer = run(["synth", "--method", "analytic", "--save", str(target), "--json"], capsys)
    assert answer.status == 0, answer.err
    assert target.is_file()


@pytest.mark.parametrize("text", ["-5e2", "-5E2", "-5e+2", "-.5e3", "-5.0e2", "-500"])
def test_negative_numbers_in_e_notation_are_values(text, capsys):
    """allocate --fmin -5e2 is --fmin -500: the same inf-norm forces as the plain spelling."""
    argv = ["allocate", "--angle", "0.3", "--torque", "40", "--method", "inf-norm", "--fmax", "500", "--json"]
    plain = run([*argv, "--fmin", "-500"], capsys)
    spelled = run([*argv, "--fmin", text], capsys)
    assert spelled.status == 0, spelled.err
    assert spelled.json()["forces"] == plain.json()["forces"]


def test_a_negative_angle_and_torque_in_e_notation(capsys):
    """tau = J^T f (Eq. 6) holds for the minimum 2-norm forces of a torque -2e1 at the angle -1e-1."""
    answer = run(["allocate", "--angle", "-1e-1", "--torque", "-2e1", "--json"], capsys)
    assert answer.status == 0, answer.err
    payload = answer.json()
    jac, forces = payload["jacobian"], payload["forces"]
    assert jac[0] * forces[0] + jac[1] * forces[1] == pytest.approx(-20.0, rel=1e-12)


@pytest.mark.parametrize("plant, stable, poles", [("1/(s^2+1)", False, [(0.0, 1.0), (0.0, -1.0)]),
                                                  ("1/(s+1)", True, [(-1.0, 0.0)]),
                                                  ("(s+3)/((s+1)*(s+2))", True, [(-1.0, 0.0), (-2.0, 0.0)])])
def test_a_zero_controller_is_answered(plant, stable, poles, capsys):
    """C = 0: chi = den G, so the loop is stable iff the plant is and its poles are the plant's; S = 1, T = 0."""
    answer = run(["analyze", "--plant", plant, "--controller", "0", "--json"], capsys)
    assert answer.status == 0, answer.err
    payload = answer.json()
    assert payload["stable"] is stable
    got = sorted((round(p["re"], 12), round(p["im"], 12)) for p in payload["closed_loop_poles"])
    assert got == sorted(poles)
    if stable:
        assert payload["peak_sensitivity"] == 1.0 and payload["peak_complementary"] == 0.0
        assert payload["stable_gain_intervals"] == [[0.0, "inf"]] and payload["phase_margin_deg"] == "inf"
    else:
        assert payload["peak_sensitivity"] == "inf" and payload["stable_gain_intervals"] == []
