"""Tests of fixed-structure robust tuning against the paper's designs and the exact worst case."""

import math

import control
import numpy as np
import pytest

from hinfdesign.paper.analytic import lead_controller
from hinfdesign.errors import InvalidArgumentError
from hinfdesign.numerics.norms import frequency_response
from hinfdesign.robust.robustness import worst_case_weighted_sensitivity
from hinfdesign.robust.structured import (control_sensitivity, default_control_sensitivity_limit, structured_controller,
                                   structured_design)

I_HAT = math.sqrt(0.2 * 1.5)  # the baselines' design inertia (geometric mean of the range)
# The paper lead's exact worst case on [0.2, 1.5] (closed form of test_robustness.lead_worst_case at rho = 1.5/I_HAT).
LEAD_BASELINE_WORST = 0.0479756995
# Grid objective and exact worst case agree after the cutting-plane rounds (the round test is 1e-7).
CUT_RTOL = 1e-6


def test_lead_structure_reproduces_eq22():
    # Eq. (22): K = I_hat omega_a^2/3, zero omega_a/3, pole 3 omega_a.
    c = structured_controller("lead", {"gain": I_HAT * 75.0, "zero": 5.0, "pole": 45.0})
    ref = lead_controller(15.0, I_HAT)
    omega = np.geomspace(0.1, 1e3, 50)
    assert frequency_response(c, omega) == pytest.approx(frequency_response(ref, omega), rel=1e-12)


def test_pid_structure_is_filtered_pid():
    kp, ki, kd, wf = 3.0, 2.0, 0.5, 40.0
    c = structured_controller("pid", [kp, ki, kd, wf])
    s = 1j * np.geomspace(0.1, 1e3, 50)
    expected = kp + ki / s + kd * s / (s / wf + 1)
    assert frequency_response(c, s.imag)[:, 0, 0] == pytest.approx(expected, rel=1e-12)


def test_control_sensitivity_matches_feedback_interconnection():
    c = lead_controller(15.0, I_HAT)
    plant = control.tf([1.0], [0.4, 0.0, 0.0])
    omega = np.geomspace(0.1, 1e3, 50)
    independent = frequency_response(c, omega)[:, 0, 0] / (1 + frequency_response(c * plant, omega)[:, 0, 0])
    assert frequency_response(control_sensitivity(c, 0.4), omega)[:, 0, 0] == pytest.approx(independent, rel=1e-9)


def test_default_gain_budget_is_the_heavy_load_lead():
    # Eq. (22) designed for I_max = 1.5 has C(inf) = 3 I_max omega_a^2; ||C S|| is at least that.
    limit = default_control_sensitivity_limit((0.2, 1.5))
    assert limit >= 3 * 1.5 * 225 * (1 - 1e-9)


def test_lead_tuning_beats_the_paper_lead_and_is_certified():
    design = structured_design((0.2, 1.5), structure="lead", starts=2)
    worst = design.worst_case
    assert worst.value < 0.5 * LEAD_BASELINE_WORST
    assert worst.piece != "unstable" and design.constraint_satisfied
    assert design.objective == pytest.approx(worst.value, rel=CUT_RTOL)
    assert design.start_objectives[0] == pytest.approx(LEAD_BASELINE_WORST, rel=1e-3)  # start: Eq. 22 itself
    assert worst.value < min(design.start_objectives)
    again = worst_case_weighted_sensitivity(design.controller, (0.2, 1.5))
    assert again.value == pytest.approx(worst.value, rel=1e-12)
    assert set(design.to_dict()["parameters"]) == {"gain", "zero", "pole"}
    assert "structured lead" in str(design)


def test_pid_tuning_is_robustly_stable_and_respects_the_budget():
    design = structured_design((0.2, 1.5), structure="pid", starts=1, max_evaluations=1500)
    assert design.worst_case.value < LEAD_BASELINE_WORST
    assert design.control_sensitivity <= design.max_control_sensitivity * (1 + 1e-6)


def test_finite_scenarios_are_a_lower_bound_of_the_interval():
    # Tuning for the two end points only: the exact worst case over the interval can only be larger.
    design = structured_design((0.2, 1.5), structure="lead", scenarios=(0.2, 1.5), starts=1)
    assert design.worst_case.value >= design.objective * (1 - 1e-9)


@pytest.mark.parametrize("kwargs,name", [
    ({"structure": "lqr"}, "structure"), ({"starts": 0}, "starts"), ({"scenarios": ()}, "scenarios"),
    ({"max_control_sensitivity": -1.0}, "max_control_sensitivity"), ({"box_decades": 0}, "box_decades"),
])
def test_bad_options(kwargs, name):
    with pytest.raises(InvalidArgumentError, match=f"^{name}="):
        structured_design((0.2, 1.5), **kwargs)


def test_bad_parameters():
    with pytest.raises(InvalidArgumentError, match="^parameters="):
        structured_controller("lead", [1.0, -2.0, 3.0])
