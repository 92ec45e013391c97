"""Tests of the coprime factorisation and base controller (hinfdesign.numerics.coprime)."""

import control
import numpy as np
import pytest

from hinfdesign.numerics.coprime import coprime_factorization
from hinfdesign.errors import InfeasibleDesignError, InvalidArgumentError
from hinfdesign.paper.plant import joint_plant

# Bezout identity and exact divisions hold to rounding on scaled, low-order polynomials.
EXACT = 1e-12
OMEGA = np.array([0.0, 0.1, 1.0, 10.0, np.inf])


@pytest.mark.parametrize("plant", [
    joint_plant(0.71),                              # double integrator (imaginary-axis poles)
    control.tf([1.0, -1.0], [1.0, -2.0, 5.0, 0.0]),  # unstable, RHP zero, integrator
    control.tf([2.0, 1.0], [1.0, 3.0]),             # biproper, stable
])
def test_bezout_identity(plant):
    fact = coprime_factorization(plant, omega0=3.0)
    r = fact.responses(OMEGA)
    np.testing.assert_allclose(r["X"] * r["M"] + r["Y"] * r["N"], 1.0, atol=EXACT)


def test_base_controller_of_double_integrator():
    # x d + y n = (x+a)^3 with d = x^2, n = 1 (scaled): x = x + 3a, y = 3a^2 x + a^3, by hand.
    fact = coprime_factorization(joint_plant(1.0), omega0=1.0, coprime_pole=2.0)
    np.testing.assert_allclose(fact.x, [1.0, 6.0], rtol=EXACT)
    np.testing.assert_allclose(fact.y, [12.0, 8.0], rtol=EXACT)


def test_shared_integrators_cancel_exactly():
    fact = coprime_factorization(joint_plant(1.0), omega0=1.0)
    num, den = fact.weight_times_m([1.0, 2.0], [1.0, 0.0, 0.0])
    # W M = (s+2)/s^2 * s^2/(s+1)^2: the s^2 cancels exactly
    np.testing.assert_array_equal(num, [1.0, 2.0])
    np.testing.assert_array_equal(den, [1.0, 2.0, 1.0])


def test_rejects_unshared_imaginary_axis_pole():
    fact = coprime_factorization(control.tf([1.0], [1.0, 1.0, 0.0]), omega0=1.0)
    with pytest.raises(InvalidArgumentError, match="imaginary-axis poles are poles of the plant"):
        fact.weight_times_m([1.0], [1.0, 0.0, 0.0])  # the plant has one integrator, W two
    with pytest.raises(InvalidArgumentError, match="imaginary-axis poles are poles of the plant"):
        fact.weight_times_m([1.0], [1.0, 0.0, 4.0])  # +-2j is not a plant pole


def test_rejects_improper_or_unstable_weight():
    fact = coprime_factorization(joint_plant(1.0), omega0=1.0)
    with pytest.raises(InvalidArgumentError, match="proper weight"):
        fact.weight_times_m([1.0, 0.0, 0.0], [1.0, 1.0])
    with pytest.raises(InvalidArgumentError, match="right-half-plane"):
        fact.weight_times_m([1.0], [1.0, -1.0])


def test_rejects_pole_zero_cancellation():
    with pytest.raises(InfeasibleDesignError, match="share a root"):
        coprime_factorization(control.tf([1.0, -1.0], [1.0, 0.0, -1.0]), omega0=1.0)


def test_stable_plant_gets_the_internal_model_factors():
    # Module docstring: f = d for a stable plant, so M = 1, X = 1, Y = 0 exactly (Q = C S).
    fact = coprime_factorization(control.tf([200.0], np.polymul([10.0, 1.0], [0.0025, 0.1, 1.0])), omega0=0.14)
    r = fact.responses(OMEGA)
    np.testing.assert_array_equal(fact.f, fact.d)  # M = d/f = 1 and X = x/h = 1 up to the division's rounding
    np.testing.assert_array_equal(fact.x, fact.h)
    np.testing.assert_allclose(r["M"], 1.0, atol=EXACT)
    np.testing.assert_array_equal(r["Y"], 0.0)


def test_unstable_and_axis_poles_are_mirrored_and_damped():
    # f's roots: stable pole kept, RHP pole 1 mirrored to -1, integrator moved to -a (module docstring).
    fact = coprime_factorization(control.tf([1.0], np.polymul([1.0, -1.0], [1.0, 5.0, 0.0])), omega0=1.0,
                                 axis_pole=2.0)
    np.testing.assert_allclose(np.sort(np.roots(fact.f).real), [-5.0, -2.0, -1.0], rtol=EXACT)
    r = fact.responses(OMEGA)
    np.testing.assert_allclose(r["X"] * r["M"] + r["Y"] * r["N"], 1.0, atol=EXACT)


def test_spread_coefficients_are_no_cancellation():
    # 1/((s-1)(0.1s+1)) at a frequency scale far from its poles: a coprime plant, so the Bezout equation holds.
    fact = coprime_factorization(control.tf([1.0], [0.1, 0.9, -1.0]), omega0=1e-3)
    r = fact.responses(OMEGA)
    np.testing.assert_allclose(r["X"] * r["M"] + r["Y"] * r["N"], 1.0, atol=1e-9)
