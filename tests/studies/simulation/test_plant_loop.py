"""The sampled plant loop (ZOH plant, Tustin controller) against python-control and closed forms."""

import math

import control
import numpy as np
import pytest

from hinfdesign.errors import InvalidArgumentError
from studies.simulation.plant_loop import RampTrajectory, sampled_loop, simulate_plant
from studies.simulation.trajectories import SineTrajectory, StepTrajectory

RATE = 1000.0
STEP = StepTrajectory(amplitude=1.0, t0=0.0, center=0.0)


def _reference_loop(plant, controller, rate):
    """The sampled loop assembled by python-control: c2d zoh plant, c2d tustin controller, unity feedback."""
    pd = control.c2d(control.ss(plant), 1.0 / rate, "zoh")
    kd = control.c2d(control.ss(controller), 1.0 / rate, "tustin")
    return pd, kd


@pytest.mark.parametrize("plant, controller", [
    (control.tf([1.0], [1.0, 2.0, 0.0]), control.tf([10.0, 10.0], [0.05, 1.0])),        # type 1, lead
    (control.tf([2.0, 6.0], [1.0, 1.0]), control.tf([0.5, 1.0], [1.0, 0.0])),            # biproper plant, PI
    (control.tf([1.0], [1.0, -1.0, 4.0]), control.tf([30.0, 60.0], [0.01, 1.0])),       # unstable plant
])
@pytest.mark.parametrize("reference", [STEP, SineTrajectory(amplitude=0.5, frequency=2.0, center=0.0),
                                       RampTrajectory(slope=0.3)])
def test_agrees_with_forced_response_of_the_sampled_closed_loop(plant, controller, reference):
    pd, kd = _reference_loop(plant, controller, RATE)
    run = simulate_plant(plant, controller, reference, duration=2.0, rate_hz=RATE)
    expected = control.forced_response(control.feedback(pd * kd, 1), T=run.time, U=run.reference[0]).outputs
    scale = max(1.0, float(np.max(np.abs(expected))))
    assert np.max(np.abs(run.output[0] - expected)) <= 1e-9 * scale
    assert run.verdict[0] == "stable"


def test_input_disturbance_and_batch_agree_with_forced_response():
    """y = T r + G S d: the disturbance enters at the plant's input (control.feedback(pd, kd) is G/(1 + G C))."""
    plant, controller = control.tf([1.0], [1.0, 2.0, 0.0]), control.tf([10.0, 10.0], [0.05, 1.0])
    pd, kd = _reference_loop(plant, controller, RATE)
    run = simulate_plant(plant, controller, STEP, duration=1.0, rate_hz=RATE, disturbance=[0.0, 0.5, -2.0])
    for i, d in enumerate((0.0, 0.5, -2.0)):
        expected = (control.forced_response(control.feedback(pd * kd, 1), T=run.time, U=run.reference[0]).outputs
                    + control.forced_response(control.feedback(pd, kd), T=run.time,
                                              U=np.full(run.time.size, d)).outputs)
        assert np.max(np.abs(run.output[i] - expected)) <= 1e-9 * max(1.0, float(np.max(np.abs(expected))))


def test_saturated_integrator_ramps_at_the_limit():
    """G = 1/s, C = 100, |u| <= 1: while 100 (1 - y) > 1 the held u is 1 and ZOH integrates exactly, y_k = k T."""
    run = simulate_plant(control.tf([1.0], [1.0, 0.0]), control.tf([100.0], [1.0]), STEP, duration=1.5,
                         rate_hz=RATE, u_max=1.0)
    y = run.output[0]
    saturated = 100.0 * (1.0 - y) > 1.0
    k = np.arange(y.size)
    assert saturated[:900].all()
    np.testing.assert_allclose(y[saturated], k[saturated] / RATE, rtol=0, atol=1e-12)
    assert np.max(np.abs(run.control[0])) <= 1.0 and run.saturated_fraction[0] > 0.5


def test_unstable_loop_at_rest_is_unstable():
    """G = 1/(s - 1), C = 0.5: ZOH pole e^T, so the loop's pole is z = e^T - 0.5 (e^T - 1) > 1 (closed form).

    The reference is at rest, so every signal stays exactly 0: only the loop can say it is unstable.
    """
    plant, controller = control.tf([1.0], [1.0, -1.0]), control.tf([0.5], [1.0])
    run = simulate_plant(plant, controller, StepTrajectory(amplitude=0.0, t0=0.0, center=0.0), duration=1.0,
                         rate_hz=RATE)
    e_t = math.exp(1.0 / RATE)
    assert run.loop.spectral_radius == pytest.approx(e_t - 0.5 * (e_t - 1.0), rel=1e-12)
    assert not run.loop.stable and run.verdict[0] == "unstable"
    assert np.all(run.output == 0.0)


def test_unstable_loop_that_moves_diverges_and_is_frozen():
    plant, controller = control.tf([1.0], [1.0, -1.0]), control.tf([0.5], [1.0])
    run = simulate_plant(plant, controller, STEP, duration=40.0, rate_hz=100.0)
    assert run.verdict[0] == "unstable" and math.isfinite(run.divergence_time_s[0])
    assert run.rms_error()[0] == math.inf and np.isnan(run.output[0, -1])


def test_poles_match_python_control():
    plant, controller = control.tf([1.0], [1.0, -1.0, 4.0]), control.tf([30.0, 60.0], [0.01, 1.0])
    pd, kd = _reference_loop(plant, controller, RATE)
    expected = np.sort_complex(control.poles(control.feedback(pd * kd, 1)))
    np.testing.assert_allclose(np.sort_complex(sampled_loop(plant, controller, rate_hz=RATE).poles), expected,
                               rtol=1e-10)


def test_steady_state_is_the_dc_gain():
    """G = 2/(s + 1), C = 3: y/r = 6/7 at DC (sampling keeps the DC gain), u/r = 3/7."""
    loop = sampled_loop(control.tf([2.0], [1.0, 1.0]), control.tf([3.0], [1.0]), rate_hz=RATE)
    np.testing.assert_allclose(loop.steady_state([1.0, 0.0, 0.0]), [6.0 / 7.0, 3.0 / 7.0], rtol=1e-12)


@pytest.mark.parametrize("plant, controller, name", [
    (control.tf([1.0, 0.0, 0.0], [1.0, 1.0]), control.tf([1.0], [1.0]), "plant"),
    (control.tf([1.0], [1.0, 1.0]), control.tf([1.0, 1.0], [1.0]), "controller"),
    (control.tf([1.0, 0.0], [1.0, 1.0]), control.tf([-1.0], [1.0]), "controller"),    # 1 + Dp Dc = 0
])
def test_bad_loops_are_refused_naming_the_argument(plant, controller, name):
    with pytest.raises(InvalidArgumentError) as info:
        sampled_loop(plant, controller, rate_hz=RATE)
    assert info.value.name == name
