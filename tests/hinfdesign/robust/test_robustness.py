"""Tests of the exact robustness analysis over an inertia interval.

Reference values: a closed form of the lead controller's worst case derived
below, Routh-Hurwitz by hand, and dense (I, w) sweeps computed here with
python-control's frequency response (independent of the envelope code).
"""

import math

import control
import numpy as np
import pytest

from hinfdesign.paper.controllers import JointController, paper_controller
from hinfdesign.errors import InvalidArgumentError
from hinfdesign.robust.robustness import (InertiaRange, performance_margin, robustness_analysis, stable_inertia_intervals,
                                   weighted_sensitivity, weighted_sensitivity_envelope,
                                   worst_case_weighted_sensitivity)
from hinfdesign.paper.weights import sensitivity_weight

OMEGA_A = 15.0
GAMMA_STAR = 3.0 / OMEGA_A**2  # Eq. (21): |W(inf)| = b/omega_a^3 with b = 3 omega_a
# The exact method and the closed form share no code; both are double precision
# root/stationary-point computations, so agreement to 1e-8 relative is expected.
CLOSED_FORM_RTOL = 1e-8
# A dense sweep is a lower bound; on 400 x 6000 points it comes within 1e-4 of a smooth peak.
SWEEP_RTOL = 1e-4
# The sweep may not exceed the exact value by more than rounding.
ROUNDING_RTOL = 1e-9


def lead_worst_case(rho: float) -> float:
    r"""||W S||_inf of the Eq. (22) lead on I = rho I_hat, in closed form.

    With x = w/omega_a, u = x^2, k = 3/omega_a^2 the loop gives
    |W S|^2/k^2 = rho^2 (1+u)^3 / (rho^2 (1+u)^3 + (rho-1) h(u)),
    h(u) = 6 rho u^2 - 3 (rho+3) u - (rho+1). The stationary points of
    h(u)/(1+u)^3 solve rho u^2 - 3 (rho+1) u + 1 = 0; the peak is at one of
    those two roots or at u = 0 (u -> inf gives k, the floor).
    """
    disc = math.sqrt(9 * (rho + 1) ** 2 - 4 * rho)
    roots = [(3 * (rho + 1) - disc) / (2 * rho), (3 * (rho + 1) + disc) / (2 * rho), 0.0]

    def ratio(u):
        return rho**2 * (1 + u) ** 3 / (rho**2 * u**3 + (9 * rho**2 - 6 * rho) * u**2 + (9 - 6 * rho) * u + 1)
    return GAMMA_STAR * math.sqrt(max(1.0, *(ratio(u) for u in roots)))


def dense_sweep(controller, inertias, omega, weight=None) -> float:
    weight = sensitivity_weight() if weight is None else weight
    feedback = controller.feedback if isinstance(controller, JointController) else controller
    best = 0.0
    for inertia in inertias:
        plant = control.tf([1.0], [inertia, 0.0, 0.0])
        loop = control.frequency_response(feedback * plant, omega)
        weight_response = control.frequency_response(weight, omega)
        best = max(best, float(np.max(np.abs(weight_response.complex / (1 + loop.complex)))))
    return best


@pytest.mark.parametrize("inertias", [(0.2, 1.5), (0.05, 0.3), (0.6, 4.0)])
def test_lead_worst_case_matches_closed_form(inertias):
    i_hat = math.sqrt(0.2 * 1.5)
    lead = paper_controller("hinf", inertia_est=i_hat)
    worst = worst_case_weighted_sensitivity(lead, inertias)
    expected = max(lead_worst_case(i / i_hat) for i in inertias)  # the closed form grows away from rho = 1
    assert worst.value == pytest.approx(expected, rel=CLOSED_FORM_RTOL)
    assert worst.consistent and worst.exact_candidates


def test_lead_limits():
    # rho = 1: W S = k at every frequency (Eq. 21). rho -> inf: the DC value rho k is a lower bound.
    # rho -> 0: the closed-loop pair near omega_a sqrt(3/rho) keeps real part -4 omega_a/3 while
    # its frequency grows, so the peak grows without bound.
    lead = paper_controller("hinf", inertia_est=1.0)
    assert worst_case_weighted_sensitivity(lead, (1.0, 1.0)).value == pytest.approx(GAMMA_STAR, rel=1e-9)
    assert worst_case_weighted_sensitivity(lead, (1.0, 50.0)).value >= 50.0 * GAMMA_STAR
    small = [worst_case_weighted_sensitivity(lead, (rho, 1.0)).value for rho in (1e-1, 1e-2, 1e-3)]
    assert small[0] < small[1] < small[2] and small[2] > 10 * GAMMA_STAR


@pytest.mark.parametrize("name", ["hinf", "pid"])
def test_paper_controllers_against_dense_sweep(name):
    controller = paper_controller(name, inertia_est=math.sqrt(0.3))
    worst = worst_case_weighted_sensitivity(controller, (0.2, 1.5))
    sweep = dense_sweep(controller, np.geomspace(0.2, 1.5, 400), np.geomspace(0.1, 1e3, 6000))
    assert sweep <= worst.value * (1 + ROUNDING_RTOL)
    assert sweep == pytest.approx(worst.value, rel=SWEEP_RTOL)


def test_interior_worst_inertia_against_dense_sweep():
    # A second-order controller and Eq. (20) with omega_a = 2 whose worst inertia is strictly
    # inside the interval (found by a random search; the sweep confirms it).
    controller = control.tf([36.0, 1043.0, 959.0], [1.0, 42.0, 57.0])
    weight = sensitivity_weight(2.0)
    worst = worst_case_weighted_sensitivity(controller, (0.18, 0.43), weight=weight)
    assert worst.piece == "interior" and 0.3 < worst.inertia < 0.4
    inertias = np.linspace(0.18, 0.43, 400)
    sweep = dense_sweep(controller, inertias, np.geomspace(1.0, 100.0, 6000), weight)
    assert sweep <= worst.value * (1 + ROUNDING_RTOL)
    assert sweep == pytest.approx(worst.value, rel=SWEEP_RTOL)
    # The end points are below it by 0.26 %, more than the sweep's 1e-4 resolution: checking
    # I_min and I_max alone would miss the worst case.
    assert max(worst.endpoint_values) < (1 - 20 * SWEEP_RTOL) * worst.value


def test_envelope_is_the_maximum_over_inertia():
    controller = control.tf([36.0, 1043.0, 959.0], [1.0, 42.0, 57.0])
    weight = sensitivity_weight(2.0)
    omega = np.geomspace(0.5, 50.0, 40)
    env = weighted_sensitivity_envelope(controller, (0.18, 0.43), omega, weight=weight)
    envelope, maximiser = env.value, env.maximiser
    inertias = np.linspace(0.18, 0.43, 2001)
    s = 1j * omega
    c = control.frequency_response(controller, omega).complex
    w = control.frequency_response(weight, omega).complex
    brute = np.max([np.abs(w * i * s**2 / (i * s**2 + c)) for i in inertias], axis=0)
    assert np.all(envelope >= brute * (1 - ROUNDING_RTOL))
    assert envelope == pytest.approx(brute, rel=1e-5)  # 2001 samples of a smooth function of I
    assert np.all((maximiser >= 0.18) & (maximiser <= 0.43))


def test_floor_at_infinity_holds_for_every_inertia():
    # S_I(inf) = 1 for a proper controller, so |W(inf)| = b/omega_a^3 bounds every inertia (analytic.py item 3).
    pid = paper_controller("pid", inertia_est=0.71)
    for inertias in [(0.71, 0.71), (0.3, 0.5), (1.0, 2.0)]:
        assert worst_case_weighted_sensitivity(pid, inertias).value >= GAMMA_STAR * (1 - ROUNDING_RTOL)


def test_pid_stability_interval_by_routh():
    # rho s^3 + Kt_d s^2 + Kt_p s + Kt_i: stable iff I < I_hat Kt_d Kt_p / Kt_i (servo.py).
    pid = paper_controller("pid", inertia_est=0.5)
    design = pid.design
    ((lo, hi),) = stable_inertia_intervals(pid)
    assert lo == 0.0 and hi == pytest.approx(0.5 * design.kd * design.kp / design.ki, rel=1e-9)
    worst = worst_case_weighted_sensitivity(pid, (1.0, 5.0))
    assert worst.value == math.inf and worst.piece == "unstable" and worst.inertia == pytest.approx(hi)
    analysis = robustness_analysis(pid, (1.0, 5.0))
    assert not analysis.robustly_stable
    assert analysis.stable_inertia_ratios[0][1] == pytest.approx(design.kd * design.kp / design.ki)


def test_weighted_sensitivity_is_minimal():
    # W has a double pole at 0 and S_I a double zero: the realisation cancels both exactly.
    lead = paper_controller("hinf", inertia_est=0.71)
    ws = weighted_sensitivity(lead, 0.71)
    assert np.all(np.real(ws.poles()) < 0)
    # At rho = 1: W S = k (s/45 + 1)(s/15 + 1)^3 / ((s/15+1)^3 (s/45+1)): poles at -15 (x3) and -45.
    assert sorted(np.abs(ws.poles())) == pytest.approx([15, 15, 15, 45], rel=1e-4)


def test_performance_margin_of_the_interval_itself():
    # At level = the interval's own worst case the margin is 1: the scaled family contains the
    # interval at k = 1 (I_0/(1 + r) = I_min, I_0/(1 - r) = I_max).
    lead = paper_controller("hinf", inertia_est=math.sqrt(0.3))
    rng = InertiaRange(0.2, 1.5)
    assert rng.centre_gain_inertia / (1 + rng.gain_radius) == pytest.approx(0.2)
    assert rng.centre_gain_inertia / (1 - rng.gain_radius) == pytest.approx(1.5)
    level = worst_case_weighted_sensitivity(lead, rng).value
    assert performance_margin(lead, rng, level) == pytest.approx(1.0, rel=1e-3)
    assert performance_margin(lead, rng, 0.5 * level) < 1.0 < performance_margin(lead, rng, 2 * level)


def test_analysis_report():
    analysis = robustness_analysis(paper_controller("hinf", inertia_est=math.sqrt(0.3)), (0.2, 1.5),
                                   performance_level=0.05)
    assert analysis.gamma_nominal == pytest.approx(GAMMA_STAR, rel=1e-9)
    assert analysis.robustly_stable and analysis.stable_inertia_intervals == ((0.0, math.inf),)
    record = analysis.to_dict()
    for key in ("gamma_nominal", "worst_case_gamma", "worst_case_inertia", "stable_inertia_ratios",
                "performance_margin"):
        assert key in record
    assert "worst case" in str(analysis)


@pytest.mark.parametrize("value", [(1.5, 0.2), (0.0, 1.0), (1.0,), (-1.0, 2.0), "0.2:1.5"])
def test_bad_inertia_range(value):
    with pytest.raises(InvalidArgumentError, match="inertia"):
        InertiaRange.of(value)


@pytest.mark.parametrize("text", ["1.5:0.2", "a:b", "-1:2", "1:2:3"])
def test_bad_inertia_range_text(text):
    with pytest.raises(InvalidArgumentError, match="inertia"):
        InertiaRange.from_text(text)


def test_weight_with_triple_integrator_is_rejected():
    with pytest.raises(InvalidArgumentError, match="^weight="):
        worst_case_weighted_sensitivity(paper_controller("hinf"), (0.5, 1.0), weight=control.tf([1], [1, 0, 0, 0]))
