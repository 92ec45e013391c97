"""Allocation across the floating-point range: scaled units (allocation.scaling) and round-off moment arms.

Independent checks: Eq. 8 written out for two actuators, f = J tau / ||J||^2, in
Python floats on hand-scaled data; the exact invariance of the problem under
J -> c J, tau -> c d tau, bounds and preload -> d bounds, forces -> d f
(allocation.scaling's docstring), which for powers of two c, d holds to the bit;
and the Clarabel reference.
"""

import math

import numpy as np
import pytest

from allocation import DEFAULT_GEOMETRY, JointGeometry, Preload, allocate
from allocation.scaling import ARM_ROUNDOFF
from hinfdesign.errors import InvalidArgumentError
from tests.allocation.cases import random_instance


def test_huge_jacobian_gives_tiny_forces_not_zeros():
    res = allocate([1e200, 2e200], 1.0)
    # Eq. 8 with ||J||^2 = 5e400 computed as 5 * (1e200)^2 without forming it: f = [1, 2] / (5e200)
    np.testing.assert_allclose(res.forces, [1.0 / 5e200, 2.0 / 5e200], rtol=1e-15)
    assert not res.saturated
    res = allocate([1e-200, 2e-200], 1.0, fmin=-1e300, fmax=1e300)
    np.testing.assert_allclose(res.forces, [1e200 / 5.0, 2e200 / 5.0], rtol=1e-15)
    assert not res.saturated


def test_torque_beyond_the_float_range_is_refused_without_limits_and_saturates_with_them():
    J = DEFAULT_GEOMETRY.jacobian(0.5)
    with pytest.raises(InvalidArgumentError) as err:
        allocate(J, 1e308)                          # |f| ~ 1e308 / 0.04: not a float
    assert err.value.name == "tau"
    res = allocate(J, 1e308, fmin=-510.0, fmax=510.0)
    # out of reach: the box vertex f_i = 510 sgn(j_i), the largest torque of the box
    np.testing.assert_array_equal(res.forces, 510.0 * np.sign(J))
    assert res.saturated and np.isfinite(res.torque)


@pytest.mark.parametrize("norm", ["2", "inf", "1"])
def test_round_off_moment_arm_carries_no_force(norm):
    J = DEFAULT_GEOMETRY.jacobian(math.pi)         # j1 = lam r sin(pi) / rho1 = 5e-18: round-off of 0
    assert 0 < abs(J[0]) <= ARM_ROUNDOFF * abs(J[1])  # 64 ulps: the rule of allocation.scaling
    for kw in ({}, {"fmin": -510.0, "fmax": 510.0}):
        res = allocate(J, 10.0, norm=norm, **kw)
        assert res.forces[0] == 0.0                 # any force there produces no torque: every norm puts none
        assert res.forces[1] == pytest.approx(10.0 / J[1], rel=1e-15)


@pytest.mark.parametrize("norm", ["2", "inf", "1"])
@pytest.mark.parametrize("j_exp, f_exp", [(-20, 0), (0, 40), (20, -30), (-600, 600), (600, -400)])
def test_solutions_are_invariant_under_power_of_two_units(norm, j_exp, f_exp):
    J, tau, kw = random_instance(700 + j_exp, 3, 2, size=5, demand=2.0)
    c, d = 2.0**j_exp, 2.0**f_exp
    J[:, 2, :] = 0.0                                # actuator 3 has no arm: e3 spans part of null(J^T)
    pre = Preload(0.1, direction=[0.0, 0.0, 1.0])
    base = allocate(J, tau, norm=norm, preload=pre, **kw)
    big = allocate(J * c, tau * (c * d), norm=norm, fmin=kw["fmin"] * d, fmax=kw["fmax"] * d,
                   preload=Preload(0.1 * d, direction=[0.0, 0.0, 1.0]))
    np.testing.assert_array_equal(big.forces, base.forces * d)
    np.testing.assert_array_equal(big.saturated, base.saturated)


def test_millimetre_geometry_with_preload_is_solved_and_agrees_with_clarabel():
    # geometry in mm (|J| ~ 40 mm) with a 300 N preload and a one-signed box: DAQP stopped at its
    # iteration limit in the joint's own units
    geom = JointGeometry(psi=DEFAULT_GEOMETRY.psi, crank=50.0, min_length=200.0)
    J = geom.jacobian(-0.564)
    kw = {"fmin": 0.0, "fmax": 510.0, "preload": 300.0}
    fast = allocate(J, 0.0, **kw)
    ref = allocate(J, 0.0, method="cvxpy", **kw)
    np.testing.assert_allclose(fast.forces, ref.forces, rtol=0, atol=1e-6 * 510.0)
    assert fast.preload_met and fast.saturated == ref.saturated


@pytest.mark.parametrize("scale", [2.0**-600, 2.0**600])
def test_default_preload_direction_at_extreme_scales(scale):
    # Eq. 10's n = [j2, -j1] / ||J|| does not depend on the scale of J
    J = DEFAULT_GEOMETRY.jacobian(0.7)
    base = allocate(J, 5.0, fmin=-510.0, fmax=510.0, preload=50.0)
    big = allocate(J * scale, 5.0 * scale, fmin=-510.0, fmax=510.0, preload=50.0)
    np.testing.assert_array_equal(big.forces, base.forces)
    assert big.preload == pytest.approx(50.0, rel=1e-12)
