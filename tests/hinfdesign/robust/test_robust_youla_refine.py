"""Tests of the SCP refinement's certification logic (hinfdesign.robust.robust_youla_refine) in isolation."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from hinfdesign.errors import SolverError
from hinfdesign.synthesis.problem import paper_problem
from hinfdesign.robust.robust_youla_refine import refine_robust_youla
from hinfdesign.robust.robustness import InertiaRange
from hinfdesign.paper.weights import weight_at_infinity

RANGE = InertiaRange(0.2, 1.5)
BASIS = 4


def _refine(certify, coefficients, **options):
    problem = paper_problem(omega_a=15.0, b=45.0, inertia_est=RANGE.centre_gain_inertia)
    omega = problem.omega0 * np.geomspace(1e-3, 1e3, 60)
    return refine_robust_youla(problem, coefficients, omega=omega, radius=RANGE.gain_radius,
                               centre_inertia=RANGE.centre_gain_inertia, floor=weight_at_infinity(15.0, 45.0),
                               c_max=1426.0, certify=certify, basis_size=BASIS,
                               dense_omega=problem.omega0 * np.geomspace(1e-4, 1e4, 300), **options)


def test_a_rejected_candidate_is_never_kept():
    # A certifier that calls every candidate unstable: the start is returned unchanged, every step rejected.
    start = np.zeros(BASIS + 1)
    calls = []

    def certify(coefficients):
        calls.append(np.array(coefficients))
        first = len(calls) == 1
        return SimpleNamespace(value=0.05 if first else math.inf, inertia=1.5 if first else 0.2,
                               frequency=5.0 if first else math.nan)
    result = _refine(certify, start, max_iterations=3)
    assert result.coefficients == pytest.approx(start)
    assert result.worst_case == result.initial_worst_case == 0.05
    assert result.accepted == 0 and all(not step.accepted for step in result.steps)
    assert len(calls) == 1 + sum(math.isfinite(step.predicted) for step in result.steps)


def test_an_unstable_start_is_refused():
    with pytest.raises(SolverError, match="not robustly stable"):
        _refine(lambda c: SimpleNamespace(value=math.inf, inertia=0.2, frequency=math.nan), np.zeros(BASIS + 1))
