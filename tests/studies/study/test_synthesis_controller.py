"""Study controllers of kind "synthesis" (studies.study.synthesis): lowest order, inside the loop's rate."""

import math

import control
import numpy as np

from studies.study.config import ControllerConfig
from studies.study.synthesis import synthesised_controller
from tests.hinfdesign.synthesis.test_sampled import independent_sampled_check


def test_a_riccati_study_controller_runs_in_its_tustin_band_and_its_sampled_loop_is_stable():
    # The Eq. 20 weight at omega_a = 15 on the joint 1/(0.71 s^2): hinfsyn's controller has a pole near 1e7 rad/s;
    # at 250 Hz the band is 0.1 x Nyquist = 78.5 rad/s.
    spec = ControllerConfig(name="ric", kind="synthesis", method="riccati", omega_a=15.0)
    joint = synthesised_controller(spec, 0.71, rate_hz=250.0)
    design = joint.design
    band = 0.1 * math.pi * 250.0
    poles = np.linalg.eigvals(np.asarray(control.ss(joint.feedback).A)) if control.ss(joint.feedback).nstates \
        else np.zeros(0)
    assert np.all(np.abs(poles) <= band * (1 + 1e-12))
    stable, reference = independent_sampled_check(design.problem, joint.feedback, 250.0, points=20_001)
    assert stable and design.sampled.stable and design.sampled.rate_hz == 250.0
    assert design.sampled.gamma >= reference * (1 - 1e-6)


def test_without_a_rate_no_sampled_certificate_is_made():
    spec = ControllerConfig(name="ric", kind="synthesis", method="riccati", omega_a=15.0)
    assert synthesised_controller(spec, 0.71, rate_hz=None).design.sampled is None


def test_a_study_designs_its_synthesis_controllers_for_its_own_simulation_rate():
    # simulation.rate_hz is the rate the study runs every controller at, so it is the rate a synthesis controller
    # is designed and certified for (not the 1 kHz default).
    import dataclasses

    from studies.study.config import SimulationConfig, StudyConfig
    from studies.study.controllers import build_controllers

    spec = ControllerConfig(name="ric", kind="synthesis", method="riccati", omega_a=15.0)
    config = dataclasses.replace(StudyConfig(), controllers=(spec,), simulation=SimulationConfig(rate_hz=250.0))
    design = build_controllers(config)["ric"].design
    assert design.sampled is not None and design.sampled.rate_hz == 250.0
