"""Tests of the Youla synthesis (hinfdesign.youla): acceptance on the paper's problem, Sec. 4.2."""

import math
import warnings

import numpy as np
import pytest

from hinfdesign.analytic import lead_controller
from hinfdesign.errors import InvalidArgumentError
from hinfdesign.mixed_sensitivity import paper_problem
from hinfdesign.norms import frequency_response
from hinfdesign.youla import youla_affine_maps, youla_controller, youla_synthesis

# Issue 4 acceptance: certified gamma within 1e-6 relative of gamma* = 3/omega_a^2 (Eq. 21).
GAMMA_RTOL = 1e-6
# Issue 4 acceptance: reduced controller within 1e-3 relative of Eq. 22 from omega_a/100 to 100 omega_a.
RESPONSE_RTOL = 1e-3
# Affine maps and the reconstructed controller are both exact rational evaluations (rounding only).
EXACT = 1e-9


@pytest.mark.parametrize("omega_a, inertia", [(5.0, 0.2), (15.0, 0.71), (50.0, 3.0)])
def test_socp_recovers_the_lead_controller(omega_a, inertia):
    result = youla_synthesis(paper_problem(omega_a=omega_a, inertia_est=inertia))
    gamma_star = 3.0 / omega_a**2  # Eq. (21) with b = 3 omega_a
    assert result.closed_loop_stable
    assert result.gamma == pytest.approx(gamma_star, rel=GAMMA_RTOL)
    assert result.gamma >= gamma_star * (1 - 1e-12)  # |W(inf)| is a lower bound for any proper C
    assert result.gamma_lower == pytest.approx(gamma_star, rel=1e-14)
    omega = np.geomspace(omega_a / 100, omega_a * 100, 300)
    reduced = frequency_response(result.reduced.system, omega)[:, 0, 0]
    lead = frequency_response(lead_controller(omega_a, inertia), omega)[:, 0, 0]
    assert np.max(np.abs(reduced / lead - 1)) < RESPONSE_RTOL
    assert result.reduced.order == 1


def test_kyp_recovers_the_optimum():
    result = youla_synthesis(paper_problem(omega_a=15.0), formulation="kyp", basis_size=8)
    assert result.gamma == pytest.approx(3.0 / 15.0**2, rel=GAMMA_RTOL)


@pytest.mark.parametrize("b_ratio", [2.5, 4.0])
def test_socp_and_kyp_agree_without_closed_form(b_ratio):
    # Independent formulations of the same convex problem over the same basis.
    problem = paper_problem(omega_a=15.0, b=b_ratio * 15.0)
    socp = youla_synthesis(problem, basis_size=8)
    kyp = youla_synthesis(problem, basis_size=8, formulation="kyp")
    assert socp.gamma == pytest.approx(kyp.gamma, rel=1e-5)
    assert min(socp.gamma, kyp.gamma) >= socp.gamma_lower * (1 - 1e-12)


def test_b_above_3_omega_a_attains_the_bound():
    # Module docstring: for b > 3 omega_a, S = S0 (s+beta)/(s+beta+b-3omega_a) attains |W(inf)|.
    problem = paper_problem(omega_a=15.0, b=5 * 15.0)
    result = youla_synthesis(problem, basis_size=8)
    assert result.gamma == pytest.approx(result.gamma_lower, rel=GAMMA_RTOL)


def test_b_below_3_omega_a_stays_above_the_bound():
    # Module docstring: the infimum |W(inf)| is not attained for b < 3 omega_a; more basis functions help.
    problem = paper_problem(omega_a=15.0, b=2.5 * 15.0)
    small, large = youla_synthesis(problem, basis_size=4), youla_synthesis(problem, basis_size=12)
    assert large.gamma_lower < large.gamma < small.gamma


def test_affine_maps_reproduce_the_closed_loop_of_the_reconstructed_controller():
    problem = paper_problem()
    omega = np.array([0.3, 7.0, 15.0, 200.0])
    maps = youla_affine_maps(problem, omega, basis_size=4)
    c = np.array([0.3, -0.2, 0.1, 0.05, -0.01]) * 100
    controller = youla_controller(maps.factorization, maps.basis, c)
    g = 1 / (0.71 * (1j * omega) ** 2)
    k = frequency_response(controller, omega)[:, 0, 0]
    s = 1 / (1 + g * k)
    a, b = maps.maps["S"]
    np.testing.assert_allclose(a + b @ c, s, rtol=EXACT)
    a, b = maps.maps["T"]
    np.testing.assert_allclose(a + b @ c, 1 - s, rtol=EXACT)
    a, b = maps.maps["CS"]
    np.testing.assert_allclose(a + b @ c, k * s, rtol=EXACT)


def test_rejects_bad_basis_pole():
    with pytest.raises(InvalidArgumentError, match="basis pole"):
        youla_synthesis(paper_problem(), basis_pole=0.0)


def test_result_is_printable_and_serialisable():
    result = youla_synthesis(paper_problem(), basis_size=4)
    text = str(result)
    assert "certified gamma" in text and "stable" in text
    payload = result.to_dict()
    assert payload["method"] == "youla-socp" and payload["controller"]["order"] >= 1
    assert math.isfinite(payload["gamma"])
