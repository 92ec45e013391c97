"""Tests of studies.simulation.discretize: the split C = d_1 s + C_p, Tustin, the rate check."""

import control
import numpy as np
import pytest

from hinfdesign.paper.controllers import JointController, paper_controller
from hinfdesign.errors import InvalidArgumentError
from studies.simulation.discretize import discretize_controller

# Coefficients from polynomial division and scipy's bilinear map: round-off only.
EXACT_TOL = 1e-9


def test_pid_split_into_filtered_derivative_and_proper_part():
    pid = paper_controller("pid")
    dc = discretize_controller(pid, rate_hz=1000.0)
    d = pid.design
    # C = I_hat (Kt_d s^2 + Kt_p s + Kt_i)/s = I_hat Kt_d s + I_hat (Kt_p + Kt_i/s) (hinfdesign.paper.servo)
    assert dc.derivative_gain == pytest.approx(pid.inertia_est * d.kd, rel=EXACT_TOL)
    np.testing.assert_allclose(dc.proper_num, pid.inertia_est * np.array([d.kp, d.ki]), rtol=EXACT_TOL)
    assert dc.velocity_filter_hz == 100.0  # min(100 Hz, rate/10)


def test_lead_matches_python_control_tustin():
    hinf = paper_controller("hinf")
    dc = discretize_controller(hinf, rate_hz=500.0)
    ref = control.ss(control.sample_system(hinf.feedback, 1 / 500.0, method="tustin"))
    z = np.exp(1j * np.array([0.01, 0.3, 2.0]))
    ours = [(dc.cd @ np.linalg.solve(zz * np.eye(1) - dc.ad, dc.bd))[0, 0] + dc.dd for zz in z]
    theirs = [complex(ref(zz)) for zz in z]
    np.testing.assert_allclose(ours, theirs, rtol=EXACT_TOL)
    assert dc.derivative_gain == 0.0


def test_rate_too_low_names_the_rate():
    with pytest.raises(InvalidArgumentError, match="rate=20"):
        discretize_controller(paper_controller("hinf"), rate_hz=20.0)


def test_relative_degree_below_minus_one_is_rejected():
    bad = JointController(name="dd", feedback=control.tf([1.0, 0.0, 0.0, 1.0], [1.0]), inertia_est=0.71)
    with pytest.raises(InvalidArgumentError, match="controller"):
        discretize_controller(bad)


def test_state_space_controller_is_discretised_as_given():
    # A StateSpace feedback is discretised from its own realisation; the Tustin map of a
    # realisation does not depend on the realisation, so it must match the polynomial path.
    import control
    import numpy as np

    from hinfdesign.paper.controllers import JointController, paper_controller
    from studies.simulation.discretize import discretize_controller

    lead = paper_controller("hinf")
    as_ss = JointController("hinf-ss", control.ss(lead.feedback), lead.inertia_est)
    z = np.exp(1j * np.geomspace(1e-3, 3.0, 50))
    responses = []
    for controller in (lead, as_ss):
        dc = discretize_controller(controller, rate_hz=1000.0)
        resolvent = np.linalg.solve(z[:, None, None] * np.eye(dc.states) - dc.ad, np.broadcast_to(dc.bd, (z.size, *dc.bd.shape)))
        responses.append((dc.cd @ resolvent)[:, 0, 0] + dc.dd)
    np.testing.assert_allclose(responses[1], responses[0], rtol=1e-9)
