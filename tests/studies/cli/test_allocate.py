"""``jointdesign allocate`` end to end, through studies.cli.main."""

import csv
import json

import numpy as np
import pytest

from allocation import DEFAULT_GEOMETRY
from studies.cli.main import main


def _run(capsys, *argv):
    code = main(["allocate", *argv, "--json"])
    out = capsys.readouterr()
    return code, (json.loads(out.out) if code == 0 else out.err)


@pytest.mark.parametrize("method", ["two-norm", "inf-norm", "one-norm", "qp", "lp"])
def test_point_produces_demanded_torque(capsys, method):
    code, out = _run(capsys, "--angle", "0.3", "--torque", "10", "--method", method, "--fmin", "-510", "--fmax", "510")
    assert code == 0
    J = DEFAULT_GEOMETRY.jacobian(0.3)  # Eq. 7
    np.testing.assert_allclose(out["jacobian"], J)
    assert float(np.dot(J, out["forces"])) == pytest.approx(10.0, rel=1e-9)  # Eq. 6
    assert out["saturated"] is False and out["torque_error"] == pytest.approx(0, abs=1e-8)
    assert out["solver"] == ("daqp" if method in ("qp", "lp") else "nullspace")


def test_saturated_reported(capsys):
    code, out = _run(capsys, "--angle", "0.3", "--torque", "1000", "--fmin", "-510", "--fmax", "510")
    assert code == 0 and out["saturated"] is True and out["torque_error"] < 0


def test_blend_and_preload(capsys):
    code, out = _run(capsys, "--angle", "0.5", "--torque", "5", "--blend", "0.5", "--preload", "50")
    assert code == 0
    J = DEFAULT_GEOMETRY.jacobian(0.5)
    assert float(np.dot(J, out["forces"])) == pytest.approx(5.0, rel=1e-9)


def test_trajectory_csv(tmp_path, capsys):
    src, dst = tmp_path / "traj.csv", tmp_path / "forces.csv"
    with open(src, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["angle", "torque"])
        for g, t in [(-0.5, 3.0), (0.0, -2.0), (1.0, 60.0)]:
            w.writerow([g, t])
    code, out = _run(capsys, "--angles", str(src), "--out", str(dst), "--fmin", "-510", "--fmax", "510")
    assert code == 0 and out["samples"] == 3 and out["saturated"] == 1  # 60 N m exceeds 510 (|j1| + |j2|)
    rows = list(csv.DictReader(open(dst)))
    assert [int(r["saturated"]) for r in rows] == [0, 0, 1]


@pytest.mark.parametrize("argv", [["--angle", "9", "--torque", "1"], ["--angle", "0.1"],
                                  ["--angle", "0.1", "--torque", "1", "--fmin", "5", "--fmax", "1"],
                                  ["--angle", "0.1", "--torque", "1", "--psi", "0"],
                                  ["--angles", "/nonexistent.csv"]])
def test_bad_input_one_line_exit_2(capsys, argv):
    code, err = _run(capsys, *argv)
    assert code == 2 and err.count("\n") == 1 and err.startswith("jointdesign: error:")
