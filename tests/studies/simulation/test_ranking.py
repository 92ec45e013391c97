r"""Tests of studies.simulation.ranking: the simulated ranking agrees with an independent linear prediction.

Independent prediction: with ideal actuators the error is the LTI response
e = ((I - I_hat) s^2 / (I s^2 + C)) gamma_des (closed form in test_simulation's
docstring), computed here with scipy.signal.lsim on the experiment-like motion.
"""

import numpy as np
import pytest
from scipy import signal

from hinfdesign.paper.controllers import paper_controller
from studies.simulation.ranking import tracking_comparison
from studies.simulation.scenarios import get_scenario
from studies.simulation.trajectories import experiment_trajectory

# lsim's continuous ideal PID versus the sampled loop with a 100 Hz derivative filter:
# the filter changes the PID's error by up to ~10 % (test_simulation: realised vs ideal).
LINEAR_TOL = 0.15


def _linear_rms(name, scenario):
    c = paper_controller(name, inertia_est=scenario.inertia_est)
    num_c, den_c = c.feedback.num[0][0], c.feedback.den[0][0]
    d_i = scenario.inertia - scenario.inertia_est
    num = np.polymul([d_i, 0.0, 0.0], den_c)
    den = np.polyadd(np.polymul([scenario.inertia, 0.0, 0.0], den_c), num_c)
    t = np.arange(0, 10.5, 1e-3)
    ref = experiment_trajectory().sample(t).position
    _, e, _ = signal.lsim((num, den), ref - ref[0], t)
    return float(np.sqrt(np.mean(e**2)))


def test_ideal_ranking_matches_linear_prediction():
    comparison = tracking_comparison(scenarios=("overestimated",), effects=("ideal", "hydraulic"))
    scenario = get_scenario("overestimated")
    row = comparison.row("overestimated", "ideal")
    assert row.rms_hinf == pytest.approx(_linear_rms("hinf", scenario), rel=LINEAR_TOL)
    assert row.rms_pid == pytest.approx(_linear_rms("pid", scenario), rel=LINEAR_TOL)
    # the measured finding (module docstring): the PID tracks better, also with hydraulic actuators
    assert {r.better for r in comparison.rows} == {"pid"}
    assert "I_hat = 0.71" in row.reading and "ranking" in str(comparison)
