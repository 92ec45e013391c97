"""Tests of allocation.kinematics against Eqs. 1-7 of Boulet and Hayward."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from allocation.kinematics import ACTUATOR_FORCE_LIMIT_N, DEFAULT_GEOMETRY, JointGeometry
from hinfdesign.errors import InvalidArgumentError

# Eqs. 3-4 invert a cosine: the arccos argument carries a round-off of about
# 2 eps lambda / r, and near arccos(+-1) that costs sqrt(4 eps lambda / r)
# ~ 3e-8 sqrt(lambda / r) rad; elsewhere the round trip is exact to a few ulps.
# Allow three times that.
ROUND_TRIP_TOL = 1e-7
# Central difference with step 1e-6 rad: truncation h^2 |rho'''| ~ 1e-13 m and
# round-off eps |rho| / h ~ 1e-10 m.
FINITE_DIFFERENCE_TOL = 1e-8
FD_STEP = 1e-6

geometries = st.builds(JointGeometry,
                       psi=st.floats(0.1, math.pi - 0.1),
                       crank=st.floats(0.01, 0.5),
                       min_length=st.floats(0.05, 1.0))


def _angles(geom, fractions):
    low, high = geom.angle_range
    return low + np.asarray(fractions) * (high - low)


@settings(max_examples=60, deadline=None)
@given(geom=geometries, fractions=st.lists(st.floats(0.0, 1.0), min_size=1, max_size=20))
def test_eqs_1_to_4_round_trip_on_both_branches(geom, fractions):
    gamma = _angles(geom, fractions)
    rho1, rho2 = geom.lengths(gamma)
    back = geom.angle_from_lengths(rho1, rho2)
    np.testing.assert_allclose(back, gamma, rtol=0, atol=ROUND_TRIP_TOL * math.sqrt(geom.lam / geom.crank))


def test_both_sensor_branches_are_used():
    # rho1 > rho2 exactly when gamma > psi/2 (identity in the kinematics docstring).
    geom = DEFAULT_GEOMETRY
    gamma = np.array([geom.psi / 2 - 0.3, geom.psi / 2 + 0.3])
    rho1, rho2 = geom.lengths(gamma)
    assert rho1[0] < rho2[0] and rho1[1] > rho2[1]
    np.testing.assert_allclose(geom.angle_from_lengths(rho1, rho2), gamma, atol=ROUND_TRIP_TOL)


def test_negative_angles_recovered_with_sign():
    # Eq. 3 alone would return |gamma|; the rule picks Eq. 4 for gamma < 0.
    geom = DEFAULT_GEOMETRY
    gamma = np.array([-1.2, -0.4, -1e-3])
    rho1, rho2 = geom.lengths(gamma)
    np.testing.assert_allclose(geom.angle_from_lengths(rho1, rho2), gamma, atol=ROUND_TRIP_TOL)


def test_lengths_span_k_to_k_plus_2r():
    # Eq. 1: rho1(0) = lambda - r = k and rho1(pi) = lambda + r = k + 2r; Eq. 2 likewise at psi, psi - pi.
    geom = DEFAULT_GEOMETRY
    rho1, rho2 = geom.lengths(np.array([0.0, math.pi, geom.psi, geom.psi - math.pi]))
    np.testing.assert_allclose(rho1[:2], [geom.min_length, geom.max_length], rtol=1e-12)
    np.testing.assert_allclose(rho2[2:], [geom.min_length, geom.max_length], rtol=1e-12)


@settings(max_examples=40, deadline=None)
@given(geom=geometries, fractions=st.lists(st.floats(0.001, 0.999), min_size=1, max_size=10))
def test_jacobian_is_derivative_of_lengths(geom, fractions):
    gamma = _angles(geom, fractions)
    up, down = geom.lengths(gamma + FD_STEP), geom.lengths(gamma - FD_STEP)
    fd = np.stack([(u - d) / (2 * FD_STEP) for u, d in zip(up, down)], axis=-1)
    np.testing.assert_allclose(geom.jacobian(gamma), fd, rtol=0, atol=FINITE_DIFFERENCE_TOL)


@settings(max_examples=40, deadline=None)
@given(geom=geometries)
def test_jacobian_has_rank_one_over_valid_range(geom):
    gamma = _angles(geom, np.linspace(0, 1, 2001))
    J = geom.jacobian(gamma)
    assert J.shape == (2001, 2)
    # smallest ||J|| is attained where one j_i vanishes: the other is then
    # lambda r |sin(psi)| / rho > 0 (Eq. 7).
    assert np.min(np.linalg.norm(J, axis=-1)) > 0.5 * geom.lam * geom.crank * math.sin(geom.psi) / geom.max_length


@pytest.mark.parametrize("psi", [0.0, math.pi, -0.5, 4.0, float("nan")])
def test_psi_multiple_of_pi_or_out_of_range_rejected(psi):
    with pytest.raises(InvalidArgumentError, match="psi"):
        JointGeometry(psi=psi, crank=0.05, min_length=0.2)


@pytest.mark.parametrize("field", ["crank", "min_length"])
def test_non_positive_lengths_rejected(field):
    kwargs = {"psi": 1.0, "crank": 0.05, "min_length": 0.2, field: -0.1}
    with pytest.raises(InvalidArgumentError, match=field):
        JointGeometry(**kwargs)


def test_lengths_outside_stroke_rejected():
    geom = DEFAULT_GEOMETRY
    with pytest.raises(InvalidArgumentError, match="rho1"):
        geom.angle_from_lengths(geom.min_length * 0.99, geom.min_length * 1.1)
    with pytest.raises(InvalidArgumentError, match="rho2"):
        geom.angle_from_lengths(geom.min_length * 1.1, geom.max_length * 1.01)


def test_angle_outside_valid_range_rejected():
    with pytest.raises(InvalidArgumentError, match="gamma"):
        DEFAULT_GEOMETRY.jacobian(math.pi + 0.01)


def test_default_torque_capacity_matches_docstring():
    # At gamma = psi/2, |j1| = |j2| = lambda r sin(psi/2) / rho (Eq. 7 by symmetry).
    geom = DEFAULT_GEOMETRY
    J = geom.jacobian(geom.psi / 2)
    rho = geom.lengths(geom.psi / 2)[0]
    expected = 2 * geom.lam * geom.crank * math.sin(geom.psi / 2) / rho
    assert np.sum(np.abs(J)) == pytest.approx(expected, rel=1e-12)
    assert ACTUATOR_FORCE_LIMIT_N * expected == pytest.approx(41.4, abs=0.05)  # the documented figure
