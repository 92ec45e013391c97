"""Tests of the orthonormal Laguerre basis (hinfdesign.numerics.laguerre)."""

import numpy as np
import pytest
import scipy.linalg

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.numerics.laguerre import laguerre_basis

# Lyapunov solution and batched solves are exact to rounding for these small sizes.
EXACT = 1e-12


def test_state_space_gramian_is_identity():
    # Orthonormality in H2: the controllability Gramian of (A, B) is I (module docstring).
    a, b = laguerre_basis(8, 3.0).state_space()
    gramian = scipy.linalg.solve_continuous_lyapunov(a, -b @ b.T)
    np.testing.assert_allclose(gramian, np.eye(8), atol=EXACT)


def test_evaluate_matches_realisation_and_closed_form():
    basis = laguerre_basis(5, 2.0)
    a, b = basis.state_space()
    omega = np.array([0.0, 0.7, 2.0, 40.0])
    values = basis.evaluate(omega)
    np.testing.assert_allclose(values[:, 0], 1.0)  # the constant term
    for k, w in enumerate(omega):
        realised = np.linalg.solve(1j * w * np.eye(5) - a, b).ravel()
        np.testing.assert_allclose(values[k, 1:], realised, atol=EXACT)
    # |L_k(j w)| = sqrt(2p/(w^2+p^2)) for every k (all-pass chain)
    np.testing.assert_allclose(np.abs(values[2, 1:]), np.sqrt(4.0 / (4.0 + 4.0)), rtol=EXACT)


def test_infinity_gives_the_constant_only():
    values = laguerre_basis(3, 1.0).evaluate([np.inf])
    np.testing.assert_array_equal(values, [[1, 0, 0, 0]])


@pytest.mark.parametrize("pole", [0.0, -1.0, np.inf, np.nan])
def test_rejects_nonpositive_pole(pole):
    with pytest.raises(InvalidArgumentError, match="basis pole"):
        laguerre_basis(4, pole)


def test_rejects_bad_size():
    with pytest.raises(InvalidArgumentError, match="basis size"):
        laguerre_basis(-1, 1.0)
