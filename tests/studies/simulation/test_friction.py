r"""studies.simulation.friction: the exact friction step against its closed forms, and passivity in the loop.

Closed forms (module docstring of studies.simulation.friction), with a = b / I:
viscous friction alone and no torque, omega(h) = omega_0 e^{-a h} and
x(h) = omega_0 (1 - e^{-a h}) / a; Coulomb friction alone and no torque, the joint
stops at t* = I |omega_0| / F_c after x = I omega_0^2 / (2 F_c) and stays at rest;
a joint at rest under |T| > F_c (b = 0) reaches (T - sgn(T) F_c) h / I.
"""

import math

import numpy as np
import pytest

from hinfdesign.paper.controllers import paper_controller
from studies.simulation.actuators import IdealActuator
from studies.simulation.friction import friction_step, step_functions
from studies.simulation.joint import JointParameters, simulate
from studies.simulation.trajectories import experiment_trajectory

# Closed forms evaluated in another order: round-off.
ROUNDOFF = 1e-13


def _series(x, offset, terms=25):
    """sum_k (-x)^k / (k + offset)!: phi / t (offset 1) and psi / t^2 (offset 2), summed term by term."""
    return sum((-x) ** k / math.factorial(k + offset) for k in range(terms))


@pytest.mark.parametrize("x", [0.0, 1e-9, 1e-4, 9.99e-4, 1e-3, 0.3, 1.0, 30.0])
def test_step_functions_match_their_series_and_closed_forms(x):
    h = 2e-3
    a = x / h
    decay, phi, psi = step_functions(np.array([a]), h)
    assert decay[0] == pytest.approx(math.exp(-x), rel=ROUNDOFF)
    want_phi = h * _series(x, 1) if x < 1 else -math.expm1(-x) / a
    want_psi = h * h * _series(x, 2) if x < 1 else (h - want_phi) / a
    assert phi[0] == pytest.approx(want_phi, rel=ROUNDOFF)
    assert psi[0] == pytest.approx(want_psi, rel=ROUNDOFF)


def _step(omega0, torque, inertia, viscous, coulomb, h):
    arr = lambda v: np.array([float(v)])  # noqa: E731
    out = friction_step(arr(omega0), arr(torque), arr(inertia), arr(viscous), arr(coulomb), h)
    return float(out.omega[0]), float(out.displacement[0]), bool(out.stuck[0])


def test_viscous_step_is_the_exact_exponential_even_where_explicit_euler_diverges():
    inertia, b, h = 0.71, 1500.0, 1e-3                    # b h / I = 2.1 > 2: explicit Euler unstable
    a = b / inertia
    omega, disp, stuck = _step(2.0, 0.0, inertia, b, 0.0, h)
    assert omega == pytest.approx(2.0 * math.exp(-a * h), rel=ROUNDOFF)
    assert disp == pytest.approx(2.0 * -math.expm1(-a * h) / a, rel=ROUNDOFF)
    assert not stuck


def test_coulomb_stops_the_joint_and_holds_it():
    omega, disp, stuck = _step(1.0, 0.0, 1.0, 0.0, 2.0, 1.0)   # t* = 0.5 s < h
    assert omega == 0.0 and stuck
    assert disp == pytest.approx(1.0 * 1.0**2 / (2 * 2.0), rel=ROUNDOFF)
    assert _step(0.0, 1.5, 1.0, 0.0, 2.0, 1.0) == (0.0, 0.0, True)   # |T| <= F_c at rest: stiction
    omega, disp, stuck = _step(0.0, -5.0, 2.0, 0.0, 2.0, 0.1)        # breaks away along T
    assert omega == pytest.approx(-3.0 * 0.1 / 2.0, rel=ROUNDOFF)
    assert disp == pytest.approx(-3.0 * 0.1**2 / 4.0, rel=ROUNDOFF)
    assert not stuck


def test_a_torque_against_the_motion_stops_then_reverses_the_joint():
    # omega_0 = 1, T = -5, F_c = 1, I = 1, b = 0: decelerates at 6 until t* = 1/6, then accelerates at -4.
    omega, disp, _ = _step(1.0, -5.0, 1.0, 0.0, 1.0, 1.0)
    rest = 1.0 - 1.0 / 6.0
    assert omega == pytest.approx(-4.0 * rest, rel=ROUNDOFF)
    assert disp == pytest.approx(1.0 / 12.0 - 4.0 * rest**2 / 2.0, rel=ROUNDOFF)


def test_friction_never_adds_energy_nor_reverses_the_velocity():
    rng = np.random.default_rng(3)
    n = 2000
    omega0 = rng.normal(size=n) * 10.0 ** rng.uniform(-6, 2, n)
    inertia = 10.0 ** rng.uniform(-3, 1, n)
    viscous = np.where(rng.random(n) < 0.3, 0.0, 10.0 ** rng.uniform(-3, 4, n))
    coulomb = np.where(rng.random(n) < 0.3, 0.0, 10.0 ** rng.uniform(-3, 6, n))
    h = 1e-3
    out = friction_step(omega0, np.zeros(n), inertia, viscous, coulomb, h)
    assert np.all(np.abs(out.omega) <= np.abs(omega0))                   # 0.5 I omega^2 never grows
    assert np.all(out.omega * omega0 >= 0.0)                             # never reversed by friction
    assert np.all(out.displacement * omega0 >= 0.0)
    assert np.all(np.abs(out.displacement) <= np.abs(omega0) * h * (1 + ROUNDOFF))


def _experiment(**kw):
    params = JointParameters.batch(inertia=0.71, **kw.pop("params"))
    return simulate(paper_controller("hinf"), params, experiment_trajectory(), duration=3.0, **kw)


def test_heavy_viscous_friction_is_stable_and_independent_of_the_rate():
    # b h / I = 2.1 at 1 kHz: the explicit step diverged; the exact one converges with the rate
    slow = _experiment(params={"viscous_friction": 1500.0}, actuator=IdealActuator())
    fast = _experiment(params={"viscous_friction": 1500.0}, actuator=IdealActuator(), rate_hz=4000.0)
    assert slow.metrics.verdict[0] == "stable"
    # the same loop sampled 4x faster: Tustin and the hold differ by O(omega T), as in
    # test_simulation.DISCRETISATION_TOL (a few tenths of a percent); measured 1.3e-4
    assert slow.metrics.rms_error_rad[0] == pytest.approx(fast.metrics.rms_error_rad[0], rel=5e-3)


def test_coulomb_friction_above_every_torque_holds_the_joint_at_rest():
    res = _experiment(params={"coulomb_friction": 1e6})
    assert np.max(np.abs(res.torque)) < 1e6          # the applied torque never reaches the Coulomb level
    np.testing.assert_array_equal(res.angle[0], res.angle[0, 0])


def test_moderate_friction_agrees_with_continuous_solve_ivp():
    """studies.simulation.reference_loop with the regularised Coulomb friction (v_c = 1e-6 rad/s) and LSODA."""
    from studies.simulation.reference_loop import reference_simulation

    controller, traj = paper_controller("pid"), experiment_trajectory()
    b, fc = 0.5, 1.0                                 # the Monte Carlo maxima of studies.montecarlo.Uncertainty
    res = simulate(controller, JointParameters.batch(inertia=1.42, viscous_friction=b, coulomb_friction=fc),
                   traj, duration=3.0)
    gamma = reference_simulation(controller, 1.42, traj, duration=3.0, viscous=b, coulomb=fc).angle
    e_ref = res.reference.position - gamma
    # as in test_simulation.test_hydraulic_loop_agrees_with_continuous_solve_ivp: the discretisation
    # (Tustin + ZOH at 1 kHz) only; measured 0.04 % in RMS and 0.18 mrad in angle
    assert res.metrics.rms_error_rad[0] == pytest.approx(np.sqrt(np.mean(e_ref**2)), rel=5e-3)
    assert np.max(np.abs(res.angle[0] - gamma)) < 5e-4


def test_friction_only_dissipates_under_an_applied_torque():
    # energy balance over the step: 0.5 I (omega^2 - omega_0^2) = T x - (friction's work <= 0)
    rng = np.random.default_rng(5)
    n = 2000
    omega0 = rng.normal(size=n) * 10.0 ** rng.uniform(-4, 1, n)
    torque = rng.normal(size=n) * 10.0 ** rng.uniform(-2, 3, n)
    inertia = 10.0 ** rng.uniform(-2, 1, n)
    viscous = np.where(rng.random(n) < 0.3, 0.0, 10.0 ** rng.uniform(-3, 4, n))
    coulomb = np.where(rng.random(n) < 0.3, 0.0, 10.0 ** rng.uniform(-3, 4, n))
    out = friction_step(omega0, torque, inertia, viscous, coulomb, 1e-3)
    gain = 0.5 * inertia * (out.omega**2 - omega0**2)
    work = torque * out.displacement
    scale = 0.5 * inertia * np.maximum(out.omega**2, omega0**2) + np.abs(work)
    assert np.all(gain <= work + 1e-12 * scale)
