"""Tests of the H-infinity norm certifier against closed forms."""

import math

import control
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from hinfdesign.numerics.norms import frequency_response, grid_peak, hinf_norm

# The Hamiltonian bracket is 1e-9 wide; the grid is refined by a scalar search.
NORM_RTOL = 1e-8


@settings(max_examples=25, deadline=None)
@given(zeta=st.floats(0.02, 0.7), wn=st.floats(0.01, 1e4))
def test_second_order_resonance(zeta, wn):
    # |1/(s^2/wn^2 + 2 zeta s/wn + 1)| peaks at 1/(2 zeta sqrt(1 - zeta^2)) for zeta < 1/sqrt(2).
    system = control.tf([1.0], [1 / wn**2, 2 * zeta / wn, 1.0])
    cert = hinf_norm(system)
    assert cert.consistent
    assert cert.value == pytest.approx(1 / (2 * zeta * math.sqrt(1 - zeta**2)), rel=NORM_RTOL)
    assert cert.peak_frequency == pytest.approx(wn * math.sqrt(1 - 2 * zeta**2), rel=1e-3)


def test_unstable_system_has_infinite_norm():
    cert = hinf_norm(control.tf([1.0], [1.0, -1.0]))
    assert not cert.stable and cert.value == math.inf


def test_peak_at_infinity_is_D():
    # (s + 2)/(s + 1) rises monotonically from 2 to ... no: |.| falls from 2 to 1; use (2s + 1)/(s + 1): 1 -> 2.
    cert = hinf_norm(control.tf([2.0, 1.0], [1.0, 1.0]))
    assert cert.value == pytest.approx(2.0, rel=NORM_RTOL)


def test_mimo_matches_grid_and_frequency_response():
    a = np.array([[-1.0, 2.0], [-3.0, -0.5]])
    system = control.ss(a, np.eye(2), np.array([[1.0, 0.0], [1.0, 1.0]]), np.zeros((2, 2)))
    cert = hinf_norm(system)
    peak = grid_peak(system, points=5000)
    value, w = peak.gain, peak.frequency
    assert cert.value == pytest.approx(value, rel=1e-7)
    response = frequency_response(system, np.array([w]))[0]
    assert np.linalg.svd(response, compute_uv=False)[0] == pytest.approx(value, rel=1e-12)


def test_peak_just_above_the_value_at_infinity():
    # C S of the Eq. 22 lead designed for I_hat = sqrt(0.3) on I = 0.3529: |C S| peaks at 370.378,
    # barely above |D| = 3 I_hat omega_a^2 = 369.71, where D^T D - gamma^2 I is nearly singular.
    # A colleague saw the inverse-based Hamiltonian claim an upper bound below the grid's value;
    # the independent reference here is a 20000-point refined grid.
    from hinfdesign.paper.analytic import lead_controller
    lead = lead_controller(15.0, math.sqrt(0.3))
    inertia = 2 * 0.2 * 1.5 / 1.7
    num_c, den_c = np.squeeze(lead.num[0][0]), np.squeeze(lead.den[0][0])
    plant_den = [inertia, 0.0, 0.0]
    cs = control.tf(np.polymul(num_c, plant_den), np.polyadd(np.polymul(den_c, plant_den), num_c))
    reference = grid_peak(cs, points=20000).gain
    cert = hinf_norm(cs)
    assert reference > 3 * math.sqrt(0.3) * 225 * 1.0017
    assert cert.consistent and cert.upper >= reference * (1 - 1e-12)
    assert cert.value == pytest.approx(reference, rel=1e-9)
