"""Tests of the full-order LMI synthesis (hinfdesign.synthesis.lmi.design)."""

import pytest

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.synthesis.generalized_plant import generalized_plant
from hinfdesign.synthesis.lmi.design import lmi_synthesis
from hinfdesign.synthesis.result import DEFAULT_REDUCTION_RTOL
from hinfdesign.synthesis.problem import paper_problem


def test_lmi_design_is_stable_and_never_below_the_bound():
    # |W(inf)| = gamma* bounds every proper controller (hinfdesign.paper.analytic, item 3).
    result = lmi_synthesis(paper_problem(), epsilon=0.1)
    gamma_star = 3.0 / 15.0**2
    assert result.closed_loop_stable
    assert result.gamma >= gamma_star * (1 - 1e-12)
    # a D12 = 0 problem at epsilon = 0.1 (module docstring): within 10 % of gamma*
    assert result.gamma < 1.1 * gamma_star
    # the options are exactly the keyword options of the call (the outputs are elsewhere)
    from hinfdesign.synthesis.registry import METHODS
    assert result.method in METHODS and result.variant == ""
    assert result.options == {"epsilon": 0.1, "backoff": 0.01, "variable_bound": None, "reduction_rtol": DEFAULT_REDUCTION_RTOL,
                              "scales": None}
    assert "solver_gamma_min" in result.outputs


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
    # b = 4 omega_a: gamma = |W(inf)| is attained (hinfdesign.synthesis.youla.design docstring); both methods reach it.
    from hinfdesign.synthesis.youla.design import youla_synthesis
    problem = paper_problem(b=4 * 15.0)
    lmi = lmi_synthesis(problem, epsilon=0.1)
    youla = youla_synthesis(problem, basis_size=8)
    assert lmi.gamma == pytest.approx(youla.gamma, rel=1e-6)  # measured: equal to ~1e-12
    assert lmi.gamma == pytest.approx(lmi.gamma_lower, rel=1e-6)


def test_lmi_shifted_optimum_and_youla_bracket_the_unattained_infimum():
    # b = 2.5 omega_a: the infimum |W(inf)| is not attained (hinfdesign.synthesis.youla.design docstring). The shifted
    # problem keeps W(inf), so its LMI optimum is >= |W(inf)|; measured 5e-4 above it at epsilon = 0.1.
    # Both certified gammas are upper bounds on the infimum and cannot attain it; with the level bisection
    # (hinfdesign.synthesis.lmi.sgc) the LMI certifies 5.6e-3 above it (Youla N = 8: 3.4e-2), inside the
    # issue's 1e-2 acceptance for an infimum.
    from hinfdesign.synthesis.youla.design import youla_synthesis
    problem = paper_problem(b=2.5 * 15.0)
    lmi = lmi_synthesis(problem, epsilon=0.1)
    youla = youla_synthesis(problem, basis_size=8)
    bound = lmi.gamma_lower
    assert bound * (1 - 1e-8) <= lmi.outputs["solver_gamma_min"] <= bound * (1 + 1e-3)
    assert bound < youla.gamma and bound < lmi.gamma <= bound * (1 + 1e-2)


# Mixed-sensitivity case of issue 4 (tests/hinfdesign/test_youla.py): W1 = Eq. 20, W2 effort, W3 actuator roll-off.
MIXED_W2 = "0.01/25.5*(s/300+1)/(s/3000+1)"
MIXED_W3 = "0.2*(s/300+1)^2/(s/3000+1)^2"
# Clarabel stops at 1e-9 relative gaps on the normalised LMI; 1e-6 covers its accuracy, not a modelling slack.
SOLVER_RTOL = 1e-6


def test_mixed_sensitivity_lmi_and_youla_bracket_the_optimum():
    # Measured: Youla N=16 pole 15 certifies 0.21264; the LMI at epsilon = 1e-3 certifies 0.21247 and its
    # shifted-problem minimum is 0.20842 (the measured-W1 formulation's minimum, 0.271, is above its own
    # certified 0.253, so the balanced formulation is tried: hinfdesign.synthesis.lmi.design); T(0) = 1 gives 0.2.
    # The shifted W1 is pointwise below W1 (|jw + e|^2 >= w^2) and a full-order LMI attains the shifted
    # optimum, so its minimum is a lower bound on the exact optimum (to solver accuracy), and every certified
    # gamma an upper bound: the exact optimum lies in [0.2084, 0.2125].
    from hinfdesign.synthesis.youla.design import youla_synthesis
    problem = paper_problem(w2=MIXED_W2, w3=MIXED_W3)
    lmi = lmi_synthesis(problem, epsilon=1e-3)
    youla = youla_synthesis(problem, basis_size=16, basis_pole=15.0)
    bound = lmi.gamma_lower
    shifted_min = lmi.outputs["solver_gamma_min"]
    assert bound == pytest.approx(0.2, rel=1e-12)
    assert lmi.closed_loop_stable and youla.closed_loop_stable
    assert bound * (1 - SOLVER_RTOL) <= shifted_min
    assert shifted_min <= youla.gamma * (1 + SOLVER_RTOL)
    assert shifted_min <= lmi.gamma * (1 + SOLVER_RTOL)
    # agreement of the two certified designs: measured 0.08 %; 3 % covers the bracket width measured above (2 %)
    assert lmi.gamma == pytest.approx(youla.gamma, rel=3e-2)
    assert min(lmi.gamma, youla.gamma) <= shifted_min * 1.03


def test_biproper_plant_by_loop_shifting_approaches_the_interpolation_optimum():
    # G = (s - 2)/(s + 3), W1 = (s/2 + 1)/(s + 1e-3): S(2) = 1 at the RHP zero, so every stabilising controller
    # has ||W1 S|| >= |W1(2)| = 2/2.001, the optimum (one interpolation point: W1 S = W1(2) is optimal;
    # hinfdesign.synthesis.bounds). The LMI designs on the loop-shifted plant (D22 = 0).
    from hinfdesign.synthesis.problem import mixed_sensitivity_problem
    problem = mixed_sensitivity_problem("(s-2)/(s+3)", w1="(s/2+1)/(s+1e-3)", omega0=1.0)
    result = lmi_synthesis(problem)
    optimum = 2.0 / 2.001
    assert result.closed_loop_stable
    assert result.outputs["loop_shift_d22"] != 0.0
    assert optimum * (1 - 1e-12) <= result.gamma
    # measured 2.6e-4 above (the fine back-off candidate of hinfdesign.synthesis.lmi.sgc); the reference
    # suite's acceptance for the LMI is 1e-3
    assert result.gamma <= optimum * (1 + 1e-3)


def test_no_stabilising_reconstruction_raises_a_solver_error_with_the_lmi_status(monkeypatch):
    # A zero controller leaves G = 1/(s - 1) unstable: the certificate says so, and lmi_synthesis must raise
    # rather than return it with gamma = inf.
    import numpy as np
    from hinfdesign.errors import SolverError
    from hinfdesign.synthesis.generalized_plant import StateSpaceMatrices
    from hinfdesign.synthesis.lmi import design, sgc
    from hinfdesign.synthesis.problem import mixed_sensitivity_problem
    zero = StateSpaceMatrices(a=np.zeros((0, 0)), b=np.zeros((0, 1)), c=np.zeros((1, 0)), d=np.zeros((1, 1)))

    def fake_solve(plant, backoff, notes, variable_bound=None, judge=None):
        return sgc.SgcSolution(candidates={"zero": zero}, solver_gamma=1.0, gamma_min=1.0, status="optimal",
                               coupling_condition=1.0)
    monkeypatch.setattr(design, "solve_sgc", fake_solve)
    problem = mixed_sensitivity_problem("1/(s-1)", w1="0.5", omega0=1.0)
    with pytest.raises(SolverError, match="no reconstructed controller stabilises") as info:
        lmi_synthesis(problem)
    assert info.value.status == "optimal"


def test_fast_unstable_reconstruction_mode_is_residualised_not_returned():
    # RobustAndOptimalControl.jl's DC-servo S/KS example (examples/hinf_example_DC.jl, the plant's integrator
    # shifted to -1e-5): the explicit reconstructions have poles beyond 1e6 times the LMI's frequency scale
    # (I - X Y nearly singular), once at +1.3e7 rad/s, which made the certified gamma inf. Residualised
    # (hinfdesign.synthesis.parasitic), the returned controller stabilises (certificate and python-control's
    # feedback poles) and certifies within 1e-3 of the reference 4.4631885638 (2-Riccati bisection, bracket
    # [4.4631885594, 4.4631885638], python-control/slycot 4.4631877; trusted to ~1e-4, so a stabilising
    # controller may not certify below it by more than that).
    import control
    import numpy as np
    from hinfdesign.synthesis.problem import mixed_sensitivity_problem
    problem = mixed_sensitivity_problem("11.2/(s^2+0.12001*s+1.2e-6)", w1="(s/1.5+20)/(s+2e-7)", w2="1",
                                        omega0=10.0)
    result = lmi_synthesis(problem)
    loop = control.feedback(control.ss(problem.plant) * result.controller, 1)
    assert result.closed_loop_stable and np.max(loop.poles().real) < 0
    reference = 4.4631885638
    assert reference * (1 - 1e-4) <= result.gamma <= reference * (1 + 1e-3)
