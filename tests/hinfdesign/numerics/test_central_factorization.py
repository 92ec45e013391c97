"""Tests of the factorisation centred at a given controller (hinfdesign.numerics.central_factorization).

Source: Zhou, Doyle and Glover (1996), Sec. 5.4 and Thm 5.6: with a doubly coprime
factorisation built from a stabilising C0, X M + Y N = 1 and the Youla parameter Q = 0
gives C0 itself.
"""

import control
import numpy as np
import pytest

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.numerics.central_factorization import factorization_about
from hinfdesign.numerics.coprime import coprime_factorization, rational_response
from hinfdesign.numerics.laguerre import LaguerreBasis
from hinfdesign.synthesis.youla.design import youla_controller

# The identity holds to rounding of low-order scaled polynomials.
EXACT = 1e-10
OMEGA = np.array([0.0, 0.01, 0.3, 1.0, 7.0, 100.0, np.inf])

CASES = [
    # unstable plant and a PI controller (each pair is checked to be stable in the test)
    (control.tf([1.0], [0.1, 0.9, -1.0]), control.tf([10.0, 5.0], [1.0, 0.0])),
    # double integrator and a lead controller (the paper's plant family, I = 1)
    (control.tf([1.0], [1.0, 0.0, 0.0]), control.tf([3.0, 1.0], [1.0 / 3.0, 1.0])),
    # stable plant with decades-apart poles and a quasi-integral controller (the DC-servo shape)
    (control.tf([11.2], [1.0, 0.12001, 1.2e-6]), control.tf([0.3, 0.02], [1.0, 2e-7]) * control.tf([1.0], [0.01, 1.0])),
]


@pytest.mark.parametrize("plant, controller", CASES)
def test_bezout_identity_and_the_centre(plant, controller):
    assert np.all(control.poles(control.feedback(plant * controller)).real < 0)  # C0 stabilises
    fact = factorization_about(coprime_factorization(plant, omega0=2.0), controller)
    r = fact.responses(OMEGA / 2.0)
    np.testing.assert_allclose(r["X"] * r["M"] + r["Y"] * r["N"], 1.0, atol=EXACT)
    # Q = 0 reproduces C0 (physical units): the base controller Y/X, and the realised controller
    basis = LaguerreBasis(pole=1.0, size=2, constant=True)
    realised = youla_controller(fact, basis, np.zeros(basis.dimension))
    w = OMEGA[np.isfinite(OMEGA)][1:]
    expected = np.array([control.evalfr(controller, 1j * x) for x in w])
    base = rational_response(fact.y, fact.x, w / 2.0) / fact.gain0
    got = np.array([control.evalfr(realised, 1j * x) for x in w])
    np.testing.assert_allclose(base, expected, rtol=1e-9)
    np.testing.assert_allclose(got, expected, rtol=1e-7)


def test_factors_stay_stable_and_proper():
    plant, controller = CASES[0]
    fact = factorization_about(coprime_factorization(plant, omega0=1.0), controller)
    for poly in (fact.f, fact.h):
        assert np.all(np.roots(poly).real < 0)
    assert fact.x.size <= fact.h.size and fact.y.size <= fact.h.size and fact.d.size == fact.f.size


def test_refuses_a_controller_that_does_not_stabilise():
    plant = control.tf([1.0], [1.0, -1.0])
    with pytest.raises(InvalidArgumentError, match="warm_start"):
        factorization_about(coprime_factorization(plant, omega0=1.0), control.tf([0.5], [1.0]))


def test_refuses_an_improper_controller():
    plant = control.tf([1.0], [1.0, 1.0, 1.0])
    with pytest.raises(InvalidArgumentError, match="proper controller"):
        factorization_about(coprime_factorization(plant, omega0=1.0), control.tf([1.0, 1.0, 1.0], [1.0, 1.0]))
