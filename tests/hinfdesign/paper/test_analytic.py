"""Tests of the closed-form design, paper Eqs. (20)-(22); derivations in hinfdesign/analytic.py."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from hinfdesign.analysis import analyze_loop, sensitivity_functions
from hinfdesign.paper.analytic import (analytic_hinf_design, lead_controller, lead_phase_margin_deg,
                                 optimal_sensitivity)
from hinfdesign.paper.controllers import JointController
from hinfdesign.errors import InfeasibleDesignError, InvalidArgumentError
from hinfdesign.numerics.norms import hinf_norm
from hinfdesign.numerics.polynomials import strip_common_origin_roots, tf_coefficients
from hinfdesign.paper.weights import sensitivity_weight, weight_at_infinity

# Polynomial evaluation of third-order rational functions: round-off only.
EVAL_RTOL = 1e-10

omegas = st.floats(min_value=0.5, max_value=200.0)
inertias = st.floats(min_value=0.01, max_value=100.0)


def _eval(system, w):
    num, den = tf_coefficients(system)
    return np.polyval(num, 1j * w) / np.polyval(den, 1j * w)


@settings(max_examples=30, deadline=None)
@given(omega_a=omegas, inertia=inertias)
def test_lead_controller_equals_T_over_GS(omega_a, inertia):
    # Eq. (22) is C = T/(G S) with S from Eq. (21) and b = 3 omega_a (analytic.py, item 5).
    w = np.geomspace(omega_a / 100, omega_a * 100, 50)
    s_val = _eval(optimal_sensitivity(omega_a), w)
    g_val = 1.0 / (inertia * (1j * w) ** 2)
    expected = (1 - s_val) / (g_val * s_val)
    np.testing.assert_allclose(_eval(lead_controller(omega_a, inertia), w), expected, rtol=1e-8)


@settings(max_examples=30, deadline=None)
@given(omega_a=omegas, ratio=st.floats(min_value=0.1, max_value=10.0))
def test_weighted_sensitivity_is_the_constant_k(omega_a, ratio):
    # Eq. (21) times Eq. (20) is k = b/omega_a^3 at every frequency, for any b.
    b = ratio * omega_a
    w = np.geomspace(omega_a / 1000, omega_a * 1000, 60)
    product = _eval(optimal_sensitivity(omega_a, b), w) * _eval(sensitivity_weight(omega_a, b), w)
    np.testing.assert_allclose(product, b / omega_a**3, rtol=EVAL_RTOL)


@pytest.mark.parametrize("omega_a", [5.0, 15.0, 50.0])
def test_gamma_star_is_certified_norm_of_closed_loop_WS(omega_a):
    # gamma* = 3/omega_a^2 (Section 4.2); W S of the actual lead loop, with the double
    # integrator cancelled exactly, certified by the Hamiltonian method.
    design = analytic_hinf_design(omega_a=omega_a)
    assert design.gamma_star == pytest.approx(3.0 / omega_a**2, rel=1e-15)
    controller = JointController("hinf", design.controller, design.inertia_est)
    sens, _ = sensitivity_functions(controller, design.inertia_est)
    num_s, den_s = tf_coefficients(sens)
    num_w, den_w = tf_coefficients(design.weight)
    num, den = strip_common_origin_roots(np.polymul(num_w, num_s), np.polymul(den_w, den_s))
    import control
    cert = hinf_norm(control.tf(num, den))
    assert cert.stable and cert.consistent
    assert cert.value == pytest.approx(3.0 / omega_a**2, rel=1e-8)


def test_closed_loop_sensitivity_is_eq21():
    design = analytic_hinf_design()
    controller = JointController("hinf", design.controller, design.inertia_est)
    sens, comp = sensitivity_functions(controller, design.inertia_est)
    w = np.geomspace(0.01, 1e4, 40)
    np.testing.assert_allclose(_eval(sens, w), _eval(design.sensitivity, w), rtol=1e-9)
    np.testing.assert_allclose(_eval(comp, w), _eval(design.complementary, w), rtol=1e-9)


def test_lead_margins_in_closed_form():
    # analytic.py item 5: crossover exactly omega_a, phase margin atan(4/3), gain margin infinite both ways.
    design = analytic_hinf_design(omega_a=15.0)
    analysis = analyze_loop(JointController("hinf", design.controller, design.inertia_est))
    assert lead_phase_margin_deg() == pytest.approx(math.degrees(math.atan(4.0 / 3.0)), rel=1e-14)
    assert analysis.phase_margin_deg == pytest.approx(lead_phase_margin_deg(), rel=1e-9)
    assert analysis.crossover_rad_s == pytest.approx(15.0, rel=1e-9)
    assert analysis.gain_margin == math.inf and analysis.gain_margin_lower == 0.0
    assert analysis.stable_inertia_ratios == ((0.0, math.inf),)


def test_peak_sensitivity_of_lead_loop():
    # |S(jx)|^2 = x^4 (x^2 + 9)/(x^2 + 1)^3, x = w/omega_a; d/du log = 0 at u = x^2 = 3,
    # so the peak is sqrt(27/16) = 3 sqrt(3)/4 at w = sqrt(3) omega_a.
    design = analytic_hinf_design(omega_a=15.0)
    analysis = analyze_loop(JointController("hinf", design.controller, design.inertia_est))
    assert analysis.peak_sensitivity == pytest.approx(3 * math.sqrt(3) / 4, rel=1e-9)
    assert analysis.peak_sensitivity_rad_s == pytest.approx(math.sqrt(3) * 15.0, rel=1e-4)


def test_b_not_3_omega_a_has_no_closed_form():
    with pytest.raises(InfeasibleDesignError, match="improper"):
        analytic_hinf_design(omega_a=15.0, b=30.0)
    assert weight_at_infinity(15.0, 30.0) == pytest.approx(30.0 / 15.0**3)  # Eq. (21): b / omega_a^3


@pytest.mark.parametrize("kwargs,name", [({"omega_a": 0.0}, "omega_a"), ({"omega_a": -1.0}, "omega_a"),
                                         ({"b": -3.0}, "b"), ({"inertia_est": 0.0}, "inertia_est"),
                                         ({"omega_a": float("nan")}, "omega_a")])
def test_bad_arguments_name_themselves(kwargs, name):
    with pytest.raises(InvalidArgumentError, match=rf"^{name}="):
        analytic_hinf_design(**kwargs)
