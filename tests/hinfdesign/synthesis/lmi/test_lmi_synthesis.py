"""Tests of the full-order LMI synthesis (hinfdesign.lmi_synthesis)."""

import pytest

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.synthesis.lmi.design import generalized_plant, lmi_synthesis
from hinfdesign.synthesis.problem import paper_problem


def test_lmi_design_is_stable_and_never_below_the_bound():
    # |W(inf)| = gamma* bounds every proper controller (hinfdesign.analytic, item 3).
    result = lmi_synthesis(paper_problem(), epsilon=0.1)
    gamma_star = 3.0 / 15.0**2
    assert result.closed_loop_stable
    assert result.gamma >= gamma_star * (1 - 1e-12)
    # measured on this problem: 2.0e-2 above gamma* (module docstring); fail if it degrades badly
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


def test_lmi_and_youla_agree_where_the_bound_is_attained():
    # b = 4 omega_a: gamma = |W(inf)| is attained (hinfdesign.youla docstring); both methods reach it.
    from hinfdesign.synthesis.youla.design import youla_synthesis
    problem = paper_problem(b=4 * 15.0)
    lmi = lmi_synthesis(problem, epsilon=0.1)
    youla = youla_synthesis(problem, basis_size=8)
    assert lmi.gamma == pytest.approx(youla.gamma, rel=1e-6)  # measured: equal to ~1e-12
    assert lmi.gamma == pytest.approx(lmi.gamma_lower, rel=1e-6)


def test_lmi_shifted_optimum_and_youla_bracket_the_unattained_infimum():
    # b = 2.5 omega_a: the infimum |W(inf)| is not attained (hinfdesign.youla docstring). The shifted
    # problem keeps W(inf), so its LMI optimum is >= |W(inf)|; measured 5e-4 above it at epsilon = 0.1.
    # Youla's certified gamma (an upper bound on the optimum) is below the LMI's certified one
    # (measured 1.13e-2 vs 1.35e-2): the LMI's reconstruction loses more than the basis truncation.
    from hinfdesign.synthesis.youla.design import youla_synthesis
    problem = paper_problem(b=2.5 * 15.0)
    lmi = lmi_synthesis(problem, epsilon=0.1)
    youla = youla_synthesis(problem, basis_size=8)
    bound = lmi.gamma_lower
    assert bound * (1 - 1e-8) <= lmi.options["solver_gamma_min"] <= bound * (1 + 1e-3)
    assert bound < youla.gamma <= lmi.gamma


# Mixed-sensitivity case of issue 4 (tests/hinfdesign/test_youla.py): W1 = Eq. 20, W2 effort, W3 actuator roll-off.
MIXED_W2 = "0.01/25.5*(s/300+1)/(s/3000+1)"
MIXED_W3 = "0.2*(s/300+1)^2/(s/3000+1)^2"
# Clarabel stops at 1e-9 relative gaps on the normalised LMI; 1e-6 covers its accuracy, not a modelling slack.
SOLVER_RTOL = 1e-6


def test_mixed_sensitivity_lmi_and_youla_bracket_the_optimum():
    # Measured (hinfdesign.lmi_synthesis docstring): Youla N=16 pole 15 certifies 0.21353, the LMI at
    # epsilon = 1e-3 certifies 0.21251 and its shifted-problem minimum is 0.20953; T(0) = 1 gives 0.2.
    # The shifted W1 is pointwise below W1 (|jw + e|^2 >= w^2) and a full-order LMI attains the shifted
    # optimum, so its minimum is a lower bound on the exact optimum (to solver accuracy), and every certified
    # gamma an upper bound: the exact optimum lies in [0.2095, 0.2125].
    from hinfdesign.synthesis.youla.design import youla_synthesis
    problem = paper_problem(w2=MIXED_W2, w3=MIXED_W3)
    lmi = lmi_synthesis(problem, epsilon=1e-3)
    youla = youla_synthesis(problem, basis_size=16, basis_pole=15.0)
    bound = lmi.gamma_lower
    shifted_min = lmi.options["solver_gamma_min"]
    assert bound == pytest.approx(0.2, rel=1e-12)
    assert lmi.closed_loop_stable and youla.closed_loop_stable
    assert bound * (1 - SOLVER_RTOL) <= shifted_min
    assert shifted_min <= youla.gamma * (1 + SOLVER_RTOL)
    assert shifted_min <= lmi.gamma * (1 + SOLVER_RTOL)
    # agreement of the two certified designs: measured 0.5 %; 3 % is the bracket width measured above
    assert lmi.gamma == pytest.approx(youla.gamma, rel=3e-2)
    assert min(lmi.gamma, youla.gamma) <= shifted_min * 1.03
