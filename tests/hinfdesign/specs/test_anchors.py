"""Tests of the anchors: the best PID (Eqs. 12-17) and lead (Eq. 22) under peak |S| <= S_max over the interval.

Reference values: the margin of each returned design by an independent brute-force sweep
(python-control closed loops on an inertia x frequency grid), the RMS errors by
``control.forced_response`` of each inertia's error transfer function, and optimality by
neighbouring designs (a slightly larger bandwidth must break the bound, a smaller one track
worse, another feedforward track worse at the same feedback). Issue 18's measurements give
the scale of the answer: the margin bound peak |S| <= 2 is met by the PID near 22 rad/s
(1.97 quoted at 22) and the lead near omega_a = 20.
"""

import control
import numpy as np
import pytest

from hinfdesign.errors import InfeasibleDesignError, InvalidArgumentError
from hinfdesign.paper.analytic import lead_controller
from hinfdesign.specs.anchors import best_lead, best_pid, pid_anchor_feedback
from hinfdesign.specs.design_model import DesignModel
from hinfdesign.specs.interval_margin import margin_over_interval
from hinfdesign.specs.tracking import tracking_errors

from tests.hinfdesign.specs.helpers import brute_force_peaks, quintic_move, servo_pid

MODEL = DesignModel(0.2, 1.5)
T, R = quintic_move()
INERTIAS = (0.2, 0.55, 1.0, 1.5)
SWEEP_INERTIAS = np.concatenate([np.linspace(0.2, 1.5, 60), np.geomspace(0.2, 1.5, 10)])


def certified_by_sweep(design):
    near_peak = np.linspace(0.98, 1.02, 200) * design.margin.sensitivity.frequency
    omega = np.concatenate([np.geomspace(0.1, 1e4, 2000), near_peak])
    sweep_s, _ = brute_force_peaks(MODEL, design.feedback, SWEEP_INERTIAS, omega)
    assert design.margin.robustly_stable
    assert sweep_s <= design.max_sensitivity * (1 + 1e-9)
    assert design.margin.sensitivity.certificate <= design.max_sensitivity * (1 + 1e-9)
    assert sweep_s == pytest.approx(design.margin.peak_sensitivity, rel=1e-4)


def direct_rms(design):
    return [np.sqrt(np.mean(control.forced_response(MODEL.tracking_error(
        design.feedback, inertia=i, feedforward_inertia=design.feedforward_inertia), T=T, U=R).outputs ** 2))
        for i in INERTIAS]


@pytest.fixture(scope="module")
def lead():
    return best_lead(MODEL, T, R, inertias=INERTIAS)


@pytest.fixture(scope="module")
def pid():
    return best_pid(MODEL, T, R, inertias=INERTIAS, damping_bounds=(0.9, 0.9))


def test_best_lead_sits_on_the_margin_bound(lead):
    omega_a = lead.parameters["omega_a"]
    assert 19.0 < omega_a < 22.0  # issue 18: omega_a = 20 under peak |S| <= 2
    certified_by_sweep(lead)
    assert lead.feedforward_inertia == MODEL.inertia_est  # the paper's feedforward (Section 5)
    assert np.allclose(lead.tracking.rms, direct_rms(lead), rtol=1e-7)
    above = margin_over_interval(MODEL, lead_controller(omega_a * 1.001, MODEL.inertia_est), certify=False)
    assert above.peak_sensitivity > 2.0
    below = tracking_errors(MODEL, lead_controller(omega_a * 0.97, MODEL.inertia_est), T, R, inertias=INERTIAS,
                            feedforward_inertia=MODEL.inertia_est)
    assert below.worst_rms > lead.worst_rms


def test_best_pid_at_the_paper_damping(pid):
    scale = pid.parameters["pole_scale"]
    assert 21.0 < scale < 23.0  # issue 18: peak |S| 1.97 at 22 rad/s on its model (this one: 2.002)
    certified_by_sweep(pid)
    assert np.allclose(pid.tracking.rms, direct_rms(pid), rtol=1e-7)
    above = margin_over_interval(MODEL, pid_anchor_feedback(scale * 1.001, 0.9, MODEL.inertia_est), certify=False)
    assert above.peak_sensitivity > 2.0
    for i_ff in (0.98 * pid.feedforward_inertia, 1.02 * pid.feedforward_inertia, MODEL.inertia_est):
        other = tracking_errors(MODEL, pid.feedback, T, R, inertias=INERTIAS, feedforward_inertia=i_ff)
        assert other.worst_rms > pid.worst_rms
    slower = tracking_errors(MODEL, pid_anchor_feedback(0.97 * scale, 0.9, MODEL.inertia_est), T, R,
                             inertias=INERTIAS)
    assert slower.worst_rms > pid.worst_rms


def test_pid_feedback_is_the_servo_design_of_eqs_12_to_17(pid):
    expected = servo_pid(pid.parameters["pole_scale"], MODEL.inertia_est).controller
    omega = np.geomspace(0.1, 1e3, 50)
    assert np.allclose(control.frequency_response(pid.feedback, omega).complex,
                       control.frequency_response(expected, omega).complex, rtol=1e-12)


def test_tuning_the_damping_does_no_worse_than_the_paper_damping(pid):
    tuned = best_pid(MODEL, T, R, inertias=INERTIAS, damping_bounds=(0.8, 1.0), damping_tol=0.01)
    assert tuned.worst_rms <= pid.worst_rms
    certified_by_sweep(tuned)


def test_joint_controller_carries_the_feedforward_inertia(pid):
    controller = pid.joint_controller()
    assert controller.inertia_est == pid.feedforward_inertia and controller.feedforward
    assert controller.feedback is pid.feedback


def test_unreachable_bound_and_bad_bound():
    with pytest.raises(InfeasibleDesignError, match="start"):
        best_lead(MODEL, T, R, inertias=INERTIAS, max_sensitivity=1.05)
    with pytest.raises(InvalidArgumentError, match="max_sensitivity"):
        best_pid(MODEL, T, R, max_sensitivity=1.0)
    with pytest.raises(InvalidArgumentError, match="damping_bounds"):
        best_pid(MODEL, T, R, damping_bounds=(0.9, 1.2))
