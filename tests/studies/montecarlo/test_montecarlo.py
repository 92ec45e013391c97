"""Tests of studies.montecarlo: seeded, executor-independent, paired draws, honest summaries."""

import numpy as np
import pytest

from hinfdesign.errors import InvalidArgumentError
from studies.montecarlo.executors import ProcessExecutor
from studies.montecarlo.campaign import Uncertainty, monte_carlo
from studies.simulation.trajectories import experiment_trajectory

KW = dict(samples=12, trajectory=experiment_trajectory(), duration=2.0, chunk_size=5, progress=False)


def test_seeded_and_independent_of_the_executor():
    a = monte_carlo(("hinf", "pid"), seed=4, **KW)
    b = monte_carlo(("hinf", "pid"), seed=4, executor=ProcessExecutor(workers=2), **KW)
    c = monte_carlo(("hinf", "pid"), seed=5, **KW)
    for name in ("hinf", "pid"):
        np.testing.assert_array_equal(a.metrics[name]["rms_error_rad"], b.metrics[name]["rms_error_rad"])
    assert not np.array_equal(a.parameters["inertia"], c.parameters["inertia"])


def test_draws_respect_the_ranges_and_summary_counts_runs():
    unc = Uncertainty(ratio_min=0.8, ratio_max=1.25, coulomb_max=0.0, viscous_max=0.0, noise_max=0.0)
    res = monte_carlo(("hinf",), seed=1, uncertainty=unc, **KW)
    ratio = res.parameters["inertia"] / 0.71
    assert np.all((ratio >= 0.8) & (ratio <= 1.25))
    summary = res.summary()["hinf"]
    assert sum(summary["verdicts"].values()) == 12
    q = summary["rms_error_rad_quantiles"]
    assert q[0] <= q[1] <= q[2]
    assert "12 samples" in str(res)


def test_bad_arguments():
    with pytest.raises(InvalidArgumentError, match="samples"):
        monte_carlo(("hinf",), **(KW | {"samples": 0}))
    with pytest.raises(InvalidArgumentError, match="ratio_max"):
        Uncertainty(ratio_min=2.0, ratio_max=1.0)
