"""The simulator's unchecked allocation path agrees with allocation.closed_forms (Eqs. 8-10)."""

import numpy as np
import pytest

from allocation import closed_forms
from allocation.kinematics import DEFAULT_GEOMETRY
from hinfdesign.errors import InvalidArgumentError
from studies.simulation.allocators import make_allocator

# Same formulas evaluated in another order: round-off on forces of order 1e3 N.
ROUNDOFF_TOL = 1e-12


@pytest.fixture
def batch():
    gamma = np.linspace(-1.4, 3.0, 25)
    return DEFAULT_GEOMETRY.jacobian(gamma), np.linspace(-30, 30, 25)


@pytest.mark.parametrize("name, reference", [
    ("two-norm", lambda J, t: closed_forms.min_two_norm_forces(J, t)),
    ("inf-norm", lambda J, t: closed_forms.min_inf_norm_forces(J, t)),
    ("preload", lambda J, t: closed_forms.two_norm_with_preload(J, t, np.full(t.shape, 50.0))),
])
def test_pairwise_matches_closed_forms(batch, name, reference):
    J, tau = batch
    alloc = make_allocator(name, preload=50.0)
    np.testing.assert_allclose(alloc.pairwise(J.T, tau).T, reference(J, tau), rtol=ROUNDOFF_TOL, atol=1e-9)
    np.testing.assert_allclose(alloc(J, tau), reference(J, tau), rtol=ROUNDOFF_TOL, atol=1e-9)


def test_qp_respects_limits_when_available(batch):
    J, tau = batch
    try:
        alloc = make_allocator("qp", force_limit=200.0)
    except InvalidArgumentError:
        pytest.skip("allocation.allocate is not available")
    f = alloc.pairwise(J.T, 3 * tau).T
    assert np.all(np.abs(f) <= 200.0 + 1e-7)


def test_unknown_allocation():
    with pytest.raises(InvalidArgumentError, match="allocation"):
        make_allocator("three-norm")
