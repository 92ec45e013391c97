"""Tests of the full-order LMI synthesis (hinfdesign.lmi_synthesis)."""

import pytest

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.lmi_synthesis import generalized_plant, lmi_synthesis
from hinfdesign.mixed_sensitivity import paper_problem


def test_lmi_design_is_stable_and_never_below_the_bound():
    # |W(inf)| = gamma* bounds every proper controller (hinfdesign.analytic, item 3).
    result = lmi_synthesis(paper_problem(), epsilon=0.1)
    gamma_star = 3.0 / 15.0**2
    assert result.closed_loop_stable
    assert result.gamma >= gamma_star * (1 - 1e-12)
    # measured on this problem: ~5.6e-3 above gamma* (module docstring); fail if it degrades badly
    assert result.gamma < 1.1 * gamma_star


def test_generalized_plant_shifts_only_the_weight_poles():
    plant = generalized_plant(paper_problem(), epsilon=0.1)
    import numpy as np
    poles = np.sort_complex(np.linalg.eigvals(plant.a))
    assert np.sum(np.abs(poles) < 1e-12) == 2      # the plant's double integrator, unshifted
    assert np.sum(np.abs(poles + 0.1) < 1e-6) == 2  # the weight's, moved to -epsilon (scaled)


def test_rejects_bad_epsilon_and_backoff():
    with pytest.raises(InvalidArgumentError, match="epsilon"):
        lmi_synthesis(paper_problem(), epsilon=0.0)
    with pytest.raises(InvalidArgumentError, match="backoff"):
        lmi_synthesis(paper_problem(), backoff=1.5)
