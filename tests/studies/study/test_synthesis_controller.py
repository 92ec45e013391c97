"""Study controllers of kind "synthesis" (studies.study.synthesis): lowest order, inside the loop's rate."""

import math

import control
import numpy as np

from studies.study.config import ControllerConfig
from studies.study.synthesis import synthesised_controller
from tests.hinfdesign.synthesis.test_sampled import independent_sampled_check


def test_a_riccati_study_controller_runs_in_its_tustin_band_and_its_sampled_loop_is_stable():
    # The Eq. 20 weight at omega_a = 15 on the joint 1/(0.71 s^2); at 100 Hz the band is 0.1 x Nyquist.
    spec = ControllerConfig(name="ric", kind="synthesis", method="riccati", omega_a=15.0)
    joint = synthesised_controller(spec, 0.71, rate_hz=100.0)
    design = joint.design
    band = 0.1 * math.pi * 100.0
    poles = np.linalg.eigvals(np.asarray(control.ss(joint.feedback).A)) if control.ss(joint.feedback).nstates \
        else np.zeros(0)
    assert np.all(np.abs(poles) <= band * (1 + 1e-12))
    stable, reference = independent_sampled_check(design.problem, joint.feedback, 100.0, points=20_001)
    assert stable and design.sampled.stable and design.sampled.rate_hz == 100.0
    assert design.sampled.gamma >= reference * (1 - 1e-6)


def test_without_a_rate_no_sampled_certificate_is_made():
    spec = ControllerConfig(name="ric", kind="synthesis", method="riccati", omega_a=15.0)
    assert synthesised_controller(spec, 0.71, rate_hz=None).design.sampled is None
