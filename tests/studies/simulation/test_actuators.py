"""Tests of studies.simulation.actuators: the Section 2 force loop (bandwidths, saturation, rate limit)."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from hinfdesign.errors import InvalidArgumentError
from studies.simulation.actuators import HydraulicActuator, IdealActuator, make_actuator

# The step formulas are closed forms of the exponential: agreement to round-off.
EXACT_TOL = 1e-12
# Measuring a -3 dB point from a 1e-5 s simulation of a 100 Hz loop: the zero-order
# hold of the command adds a lag of order omega h / 2 = 3e-3.
BODE_TOL = 5e-3


def test_bandwidth_interpolates_between_the_section_2_points():
    bw = HydraulicActuator.bandwidth_hz(np.array([0.0, 20.0, 265.0, 510.0, 900.0]))
    # Section 2: 100 Hz at 20 N, 50 Hz at 510 N; linear in between (module docstring), held outside.
    np.testing.assert_allclose(bw, [100.0, 100.0, 75.0, 50.0, 50.0], rtol=EXACT_TOL)
    assert HydraulicActuator.bandwidth_hz(20.0, bandwidth_scale=1.2) == pytest.approx(120.0, rel=EXACT_TOL)


def test_step_mean_and_double_integral_match_quadrature():
    act, h = HydraulicActuator(), 1e-3
    f0, cmd = np.array([5.0]), np.array([15.0])
    out = act.step(f0, cmd, h)
    w = 2 * math.pi * 100.0  # |command| < 20 N
    f = lambda t: 15.0 + (5.0 - 15.0) * math.exp(-w * t)
    assert out.final[0] == pytest.approx(f(h), rel=EXACT_TOL)
    assert out.mean[0] == pytest.approx(quad(f, 0, h)[0] / h, rel=1e-10)
    double = quad(lambda s: quad(f, 0, s)[0], 0, h)[0]
    assert out.double[0] == pytest.approx(2 * double / h**2, rel=1e-10)


def test_small_signal_bandwidth_is_100_hz_by_simulation():
    # Independent check: drive the loop with a 10 N sine at 100 Hz in tiny steps; the
    # steady amplitude of a first-order loop at its bandwidth is 1/sqrt(2) of the command.
    act, h = HydraulicActuator(), 1e-5
    t = np.arange(0, 0.1, h)
    cmd = 10.0 * np.sin(2 * math.pi * 100.0 * t)
    f, out = np.zeros(1), np.empty(t.size)
    for k in range(t.size):
        f = act.step(f, cmd[k:k + 1], h).final
        out[k] = f[0]
    tail = t > 0.05
    x = np.column_stack([np.sin(2 * math.pi * 100 * t[tail]), np.cos(2 * math.pi * 100 * t[tail])])
    a, b = np.linalg.lstsq(x, out[tail], rcond=None)[0]
    assert math.hypot(a, b) / 10.0 == pytest.approx(1 / math.sqrt(2), rel=BODE_TOL)


def test_saturation_and_rate_limit():
    act = HydraulicActuator(rate_limit=1e4)
    out = act.step(np.zeros(2), np.array([600.0, -100.0]), 1e-3)
    assert out.saturated.tolist() == [True, False]
    assert np.all(np.abs(out.final) <= 1e4 * 1e-3 + EXACT_TOL)  # |df| <= R h
    held = HydraulicActuator().step(np.array([510.0]), np.array([2000.0]), 1e-3)
    assert held.final[0] == pytest.approx(510.0, rel=EXACT_TOL)  # never beyond the 510 N limit


def test_ideal_actuator_passes_the_command():
    out = IdealActuator().step(np.zeros(2), np.array([1e4, -3.0]), 1e-3)
    assert out.final.tolist() == [1e4, -3.0] and not out.saturated.any()


def test_bad_names_and_values():
    with pytest.raises(InvalidArgumentError, match="actuator"):
        make_actuator("pneumatic")
    with pytest.raises(InvalidArgumentError, match="rate_limit"):
        HydraulicActuator(rate_limit=-1.0)
