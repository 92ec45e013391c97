"""The two-Riccati assumptions (Zhou, Doyle and Glover 1996, Sec. 14.1) on the paper's problem."""

import pytest

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.synthesis.assumptions import check_hinf_assumptions, require_hinf_assumptions
from hinfdesign.synthesis.generalized_plant import generalized_plant
from hinfdesign.synthesis.problem import paper_problem


def test_paper_problem_as_posed_fails_what_peers_report():
    # peers.md: hinfsyn refuses the problem (D12 = 0 without a control penalty; the plant's double
    # integrator is not driven by w). The weight's integrators are shifted by the LMI plant only.
    plant = generalized_plant(paper_problem(), epsilon=1e-3).state_space()
    checks = {a.name: a for a in check_hinf_assumptions(plant)}
    assert not checks["A2 D12 full column rank"].holds
    assert not checks["A4 no imaginary-axis zeros of (A, B1, C2, D21)"].holds
    with pytest.raises(InvalidArgumentError, match="D12|A1|A4"):
        require_hinf_assumptions(plant)


def test_regularised_problem_satisfies_all():
    # hinfdesign/riccati.py: shifted plant and weight poles and z = rho u.
    plant = generalized_plant(paper_problem(), epsilon=1e-3, shift_plant=True, rho=1e-3).state_space()
    assert all(a.holds for a in check_hinf_assumptions(plant)), [str(a) for a in check_hinf_assumptions(plant)]
