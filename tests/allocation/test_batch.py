"""The batch axis of allocation.allocate: explicit, never guessed, the same answer at every batch size.

Independent checks: each sample of a batch is solved alone (``batch=False``);
without limits the answer is the minimum 2-norm solution ``f = J (J^T J)^-1 tau``
(Eq. 8 for ``n = 1``, the Moore-Penrose solution for any ``n``), computed here by
``numpy.linalg.lstsq`` on ``J^T f = tau``.
"""

import numpy as np
import pytest

from allocation import DEFAULT_GEOMETRY, allocate, closed_forms
from hinfdesign.errors import InvalidArgumentError

# Both paths are exact solutions of the same linear or active-set system: round-off on forces of order 1.
ROUNDOFF = 1e-10


def _lstsq(J, tau):
    """Minimum-norm solution of ``J^T f = tau`` for one sample (J (m, n), tau (n,))."""
    return np.linalg.lstsq(J.T, tau, rcond=None)[0]


@pytest.mark.parametrize("size", [1, 2, 3])
@pytest.mark.parametrize("m, n", [(2, 1), (2, 2), (3, 1), (3, 2), (4, 3)])
@pytest.mark.parametrize("limits", [False, True])
def test_every_batch_size_matches_the_samples_solved_alone(size, m, n, limits):
    rng = np.random.default_rng(100 * size + 10 * m + n)
    J = rng.normal(size=(size, m, n))
    tau = rng.normal(size=(size, n))
    box = {"fmin": -0.8, "fmax": 0.8} if limits else {}
    J2, tau2 = (J[:, :, 0], tau[:, 0]) if n == 1 else (J, tau)       # the (N, m) form for one joint
    res = allocate(J2, tau2, batch=True, **box)
    assert res.forces.shape == (size, m)
    for k in range(size):
        one = allocate(J2[k], tau2[k], batch=False, **box)
        np.testing.assert_allclose(res.forces[k], one.forces, rtol=0, atol=ROUNDOFF)
        assert bool(res.saturated[k]) == bool(one.saturated)
        if not limits:
            np.testing.assert_allclose(res.forces[k], _lstsq(J[k], tau[k]), rtol=0, atol=ROUNDOFF)


def test_square_two_dimensional_J_is_refused_without_batch():
    J = DEFAULT_GEOMETRY.jacobian(np.array([0.3, 1.2]))                # (2, 2): two samples of the joint
    tau = np.array([10.0, -5.0])
    with pytest.raises(InvalidArgumentError) as err:
        allocate(J, tau)
    assert err.value.name == "batch"
    # batch=True: two one-joint problems, Eq. 8 per row
    np.testing.assert_allclose(allocate(J, tau, batch=True).forces, closed_forms.min_two_norm_forces(J, tau),
                               rtol=1e-12)
    # batch=False: one two-torque problem, J^T f = tau has the unique solution f = J^-T tau
    np.testing.assert_allclose(allocate(J, tau, batch=False).forces, np.linalg.solve(J.T, tau), rtol=1e-12)


@pytest.mark.parametrize("J_shape, tau_shape, batched", [
    ((2,), (), False), ((5, 2), (5,), True), ((3, 2), (2,), False), ((4, 3, 2), (4, 2), True),
    ((4, 3, 1), (4,), True), ((3, 1), (), False),
])
def test_unambiguous_shapes_are_inferred(J_shape, tau_shape, batched):
    rng = np.random.default_rng(7)
    J, tau = rng.normal(size=J_shape), rng.normal(size=tau_shape)
    inferred = allocate(J, tau)
    explicit = allocate(J, tau, batch=batched)
    np.testing.assert_array_equal(inferred.forces, explicit.forces)
    assert np.asarray(inferred.saturated).ndim == (1 if batched else 0)
