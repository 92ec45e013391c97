"""Tests of the sampled-loop certificate and the Tustin band (hinfdesign.synthesis.sampled).

Every expected value comes from python-control's own discretisation (``control.c2d``) and a dense grid on
the unit circle, or from a closed form stated in the test.
"""

import math

import control
import numpy as np
import pytest

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.numerics.norms import frequency_response
from hinfdesign.synthesis.problem import mixed_sensitivity_problem, paper_problem
from hinfdesign.synthesis.sampled import (_inverse_bilinear, certify_sampled, controller_band, within_band)

S = control.tf("s")
DC_MOTOR = mixed_sensitivity_problem(50 / (S * (0.02 * S + 1)), w1=(S / 2 + 10) / (S + 0.01), w2=0.1)
# A first-order controller for it (python-control's mixsyn design with its 2e9 rad/s pole residualised).
DC_MOTOR_CONTROLLER = control.tf([2.044, 102.2], [1.0, 276.2])


def independent_sampled_check(problem, controller, rate_hz, points=40_001):
    """(stable, discrete weighted-sensitivity norm on a dense unit-circle grid) from control.c2d alone."""
    period = 1.0 / rate_hz
    g = control.c2d(control.ss(problem.plant), period, "zoh")
    k = control.c2d(control.ss(controller), period, "tustin")
    loop = control.feedback(control.series(k, g), 1)
    stable = bool(np.all(np.abs(loop.poles()) < 1.0))
    theta = np.concatenate([np.geomspace(1e-8, 1e-2, points // 4), np.linspace(1e-2, math.pi, points)])
    z = np.exp(1j * theta)
    gz, kz = g(z).ravel(), k(z).ravel()
    sens = 1 / (1 + gz * kz)
    total = np.zeros(theta.size)
    for weight, closed in ((problem.w1, sens), (problem.w2, kz * sens), (problem.w3, gz * kz * sens)):
        if weight is not None:
            total += np.abs(control.c2d(control.ss(weight), period, "tustin")(z).ravel() * closed) ** 2
    return stable, float(np.sqrt(np.max(total)))


def test_the_band_moves_a_pole_at_its_edge_by_less_than_one_percent():
    # Tustin sends s = p to z = (1 + p T/2)/(1 - p T/2); the pole it realises is log(z)/T.
    rate = 1000.0
    band = controller_band(rate)
    assert band == pytest.approx(0.1 * math.pi * rate, rel=1e-15)
    z = (1 - band / (2 * rate)) / (1 + band / (2 * rate))
    assert abs(-math.log(z) * rate / band - 1) < 0.01


@pytest.mark.parametrize("problem, controller, rate, method", [
    (DC_MOTOR, DC_MOTOR_CONTROLLER, 1000.0, "hamiltonian"),
    (paper_problem(omega_a=15.0), 0.71 * 75 * (S / 5 + 1) / (S / 45 + 1), 1000.0, "grid"),  # Eq. 22; W1 has poles at 0
])
def test_sampled_gamma_agrees_with_an_independent_c2d_check(problem, controller, rate, method):
    cert = certify_sampled(problem, controller, rate_hz=rate)
    stable, reference = independent_sampled_check(problem, controller, rate)
    assert cert.stable and stable and cert.spectral_radius < 1.0
    assert cert.method == method
    if method == "hamiltonian":  # a certified norm: no grid value exceeds it
        assert reference <= cert.gamma * (1 + 1e-9)
    assert cert.gamma == pytest.approx(reference, rel=1e-6)


def test_a_loop_too_slow_for_its_controller_is_reported_unstable():
    # At 10 Hz (Nyquist 31 rad/s, next to the loop's bandwidth) the independent check finds the loop unstable.
    stable, _ = independent_sampled_check(DC_MOTOR, DC_MOTOR_CONTROLLER, 10.0, points=1001)
    cert = certify_sampled(DC_MOTOR, DC_MOTOR_CONTROLLER, rate_hz=10.0)
    assert not stable and not cert.stable and cert.gamma == math.inf


def test_inverse_bilinear_image_has_the_same_response():
    # H(j w) = Hd(e^{j theta}) with w = (2/T) tan(theta/2) (the bilinear map of the unit circle).
    period = 1e-3
    discrete = control.c2d(control.ss(control.tf([1.0, 3.0], [1.0, 2.0, 40.0])), period, "tustin")
    image = _inverse_bilinear(discrete, period)
    theta = np.array([1e-3, 0.1, 1.0, 3.0])
    omega = 2 / period * np.tan(theta / 2)
    np.testing.assert_allclose(frequency_response(image, omega)[:, 0, 0], discrete(np.exp(1j * theta)).ravel(),
                               rtol=1e-10)


def test_fast_modes_become_their_dc_gain():
    # K = 1000 (s + 1)/((s + 10)(s + 1000)) = -9.0909/(s + 10) + 1009.0909/(s + 1000) (partial fractions);
    # beyond a 100 rad/s band the fast term becomes its DC value 1009.0909/1000.
    k = 1000 * (S + 1) / ((S + 10) * (S + 1000))
    slow = within_band(k, 100.0)
    expected = -(9000 / 990) / (S + 10) + (999000 / 990) / 1000
    omega = np.geomspace(0.1, 1e4, 7)
    assert slow.nstates == 1
    np.testing.assert_allclose(frequency_response(slow, omega)[:, 0, 0], frequency_response(expected, omega)[:, 0, 0],
                               rtol=1e-10)


def test_bad_rate_names_the_argument():
    with pytest.raises(InvalidArgumentError, match="rate_hz"):
        certify_sampled(DC_MOTOR, DC_MOTOR_CONTROLLER, rate_hz=0.0)
