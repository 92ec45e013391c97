"""Every fast solver against the Clarabel reference (issue 3, Verification).

The reference (allocation.cvxpy_reference) is independent of the fast paths:
a generic conic formulation solved by an interior-point method.
"""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from allocation import allocate
from allocation.problem import Preload

from allocation_cases import assert_agree, assert_within_limits, random_instance

seeds = st.integers(0, 2**32 - 1)
norms = st.sampled_from(["2", "inf", "1"])


@settings(max_examples=25, deadline=None)
@given(seed=seeds, n=st.integers(1, 3), norm=norms, demand=st.sampled_from([0.3, 3.0]),
       preload=st.sampled_from([None, 0.2, "exact"]))
def test_nullspace_solver_equals_reference(seed, n, norm, demand, preload):
    J, tau, kw = random_instance(seed, n + 1, n, demand=demand)
    pre = Preload(0.2, exact=True) if preload == "exact" else preload
    ref = allocate(J, tau, norm=norm, preload=pre, method="cvxpy", **kw)
    fast = allocate(J, tau, norm=norm, preload=pre, method="nullspace", **kw)
    assert fast.method.startswith("nullspace")
    assert_agree(fast, ref)
    assert_within_limits(fast, kw["fmin"], kw["fmax"])


@settings(max_examples=30, deadline=None)
@given(seed=seeds, m=st.integers(2, 8), n=st.integers(1, 3), norm=norms, demand=st.sampled_from([0.3, 3.0]),
       limits=st.booleans())
def test_dense_solver_equals_reference(seed, m, n, norm, demand, limits):
    if m < n + 1:
        m = n + 1
    J, tau, kw = random_instance(seed, m, n, demand=demand, limits=limits)
    ref = allocate(J, tau, norm=norm, method="cvxpy", **kw)
    fast = allocate(J, tau, norm=norm, method="daqp", **kw)
    assert fast.method == "daqp"
    assert_agree(fast, ref)
    if limits:
        assert_within_limits(fast, kw["fmin"], kw["fmax"])


@settings(max_examples=15, deadline=None)
@given(seed=seeds, m=st.integers(2, 6), n=st.integers(1, 3), norm=norms)
def test_weighted_and_prioritised_equal_reference(seed, m, n, norm):
    m = max(m, n + 1)
    J, tau, kw = random_instance(seed, m, n, demand=3.0)
    rng = np.random.default_rng(seed + 1)
    kw.update(weights=rng.uniform(0.2, 5.0, size=m), priority=rng.uniform(0.2, 5.0, size=n))
    ref = allocate(J, tau, norm=norm, method="cvxpy", **kw)
    for method in (["nullspace", "daqp"] if m == n + 1 else ["daqp"]):
        assert_agree(allocate(J, tau, norm=norm, method=method, **kw), ref, weights=kw["weights"])


@settings(max_examples=15, deadline=None)
@given(seed=seeds, m=st.integers(2, 8), n=st.integers(1, 3), norm=norms)
def test_closed_forms_equal_reference_without_limits(seed, m, n, norm):
    m = max(m, n + 1)
    if norm != "2":
        n = 1
    J, tau, _ = random_instance(seed, m, n, limits=False)
    closed = allocate(J, tau, norm=norm)
    assert closed.method == "closed_form"
    assert_agree(closed, allocate(J, tau, norm=norm, method="cvxpy"))


def test_inf_norm_capacity_of_paper_joint():
    # Sec. 3.2: the inf-norm maximises torque under limits; the largest attainable
    # torque with |f_i| <= fmax is fmax (|j1| + |j2|) (Eq. 9 at ||f||_inf = fmax).
    from allocation.kinematics import ACTUATOR_FORCE_LIMIT_N as FMAX, DEFAULT_GEOMETRY

    gamma = np.linspace(-1.4, 3.0, 7)
    J = DEFAULT_GEOMETRY.jacobian(gamma)
    capacity = FMAX * np.sum(np.abs(J), axis=1)
    for method in ("nullspace", "cvxpy"):
        res = allocate(J, 10 * capacity, norm="inf", fmin=-FMAX, fmax=FMAX, method=method)
        assert np.all(res.saturated)
        np.testing.assert_allclose(res.torque, capacity, rtol=1e-7)
        # just below capacity it is attainable, with equal magnitudes (Eq. 9)
        below = allocate(J, capacity * (1 - 1e-6), norm="inf", fmin=-FMAX, fmax=FMAX, method=method)
        assert not np.any(below.saturated)


def test_saturated_forces_minimise_error_then_norm():
    # m = 2, tau beyond the box: the answer is the box vertex maximising J^T f (nullspace_solver docstring)
    J = np.array([0.03, -0.04])
    res = allocate(J, 100.0, fmin=-510, fmax=510)
    np.testing.assert_allclose(res.forces, [510, -510])
    assert res.saturated and res.torque == pytest.approx(510 * 0.07)
    np.testing.assert_array_equal(res.active, [1, -1])


def test_zero_entry_saturated_prefers_least_norm():
    # j1 = 0 (gamma = 0 of the paper's joint): f1 does not act, so the least norm sets it to 0
    J = np.array([0.0, 0.05])
    for method in ("nullspace", "daqp", "cvxpy"):
        res = allocate(J, 100.0, fmin=-510, fmax=510, method=method)
        np.testing.assert_allclose(res.forces, [0.0, 510.0], atol=1e-5)


def test_two_actuators_saturated_with_a_zero_entry_is_finite():
    # j_i = 0 with tau beyond the box: f_i = 0 works nothing, so the other force takes its limit
    # (test_zero_entry_saturated_prefers_least_norm, batched; round-off once made this NaN)
    rng = np.random.default_rng(3)
    J = rng.normal(size=(500, 2))
    J[::2, 0] = 0.0
    J[1::2, 1] = 0.0
    res = allocate(J, 10.0 * rng.normal(size=500), fmin=-1.0, fmax=1.0, method="nullspace")
    assert np.all(np.isfinite(res.forces))
    np.testing.assert_allclose(res.forces[J == 0.0], 0.0, atol=1e-12)
    np.testing.assert_allclose(np.abs(res.forces[(J != 0.0) & res.saturated[:, None]]), 1.0)
