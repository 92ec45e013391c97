"""The two-actuator batch path gives bit for bit the general path's forces, and the same verdicts.

The independent method is the general path itself: :func:`allocation.problem.build_problem` then
:func:`allocation.ladder.solve_problem`, which validates per problem and solves in power-of-two scaled
units (:mod:`allocation.scaling`). An exact power-of-two change of units commutes with the closed form's
rounding, so the forces must be equal, not merely close; the torque is summed in another order (einsum),
hence 1 ulp.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from allocation import ACTUATOR_FORCE_LIMIT_N as FMAX, DEFAULT_GEOMETRY, allocate, build_problem
from allocation.ladder import solve_problem
from allocation.two_actuator_batch import SAFE_EXPONENT
from hinfdesign.errors import InvalidArgumentError


def _batch(n=4000, seed=0, scale_j=1.0, torque=45.0):
    rng = np.random.default_rng(seed)
    low, high = DEFAULT_GEOMETRY.angle_range
    gamma = rng.uniform(low, high, size=n)
    gamma[:3] = (0.0, low, high)                   # j1 = 0 at gamma = 0; the ends of the angle range
    return DEFAULT_GEOMETRY.jacobian(gamma) * scale_j, rng.uniform(-torque, torque, size=n)


def _general(J, tau, **box):
    return solve_problem(build_problem(J, tau, batch=True, **box))


CASES = {
    "paper box": ({}, {"fmin": -FMAX, "fmax": FMAX}),
    "upper only": ({}, {"fmax": 300.0}),
    "lower only": ({}, {"fmin": -300.0}),
    "one-sided box": ({}, {"fmin": 0.0, "fmax": FMAX}),
    "tight box": ({"torque": 200.0}, {"fmin": -20.0, "fmax": 20.0}),
    "integer limits": ({}, {"fmin": -510, "fmax": 510}),
    "numpy limits": ({}, {"fmin": np.float64(-510.0), "fmax": np.int64(510)}),
    "millimetres": ({"scale_j": 1000.0}, {"fmin": -FMAX, "fmax": FMAX}),
    "2^250 arms": ({"scale_j": 2.0**250}, {"fmin": -FMAX, "fmax": FMAX}),
    "2^-250 arms": ({"scale_j": 2.0**-250, "torque": 1e-74}, {"fmin": -FMAX, "fmax": FMAX}),
    "beyond the safe range": ({"scale_j": 2.0**(SAFE_EXPONENT + 10)}, {"fmin": -FMAX, "fmax": FMAX}),
    "2^250 limits": ({}, {"fmin": -2.0**250, "fmax": 2.0**250}),
    "huge limits": ({}, {"fmin": -1e200, "fmax": 1e200}),
}


@pytest.mark.parametrize("kind", sorted(CASES))
def test_batch_path_matches_the_general_path(kind):
    data, box = CASES[kind]
    J, tau = _batch(**data)
    fast, general = allocate(J, tau, batch=True, **box), _general(J, tau, **box)
    assert np.array_equal(fast.forces, general.forces)
    assert np.array_equal(fast.saturated, general.saturated)
    assert np.array_equal(fast.active, general.active)
    assert fast.method == general.method == "nullspace"
    np.testing.assert_allclose(fast.torque, general.torque, rtol=4 * np.finfo(float).eps, atol=0)
    assert fast.saturated.dtype == bool and fast.active.dtype == np.int8 and fast.torque.shape == tau.shape


def test_some_samples_saturate_and_some_bounds_are_active():
    """The table above is not vacuous: the paper box at 45 N m saturates some samples (capacity 25..41 N m)."""
    J, tau = _batch()
    result = allocate(J, tau, batch=True, fmin=-FMAX, fmax=FMAX)
    assert 0 < result.saturated.sum() < tau.size and np.any(result.active == 1) and np.any(result.active == -1)


def test_roundoff_arms_are_zeroed_as_in_the_general_path():
    """j1 = sin(pi)-size next to j2 = 1 is round-off (allocation.scaling.zero_roundoff_arms): no force on it."""
    J = np.array([[1e-17, 0.05], [0.05, -2e-18], [0.03, 0.04]])
    tau = np.array([1.0, -2.0, 3.0])
    fast, general = allocate(J, tau, batch=True, fmin=-FMAX, fmax=FMAX), _general(J, tau, fmin=-FMAX, fmax=FMAX)
    assert np.array_equal(fast.forces, general.forces)
    assert fast.forces[0, 0] == 0.0 and fast.forces[1, 1] == 0.0


@pytest.mark.parametrize("bad, name", [("nan J", "J"), ("inf tau", "tau"), ("zero J", "J"), ("fmin > fmax", "fmin"),
                                       ("nan fmax", "fmax")])
def test_bad_batches_get_the_general_paths_refusal(bad, name):
    J, tau = _batch(n=10)
    box = {"fmin": -FMAX, "fmax": FMAX}
    if bad == "nan J":
        J[4, 1] = math.nan
    elif bad == "inf tau":
        tau[2] = math.inf
    elif bad == "zero J":
        J[5] = 0.0
    elif bad == "fmin > fmax":
        box = {"fmin": 10.0, "fmax": -10.0}
    else:
        box = {"fmin": -1.0, "fmax": math.nan}
    with pytest.raises(InvalidArgumentError, match=name):
        allocate(J, tau, batch=True, **box)


def test_the_paper_batch_takes_the_batch_path(monkeypatch):
    """The benchmark's case never builds the general problem (its per-array copies are what this path saves)."""
    from allocation import ladder

    def refuse(*args, **kwargs):
        raise AssertionError("general path taken")

    monkeypatch.setattr(ladder, "build_problem", refuse)
    J, tau = _batch(n=100)
    assert allocate(J, tau, batch=True, fmin=-FMAX, fmax=FMAX).forces.shape == (100, 2)
    with pytest.raises(AssertionError, match="general path"):
        allocate(J, tau, batch=True, fmin=-FMAX, fmax=FMAX, preload=10.0)
