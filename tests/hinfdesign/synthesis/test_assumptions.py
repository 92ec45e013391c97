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


def _system(a, b, c, d):
    import control
    import numpy as np
    return control.ss(np.asarray(a, float), np.asarray(b, float), np.asarray(c, float), np.asarray(d, float))


def _a3(system):
    return {a.name: a for a in check_hinf_assumptions(system)}["A3 no imaginary-axis zeros of (A, B2, C1, D12)"]


def test_a3_holds_on_a_companion_form_of_two_lightly_damped_modes():
    # P12 = 1/((s + 1e-3) s^2 m(40) m(120)), m(w) = (s/w)^2 + 0.02 s/w + 1, has no finite zero (constant
    # numerator), so [A - jwI, B2; C1, D12] has full column rank for every w (Zhou, Doyle and Glover 1996,
    # Sec. 3.11: rank is lost only at invariant zeros). In companion form its coefficients reach 2e7 and
    # the pencil's singular values at w = 0 span 1e-3 to 2e7, below a relative grid threshold of 1e-9.
    import numpy as np
    den = np.polymul(np.polymul([1, 1e-3, 0, 0], [1, 0.8, 1600]), [1, 2.4, 14400])
    n = den.size - 1
    a = np.zeros((n, n))
    a[:-1, 1:] = np.eye(n - 1)
    a[-1, :] = -den[1:][::-1]
    b = np.zeros((n, 2))
    b[-1, 1] = 1.0
    c = np.zeros((2, n))
    c[0, 0] = 1.0
    system = _system(a, b, c, [[0, 0], [1, 0]])
    assert _a3(system).holds


def test_a3_fails_at_an_imaginary_axis_zero():
    # P12 = s/(s + 1)^2 has its zero at s = 0 on the axis: A3 fails there (w = 0).
    a = [[0, 1], [-1, -2]]  # (s + 1)^2, controllable canonical form
    system = _system(a, [[0, 0], [0, 1]], [[0, 1], [0, 0]], [[0, 0], [1, 0]])
    check = _a3(system)
    assert not check.holds and "w = 0" in check.detail
