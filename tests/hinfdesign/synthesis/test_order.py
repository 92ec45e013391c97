"""Tests of the lowest-order search (hinfdesign.synthesis.order) and fixed-order refinement (fixed_order)."""

import math
import warnings

import control
import numpy as np
import pytest

from hinfdesign import paper_controller, synthesize
from hinfdesign.errors import InvalidArgumentError
from hinfdesign.numerics.norms import frequency_response
from hinfdesign.numerics.polynomials import tf_coefficients
from hinfdesign.synthesis.fixed_order import GridObjective, refine_fixed_order
from hinfdesign.synthesis.order import (DEFAULT_GAMMA_TOL, generalized_plant_order, lowest_order,
                                        lowest_order_controller)
from hinfdesign.synthesis.problem import mixed_sensitivity_problem, paper_problem
from hinfdesign.synthesis.result import certify

S = control.tf("s")


def _lead(omega_a: float, inertia: float = 0.71) -> control.TransferFunction:
    # Eq. (22): C = (I_hat omega_a^2 / 3) (3 s / omega_a + 1) / (s / (3 omega_a) + 1)
    return inertia * omega_a**2 / 3 * (3 * S / omega_a + 1) / (S / (3 * omega_a) + 1)


def _weighted_norm_on_grid(problem, controller, omega) -> float:
    """max |[W1 S; W2 C S]| on ``omega`` from python-control's own frequency responses (no project code)."""
    g = control.frequency_response(problem.plant, omega).complex.ravel()
    c = control.frequency_response(controller, omega).complex.ravel()
    total = np.zeros(omega.size)
    for weight, closed in ((problem.w1, 1 / (1 + g * c)), (problem.w2, c / (1 + g * c))):
        if weight is not None:
            total += np.abs(control.frequency_response(weight, omega).complex.ravel() * closed) ** 2
    return float(np.sqrt(np.max(total)))


def test_the_paper_problem_returns_eq_22_itself():
    # Eq. 22 is first order and optimal (Eq. 21): the default design is it, to 1e-6 in its coefficients.
    result = synthesize(paper_problem(omega_a=15.0))
    assert result.reduced.order == 1 and result.order_search.within_tolerance
    num, den = tf_coefficients(control.tf(result.reduced.system))
    ref_num, ref_den = tf_coefficients(paper_controller("hinf").feedback)
    scale = den[0]
    np.testing.assert_allclose(num / scale, ref_num / ref_den[0], rtol=1e-6)
    np.testing.assert_allclose(den / scale, ref_den / ref_den[0], rtol=1e-6)


@pytest.fixture(scope="module")
def dc_motor():
    """The DC-motor position loop of the rig issue and python-control's mixsyn order on it."""
    problem = mixed_sensitivity_problem(50 / (S * (0.02 * S + 1)), w1=(S / 2 + 10) / (S + 0.01), w2=0.1)
    regularised = 50 / ((S + 1e-4) * (0.02 * S + 1))  # mixsyn needs the integrator off the axis
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)  # python-control's own use of connect()
        k, _, _ = control.mixsyn(control.ss(regularised), control.ss(problem.w1), control.ss(problem.w2))
    return problem, int(k.nstates)


def test_the_riccati_design_reduces_within_tolerance_and_never_above_the_generalized_plant(dc_motor):
    problem, mixsyn_order = dc_motor
    assert generalized_plant_order(problem) == 3  # plant 2 + W1 1 + W2 0
    result = synthesize(problem, method="riccati", reduction_rtol=DEFAULT_GAMMA_TOL)
    search = result.order_search
    assert search.full_gamma == result.gamma and search.full_order == result.order
    assert result.reduced.order <= min(mixsyn_order, 3)
    assert result.certificate_reduced.gamma <= result.gamma * (1 + DEFAULT_GAMMA_TOL)
    omega = np.geomspace(1e-4, 1e5, 20001)
    independent = _weighted_norm_on_grid(problem, result.reduced.system, omega)
    # a grid is a lower bound on the norm; the certificate may exceed it only by what the grid misses
    assert independent <= result.certificate_reduced.gamma * (1 + 1e-9)
    assert independent == pytest.approx(result.certificate_reduced.gamma, rel=1e-4)


def test_each_controller_is_certified_once(dc_motor, monkeypatch):
    problem, _ = dc_motor
    import hinfdesign.synthesis.order as order_module
    full = control.ss(control.tf([2.0, 100.0], [1.0, 270.0]) * control.tf([1.0, 30.0], [1.0, 40.0]))
    cert = certify(problem, full)
    seen = []

    def counting(problem_, controller):
        seen.append(tuple(np.asarray(m).tobytes() for m in (controller.A, controller.B, controller.C, controller.D)))
        return certify(problem_, controller)

    monkeypatch.setattr(order_module, "certify", counting)
    search = lowest_order_controller(problem, full, cert, gamma_tol=0.05)
    assert len(seen) == len(set(seen))  # no controller certified twice, the full one not again
    assert full.A.tobytes() not in {entry[0] for entry in seen}
    assert search.gamma <= search.target and search.order <= 1


def test_gamma_tol_is_validated(dc_motor):
    problem, _ = dc_motor
    k = control.ss(control.tf([2.0, 100.0], [1.0, 270.0]))
    with pytest.raises(InvalidArgumentError, match="gamma_tol"):
        lowest_order_controller(problem, k, certify(problem, k), gamma_tol=-1.0)
    with pytest.raises(InvalidArgumentError, match="result"):
        lowest_order(k)


def test_an_exact_lower_bound_sets_the_target():
    # For an infimum the tolerance is relative to the optimum, never below the full-order gamma.
    from hinfdesign.synthesis.order import _target
    assert _target(0.50021, 1e-3, 0.5, True) == pytest.approx(0.5005, rel=1e-15)
    assert _target(0.5008, 1e-3, 0.5, True) == 0.5008
    assert _target(0.54, 1e-3, 0.5, False) == pytest.approx(0.54054, rel=1e-15)


@pytest.mark.parametrize("omega_a", [5.0, 50.0])
def test_grid_screen_rejects_only_what_the_certificate_would(omega_a):
    # Eq. (22): |S W| = 3/omega_a^2 at every frequency, so any grid value equals gamma*; the negated lead
    # destabilises the loop (characteristic polynomial with negative coefficients), i.e. gamma = inf.
    problem = paper_problem(omega_a=omega_a)
    objective = GridObjective(problem, omega_a * np.geomspace(1e-3, 1e3, 7))
    assert objective(control.ss(_lead(omega_a))) == pytest.approx(3 / omega_a**2, rel=1e-9)
    assert objective(control.ss(-_lead(omega_a))) == math.inf
    assert not certify(problem, control.ss(-_lead(omega_a))).closed_loop_stable
    bounded = GridObjective(problem, omega_a * np.geomspace(1e-3, 1e3, 7), max_pole=2 * omega_a)
    assert bounded(control.ss(_lead(omega_a))) == math.inf  # its pole 3 omega_a is beyond the bound


def test_fixed_order_refinement_descends_to_the_first_order_optimum():
    # From a detuned lead the first-order optimum is Eq. 22 at gamma* = 3/omega_a^2 (Eq. 21).
    omega_a = 15.0
    problem = paper_problem(omega_a=omega_a)
    detuned = 1.3 * 0.71 * omega_a**2 / 3 * (3 * S / (1.2 * omega_a) + 1) / (S / (2.5 * omega_a) + 1)
    objective = GridObjective(problem, omega_a * np.geomspace(1e-4, 1e4, 400))
    start = objective(control.ss(detuned))
    refined = refine_fixed_order(objective, control.ss(detuned))
    assert refined is not None and refined.nstates == 1
    gamma = certify(problem, refined).gamma
    assert gamma < start
    assert gamma == pytest.approx(3 / omega_a**2, rel=1e-3)
    omega = np.geomspace(omega_a / 100, omega_a * 100, 50)
    ratio = frequency_response(refined, omega)[:, 0, 0] / frequency_response(_lead(omega_a), omega)[:, 0, 0]
    assert np.max(np.abs(ratio - 1)) < 0.05  # near Eq. 22 (the optimum is flat: |S W| = gamma* everywhere)


def test_without_a_band_the_returned_controller_meets_the_tolerance_within_the_cap():
    # The reference suite's Pade-delay Pick problem: truncations of the 60-state Youla design to the generalized
    # plant's order (3) are far from it (one certified 27.5 against 1.80). A controller of the generalized plant's
    # order meets any level above the optimum (the central controller; Gahinet and Apkarian 1994, whose LMI
    # design the search then starts from), so the returned controller is within the target (the full-order
    # gamma times 1 + DEFAULT_GAMMA_TOL) and of at most that order.
    from studies.bench.synthesis_suite import REFERENCE_PROBLEMS, suite_problem

    reference = next(r for r in REFERENCE_PROBLEMS if r.name == "interp_pade_delay_pick_s")
    result = synthesize(suite_problem(reference))
    search = result.order_search
    assert search.within_tolerance
    assert result.certificate_reduced.gamma <= search.target
    assert search.target <= result.gamma * (1 + DEFAULT_GAMMA_TOL) * (1 + 1e-12)
    assert result.reduced.order <= generalized_plant_order(result.problem)
