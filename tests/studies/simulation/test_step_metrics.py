r"""Step metrics against closed forms.

Second-order loop: G = wn^2/(s (s + 2 zeta wn)) with C = 1 gives T = wn^2/(s^2 + 2 zeta wn s + wn^2),
whose step response is y(t) = 1 - e^{-zeta wn t} (cos wd t + zeta/sqrt(1 - zeta^2) sin wd t),
wd = wn sqrt(1 - zeta^2): overshoot exp(-pi zeta/sqrt(1 - zeta^2)) at the peak time pi/wd
(Franklin, Powell and Emami-Naeini, Sec. 3.4). Rise and settling times have no closed form; they
are the roots of y(t) = 0.1, 0.9 and |y(t) - 1| = 0.02 (the last exit), found here by Brent's
method on this formula. The control is u = C (r - y) = 1 - y, largest at t = 0: peak control 1.

First-order loop: G = a/s, C = 1 gives y = 1 - e^{-a t}: rise ln(9)/a, settling ln(50)/a.
"""

import math

import control
import numpy as np
import pytest
from scipy.optimize import brentq

from studies.simulation.plant_loop import simulate_plant
from studies.simulation.step_metrics import loop_step_metrics, sampled_step_metrics
from studies.simulation.trajectories import StepTrajectory

ZETA, WN = 0.4, 10.0


def _second_order_closed_forms(zeta=ZETA, wn=WN):
    wd = wn * math.sqrt(1 - zeta**2)

    def y(t):
        return 1 - math.exp(-zeta * wn * t) * (math.cos(wd * t) + zeta / math.sqrt(1 - zeta**2) * math.sin(wd * t))

    tp = math.pi / wd
    rise = brentq(lambda t: y(t) - 0.9, 0, tp) - brentq(lambda t: y(t) - 0.1, 0, tp)
    # The last exit from the 2 % band: after the last extremum whose excursion exceeds 0.02.
    overshoot = math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2))
    last = max(k for k in range(1, 200) if overshoot**k > 0.02)   # extremum k at k pi/wd, |y - 1| = overshoot^k
    level = 1 + (0.02 if last % 2 else -0.02)
    settling = brentq(lambda t: y(t) - level, last * tp, (last + 1) * tp)
    return {"rise_time_s": rise, "settling_time_s": settling, "overshoot_percent": 100 * overshoot,
            "peak_time_s": tp, "peak_control": 1.0, "final_value": 1.0}


def _plant(zeta=ZETA, wn=WN):
    return control.tf([wn**2], [1.0, 2 * zeta * wn, 0.0])


def test_continuous_loop_metrics_match_the_second_order_closed_forms():
    metrics = loop_step_metrics(_plant(), control.tf([1.0], [1.0])).to_dict()
    for key, value in _second_order_closed_forms().items():
        assert metrics[key] == pytest.approx(value, rel=1e-8), key


def test_sampled_loop_metrics_approach_the_closed_forms_at_a_fine_sample_time():
    """At 20 kHz (wn T = 5e-4) the ZOH loop is the continuous one to O(wn T): 2e-3 relative covers it."""
    rate = 20_000.0
    run = simulate_plant(_plant(), control.tf([1.0], [1.0]), StepTrajectory(amplitude=1.0, t0=0.0, center=0.0),
                         duration=1.5, rate_hz=rate)
    metrics = sampled_step_metrics(run.time, run.output[0], final_value=1.0, control=run.control[0]).to_dict()
    for key, value in _second_order_closed_forms().items():
        assert metrics[key] == pytest.approx(value, rel=2e-3), key


def test_first_order_loop():
    a = 3.0
    metrics = loop_step_metrics(control.tf([a], [1.0, 0.0]), control.tf([1.0], [1.0]))
    assert metrics.rise_time_s == pytest.approx(math.log(9) / a, rel=1e-9)
    assert metrics.settling_time_s == pytest.approx(math.log(50) / a, rel=1e-9)
    assert metrics.overshoot_percent == pytest.approx(0.0, abs=1e-9)
    assert metrics.peak_control == pytest.approx(1.0, rel=1e-12) and metrics.final_value == pytest.approx(1.0)


def test_sampled_metrics_of_a_tabulated_first_order_response():
    """Linear interpolation between samples of y = 1 - e^{-t}: errors O(h^2) with h = 1e-4."""
    t = np.arange(0.0, 10.0, 1e-4)
    m = sampled_step_metrics(t + 0.5, 2.0 * (1 - np.exp(-t)), final_value=2.0, start=0.5)
    assert m.rise_time_s == pytest.approx(math.log(9), rel=1e-6)
    assert m.settling_time_s == pytest.approx(math.log(50), rel=1e-6)
    assert m.overshoot_percent == 0.0


def test_unstable_or_zero_gain_loops_have_no_metrics():
    assert loop_step_metrics(control.tf([1.0], [1.0, -1.0]), control.tf([0.5], [1.0])) is None
    assert sampled_step_metrics([0.0, 1.0], [0.0, 0.0], final_value=0.0) is None


def test_not_settled_in_the_window():
    t = np.linspace(0.0, 1.0, 1001)
    m = sampled_step_metrics(t, 1 - np.exp(-t), final_value=1.0)
    assert m.settling_time_s is None and m.rise_time_s is None


def test_improper_controller_from_the_loop_polynomials():
    """C = 2 s + 1 on G = 1/(s (s + 1)): T = (2 s + 1)/(s^2 + 3 s + 1), poles p = (-3 +- sqrt 5)/2, and
    y(t) = 1 + sum_p (2 p + 1)/(p (p - p')) e^{p t} (partial fractions); u holds an impulse: peak control inf."""
    p1, p2 = (-3 + math.sqrt(5)) / 2, (-3 - math.sqrt(5)) / 2

    def y(t):
        return 1 + (2 * p1 + 1) / (p1 * (p1 - p2)) * math.exp(p1 * t) + (2 * p2 + 1) / (p2 * (p2 - p1)) * math.exp(p2 * t)

    rise = brentq(lambda t: y(t) - 0.9, 0, 50) - brentq(lambda t: y(t) - 0.1, 0, 50)
    settling = brentq(lambda t: y(t) - 0.98, 0, 50)   # y rises monotonically (both residues' terms decay)
    metrics = loop_step_metrics(control.tf([1.0], [1.0, 1.0, 0.0]), control.tf([2.0, 1.0], [1.0]))
    assert metrics.rise_time_s == pytest.approx(rise, rel=1e-8)
    assert metrics.settling_time_s == pytest.approx(settling, rel=1e-8)
    assert metrics.peak_control == math.inf
