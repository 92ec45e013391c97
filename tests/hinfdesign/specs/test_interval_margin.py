"""Tests of the exact interval margin: robust stability and the peaks of |S| and |T| over [I_min, I_max].

Reference values: an independent brute force (python-control closed loops
``feedback(1, L_I)`` and ``feedback(L_I, 1)`` on a dense inertia x frequency grid), the exact
stable inertia intervals of :mod:`hinfdesign.analysis` for the bare double integrator,
Routh's condition of the servo PID (g > 1/(1 + 2 zeta)^2, servo.py's docstring), closed-loop
poles from python-control, and the exact delay e^{-j w T/2} in place of its Pade approximant.
"""

import math

import control
import numpy as np
import pytest

from hinfdesign.analysis import sensitivity_functions, stable_inertia_intervals
from hinfdesign.numerics.norms import hinf_norm
from hinfdesign.paper.analytic import lead_controller
from hinfdesign.specs.design_model import DesignModel
from hinfdesign.specs.interval_margin import interval_envelope, interval_margin

from tests.hinfdesign.specs.pid_family import servo_pid

MODEL = DesignModel(0.2, 1.5)
# A brute-force grid is a lower bound of the exact peak; it may exceed it by rounding only.
ROUNDING_RTOL = 1e-9
# 120 inertias (ends included) x a log grid of 3000 points + a fine grid near the peak: within 1e-4 of it.
SWEEP_RTOL = 1e-4


def brute_force_peaks(model, feedback, inertias, omega):
    peak_s = peak_t = 0.0
    for inertia in inertias:
        loop = model.loop(feedback, inertia)
        s = np.abs(control.frequency_response(control.feedback(1, loop), omega).complex).ravel()
        t = np.abs(control.frequency_response(control.feedback(loop, 1), omega).complex).ravel()
        peak_s, peak_t = max(peak_s, s.max()), max(peak_t, t.max())
    return peak_s, peak_t


@pytest.mark.parametrize("controller", ["pid22", "pid30", "lead20"])
def test_peaks_match_a_dense_inertia_frequency_sweep(controller):
    feedback = (servo_pid(float(controller[3:]), MODEL.inertia_est).controller if controller.startswith("pid")
                else lead_controller(20.0, MODEL.inertia_est))
    margin = interval_margin(MODEL, feedback)
    assert margin.robustly_stable
    inertias = np.concatenate([np.linspace(0.2, 1.5, 100), np.geomspace(0.2, 1.5, 20)])
    omega = np.concatenate([np.geomspace(0.1, 1e4, 3000),
                            np.linspace(0.98, 1.02, 400) * margin.sensitivity.frequency,
                            np.linspace(0.98, 1.02, 400) * margin.complementary.frequency])
    sweep_s, sweep_t = brute_force_peaks(MODEL, feedback, inertias, omega)
    for exact, sweep in ((margin.peak_sensitivity, sweep_s), (margin.peak_complementary, sweep_t)):
        assert sweep <= exact * (1 + ROUNDING_RTOL)
        assert sweep >= exact * (1 - SWEEP_RTOL)
    # the Hamiltonian norms at the worst inertia and at both ends are lower bounds that reach the peak
    assert margin.sensitivity.certificate == pytest.approx(margin.peak_sensitivity, rel=1e-6)
    assert margin.complementary.certificate == pytest.approx(margin.peak_complementary, rel=1e-6)


def test_envelope_is_the_maximum_over_a_dense_inertia_set_at_each_frequency():
    feedback = servo_pid(22.0, MODEL.inertia_est).controller
    omega = np.geomspace(1.0, 2000.0, 60)
    env = interval_envelope(MODEL, feedback, omega)
    responses = [np.abs(control.frequency_response(control.feedback(1, MODEL.loop(feedback, i)), omega).complex)
                 .ravel() for i in np.linspace(0.2, 1.5, 400)]
    sweep = np.max(responses, axis=0)
    assert np.all(sweep <= env.sensitivity * (1 + ROUNDING_RTOL))
    assert np.all(sweep >= env.sensitivity * (1 - 1e-4))
    at_maximiser = [np.abs(control.frequency_response(control.feedback(1, MODEL.loop(feedback, i)), [w]).complex)
                    .ravel()[0] for i, w in zip(env.sensitivity_inertia, omega)]
    assert np.allclose(at_maximiser, env.sensitivity, rtol=1e-9)


def test_exact_delay_changes_the_peak_by_less_than_the_pade_bound():
    """Replacing R_2(j w) by e^{-j w T/2} in L moves max |S| by under 1e-5 (design_model docstring: error < 5e-6 |L|)."""
    feedback = servo_pid(22.0, MODEL.inertia_est).controller
    no_hold = DesignModel(0.2, 1.5, rate_hz=None)
    omega = np.geomspace(10.0, 2000.0, 40000)
    loop = control.frequency_response(no_hold.loop(feedback), omega).complex.ravel() * np.exp(-0.5e-3j * omega)
    g_min, g_max = no_hold.gain_range
    worst = np.max([np.max(1.0 / np.abs(1.0 + g * loop)) for g in np.linspace(g_min, g_max, 200)])
    assert worst == pytest.approx(interval_margin(MODEL, feedback).peak_sensitivity, rel=1e-5)


@pytest.mark.parametrize("inertia_est, stable", [(0.2, True), (0.15, False)])
def test_bare_pid_robust_stability_is_routh_and_the_exact_inertia_intervals(inertia_est, stable):
    """Servo PID, zeta = 0.9: stable iff I/I_hat < (1 + 2 zeta)^2 = 7.84 (servo.py, Routh); 1.5/0.2 = 7.5, 1.5/0.15 = 10."""
    bare = DesignModel.bare((0.2, 1.5), inertia_est=inertia_est)
    feedback = servo_pid(10.0, inertia_est).controller
    margin = interval_margin(bare, feedback)
    assert margin.robustly_stable is stable
    exact = stable_inertia_intervals(feedback)
    assert any(lo < 0.2 and 1.5 < hi for lo, hi in exact) is stable
    (lo, hi), = exact
    assert hi == pytest.approx(7.84 * inertia_est, rel=1e-9)
    assert margin.stable_gain_intervals[0][0] == pytest.approx(inertia_est / hi, rel=1e-9)
    if not stable:
        assert math.isinf(margin.peak_sensitivity)
        beyond = control.feedback(bare.loop(feedback, 1.01 * hi), 1)
        assert np.max(np.real(control.poles(beyond))) > 0


def test_bare_peaks_match_the_exact_analysis_at_dense_inertias():
    """On 1/(I s^2) the peak over the interval is the largest certified ||S_I|| of hinfdesign.analysis."""
    bare = DesignModel.bare((0.2, 1.5))
    feedback = servo_pid(10.0, bare.inertia_est).controller
    margin = interval_margin(bare, feedback)
    sweep = max(hinf_norm(sensitivity_functions(feedback, i)[0]).value for i in np.linspace(0.2, 1.5, 40))
    assert sweep <= margin.peak_sensitivity * (1 + 1e-7)
    assert sweep >= margin.peak_sensitivity * (1 - 1e-3)  # 40 inertias: the peak's inertia lies between samples


def test_lead_on_the_bare_model_is_stable_for_every_interval():
    """Eq. (22): the closed loop is Hurwitz for every rho > 0 (Routh, analytic.py item 5)."""
    bare = DesignModel.bare((1e-3, 1e3), inertia_est=1.0)
    margin = interval_margin(bare, lead_controller(15.0, 1.0))
    assert margin.robustly_stable and margin.stable_gain_intervals == ((0.0, math.inf),)


def test_issue_quoted_figures_qualitatively():
    """Issue 18's measurements on this model (50 Hz lag, T/2 hold at 1 kHz, 100 Hz filter, [0.2, 1.5]):
    peak |S| 1.97 at PID scale 22 rad/s and 2.9 at 30 rad/s; the lead's bound |S| <= 2 near omega_a = 20.

    The issue does not state its realisation in full (filter placement, hold model), and this model gives
    2.002 and 2.719 (the delay's Pade order moves them by < 1e-5, test above), so the figures are checked to
    the issue's precision: within 5 percent at 22 rad/s, well above 2 at 30, and the lead crossing 2 in [19, 22].
    """
    at22 = interval_margin(MODEL, servo_pid(22.0, MODEL.inertia_est).controller, certify=False).peak_sensitivity
    at30 = interval_margin(MODEL, servo_pid(30.0, MODEL.inertia_est).controller, certify=False).peak_sensitivity
    assert at22 == pytest.approx(1.97, rel=0.05) and at30 > 2.5
    lead = [interval_margin(MODEL, lead_controller(w, MODEL.inertia_est), certify=False).peak_sensitivity
            for w in (19.0, 22.0)]
    assert lead[0] < 2.0 < lead[1]
