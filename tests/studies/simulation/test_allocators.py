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


@pytest.mark.parametrize("size", [1, 2, 3])
def test_qp_equals_the_two_norm_within_the_limits_at_every_batch_size(size):
    # Within +-510 N the least 2-norm QP is Eq. 8 itself (no bound active): a batch of two
    # (J of shape (2, 2)) must not be read as one two-torque problem.
    J = DEFAULT_GEOMETRY.jacobian(np.linspace(-0.5, 1.5, size))
    tau = np.linspace(-10.0, 12.0, size)
    want = closed_forms.min_two_norm_forces(J, tau)
    alloc = make_allocator("qp")
    np.testing.assert_allclose(alloc(J, tau), want, rtol=1e-10, atol=1e-9)
    np.testing.assert_allclose(alloc.pairwise(J.T, tau).T, want, rtol=1e-10, atol=1e-9)


@pytest.mark.parametrize("samples", [3, 4, 5])
def test_monte_carlo_chunks_of_every_remainder_agree_between_qp_and_two_norm(samples):
    # chunk_size 3: last chunks of 3, 1 and 2 samples. The experiment stays far inside +-510 N, so the
    # QP allocation is Eq. 8 and every metric equals the two-norm run's (same seed, same noise).
    from studies.montecarlo.campaign import monte_carlo
    from studies.simulation.trajectories import experiment_trajectory

    kw = dict(samples=samples, trajectory=experiment_trajectory(), duration=0.5, chunk_size=3, progress=False)
    two = monte_carlo(("hinf",), allocator=make_allocator("two-norm"), **kw).metrics["hinf"]
    qp = monte_carlo(("hinf",), allocator=make_allocator("qp"), **kw).metrics["hinf"]
    assert np.all(np.max(qp["peak_forces_N"], axis=1) < 510.0)
    np.testing.assert_allclose(qp["rms_error_rad"], two["rms_error_rad"], rtol=1e-9)
    np.testing.assert_allclose(qp["peak_forces_N"], two["peak_forces_N"], rtol=1e-9)
