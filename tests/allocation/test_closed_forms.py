"""Tests of allocation.closed_forms (Eqs. 6, 8, 9, 10 and Sec. 3.3).

Independent references: numpy's pseudo-inverse, scipy's HiGHS LP solver, a KKT
linear system, and a brute-force scan along the nullspace for m = 2.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from hypothesis.extra.numpy import arrays
from scipy.optimize import linprog

from allocation import closed_forms as cf
from allocation.kinematics import DEFAULT_GEOMETRY
from hinfdesign.errors import InvalidArgumentError

# Closed forms are a few flops: agreement with another direct method to
# round-off, scaled by the data (entries up to 1e2).
DIRECT_TOL = 1e-10
# HiGHS's default feasibility/optimality tolerances are 1e-7.
LP_TOL = 1e-6

finite = st.floats(-10, 10, allow_nan=False).filter(lambda v: abs(v) > 1e-3)


@st.composite
def single_dof(draw, max_m=8, batch=True):
    m = draw(st.integers(2, max_m))
    nb = draw(st.integers(1, 4)) if batch else 1
    J = draw(arrays(float, (nb, m), elements=finite))
    tau = draw(arrays(float, (nb,), elements=st.floats(-100, 100)))
    return J, tau


ALLOCATORS = [cf.min_two_norm_forces, cf.min_inf_norm_forces, cf.min_one_norm_forces,
              lambda J, t: cf.blended_forces(J, t, 0.3)]


@settings(max_examples=60, deadline=None)
@given(data=single_dof())
def test_every_allocator_produces_the_torque(data):
    J, tau = data
    for alloc in ALLOCATORS:
        f = alloc(J, tau)  # Eq. 6: tau = J^T f
        np.testing.assert_allclose(np.sum(J * f, axis=-1), tau, rtol=DIRECT_TOL, atol=DIRECT_TOL)


@settings(max_examples=60, deadline=None)
@given(data=single_dof())
def test_two_norm_is_pseudo_inverse_and_orthogonal_to_nullspace(data):
    J, tau = data
    f = cf.min_two_norm_forces(J, tau)
    for k in range(len(tau)):
        expected = np.linalg.pinv(J[k][None, :]) @ [tau[k]]  # Eq. 8 = pinv(J^T) tau
        np.testing.assert_allclose(f[k], expected, rtol=DIRECT_TOL, atol=DIRECT_TOL)
        # orthogonal to every vector of null(J^T): f is a multiple of J
        null = np.linalg.svd(J[k][None, :])[2][1:]
        np.testing.assert_allclose(null @ f[k], 0, atol=DIRECT_TOL * (1 + abs(tau[k])))


@settings(max_examples=40, deadline=None)
@given(data=single_dof())
def test_inf_norm_equal_magnitudes_and_least_maximum(data):
    J, tau = data
    f = cf.min_inf_norm_forces(J, tau)
    for k in range(len(tau)):
        mag = np.abs(f[k])
        np.testing.assert_allclose(mag, mag[0], rtol=DIRECT_TOL, atol=DIRECT_TOL)  # all j_i != 0 here
        m = J.shape[1]
        # LP: min t s.t. J^T f = tau, -t <= f_i <= t; variables (f, t)
        A_ub = np.block([[np.eye(m), -np.ones((m, 1))], [-np.eye(m), -np.ones((m, 1))]])
        res = linprog(np.r_[np.zeros(m), 1.0], A_ub=A_ub, b_ub=np.zeros(2 * m),
                      A_eq=np.r_[J[k], 0.0][None, :], b_eq=[tau[k]], bounds=[(None, None)] * (m + 1))
        assert res.status == 0
        assert mag.max() == pytest.approx(res.fun, rel=LP_TOL, abs=LP_TOL)


def test_inf_norm_brute_force_along_nullspace_m2():
    # every solution of J^T f = tau is f_2norm + alpha n (m = 2); scan alpha finely
    J = DEFAULT_GEOMETRY.jacobian(0.3)
    tau = 12.0
    f = cf.min_inf_norm_forces(J, tau)
    base, n = cf.min_two_norm_forces(J, tau), cf.preload_direction(J)
    alphas = np.linspace(-2000, 2000, 400001)
    scan = np.max(np.abs(base + alphas[:, None] * n), axis=1).min()
    assert np.max(np.abs(f)) <= scan + 1e-9
    assert np.max(np.abs(f)) == pytest.approx(scan, rel=1e-4)  # grid step 0.01 N


def test_inf_norm_with_a_zero_entry_sets_that_force_to_zero():
    # documented choice: least 2-norm among the (non-unique) minimisers
    f = cf.min_inf_norm_forces(np.array([2.0, 0.0, -1.0]), 6.0)
    np.testing.assert_allclose(f, [2.0, 0.0, -2.0])  # |tau| / ||J||_1 = 2


@settings(max_examples=40, deadline=None)
@given(data=single_dof())
def test_one_norm_matches_lp(data):
    J, tau = data
    f = cf.min_one_norm_forces(J, tau)
    m = J.shape[1]
    for k in range(len(tau)):
        # LP: min sum s s.t. J^T f = tau, -s <= f <= s; variables (f, s)
        A_ub = np.block([[np.eye(m), -np.eye(m)], [-np.eye(m), -np.eye(m)]])
        res = linprog(np.r_[np.zeros(m), np.ones(m)], A_ub=A_ub, b_ub=np.zeros(2 * m),
                      A_eq=np.r_[J[k], np.zeros(m)][None, :], b_eq=[tau[k]], bounds=[(None, None)] * (2 * m))
        assert res.status == 0
        assert np.sum(np.abs(f[k])) == pytest.approx(res.fun, rel=LP_TOL, abs=LP_TOL)


def test_one_norm_ties_share_equally():
    f = cf.min_one_norm_forces(np.array([1.0, -1.0, 0.5]), 4.0)
    np.testing.assert_allclose(f, [2.0, -2.0, 0.0])


@settings(max_examples=40, deadline=None)
@given(fractions=st.lists(st.floats(0, 1), min_size=1, max_size=30))
def test_eq10_unit_orthogonal_and_oriented(fractions):
    geom = DEFAULT_GEOMETRY
    low, high = geom.angle_range
    gamma = low + np.asarray(fractions) * (high - low)
    J = geom.jacobian(gamma)
    n = cf.preload_direction(J)
    np.testing.assert_allclose(np.linalg.norm(n, axis=-1), 1.0, rtol=DIRECT_TOL)
    np.testing.assert_allclose(np.sum(J * n, axis=-1), 0.0, atol=DIRECT_TOL)
    # Eq. 10 as printed, case by case on gamma, is the same vector (the reading documented)
    np.testing.assert_allclose(cf.preload_direction(J, gamma), n, atol=DIRECT_TOL)


def test_eq10_orientation_is_tension_between_the_actuators():
    geom = DEFAULT_GEOMETRY
    gamma = np.linspace(0.01, geom.psi - 0.01, 50)
    assert np.all(cf.preload_direction(geom.jacobian(gamma)) < 0)  # both n_i < 0 for 0 < gamma < psi


@settings(max_examples=30, deadline=None)
@given(n=st.integers(1, 4), seed=st.integers(0, 2**32 - 1))
def test_nullspace_direction_general(n, seed):
    J = np.random.default_rng(seed).normal(size=(3, n + 1, n))
    v = cf.nullspace_direction(J)
    np.testing.assert_allclose(np.linalg.norm(v, axis=-1), 1.0, rtol=DIRECT_TOL)
    np.testing.assert_allclose(np.einsum("kij,ki->kj", J, v), 0.0, atol=DIRECT_TOL)
    if n == 1:
        np.testing.assert_allclose(v, cf.preload_direction(J[..., 0]), atol=DIRECT_TOL)


def test_two_norm_with_preload():
    J = DEFAULT_GEOMETRY.jacobian(np.array([-0.5, 0.2, 1.0]))
    f = cf.two_norm_with_preload(J, np.array([5.0, -3.0, 10.0]), 100.0)
    np.testing.assert_allclose(np.sum(J * f, -1), [5.0, -3.0, 10.0], atol=DIRECT_TOL)
    np.testing.assert_allclose(np.sum(cf.preload_direction(J) * f, -1), 100.0, atol=DIRECT_TOL)


def test_blend_end_points():
    J = DEFAULT_GEOMETRY.jacobian(0.4)
    np.testing.assert_allclose(cf.blended_forces(J, 7.0, 1.0), cf.min_two_norm_forces(J, 7.0))
    np.testing.assert_allclose(cf.blended_forces(J, 7.0, 0.0), cf.min_inf_norm_forces(J, 7.0))
    with pytest.raises(InvalidArgumentError, match="weight"):
        cf.blended_forces(J, 7.0, 1.5)


@settings(max_examples=30, deadline=None)
@given(n=st.integers(1, 3), extra=st.integers(1, 4), seed=st.integers(0, 2**32 - 1), diagonal=st.booleans())
def test_weighted_two_norm_solves_kkt(n, extra, seed, diagonal):
    rng = np.random.default_rng(seed)
    m = n + extra
    J, tau = rng.normal(size=(m, n)), rng.normal(size=n)
    if diagonal:
        w = rng.uniform(0.1, 10, size=m)
        W = np.diag(w)
    else:
        A = rng.normal(size=(m, m))
        W = w = A @ A.T + 0.1 * np.eye(m)
    f = cf.weighted_two_norm_forces(J, tau, weights=w)
    # stationarity W f = J mu and J^T f = tau: one linear system
    kkt = np.block([[W, -J], [J.T, np.zeros((n, n))]])
    expected = np.linalg.solve(kkt, np.r_[np.zeros(m), tau])[:m]
    np.testing.assert_allclose(f, expected, rtol=1e-8, atol=1e-8)


def test_bad_input_named():
    with pytest.raises(InvalidArgumentError, match="J"):
        cf.min_two_norm_forces(np.zeros(2), 1.0)
    with pytest.raises(InvalidArgumentError, match="tau"):
        cf.min_two_norm_forces(np.ones((3, 2)), np.ones(4))
    with pytest.raises(InvalidArgumentError, match="J"):
        cf.min_inf_norm_forces([1.0, math.nan], 1.0)
    with pytest.raises(InvalidArgumentError, match="weights"):
        cf.weighted_two_norm_forces(np.ones((2, 1)), [1.0], weights=[1.0, -1.0])
    with pytest.raises(InvalidArgumentError, match="J"):
        cf.nullspace_direction(np.ones((3, 2)))
