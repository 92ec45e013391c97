"""Tests of studies.simulation.trajectories: derivatives, the experiment-like motion, CSV input, range checks."""

import math

import numpy as np
import pytest

from hinfdesign.errors import InvalidArgumentError
from studies.simulation.trajectories import (DEFAULT_CENTER, QuinticTrajectory, SineTrajectory, check_within_range,
                                  experiment_trajectory, load_csv_trajectory, make_trajectory)

# Central differences at 1e-4 s on motions with third derivatives below 1e3 rad/s^3.
FD_TOL = 1e-5


def _finite_difference_check(traj, t):
    s = traj.sample(t)
    h = t[1] - t[0]
    np.testing.assert_allclose(np.gradient(s.position, h)[1:-1], s.velocity[1:-1], atol=FD_TOL * 10)
    np.testing.assert_allclose(np.gradient(s.velocity, h)[1:-1], s.acceleration[1:-1], atol=FD_TOL * 1e3)


def test_quintic_is_rest_to_rest_and_consistent():
    traj = QuinticTrajectory(start=0.2, end=0.7, move_time=1.0, t0=0.5)
    s = traj.sample(np.array([0.0, 0.5, 1.0, 1.5, 3.0]))
    np.testing.assert_allclose(s.position, [0.2, 0.2, 0.45, 0.7, 0.7], atol=1e-15)
    # peak velocity of 10u^3 - 15u^4 + 6u^5 is 15/8 at u = 1/2 (closed form)
    assert s.velocity[2] == pytest.approx(0.5 * 15 / 8)
    np.testing.assert_allclose(s.velocity[[0, 1, 3, 4]], 0.0, atol=1e-15)
    _finite_difference_check(traj, np.arange(0, 2.5, 1e-4))


def test_sine_and_experiment_derivatives():
    _finite_difference_check(SineTrajectory(amplitude=0.2, frequency=1.0), np.arange(0, 2, 1e-4))
    exp = experiment_trajectory()
    _finite_difference_check(exp, np.arange(0, exp.default_duration, 1e-4))
    s = exp.sample(np.array([0.0, 1.5, 3.0, 4.5]))
    # waypoints center, +A, -A, center, a move of 1 s after each 0.5 s rest
    np.testing.assert_allclose(s.position, DEFAULT_CENTER + np.array([0.0, 0.5, -0.5, 0.0]), atol=1e-12)


def test_csv_round_trip(tmp_path):
    t = np.linspace(0, 4, 4001)
    path = tmp_path / "ref.csv"
    np.savetxt(path, np.column_stack([t, 0.7 + 0.1 * np.sin(t)]), delimiter=",", header="time,angle", comments="")
    traj = load_csv_trajectory(path)
    s = traj.sample(np.array([1.0, 2.0]))
    # a natural cubic spline through 1 ms samples of a unit-frequency sine: errors ~ h^2 in the second derivative
    np.testing.assert_allclose(s.position, 0.7 + 0.1 * np.sin([1.0, 2.0]), atol=1e-10)
    np.testing.assert_allclose(s.acceleration, -0.1 * np.sin([1.0, 2.0]), atol=1e-5)


def test_csv_missing_column(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("time,position\n0,0\n1,0\n")
    with pytest.raises(InvalidArgumentError, match="missing: angle"):
        load_csv_trajectory(path)


def test_out_of_range_trajectory_is_rejected():
    traj = make_trajectory("sine", amplitude=3.0, frequency=0.5)
    with pytest.raises(InvalidArgumentError, match="trajectory"):
        check_within_range(traj.sample(np.linspace(0, 2, 101)))
    with pytest.raises(InvalidArgumentError, match="trajectory"):
        make_trajectory("zigzag")
    assert math.isfinite(make_trajectory("step").sample(np.zeros(1)).position[0])


def test_a_csv_path_with_another_trajectory_is_refused():
    # Silently ignoring the file would simulate a motion the user did not ask for.
    with pytest.raises(InvalidArgumentError, match="csv"):
        make_trajectory("sine", csv_path="motion.csv")
