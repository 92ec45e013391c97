"""Tests of the orthonormal basis with prescribed poles (hinfdesign.numerics.orthonormal_basis)."""

import numpy as np
import pytest
import scipy.linalg

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.numerics.laguerre import laguerre_basis
from hinfdesign.numerics.orthonormal_basis import orthonormal_basis

# Lyapunov solve and resolvents of a well-conditioned realisation: rounding only.
EXACT = 1e-11
POLES = [-1.0, -3.0 + 2.0j, -0.01, -100.0, -1.0, -0.5 + 40.0j]


def test_cascade_states_are_orthonormal_in_h2():
    # Module docstring: every section input-normal and all-pass completed, so the Gramian is I.
    a, b = orthonormal_basis(POLES).state_space()
    gramian = scipy.linalg.solve_continuous_lyapunov(a, -b @ b.T)
    np.testing.assert_allclose(gramian, np.eye(a.shape[0]), atol=EXACT)


def test_evaluation_is_the_resolvent_of_the_realisation():
    basis = orthonormal_basis(POLES)
    a, b = basis.state_space()
    omega = np.array([0.3, 2.0, 50.0])
    direct = np.array([np.linalg.solve(1j * w * np.eye(a.shape[0]) - a, b)[:, 0] for w in omega])
    np.testing.assert_allclose(basis.evaluate(omega)[:, 1:], direct, atol=EXACT)
    np.testing.assert_array_equal(basis.evaluate([np.inf])[0], np.eye(basis.dimension)[0])


def test_equal_real_poles_are_the_laguerre_functions():
    # Wahlberg (1991): the cascade of one repeated real pole is the Laguerre basis.
    omega = np.array([0.0, 0.7, 3.0, 40.0])
    np.testing.assert_allclose(orthonormal_basis([-2.0] * 4).evaluate(omega),
                               laguerre_basis(4, 2.0).evaluate(omega), atol=EXACT)


@pytest.mark.parametrize("pole", [0.0, 1.0, 2.0j, np.inf])
def test_rejects_poles_off_the_open_left_half_plane(pole):
    with pytest.raises(InvalidArgumentError, match="basis poles"):
        orthonormal_basis([-1.0, pole])
