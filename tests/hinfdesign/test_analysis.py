"""Tests of the exact loop analysis against Routh-Hurwitz by hand and an independent margin routine."""

import math

import control
import numpy as np
import pytest

from hinfdesign.analysis import (analyze_loop, loop_response, phase_margin, stable_gain_intervals,
                                 stable_inertia_intervals)
from hinfdesign.paper.controllers import paper_controller
from hinfdesign.errors import InvalidArgumentError


def test_third_order_interval_by_routh():
    # s^3 + 3 s^2 + 2 s + g: Routh gives 3 * 2 > g > 0, so g in (0, 6).
    ((lo, hi),) = stable_gain_intervals([1, 3, 2, 0], [1])
    assert lo == 0.0 and hi == pytest.approx(6.0, rel=1e-9)


def test_lower_bounded_interval_by_routh():
    # s^3 + g (s^2 + 2 s + 1): stable iff g * 2 g > g, i.e. g > 1/2.
    (interval,) = stable_gain_intervals([1, 0, 0, 0], [1, 2, 1])
    assert interval[0] == pytest.approx(0.5) and interval[1] == math.inf


def test_never_stable():
    # s^2 + g: roots +-j sqrt(g) for every g > 0.
    assert stable_gain_intervals([1, 0, 0], [1]) == ()


def test_pid_stable_ratios_by_routh():
    # rho s^3 + Kt_d s^2 + Kt_p s + Kt_i (rho = I/I_hat): stable iff rho < Kt_d Kt_p / Kt_i.
    pid = paper_controller("pid")
    design = pid.design
    ((lo, hi),) = analyze_loop(pid).stable_inertia_ratios
    assert lo == 0.0 and hi == pytest.approx(design.kd * design.kp / design.ki, rel=1e-9)


def test_pid_stable_inertias_by_routh():
    # I s^3 + I_hat (Kt_d s^2 + Kt_p s + Kt_i): stable iff I < I_hat Kt_d Kt_p / Kt_i (in kg m^2).
    pid = paper_controller("pid", inertia_est=0.5)
    design = pid.design
    ((lo, hi),) = stable_inertia_intervals(pid)
    assert lo == 0.0 and hi == pytest.approx(0.5 * design.kd * design.kp / design.ki, rel=1e-9)


@pytest.mark.parametrize("name", ["hinf", "pd", "pid"])
@pytest.mark.parametrize("inertia", [0.2, 0.36, 0.71, 1.5])
def test_phase_margin_matches_python_control(name, inertia):
    # Independent routine: python-control's stability_margins on a dense evaluation.
    controller = paper_controller(name)
    analysis = analyze_loop(controller, inertia=inertia)
    loop = controller.feedback * control.tf([1.0], [inertia, 0.0, 0.0])
    _, pm, _, _, wpc, _ = control.stability_margins(loop, returnall=False)
    assert analysis.phase_margin_deg == pytest.approx(pm, abs=1e-3)


def test_pid_gain_margins():
    analysis = analyze_loop(paper_controller("pid"))
    design = paper_controller("pid").design
    assert analysis.gain_margin == math.inf
    assert analysis.gain_margin_lower == pytest.approx(design.ki / (design.kd * design.kp), rel=1e-9)
    assert analysis.gain_margin_lower_db == pytest.approx(-17.886, abs=1e-3)


def test_unstable_inertia_is_reported():
    pid = paper_controller("pid")
    analysis = analyze_loop(pid, inertia=0.71 * 10)  # rho = 10 > 7.84
    assert not analysis.stable and analysis.peak_sensitivity == math.inf
    assert max(p.real for p in analysis.closed_loop_poles) > 0


def test_figure4_ordering_below_crossover():
    # Figure 4 / Section 4.2: the H-infinity design has the largest |S| of the three.
    omega = np.geomspace(0.01, 15.0, 200)
    mags = {n: np.abs(loop_response(paper_controller(n), 0.71, omega).sensitivity) for n in ("hinf", "pd", "pid")}
    assert np.all(mags["hinf"] > mags["pd"]) and np.all(mags["pd"] > mags["pid"])


def test_bad_inertia():
    with pytest.raises(InvalidArgumentError, match="^inertia="):
        analyze_loop(paper_controller("hinf"), inertia=-1.0)


def test_phase_margin_without_crossover():
    assert phase_margin([0.5], [1.0, 1.0])[0] == math.inf


@pytest.mark.parametrize("name", ["hinf", "pid", "pd"])
@pytest.mark.parametrize("inertia_est", [1e-140, 1e-20, 1e20, 1e140])
def test_loop_figures_do_not_depend_on_the_units_of_the_inertia(name, inertia_est):
    # Every paper controller is proportional to I_hat (Eqs. 12-17, 22), so with I = I_hat the loop
    # L = C/(I_hat s^2) is the same for every I_hat: its margins and peaks must be too.
    reference = analyze_loop(paper_controller(name, inertia_est=1.0))
    scaled = analyze_loop(paper_controller(name, inertia_est=inertia_est))
    for key in ("peak_sensitivity", "peak_complementary", "phase_margin_deg", "crossover_rad_s"):
        assert getattr(scaled, key) == pytest.approx(getattr(reference, key), rel=1e-9), key


# C = (b2 s^2 + b1 s + b0)/(s^2 + a1 s) on 1/(I s^2): chi = I s^4 + I a1 s^3 + b2 s^2 + b1 s + b0. The
# quartic's Routh conditions are a1 b2 > b1 (free of I) and I a1 b2 b1 > I b1^2 + I^2 a1^2 b0, i.e.
# I < b1 (a1 b2 - b1) / (a1^2 b0); with a1 = 100, b2 = 10, b1 = 20, b0 = 5 that is 20 * 980 / 50000 = 0.392.
FILTERED_PID = control.tf([10.0, 20.0, 5.0], [1.0, 100.0, 0.0])
ROUTH_INERTIA_LIMIT = 0.392


@pytest.mark.parametrize("as_state_space", [False, True])
def test_lti_controller_stable_ratios_by_routh(as_state_space):
    controller = control.ss(FILTERED_PID) if as_state_space else FILTERED_PID
    ((lo, hi),) = analyze_loop(controller, inertia=0.2, inertia_est=0.5).stable_inertia_ratios
    assert lo == 0.0 and hi == pytest.approx(ROUTH_INERTIA_LIMIT / 0.5, rel=1e-9)
    # A bare LTI controller carries no I_hat: the ratios are in units of the paper's 0.71 (Section 5).
    ((_, hi_default),) = analyze_loop(controller).stable_inertia_ratios
    assert hi_default == pytest.approx(ROUTH_INERTIA_LIMIT / 0.71, rel=1e-9)


def test_state_space_controller_matches_transfer_function():
    by_tf = analyze_loop(FILTERED_PID, inertia=0.2)
    by_ss = analyze_loop(control.ss(FILTERED_PID), inertia=0.2)
    assert by_ss.controller == by_tf.controller == "C" and by_ss.stable and by_tf.stable
    for key in ("gain_margin", "gain_margin_lower", "phase_margin_deg", "crossover_rad_s", "peak_sensitivity",
                "peak_complementary"):
        assert getattr(by_ss, key) == pytest.approx(getattr(by_tf, key), rel=1e-8), key
    # The closed-loop poles against python-control's own feedback connection.
    loop = control.feedback(FILTERED_PID * control.tf([1.0], [0.2, 0.0, 0.0]), 1)
    assert np.sort_complex(np.array(by_ss.closed_loop_poles)) == pytest.approx(np.sort_complex(loop.poles()),
                                                                               rel=1e-8)


@pytest.mark.parametrize("controller, message", [
    (control.tf([1.0], [1.0, 1.0], dt=0.01), "^controller=.*continuous"),
    (control.ss(-np.eye(2), np.eye(2), np.eye(2), 0), "^controller=.*SISO"),
    (np.array([1.0]), "^controller=.*JointController"),
])
def test_bad_lti_controller(controller, message):
    with pytest.raises(InvalidArgumentError, match=message):
        analyze_loop(controller)
