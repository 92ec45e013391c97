"""Tests of the control.hinfsyn peer (hinfdesign.riccati)."""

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
