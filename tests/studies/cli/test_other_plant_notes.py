"""A design made for its own plant says so, in one note, wherever a command runs it on the joint (issue 22:
"nothing runs a design on a plant it was not designed for without saying so")."""

import control
import pytest

from hinfdesign.synthesis.problem import mixed_sensitivity_problem
from studies.cli.main import main
from studies.design_file import save_controller


@pytest.fixture(scope="module")
def motor_design(tmp_path_factory):
    # C = 10 on G = 1/(s (s + 2)): s^2 + 2 s + 10 is Hurwitz, so the file certifies (a finite gamma)
    path = tmp_path_factory.mktemp("motor") / "motor.json"
    problem = mixed_sensitivity_problem("1/(s*(s+2))", w1="(s/2+5)/(s+0.05)")
    return save_controller(path, problem, control.tf([10.0], [1.0]), method="hand")


@pytest.mark.parametrize("argv", [
    ["sweep", "--controllers", "pid", "--points", "5", "--frequencies", "20"],
    ["compare", "--controllers", "pid", "--scenarios", "overestimated"],
    ["design"],
])
def test_a_non_joint_design_on_the_joint_is_named_once(capsys, motor_design, argv):
    status = main([*argv, "--controller-file", str(motor_design), "--no-progress"] if argv[0] == "compare"
                  else [*argv, "--controller-file", str(motor_design)])
    err = capsys.readouterr().err
    assert status == 0
    assert err.count("was designed for G = 1 / (s^2 + 2 s)") == 1
