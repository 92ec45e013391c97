"""|W(inf)| of Eq. (20) in closed form and from any weight's coefficients."""

import control
import pytest

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.paper.weights import high_frequency_gain, sensitivity_weight, weight_at_infinity


@pytest.mark.parametrize("omega_a, b", [(15.0, None), (15.0, 30.0), (2.0, 100.0)])
def test_eq20_value_at_infinity_from_its_coefficients(omega_a, b):
    # W = (s/omega_a + 1)^3 / (s^2 (s/b + 1)): leading coefficients omega_a^-3 over b^-1.
    expected = (3.0 * omega_a if b is None else b) / omega_a**3
    assert weight_at_infinity(omega_a, b) == pytest.approx(expected, rel=1e-15)
    assert high_frequency_gain(sensitivity_weight(omega_a, b)) == pytest.approx(expected, rel=1e-14)


def test_paper_value_is_three_over_omega_a_squared():
    assert weight_at_infinity() == pytest.approx(3.0 / 15.0**2, rel=1e-15)  # Eq. (21), b = 3 omega_a


def test_strictly_proper_and_improper_weights():
    assert high_frequency_gain(control.tf([1.0], [1.0, 1.0])) == 0.0
    assert high_frequency_gain(control.tf([-2.0, 1.0], [4.0, 1.0])) == 0.5
    with pytest.raises(InvalidArgumentError, match="weight"):
        high_frequency_gain(control.tf([1.0, 0.0, 1.0], [1.0, 1.0]))
