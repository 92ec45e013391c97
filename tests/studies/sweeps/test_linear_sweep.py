"""Tests of studies.sweeps.linear against the exact per-ratio analysis and scipy step responses."""

import numpy as np
import pytest
from scipy import signal

from hinfdesign.analysis import analyze_loop, sensitivity_functions
from hinfdesign.paper.controllers import paper_controller
from hinfdesign.errors import InvalidArgumentError
from studies.sweeps.linear import linear_sweep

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


# --- the fast formulations against the direct ones they replace -----------------------------------

# The blocked products regroup the sums of the step recursion. y = C x + D cancels
# large terms when chi_0 = rho p_0[0] is small (|C| ~ 1e5 at rho = 0.01), so both
# formulations carry round-off of order eps |C|_1 max|x|: the samples are compared
# within STEP_SAMPLE_SCALE |C, D|_1 per ratio (observed up to 1e-13). The Pade
# exponential is the same approximant as scipy's (degree 13, one scaling per matrix).
STEP_SAMPLE_SCALE, EXPM_RTOL = 1e-12, 1e-12


def _stable_setup(name, ratios):
    from hinfdesign.analysis import closed_loop_polynomial

    controller = paper_controller(name)
    _, p0, q = closed_loop_polynomial(controller, controller.inertia_est)
    n = max(p0.size, q.size) - 1
    p0, q = np.pad(p0, (n + 1 - p0.size, 0)), np.pad(q, (n + 1 - q.size, 0))
    chi = ratios[:, None] * p0 + q
    companion = np.zeros((ratios.size, n, n))
    companion[:, 0, :] = -chi[:, 1:] / chi[:, :1]
    companion[:, np.arange(1, n), np.arange(n - 1)] = 1.0
    poles = np.linalg.eigvals(companion)
    keep = np.all(poles.real < 0, axis=1)
    return companion[keep], chi[keep], q, poles[keep]


def _augmented(companion, poles):
    nb, n, _ = companion.shape
    dt = 12.0 / np.min(-poles.real, axis=1) / 1000
    aug = np.zeros((nb, n + 1, n + 1))
    aug[:, :n, :n] = companion * dt[:, None, None]
    aug[:, 0, n] = dt
    return aug


def _recursion(phi_gamma, c_aug, steps):
    """The zero-order-hold recursion x_{k+1} = Phi x_k + Gamma, y = C x + D, step by step."""
    n = phi_gamma.shape[1] - 1
    phi, gamma = phi_gamma[:, :n, :n], phi_gamma[:, :n, n]
    x = np.zeros(gamma.shape)
    y = np.empty((phi.shape[0], steps + 1))
    for k in range(steps + 1):
        y[:, k] = np.einsum("bi,bi->b", c_aug[:, :n], x) + c_aug[:, n]
        x = np.einsum("bij,bj->bi", phi, x) + gamma
    return y


@pytest.mark.parametrize("name", ["hinf", "pid", "pd"])
def test_blocked_step_samples_and_expm_match_recursion_and_scipy(name):
    from scipy.linalg import expm

    from studies.sweeps.linear import _expm, _step_samples

    # includes the lead design's triple pole at rho = 1 (no eigendecomposition is used)
    ratios = np.concatenate([np.logspace(-2, 2, 41), [1.0, 7.8]])
    companion, chi, q, poles = _stable_setup(name, ratios)
    aug = _augmented(companion, poles)
    m = _expm(aug)
    np.testing.assert_allclose(m, np.stack([expm(a) for a in aug]), rtol=EXPM_RTOL, atol=EXPM_RTOL)
    lead = chi[:, :1]
    num = q[None, :] / lead
    c_aug = np.column_stack([num[:, 1:] - num[:, :1] * (chi[:, 1:] / lead), num[:, 0]])
    for steps in (1000, 500, 7):
        diff = np.abs(_step_samples(m, c_aug, steps) - _recursion(m, c_aug, steps))
        assert np.all(diff <= STEP_SAMPLE_SCALE * np.abs(c_aug).sum(axis=1)[:, None])


def _dense_frequency_metrics(controller, ratios, omega):
    """Phase margin, peak |S| and bandwidth on the full ratios x grid block (the direct formulation)."""
    from hinfdesign.numerics.polynomials import tf_coefficients

    num_c, den_c = tf_coefficients(controller.feedback)
    s = 1j * omega
    l0 = np.polyval(num_c, s) / (controller.inertia_est * s**2 * np.polyval(den_c, s))
    log_l0, phase, log_w = np.log(np.abs(l0)), np.unwrap(np.angle(l0)), np.log(omega)
    rho = ratios[:, None]
    gap = log_l0[None, :] - np.log(rho)
    cross = (gap[:, :-1] > 0) != (gap[:, 1:] > 0)
    frac = gap[:, :-1] / np.where(cross, gap[:, :-1] - gap[:, 1:], 1.0)
    margin = (np.degrees(phase[:-1] + frac * np.diff(phase)) + 180.0 + 180.0) % 360.0 - 180.0
    pm = np.min(np.where(cross, margin, np.inf), axis=1)
    denom = np.abs(rho + l0[None, :])
    peak = np.max(rho / denom, axis=1)
    below = np.abs(l0)[None, :] / denom < 1 / np.sqrt(2)
    first = np.argmax(below, axis=1)
    rows = np.arange(ratios.size)
    has = below[rows, first]
    t_lo, t_hi = np.abs(l0[first - 1]) / denom[rows, first - 1], np.abs(l0[first]) / denom[rows, first]
    w = (t_lo - 1 / np.sqrt(2)) / np.where(t_lo != t_hi, t_lo - t_hi, 1.0)
    bw = np.where(has & (first > 0), np.exp(log_w[first - 1] + w * (log_w[first] - log_w[first - 1])),
                  np.where(has, omega[0], np.inf))
    return pm, peak, bw


@pytest.mark.parametrize("name", ["hinf", "pid", "pd"])
def test_frequency_metrics_match_dense_formulation(name):
    controller = paper_controller(name)
    ratios = np.random.default_rng(1).permutation(np.logspace(-2, 2, 1500))  # unsorted on purpose
    omega = np.logspace(-3, 5, 1000)
    sweep = linear_sweep(controller, ratios, omega=omega, step_metrics=False)
    pm, peak, bw = _dense_frequency_metrics(controller, ratios, omega)
    np.testing.assert_array_equal(sweep.phase_margin_deg, pm)  # same expressions, pair by pair
    np.testing.assert_allclose(sweep.bandwidth_rad_s, bw, rtol=1e-13)
    stable = sweep.stable  # peak |S| via the real |rho + L_0|^2: round-off only
    np.testing.assert_allclose(sweep.peak_sensitivity[stable], peak[stable], rtol=1e-13)
