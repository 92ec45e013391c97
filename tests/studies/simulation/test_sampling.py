"""studies.simulation.trajectories.check_sampled: no trajectory aliases silently at the controller rate.

Shannon: a sine at or above rate / 2 is indistinguishable, at the samples, from one
below it. Tabulated cases: a 300 Hz sine tabulated at 5 kHz carries all its variation
above the 200 Hz Nyquist frequency of a 400 Hz controller and none above 500 Hz; a
quintic move (content below a few Hz) tabulated at 10 kHz carries none above 500 Hz.
"""

import math

import numpy as np
import pytest

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.paper.controllers import paper_controller
from studies.simulation.joint import JointParameters, simulate
from studies.simulation.trajectories import (DEFAULT_CENTER, SineTrajectory, TabulatedTrajectory, _quintic,
                                             check_sampled)


def test_sine_at_or_above_nyquist_is_refused_by_the_simulator():
    params = JointParameters.batch(inertia=0.71)
    for frequency in (500.0, 600.0):
        with pytest.raises(InvalidArgumentError) as err:
            simulate(paper_controller("hinf"), params, SineTrajectory(amplitude=1e-3, frequency=frequency),
                     duration=0.01, rate_hz=1000.0)
        assert err.value.name == "frequency"
    check_sampled(SineTrajectory(amplitude=1e-3, frequency=499.0), 1000.0)


def _table(times, angle):
    return TabulatedTrajectory(time=times, angle=angle, source="test")


def test_tabulated_content_above_nyquist_is_refused():
    t = np.arange(0, 0.2, 1 / 5000)
    fast = _table(t, DEFAULT_CENTER + 0.01 * np.sin(2 * math.pi * 300.0 * t))
    with pytest.raises(InvalidArgumentError) as err:
        check_sampled(fast, 400.0)
    assert err.value.name == "rate_hz"
    check_sampled(fast, 1000.0)


def test_smooth_tabulated_motion_finely_sampled_is_accepted():
    t = np.arange(0, 3.0, 1e-4)
    s, _, _ = _quintic(np.clip(t - 0.5, 0.0, 1.0))
    check_sampled(_table(t, DEFAULT_CENTER + 0.5 * s), 1000.0)
    check_sampled(_table(t, DEFAULT_CENTER + 0.5 * s), 50.0)
