"""Tests of studies.linear_sweep against the exact per-ratio analysis and scipy step responses."""

import numpy as np
import pytest
from scipy import signal

from hinfdesign.analysis import analyze_loop, sensitivity_functions
from hinfdesign.controllers import paper_controller
from hinfdesign.errors import InvalidArgumentError
from studies.linear_sweep import linear_sweep

I_HAT = 0.71
# Crossovers are interpolated in log w on a 1000-point grid over 8 decades (0.8 %
# spacing): phase errors of order 1e-3 deg; peaks of |S| sampled on that grid are
# low by at most the curvature over half a spacing (~0.5 %).
PM_TOL_DEG, PEAK_TOL = 0.02, 5e-3
# 1000 zero-order-hold samples over 12 time constants (interpolated band crossing).
STEP_TOL = 1e-2
RATIOS = np.array([0.05, 0.5, 1.0, 3.55, 7.0, 9.0, 50.0])


@pytest.mark.parametrize("name", ["hinf", "pid", "pd"])
def test_matches_exact_analysis(name):
    controller = paper_controller(name)
    sweep = linear_sweep(controller, RATIOS)
    np.testing.assert_array_equal(sweep.stable, sweep.stable_by_eigenvalues)
    for i, ratio in enumerate(RATIOS):
        exact = analyze_loop(controller, inertia=I_HAT * ratio)
        assert sweep.stable[i] == exact.stable
        assert sweep.phase_margin_deg[i] == pytest.approx(exact.phase_margin_deg, abs=PM_TOL_DEG)
        if exact.stable:
            assert sweep.peak_sensitivity[i] == pytest.approx(exact.peak_sensitivity, rel=PEAK_TOL)
            assert sweep.gain_margin_lower[i] == pytest.approx(exact.gain_margin_lower, rel=1e-9, abs=1e-12)
        else:
            assert sweep.peak_sensitivity[i] == np.inf and sweep.overshoot_pct[i] == np.inf


def test_pid_interval_and_lead_infinite_gain_margin():
    ratios = np.logspace(-2, 2, 401)
    pid, lead = linear_sweep(paper_controller("pid"), ratios), linear_sweep(paper_controller("hinf"), ratios)
    # PID: stable for I/I_hat in (0, 7.84) (servo docstring: 1/(1 + 2 zeta)^2 = 0.1276)
    np.testing.assert_array_equal(pid.stable, ratios < 7.84)
    assert lead.stable.all() and np.all(lead.gain_margin_upper == np.inf)


@pytest.mark.parametrize("name, ratio", [("hinf", 3.55), ("pid", 0.5), ("pd", 7.0)])
def test_step_metrics_match_scipy(name, ratio):
    controller = paper_controller(name)
    sweep = linear_sweep(controller, np.array([ratio]))
    _, t_cl = sensitivity_functions(controller, I_HAT * ratio)
    t = np.linspace(0, 3 * sweep.settling_time_s[0], 200_001)
    _, y = signal.step((t_cl.num[0][0], t_cl.den[0][0]), T=t)
    overshoot = 100 * (y.max() - 1.0)
    settled = t[np.nonzero(np.abs(y - 1.0) > 0.02)[0][-1] + 1]
    assert sweep.overshoot_pct[0] == pytest.approx(overshoot, rel=STEP_TOL)
    assert sweep.settling_time_s[0] == pytest.approx(settled, rel=STEP_TOL)


def test_bad_ratios():
    with pytest.raises(InvalidArgumentError, match="ratios"):
        linear_sweep(paper_controller("hinf"), np.array([1.0, -2.0]))
