"""Tests of the independent certificate (hinfdesign.synthesis.result)."""

import math

import control
import numpy as np
import pytest

from hinfdesign.paper.analytic import lead_controller
from hinfdesign.errors import InvalidArgumentError
from hinfdesign.synthesis.problem import mixed_sensitivity_problem, paper_problem, stacked_response
from hinfdesign.paper.plant import joint_plant
from hinfdesign.synthesis.result import certify, controller_to_dict

# The flat |S W| = gamma* of Eq. (21) is certified to rounding by both methods.
FLAT_RTOL = 1e-9


@pytest.mark.parametrize("omega_a, inertia", [(5.0, 0.2), (15.0, 0.71), (50.0, 3.0)])
def test_lead_controller_is_certified_at_gamma_star(omega_a, inertia):
    # Eq. (22) gives S W = 3/omega_a^2 at every frequency (hinfdesign.paper.analytic, item 4).
    cert = certify(paper_problem(omega_a=omega_a, inertia_est=inertia), lead_controller(omega_a, inertia))
    assert cert.closed_loop_stable and cert.consistent
    assert cert.gamma == pytest.approx(3.0 / omega_a**2, rel=FLAT_RTOL)
    assert cert.gamma_pointwise == pytest.approx(3.0 / omega_a**2, rel=FLAT_RTOL)
    # closed-loop poles: the triple zero of W at -omega_a (Eq. 21 denominator); a triple root is
    # only determined to ~eps^(1/3) relative
    np.testing.assert_allclose(cert.closed_loop_poles, -omega_a, rtol=1e-4)


def test_unstable_loop_is_reported_not_normed():
    cert = certify(paper_problem(), control.tf([-1.0], [1.0]))  # positive feedback on 1/(I s^2)
    assert not cert.closed_loop_stable and math.isinf(cert.gamma)


def test_mixed_sensitivity_norm_matches_pointwise_grid():
    problem = mixed_sensitivity_problem(joint_plant(0.71), w1="(s/15+1)^3/(s^2*(s/45+1))",
                                        w2="1e-4*(s/100+1)/(s/1000+1)", w3="(s/300+1)/(s/3000+1)*0.5")
    controller = lead_controller(15.0, 0.71)
    cert = certify(problem, controller)
    omega = np.geomspace(0.01, 1e5, 20000)
    dense = np.max(np.linalg.norm(stacked_response(problem, controller, omega), axis=1))
    assert cert.gamma >= dense * (1 - 1e-12)  # the certificate is never below a sampled value
    assert cert.gamma == pytest.approx(dense, rel=1e-6)


def test_weight_with_unshared_integrator_is_rejected():
    problem = mixed_sensitivity_problem(control.tf([1.0], [1.0, 1.0]), w1="1/s")
    with pytest.raises(InvalidArgumentError, match="imaginary-axis poles"):
        certify(problem, control.tf([1.0], [1.0]))


def test_controller_dict_has_polynomials_and_balanced_matrices():
    out = controller_to_dict(lead_controller())
    assert out["order"] == 1
    assert set(out) >= {"num", "den", "A", "B", "C", "D"}
    system = control.ss(out["A"], out["B"], out["C"], out["D"])
    assert complex(system(0)) == pytest.approx(complex(lead_controller()(0)), rel=1e-12)


def test_integrating_controller_is_certified_through_its_coprime_factors():
    # C = Eq. 22 lead * (s + 1)/s has a pole at s = 0. Independent value: W S formed from
    # polynomials, the weight's s^2 cancelled exactly against S's zeros at 0, normed by
    # hinfdesign.numerics.norms (no coprime factors). A certificate that realised C's own poles
    # would see an unstable mode and report inf although the loop is stable.
    from hinfdesign.numerics.norms import hinf_norm
    from hinfdesign.numerics.polynomials import strip_common_origin_roots, tf_coefficients
    from hinfdesign.paper.weights import sensitivity_weight

    controller = lead_controller(15.0, 0.71) * control.tf([1.0, 1.0], [1.0, 0.0])
    num_c, den_c = tf_coefficients(controller)
    plant_den = 0.71 * np.array([1.0, 0.0, 0.0])
    chi = np.polyadd(np.polymul(plant_den, den_c), num_c)
    num_w, den_w = tf_coefficients(sensitivity_weight(15.0))
    num, den = strip_common_origin_roots(np.polymul(num_w, np.polymul(plant_den, den_c)), np.polymul(den_w, chi))
    reference = hinf_norm(control.tf(num, den)).value
    cert = certify(paper_problem(), controller)
    assert cert.closed_loop_stable and cert.consistent
    assert cert.gamma == pytest.approx(reference, rel=1e-8)


def test_certify_keeps_no_state_between_calls():
    # Eq. 22's lead gives |S W| = 3/omega_a^2 on the paper's problem; the lead times 1.01 does not. Certifying
    # in either order gives each controller its own value: no memo of an earlier call leaks into a later one.
    problem = paper_problem(omega_a=15.0)
    lead = control.ss(lead_controller(15.0, 0.71))
    first = certify(problem, 1.01 * lead)
    exact = certify(problem, lead)
    assert exact.gamma == pytest.approx(3.0 / 15.0**2, rel=FLAT_RTOL)
    assert first.gamma != pytest.approx(exact.gamma, rel=1e-6)
    assert certify(problem, 1.01 * lead).gamma == first.gamma


def test_importing_the_result_module_leaves_pickling_alone():
    # a library import must not change how python-control objects pickle for the whole process
    import copyreg
    import importlib

    import hinfdesign.synthesis.result as result_module
    importlib.reload(result_module)
    assert control.StateSpace not in copyreg.dispatch_table


def test_a_result_names_its_method_and_repeats_from_its_options():
    # The closed form of Eq. 22 on the paper's problem: gamma* = 3/omega_a^2 (hinfdesign.paper.analytic).
    import pickle

    from hinfdesign.synthesis.registry import METHODS, synthesize
    from hinfdesign.solver_status import SYNTHESIS_STATUSES
    problem = paper_problem(omega_a=15.0)
    result = synthesize(problem, method="analytic")
    assert result.method in METHODS and result.solver_status in SYNTHESIS_STATUSES
    assert result.options == {} and result.outputs["b"] == pytest.approx(45.0)
    again = synthesize(problem, method=result.method, **result.options)
    assert again.gamma == pytest.approx(result.gamma, rel=1e-12) == pytest.approx(3.0 / 15.0**2, rel=FLAT_RTOL)
    assert len(repr(result)) < 200 and len(repr(result.certificate)) < 200 and len(repr(problem)) < 200
    copy = pickle.loads(pickle.dumps(result))
    assert copy.gamma == result.gamma and np.array_equal(copy.controller.A, result.controller.A)
