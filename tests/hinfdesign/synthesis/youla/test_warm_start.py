"""Youla synthesis centred at a warm-start controller (hinfdesign.synthesis.youla.design, warm_start).

Source: with the factors centred at a stabilising C0 (Zhou, Doyle and Glover 1996, Thm 5.6;
hinfdesign.numerics.central_factorization) Q = 0 is C0 itself, so the certified result can be no
worse than C0's own certified gamma; reference values from studies.bench.synthesis_suite.
"""

import warnings

import control
import pytest

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.synthesis.registry import synthesize
from hinfdesign.synthesis.youla.design import youla_synthesis
from studies.bench.synthesis_suite import REFERENCE_PROBLEMS, suite_problem

BY_NAME = {p.name: p for p in REFERENCE_PROBLEMS}


def _quiet(function, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return function(*args, **kwargs)


def test_centred_design_is_never_worse_than_its_centre():
    # A Riccati design with a control penalty the problem does not ask for (rho = 1e-3) is 2.4 times the
    # optimum of the unstable-plant S/KS problem (suite reference): a poor but stabilising centre.
    reference = BY_NAME["plant_unstable_s_ks"]
    problem = suite_problem(reference)
    centre = _quiet(synthesize, problem, method="riccati", rho=1e-3)
    assert centre.gamma > 2 * reference.reference_gamma
    result = _quiet(youla_synthesis, problem, warm_start=centre.controller, max_level=1)
    assert result.closed_loop_stable
    assert result.gamma <= centre.gamma * (1 + 1e-9)
    assert result.gamma / reference.reference_gamma - 1 <= 1e-4
    assert result.options["centred_at"] == "warm start"


def test_auto_centres_the_design_where_the_problem_basis_is_poor():
    # DC servo of RobustAndOptimalControl.jl, |W1(0)| = 1e8: the problem basis alone stays ~16 times above
    # the peer's value; centred at the Riccati or LMI design the default meets the suite's 1e-4.
    reference = BY_NAME["rac_hinf_example_dc_servo_shifted_s_ks"]
    result = _quiet(youla_synthesis, suite_problem(reference))
    assert result.closed_loop_stable
    assert result.options["centred_at"] in ("riccati", "lmi")
    assert abs(result.gamma / reference.reference_gamma - 1) <= 1e-4
    centred = [s for s in result.options["starts"] if s.method == f"youla ({result.options['centred_at']})"]
    assert centred and not centred[0].failed and centred[0].certified_gamma == result.gamma


@pytest.mark.parametrize("warm_start, match", [
    ("riccati-ish", "warm_start"),
    (control.tf([-0.5], [1.0]), "does not stabilise"),
])
def test_bad_warm_start_is_refused(warm_start, match):
    problem = suite_problem(BY_NAME["plant_unstable_s_ks"])
    with pytest.raises(InvalidArgumentError, match=match):
        youla_synthesis(problem, warm_start=warm_start)


def test_controller_warm_start_needs_the_automatic_basis():
    problem = suite_problem(BY_NAME["plant_unstable_s_ks"])
    with pytest.raises(InvalidArgumentError, match="warm_start"):
        youla_synthesis(problem, basis_size=8, warm_start=control.tf([5.0], [1.0]))
