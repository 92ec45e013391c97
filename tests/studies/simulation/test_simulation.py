r"""Tests of studies.simulation against closed forms and the paper's robustness argument.

Closed form used (acceleration feedforward with a wrong inertia): with
tau = I_hat gamma_ddot_des + C (gamma_des - gamma) on I gamma_ddot = tau,

    I s^2 gamma = I_hat s^2 gamma_des + C (gamma_des - gamma)
    => e = gamma_des - gamma = ((I - I_hat) s^2) / (I s^2 + C) gamma_des
         = (1 - g) / (1 + g C/(I_hat s^2)) gamma_des = (1 - g) S_g gamma_des,   g = I_hat / I,

where S_g = 1/(1 + g L_0) is the sensitivity at loop gain g. A sine of amplitude A
thus leaves a steady error of amplitude |1 - g| |S_g(j omega)| A. When the
derivative of the ideal PID acts on the filtered velocity (studies.simulation.discretize),
C_fb = C_p + d_1 s omega_f/(s + omega_f) on the measurement and C_ref = C on the
reference give e = ((I - I_hat) s^2 + C_fb - C_ref)/(I s^2 + C_fb) gamma_des.
"""

import math

import numpy as np
import pytest

from hinfdesign.analysis import loop_response, stable_inertia_ratios
from hinfdesign.paper.controllers import paper_controller
from hinfdesign.errors import InvalidArgumentError
from hinfdesign.paper.plant import PAPER_INERTIA_ESTIMATE as I_HAT
from studies.simulation.actuators import IdealActuator
from studies.simulation.discretize import discretize_controller
from studies.simulation.joint import JointParameters, simulate
from studies.simulation.trajectories import SineTrajectory, experiment_trajectory

# Tustin and the zero-order hold at 1 kHz perturb the loop by a phase of order
# omega T / 2 at the frequencies that matter (crossovers of 10-50 rad/s): a few
# tenths of a percent of the error amplitude (observed up to 0.17 %).
DISCRETISATION_TOL = 5e-3
AMPLITUDE, FREQUENCY = 0.2, 0.5


def _steady_amplitude(result, t_from):
    w = 2 * math.pi * FREQUENCY
    t, e = result.time, result.error
    m = t >= t_from
    x = np.column_stack([np.sin(w * t[m]), np.cos(w * t[m]), np.ones(m.sum())])
    coef = np.linalg.lstsq(x, e[:, m].T, rcond=None)[0]
    return np.hypot(coef[0], coef[1])


def _sine_run(name, ratios):
    controller = paper_controller(name)
    params = JointParameters.batch(inertia=I_HAT * np.asarray(ratios))
    res = simulate(controller, params, SineTrajectory(amplitude=AMPLITUDE, frequency=FREQUENCY), duration=8.0,
                   actuator=IdealActuator())
    return controller, _steady_amplitude(res, 4.0)


def test_ideal_loop_matches_continuous_closed_loop_lead():
    ratios = [0.5, 2.0, 5.0]
    controller, amp = _sine_run("hinf", ratios)
    w = np.array([2 * math.pi * FREQUENCY])
    for ratio, a in zip(ratios, amp):
        g = 1 / ratio
        s_g = loop_response(controller, I_HAT * ratio, w).sensitivity[0]
        assert a == pytest.approx(abs(1 - g) * abs(s_g) * AMPLITUDE, rel=DISCRETISATION_TOL)


def test_ideal_loop_matches_realised_pid():
    ratios = [0.5, 2.0]
    controller, amp = _sine_run("pid", ratios)
    cfb = discretize_controller(controller).realised_feedback()
    s = 2j * math.pi * FREQUENCY
    c_fb = np.polyval(cfb.num[0][0], s) / np.polyval(cfb.den[0][0], s)
    c_ref = np.polyval(controller.feedback.num[0][0], s) / np.polyval(controller.feedback.den[0][0], s)
    for ratio, a in zip(ratios, amp):
        inertia = I_HAT * ratio
        expected = abs(((inertia - I_HAT) * s**2 + c_fb - c_ref) / (inertia * s**2 + c_fb)) * AMPLITUDE
        assert a == pytest.approx(expected, rel=DISCRETISATION_TOL)


def test_pid_degrades_towards_its_lower_gain_margin_and_diverges_beyond():
    pid = paper_controller("pid")
    (low, high), = stable_inertia_ratios(pid)  # (0, 7.84): I_hat/I above 0.128 (-17.9 dB)
    ratios = np.array([1.5, 3.0, 5.0, 6.5, 1.2 * high, 3.0 * high])
    res = simulate(pid, JointParameters.batch(inertia=I_HAT * ratios), experiment_trajectory(), duration=10.0,
                   actuator=IdealActuator(), record=False)
    inside = ratios < high
    rms = res.metrics.rms_error_rad[inside]
    assert np.all(np.diff(rms) > 0) and rms[-1] > 10 * rms[0]
    assert np.all(res.metrics.stable[inside])
    assert np.all(res.metrics.verdict[~inside] == "diverged")
    assert np.all(np.isinf(res.metrics.rms_error_rad[~inside]))  # reported as diverged, never NaN


def test_lead_stays_stable_at_every_ratio_with_ideal_actuators():
    ratios = np.logspace(-2, 2, 9)
    res = simulate(paper_controller("hinf"), JointParameters.batch(inertia=I_HAT * ratios),
                   experiment_trajectory(), duration=10.0, actuator=IdealActuator(), record=False)
    assert np.all(res.metrics.stable), res.metrics.verdict
    assert np.all(np.isfinite(res.metrics.rms_error_rad))


def test_noise_is_seeded_and_batched_runs_are_independent_of_batch_size():
    ctrl = paper_controller("pid")
    params = JointParameters.batch(inertia=[0.71, 0.36], length_noise=[0.0, 2e-6])
    a = simulate(ctrl, params, experiment_trajectory(), duration=1.0, seed=7)
    b = simulate(ctrl, params, experiment_trajectory(), duration=1.0, seed=7)
    c = simulate(ctrl, params, experiment_trajectory(), duration=1.0, seed=8)
    np.testing.assert_array_equal(a.angle, b.angle)
    assert not np.array_equal(a.angle[1], c.angle[1])
    single = simulate(ctrl, JointParameters.batch(inertia=0.71), experiment_trajectory(), duration=1.0)
    np.testing.assert_allclose(single.angle[0], a.angle[0], rtol=0, atol=1e-15)


def test_series_shapes_and_saturation_flags():
    res = simulate(paper_controller("hinf"), JointParameters.batch(inertia=20 * I_HAT), experiment_trajectory(),
                   duration=4.0)
    assert res.angle.shape == (1, 4000) and res.forces.shape == (1, 4000, 2)
    assert res.saturated.any() and res.metrics.saturated_fraction[0] == pytest.approx(res.saturated.mean())
    assert np.max(np.abs(res.forces)) <= 510.0 + 1e-9


@pytest.mark.parametrize("kwargs, name", [
    (dict(inertia=-1.0), "inertia"), (dict(inertia=0.71, viscous_friction=-0.1), "viscous_friction")])
def test_bad_parameters(kwargs, name):
    with pytest.raises(InvalidArgumentError, match=name):
        JointParameters.batch(**kwargs)


def test_bad_duration_and_rate():
    params = JointParameters.batch(inertia=0.71)
    with pytest.raises(InvalidArgumentError, match="duration"):
        simulate(paper_controller("hinf"), params, experiment_trajectory(), duration=-1.0)
    with pytest.raises(InvalidArgumentError, match="rate"):
        simulate(paper_controller("pid"), params, experiment_trajectory(), duration=1.0, rate_hz=50.0)


def test_hydraulic_loop_agrees_with_continuous_solve_ivp():
    """The sampled loop against studies.simulation.reference_loop (solve_ivp of the same loop in continuous time)."""
    from studies.simulation.reference_loop import reference_simulation

    controller = paper_controller("pid")
    traj = experiment_trajectory()
    res = simulate(controller, JointParameters.batch(inertia=1.42), traj, duration=3.0)
    gamma = reference_simulation(controller, 1.42, traj, duration=3.0).angle
    e_ref = res.reference.position - gamma
    # The two differ by the discretisation only (Tustin + ZOH at 1 kHz): a fraction of a
    # percent of the RMS error (0.05 % over 10 s when measured), 0.2 mrad in angle.
    assert res.metrics.rms_error_rad[0] == pytest.approx(np.sqrt(np.mean(e_ref**2)), rel=DISCRETISATION_TOL)
    assert np.max(np.abs(res.angle[0] - gamma)) < 5e-4


# Block sums of e^2 against step-by-step ones: round-off of a few ulps of the sum.
TALLY_SUM_RTOL = 1e-12


@pytest.mark.parametrize("steps, start", [(1000, 0), (700, 333), (5, 2), (2, 0)])
def test_tally_blocks_equal_step_by_step_accumulation(steps, start):
    """studies.simulation._Tally (buffered, flushed on divergence) against the per-step updates it replaced."""
    from studies.simulation.joint import _Tally

    rng = np.random.default_rng(steps)
    nb = 3
    ae, mean = np.abs(rng.standard_normal((steps, nb))), rng.standard_normal((steps, 2, nb)) * 300
    sat = rng.random((steps, nb)) < 0.3
    dies = {steps // 2: 1, steps - 1: 2}  # run 1 diverges mid-way, run 2 at the last step
    tally, alive = _Tally(nb, steps, start), np.ones(nb, dtype=bool)
    win = max(1, steps // 3)
    sum_e2, max_e, peak_f, sat_count = np.zeros(nb), np.zeros(nb), np.zeros((2, nb)), np.zeros(nb)
    env_prev, env_last, sat_last = np.zeros(nb), np.zeros(nb), np.zeros(nb)
    for k in range(steps):
        if k >= start:
            sum_e2 += ae[k] ** 2
            np.maximum(max_e, ae[k], out=max_e)
        np.maximum(peak_f, np.abs(mean[k]), out=peak_f, where=alive)
        sat_count += sat[k] & alive
        if k >= steps - win:
            np.maximum(env_last, ae[k], out=env_last)
            sat_last += sat[k]
        elif k >= steps - 2 * win:
            np.maximum(env_prev, ae[k], out=env_prev)
        tally.add(ae[k], mean[k], sat[k], alive)
        if k in dies:
            tally.flush(alive)
            alive[dies[k]] = False
    tally.flush(alive)
    np.testing.assert_allclose(tally.sum_e2, sum_e2, rtol=TALLY_SUM_RTOL)
    for got, want in [(tally.max_e, max_e), (tally.peak_f, peak_f), (tally.sat_count, sat_count),
                      (tally.env_prev, env_prev), (tally.env_last, env_last), (tally.sat_last, sat_last)]:
        np.testing.assert_array_equal(got, want)
