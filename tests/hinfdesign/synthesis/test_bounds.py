"""Tests of the interpolation lower bounds (hinfdesign.synthesis.bounds).

Closed forms are derived in the module docstring of hinfdesign.synthesis.bounds; the designs that approach
them from above are independent of the bound code (control.hinfsyn through riccati_synthesis, certified by
hinfdesign.synthesis.result.certify).
"""

import math

import numpy as np
import pytest

from hinfdesign.synthesis import lower_bound
from hinfdesign.synthesis.bounds import LowerBound, pick_bound
from hinfdesign.synthesis.problem import mixed_sensitivity_problem, paper_problem

W_A = "(s/2+1)/(s+0.01)"
# A Cholesky factor and a Hermitian eigenvalue of a well-conditioned 2 x 2 or 3 x 3 Pick matrix: round-off only.
PICK_RTOL = 1e-10
# Designs for infimum cases only approach the bound (module docstring: the optimum is not attained); the
# acceptance of the reference suite asks for 1e-2 there.
INFIMUM_RTOL = 1e-2


def _w_a(s):
    return (s / 2 + 1) / (s + 0.01)


def test_one_rhp_zero_of_a_biproper_plant_gives_the_weight_at_the_zero():
    # G = (s - 2)/(s + 3), W1 = (s/2 + 1)/(s + 1e-3): S(2) = 1, one Pick point, optimum |W1(2)| = 2/2.001.
    bound = lower_bound(mixed_sensitivity_problem("(s-2)/(s+3)", w1="(s/2+1)/(s+1e-3)"))
    assert isinstance(bound, LowerBound)
    assert bound.value == pytest.approx(2.0 / 2.001, rel=PICK_RTOL)
    assert bound.exact


def test_rhp_zero_and_pole_give_the_skogestad_postlethwaite_factor():
    # G = (s - 3)/(s - 1): z = 3, p = 1; the 2 x 2 Pick determinant gives |W1(z)| |z + p|/|z - p|
    # (module docstring; Skogestad and Postlethwaite 2005, Sec. 5.9).
    bound = lower_bound(mixed_sensitivity_problem("(s-3)/(s-1)", w1=W_A))
    assert bound.value == pytest.approx(abs(_w_a(3.0)) * 4.0 / 2.0, rel=PICK_RTOL)
    assert bound.exact


def test_two_rhp_zeros_solve_the_two_point_pick_determinant():
    # G = (s - 1)(s - 4)/((s + 2)(s + 3)): F(1) = a = W1(1), F(4) = b = W1(4) (real). det P(gamma) = 0 reads
    # (g - a^2)(g - b^2)/(4 z1 z2) = (g - a b)^2/(z1 + z2)^2 with g = gamma^2, a quadratic in g.
    z1, z2, a, b = 1.0, 4.0, _w_a(1.0), _w_a(4.0)
    k = 4 * z1 * z2 / (z1 + z2) ** 2
    coeffs = [1 - k, -(a * a + b * b) + 2 * k * a * b, a * a * b * b - k * a * a * b * b]
    expected = math.sqrt(max(np.roots(coeffs).real))
    bound = lower_bound(mixed_sensitivity_problem("(s-1)*(s-4)/((s+2)*(s+3))", w1=W_A))
    assert bound.value == pytest.approx(expected, rel=PICK_RTOL)
    assert bound.value > max(a, b)  # two constraints together cost more than either alone


def test_pick_bound_of_complex_conjugate_points_is_real_and_symmetric():
    # Conjugate points with conjugate values (a real-rational interpolant): the bound equals that of the
    # data mirrored, and a single point gives |v|.
    points, values = [1 + 2j, 1 - 2j], [0.5 + 0.1j, 0.5 - 0.1j]
    assert pick_bound(points, values) == pytest.approx(pick_bound(np.conj(points), np.conj(values)), rel=1e-12)
    assert pick_bound([2.0 + 1j], [0.3 - 0.4j]) == pytest.approx(0.5, rel=1e-12)


def test_strictly_proper_plant_takes_the_larger_of_pick_and_infinity():
    # G = (s - 1)/((s + 2)(s + 3)), W1 = (s/2 + 0.5)/(s + 5e-5): |W1(1)| = 1/1.00005 > |W1(inf)| = 1/2.
    zero_dominates = lower_bound(mixed_sensitivity_problem("(s-1)/((s+2)*(s+3))", w1="(s/2+0.5)/(s+5e-5)"))
    assert zero_dominates.value == pytest.approx(1.0 / 1.00005, rel=PICK_RTOL)
    assert zero_dominates.exact
    # G = (s - 0.1)/((s + 1)(s + 2)), W1 = (2 s + 1)/(s + 1): |W1(0.1)| = 1.2/1.1 < |W1(inf)| = 2.
    infinity_dominates = lower_bound(mixed_sensitivity_problem("(s-0.1)/((s+1)*(s+2))", w1="(2*s+1)/(s+1)"))
    assert infinity_dominates.value == pytest.approx(2.0, rel=1e-12)
    assert "inf" in infinity_dominates.source and infinity_dominates.exact


def test_complementary_sensitivity_alone_uses_the_rhp_pole():
    # G = (s + 2)/(s - 1): T(1) = 1, so ||W3 T|| >= |W3(1)| = 2/2.1 for W3 = (s + 1)/(0.1 s + 2).
    bound = lower_bound(mixed_sensitivity_problem("(s+2)/(s-1)", w3="(s+1)/(0.1*s+2)"))
    assert bound.value == pytest.approx(2.0 / 2.1, rel=PICK_RTOL)
    assert bound.exact and "W3 T" in bound.source


def test_general_problems_get_a_valid_but_inexact_bound():
    # Adding W2 only adds a row: the W1 S bound stays valid (dropping rows cannot increase the norm).
    two_block = lower_bound(mixed_sensitivity_problem("(s-3)/(s-1)", w1=W_A, w2="0.1"))
    assert two_block.value == pytest.approx(abs(_w_a(3.0)) * 2.0, rel=PICK_RTOL)
    assert not two_block.exact
    # The paper's W1 has a double pole at 0 (not stable): only |W(inf)| = 3/omega_a^2 (S(inf) = 1), as before.
    paper = lower_bound(paper_problem())
    assert paper.value == pytest.approx(3.0 / 15.0 ** 2, rel=1e-12) and not paper.exact
    # relative degree 2: the derivative constraints at infinity are not imposed, so not claimed exact
    assert not lower_bound(mixed_sensitivity_problem("1/(s*(s+2))", w1="(0.5*s+5)/(s+0.05)")).exact


def test_problem_lower_bound_delegates():
    problem = mixed_sensitivity_problem("(s-2)/(s+3)", w1="(s/2+1)/(s+1e-3)")
    bound = lower_bound(problem)
    assert problem.lower_bound() == (bound.value, bound.source)


@pytest.mark.parametrize("plant, weights, omega0", [
    ("(s-3)/(s-1)", {"w1": W_A}, 1.0),                                   # biproper: attained
    ("(s-1)*(s-4)/((s+2)*(s+3))", {"w1": W_A}, 1.0),                    # biproper, two zeros: attained
    ("(s-1)/((s+2)*(s+3))", {"w1": "(s/2+0.5)/(s+5e-5)"}, 1.0),        # strictly proper: infimum
    ("(s-4)/(s-1)", {"w3": "(s+1)/(0.1*s+2)"}, 1.0),                     # T only, zero and pole
])
def test_an_independent_design_approaches_the_exact_bound_from_above(plant, weights, omega0):
    # riccati_synthesis (control.hinfsyn, regularised, certified on the exact problem) shares no code with the
    # Pick computation. Measured 1.4e-3, 7.5e-4, 5.8e-4 and 1.5e-6 above the bound: hinfsyn solves a regularised
    # problem (rho = 1e-3 control penalty), so it approaches the optimum only to the 1e-2 of the acceptance.
    from hinfdesign.synthesis.riccati import riccati_synthesis
    problem = mixed_sensitivity_problem(plant, omega0=omega0, **weights)
    bound = lower_bound(problem)
    result = riccati_synthesis(problem)
    assert bound.exact and result.closed_loop_stable
    assert bound.value * (1 - PICK_RTOL) <= result.gamma <= bound.value * (1 + INFIMUM_RTOL)


def test_a_singular_pick_matrix_falls_back_to_single_points_and_is_not_exact(monkeypatch):
    # If the Cauchy matrix is singular even in extended precision, each interpolation point alone still bounds
    # the level: ||W1 S|| >= |W1(z)| at the zero z = 3 (value 0 at the pole); that weaker bound is not the optimum.
    from hinfdesign.synthesis import bounds

    def singular(points, values, **_):
        raise np.linalg.LinAlgError("not positive definite")
    monkeypatch.setattr(bounds, "pick_solution", singular)
    bound = bounds.lower_bound(mixed_sensitivity_problem("(s-3)/(s-1)", w1=W_A))
    assert bound.value == pytest.approx(abs(_w_a(3.0)), rel=1e-12)
    assert bound.precision == "single-point" and not bound.exact


def test_near_cancellation_pick_matrix_is_evaluated_in_extended_precision():
    # G = (s - 1)/(s - p), p = 1 + 1e-6: the zero z = 1 and pole p give (as in the test above)
    # gamma* = |W1(z)| (z + p)/(p - z) = (1.5/1.01) (2 + d)/d, d = p - 1 (exact in float64 by Sterbenz), the
    # attained optimum of this one-block problem (hinfdesign.synthesis.bounds). The Cauchy matrix has
    # condition ~1e13, so float64 would lose ~3 digits; the bound must not exceed the optimum beyond rounding.
    p = 1.0 + 1e-6
    d = p - 1.0
    optimum = (1.5 / 1.01) * (2.0 + d) / d
    import control
    bound = lower_bound(mixed_sensitivity_problem(control.tf([1.0, -1.0], [1.0, -p]), w1=W_A))
    assert bound.precision == "extended" and bound.exact
    assert bound.value == pytest.approx(optimum, rel=1e-12)


def test_control_block_bound_at_an_rhp_pole():
    # G = 1/(s - 1), W2 = 1: ||C S|| >= 1/|G_s(1)| = 2 with G_s = 1/(s + 1) (module docstring), and C = 2
    # reaches it: C S = 2 (s - 1)/(s + 1) is all-pass times 2, certified independently here.
    from hinfdesign.synthesis.result import certify
    import control
    problem = mixed_sensitivity_problem("1/(s-1)", w2="1", omega0=1.0)
    bound = lower_bound(problem)
    assert bound.value == pytest.approx(2.0, rel=PICK_RTOL) and "W2 C S" in bound.source
    assert certify(problem, control.ss([], [], [], [[2.0]])).gamma == pytest.approx(2.0, rel=1e-9)
    # G = (s + 2)/((s - 1)(s - 3)), W2 = (s + 1)/(s + 10): B_p = (s - 1)(s - 3)/((s + 1)(s + 3)), so
    # G_s = (s + 2)/((s + 1)(s + 3)); H(p) = W2(p)/G_s(p) at p = 1, 3, then the two-point Pick determinant.
    def w2(s):
        return (s + 1) / (s + 10)
    g_s = {1.0: (1 + 2) / ((1 + 1) * (1 + 3)), 3.0: (3 + 2) / ((3 + 1) * (3 + 3))}
    a, b = w2(1.0) / g_s[1.0], w2(3.0) / g_s[3.0]
    z1, z2 = 1.0, 3.0
    k = 4 * z1 * z2 / (z1 + z2) ** 2
    expected = math.sqrt(max(np.roots([1 - k, -(a * a + b * b) + 2 * k * a * b, a * a * b * b * (1 - k)]).real))
    two = lower_bound(mixed_sensitivity_problem("(s+2)/((s-1)*(s-3))", w2="(s+1)/(s+10)", omega0=1.0))
    assert two.value == pytest.approx(expected, rel=PICK_RTOL) and not two.exact
