"""Tests of the control.hinfsyn peer (hinfdesign.synthesis.riccati)."""

import pytest

from hinfdesign.errors import SolverError
from hinfdesign.synthesis.problem import paper_problem
from hinfdesign.synthesis.riccati import riccati_synthesis


def test_regularised_design_is_certified_on_the_exact_problem():
    result = riccati_synthesis(paper_problem(), epsilon=1e-3, rho=1e-3)
    gamma_star = 3.0 / 15.0**2
    assert result.closed_loop_stable
    assert result.gamma >= gamma_star * (1 - 1e-12)  # |W(inf)| lower bound
    assert result.solver == "control.hinfsyn"


def test_time_limit_turns_into_a_solver_error():
    with pytest.raises(SolverError, match="did not answer"):
        riccati_synthesis(paper_problem(), timeout=1e-6)


def test_parasitic_mode_no_longer_makes_a_stable_loop_certify_as_unstable():
    # Skogestad and Postlethwaite (2005), Example 2.11, second design: G = 200/((10s+1)(0.05s+1)^2),
    # W1 = (s/sqrt(M) + wb)^2/(s + wb sqrt(A))^2 with M = 1.5, wb = 10, A = 1e-4, W2 = 1. hinfsyn's controller has
    # a mode at -4e9 rad/s whose ill-conditioned closed loop certified as unstable (gamma = inf) although the
    # loop is stable (Nyquist: G, K stable, no encirclement). After residualisation (hinfdesign.synthesis.parasitic)
    # the returned controller is certified stable, and independently so by python-control's feedback poles.
    import control
    import numpy as np
    from hinfdesign.synthesis.problem import mixed_sensitivity_problem
    m, wb, a = 1.5, 10.0, 1e-4
    w1 = control.tf([1 / m, 2 * wb / m ** 0.5, wb ** 2], [1.0, 2 * wb * a ** 0.5, wb ** 2 * a])
    problem = mixed_sensitivity_problem("200/((10*s+1)*(0.05*s+1)^2)", w1=w1, w2="1", omega0=1.8)
    result = riccati_synthesis(problem)
    assert result.closed_loop_stable
    loop = control.feedback(control.ss(problem.plant) * result.controller, 1)
    assert np.max(loop.poles().real) < 0
    # hinfsyn's gamma is for the regularised problem (z = rho u added, so not below the exact level of its own
    # controller); residualising a mode at 1e6 omega0 changes the level by O(omega_peak/(1e6 omega0)) times the
    # controller's high-frequency gain: measured 1.7e-5 relative, bounded here by 1e-4
    assert result.gamma <= result.solver_gamma * (1 + 1e-4)


def test_no_control_penalty_where_d12_has_full_rank():
    # Lightly damped S/KS problem of the reference suite (W2 = 0.1, so D12 has full rank): without a penalty
    # hinfsyn's design certifies at the suite's peer value (2-Riccati bisection); z = 1e-3 u on the scaled
    # control moves the optimum to more than three times it.
    import warnings
    from studies.bench.synthesis_suite import REFERENCE_PROBLEMS, suite_problem
    reference = next(p for p in REFERENCE_PROBLEMS if p.name == "plant_lightly_damped_s_ks")
    problem = suite_problem(reference)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        default = riccati_synthesis(problem)
        penalised = riccati_synthesis(problem, rho=1e-3)
    assert default.options["rho"] == 0.0
    assert abs(default.gamma / reference.reference_gamma - 1) <= 1e-4
    assert penalised.gamma > 3 * reference.reference_gamma


def test_riccati_answers_a_double_integrator_with_two_lightly_damped_modes():
    # G = 1/(s^2 m(40) m(120)), m(w) = (s/w)^2 + 0.02 s/w + 1, W1 = (s/2 + 1)/(s + 0.001),
    # W2 = 0.05 (s + 1)/(0.001 s + 1) (studies.bench.flexible_family): the companion form's entries span
    # 1 to 2e7. Independent reference: GNU Octave's mixsyn (SB10AD, integrators at -1e-4), its controller
    # certified on the exact problem at 0.98589 (studies.bench.peers). The regularised design (epsilon
    # 1e-3) is not the optimum; it is asked to answer, stabilise and come within 1 % of that peer.
    from hinfdesign.synthesis.riccati import riccati_synthesis
    from studies.bench.flexible_family import FLEXIBLE_PROBLEMS
    from studies.bench.synthesis_suite import suite_problem

    reference = next(p for p in FLEXIBLE_PROBLEMS if p.name == "flex_two_modes_double_integrator")
    # hinfsyn answers in about 4 s on an idle machine; the limit only guards against a hang
    result = riccati_synthesis(suite_problem(reference), timeout=300.0)
    assert result.closed_loop_stable
    assert result.gamma <= 0.98589 * 1.01
