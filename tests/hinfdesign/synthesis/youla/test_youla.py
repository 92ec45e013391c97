"""Tests of the Youla synthesis (hinfdesign.synthesis.youla.design): acceptance on the paper's problem, Sec. 4.2."""

import math

import numpy as np
import pytest

from hinfdesign.paper.analytic import lead_controller
from hinfdesign.errors import InvalidArgumentError
from hinfdesign.synthesis.problem import paper_problem
from hinfdesign.numerics.norms import frequency_response
from hinfdesign.synthesis.youla.design import youla_affine_maps, youla_controller, youla_synthesis

# Issue 4 acceptance: certified gamma within 1e-6 relative of gamma* = 3/omega_a^2 (Eq. 21).
GAMMA_RTOL = 1e-6
# Issue 4 acceptance: reduced controller within 1e-3 relative of Eq. 22 from omega_a/100 to 100 omega_a.
RESPONSE_RTOL = 1e-3
# Affine maps and the reconstructed controller are both exact rational evaluations (rounding only).
EXACT = 1e-9


@pytest.mark.parametrize("omega_a, inertia", [(5.0, 0.2), (15.0, 0.71), (50.0, 3.0)])
def test_socp_recovers_the_lead_controller(omega_a, inertia):
    # A Laguerre basis at W1's frequency scale (basis_size given): its optimum reduces to Eq. 22 itself. The
    # default problem basis reaches gamma* as closely (test_reference_suite) with a controller that differs from
    # the lead where |S W| has no slack to lose (high frequency), so it does not reduce to first order.
    result = youla_synthesis(paper_problem(omega_a=omega_a, inertia_est=inertia), basis_size=16)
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
    assert payload["method"] == "youla" and payload["variant"] == "socp" and payload["controller"]["order"] >= 1
    assert math.isfinite(payload["gamma"])


# Mixed-sensitivity acceptance case (issue 4): W1 = Eq. 20, an effort weight on C S normalised by the torque
# scale 510 N x 0.05 m = 25.5 N m, and an actuator roll-off weight on T with corners at 300 and 3000 rad/s
# (the force loops roll off between 314 and 628 rad/s).
MIXED_W2 = "0.01/25.5*(s/300+1)/(s/3000+1)"
MIXED_W3 = "0.2*(s/300+1)^2/(s/3000+1)^2"
# SOCP (grid + cuts) and KYP (all frequencies) optimise over the same basis; measured agreement ~1e-7 relative
# (Clarabel at 1e-9 gaps on problems scaled to O(1)); 1e-6 leaves a margin without hiding a formulation error.
FORMULATION_RTOL = 1e-6


@pytest.fixture(scope="module")
def mixed_designs():
    problem = paper_problem(w2=MIXED_W2, w3=MIXED_W3)
    return (problem, youla_synthesis(problem, basis_size=8, basis_pole=15.0),
            youla_synthesis(problem, basis_size=8, basis_pole=15.0, formulation="kyp"))


def test_mixed_sensitivity_lower_bound_is_the_roll_off_weight_at_dc(mixed_designs):
    # T(0) = 1 at the plant's double integrator for every stabilising controller, so gamma >= |W3(0)| = 0.2.
    problem, _, _ = mixed_designs
    bound, source = problem.lower_bound()
    assert bound == pytest.approx(0.2, rel=1e-12) and "W3" in source


def test_mixed_sensitivity_socp_and_kyp_agree(mixed_designs):
    problem, socp, kyp = mixed_designs
    assert socp.closed_loop_stable and kyp.closed_loop_stable
    assert socp.gamma == pytest.approx(kyp.gamma, rel=FORMULATION_RTOL)
    for result in (socp, kyp):
        assert result.gamma >= result.gamma_lower * (1 - 1e-12)
        assert result.certificate.consistent


def test_mixed_sensitivity_cutting_planes_reach_the_basis_optimum(mixed_designs):
    # The grid optimum t is a lower bound on the basis optimum and the certified gamma an upper bound:
    # the loop stops when they meet, and never returns a design worse than one it evaluated (the exact
    # objective's dense-grid peak, a lower bound on each round's norm, is within the certificate's accuracy).
    _, socp, _ = mixed_designs
    assert socp.gamma <= socp.solver_gamma * (1 + FORMULATION_RTOL)
    assert socp.gamma <= min(h["dense_peak"] for h in socp.history) * (1 + FORMULATION_RTOL)


def test_socp_grid_spans_every_corner_frequency_by_three_decades():
    from hinfdesign.synthesis.youla.socp import corner_frequencies, frequency_grid
    problem = paper_problem(w2=MIXED_W2, w3=MIXED_W3)
    corners = corner_frequencies(problem, (40.0,))
    # Eq. 20: 15 (triple zero), 45; W2: 300, 3000; W3: 300, 3000; the extra basis pole 40
    np.testing.assert_allclose(corners, [15.0, 40.0, 45.0, 300.0, 3000.0], rtol=1e-4)  # triple root: ~eps^(1/3)
    grid = frequency_grid(corners, 50)
    assert grid[0] == 0.0 and math.isinf(grid[-1])
    assert grid[1] == pytest.approx(15.0e-3, rel=1e-4) and grid[-2] == pytest.approx(3000.0e3, rel=1e-4)
    assert np.all(np.isin(corners, grid))


def test_default_basis_pole_follows_the_performance_weight():
    # youla.default_basis_pole: W1's frequency scale, (15^3 45)^(1/4) for Eq. 20 with omega_a = 15, b = 45;
    # on the paper's problem (W1 only) it is omega0, so the acceptance designs above are unchanged.
    from hinfdesign.synthesis.youla.design import default_basis_pole
    expected = (15.0**3 * 45.0) ** 0.25
    assert default_basis_pole(paper_problem()) == pytest.approx(expected, rel=1e-9)
    mixed = paper_problem(w2=MIXED_W2, w3=MIXED_W3)
    assert default_basis_pole(mixed) == pytest.approx(expected, rel=1e-9)
    # a Laguerre pole at the 3000 rad/s roll-off corners of W2 and W3 instead does worse at N = 8
    # (measured 0.2216 against 0.2710 with the plant-pole coprime factors)
    default = youla_synthesis(mixed, basis_size=8)
    at_roll_off = youla_synthesis(mixed, basis_size=8, basis_pole=3000.0)
    assert default.gamma < 0.9 * at_roll_off.gamma
