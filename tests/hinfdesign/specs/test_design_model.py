"""Tests of the design model: the joint's linearisation with force lag, hold and velocity filter.

Reference values: the blocks' closed forms evaluated here with numpy (the exact delay
e^{-j w T/2}, the first-order lag, the PID of Eqs. 16-17 with its derivative through
omega_f s/(s + omega_f)), and the error e = r - y of the two-degree-of-freedom loop
formed from those blocks' frequency responses without the module's cancellations.
"""

import math

import control
import numpy as np
import pytest

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.paper.analytic import lead_controller
from hinfdesign.specs.design_model import DesignModel

from tests.hinfdesign.specs.pid_family import servo_pid

MODEL = DesignModel(0.2, 1.5)
OMEGA = np.geomspace(0.1, 2000.0, 400)
# Frequency responses of rational functions of degree <= 8 agree to rounding, scaled by the loop's range.
RESPONSE_RTOL = 1e-9


def response(system, omega):
    return np.asarray(control.frequency_response(system, omega).complex).ravel()


def test_defaults_are_the_simulator_at_1khz_and_the_paper_worst_case_bandwidth():
    assert (MODEL.force_bandwidth_hz, MODEL.rate_hz, MODEL.velocity_filter_hz) == (50.0, 1000.0, 100.0)
    assert MODEL.inertia_est == pytest.approx(math.sqrt(0.2 * 1.5), rel=1e-15)
    assert MODEL.gain_range == pytest.approx((math.sqrt(0.3) / 1.5, math.sqrt(0.3) / 0.2), rel=1e-15)
    assert DesignModel.of_simulator((0.2, 1.5), rate_hz=500.0).velocity_filter_hz == 50.0  # min(100, rate/10)


@pytest.mark.parametrize("order", [1, 2, 3, 4])
def test_pade_error_is_below_its_leading_remainder_term(order):
    """|e^{-jx} - R_m(jx)| <= (m!)^2/((2m)!(2m+1)!) x^{2m+1} for x = w T/2 in (0, 1] (design_model docstring)."""
    model = DesignModel(0.2, 1.5, pade_order=order)
    omega = np.linspace(1.0, 1.0 / model.hold_delay, 500)
    num, den = control.pade(model.hold_delay, order)
    error = np.abs(np.exp(-1j * omega * model.hold_delay) - np.polyval(num, 1j * omega) / np.polyval(den, 1j * omega))
    assert np.all(error <= model.hold_error_bound(omega) * (1 + 1e-9) + 1e-15)
    assert np.max(error) > 0.5 * np.max(model.hold_error_bound(omega))  # the bound is the leading term, not loose


def test_plant_is_lag_times_delay_over_inertia_s_squared():
    """P_I(j w) = omega_b/(j w + omega_b) e^{-j w T/2}/(I (j w)^2), up to the Pade error bound."""
    inertia, wb, tau = 0.7, 2 * math.pi * 50.0, 0.5e-3
    exact = wb / (1j * OMEGA + wb) * np.exp(-1j * OMEGA * tau) / (inertia * (1j * OMEGA) ** 2)
    bound = MODEL.hold_error_bound(OMEGA) * np.abs(exact)
    assert np.all(np.abs(response(MODEL.plant(inertia), OMEGA) - exact) <= bound + RESPONSE_RTOL * np.abs(exact))


def test_bare_model_is_the_double_integrator():
    bare = DesignModel.bare((0.2, 1.5))
    assert np.allclose(response(bare.plant(0.4), OMEGA), 1.0 / (0.4 * (1j * OMEGA) ** 2), rtol=RESPONSE_RTOL, atol=0)


def test_pid_derivative_is_realised_on_the_100hz_filtered_velocity():
    """C_fb = I_hat (Kt_p + Kt_i/s + Kt_d w_f s/(s + w_f)) for the PID of Eqs. (16)-(17)."""
    design = servo_pid(22.0, MODEL.inertia_est)
    wf = 2 * math.pi * 100.0
    s = 1j * OMEGA
    expected = MODEL.inertia_est * (design.kp + design.ki / s + design.kd * wf * s / (s + wf))
    real = MODEL.realise(design.controller)
    assert real.derivative_gain == pytest.approx(MODEL.inertia_est * design.kd, rel=1e-12)
    assert np.allclose(response(real.feedback, OMEGA), expected, rtol=RESPONSE_RTOL, atol=0)


def test_proper_controller_is_realised_unchanged():
    lead = lead_controller(20.0, MODEL.inertia_est)
    real = MODEL.realise(lead)
    assert real.filter_rad_s is None and real.derivative_gain == 0.0
    assert np.allclose(response(real.feedback, OMEGA), response(lead, OMEGA), rtol=RESPONSE_RTOL, atol=0)


@pytest.mark.parametrize("inertia, feedforward", [(0.2, 0.5477), (1.5, 0.9), (0.7, 0.0)])
def test_tracking_error_is_the_two_degree_of_freedom_loop(inertia, feedforward):
    """e/r = 1 - P (I_ff s^2 + C)/(1 + P C_fb): the derivative on the reference velocity, C_fb on the angle."""
    design = servo_pid(22.0, MODEL.inertia_est)
    s = 1j * OMEGA
    plant = response(MODEL.plant(inertia), OMEGA)
    c_ref = MODEL.inertia_est * (design.kd * s + design.kp + design.ki / s)
    c_fb = response(MODEL.realise(design.controller).feedback, OMEGA)
    expected = 1.0 - plant * (feedforward * s**2 + c_ref) / (1.0 + plant * c_fb)
    got = response(MODEL.tracking_error(design.controller, inertia=inertia, feedforward_inertia=feedforward), OMEGA)
    assert np.allclose(got, expected, rtol=1e-7, atol=1e-12)  # 1 - P(...) cancels to ~1e-6 at low frequency
    e0, e1 = MODEL.tracking_parts(design.controller, inertia=inertia)
    assert np.allclose(response(e0, OMEGA) - feedforward * response(e1, OMEGA), expected, rtol=1e-7, atol=1e-12)


def test_loop_at_an_inertia_is_the_gain_factor_times_the_nominal_loop():
    design = servo_pid(22.0, MODEL.inertia_est)
    nominal = response(MODEL.plant(), OMEGA) * response(MODEL.realise(design.controller).feedback, OMEGA)
    got = response(MODEL.loop(design.controller, 0.2), OMEGA)
    assert np.allclose(got, MODEL.inertia_est / 0.2 * nominal, rtol=RESPONSE_RTOL, atol=0)


@pytest.mark.parametrize("kwargs, name", [
    (dict(inertia_min=1.5, inertia_max=0.2), "inertia_max"),
    (dict(inertia_min=0.2, inertia_max=1.5, velocity_filter_hz=600.0), "velocity_filter_hz"),
    (dict(inertia_min=0.2, inertia_max=1.5, pade_order=0), "pade_order"),
    (dict(inertia_min=0.2, inertia_max=1.5, force_bandwidth_hz=-50.0), "force_bandwidth_hz"),
    (dict(inertia_min=0.2, inertia_max=1.5, inertia_est=math.nan), "inertia_est"),
])
def test_bad_parameters_are_refused_by_name(kwargs, name):
    with pytest.raises(InvalidArgumentError, match=name):
        DesignModel(**kwargs)


def test_controller_improper_by_two_is_refused():
    with pytest.raises(InvalidArgumentError, match="feedback"):
        MODEL.realise(control.tf([1.0, 0.0, 0.0], [1.0]))
    with pytest.raises(InvalidArgumentError, match="feedforward_inertia"):
        MODEL.tracking_error(lead_controller(), inertia=0.5, feedforward_inertia=-1.0)
