"""Tests of the convex robust-performance design: its derivation, its bound and the exact worst case."""

import math

import control
import numpy as np
import pytest

from hinfdesign.controllers import paper_controller
from hinfdesign.errors import InfeasibleDesignError, InvalidArgumentError
from hinfdesign.norms import frequency_response
from hinfdesign.robust_youla import robust_performance_bound, robust_youla_design
from hinfdesign.robustness import InertiaRange
from hinfdesign.weights import sensitivity_weight

# The paper lead's exact worst case on [0.2, 1.5] (closed form, test_robustness.lead_worst_case).
LEAD_BASELINE_WORST = 0.0479756995
# The bound is evaluated on a dense grid and the controller is reduced with rtol 1e-6, so the
# exact worst case may exceed the bound by about that much.
BOUND_RTOL = 1e-4


@pytest.fixture(scope="module")
def design():
    return robust_youla_design((0.2, 1.5), basis_size=12)


def test_perturbed_sensitivity_identity():
    # S_g = S0/(1 + delta T0) for g = g0 (1 + delta), checked pointwise on the paper's lead loop.
    lead = paper_controller("hinf", inertia_est=0.71).feedback
    rng = InertiaRange(0.2, 1.5)
    i0, r = rng.centre_gain_inertia, rng.gain_radius
    omega = np.geomspace(0.1, 1e3, 60)
    loop0 = frequency_response(lead * control.tf([1.0], [i0, 0.0, 0.0]), omega)[:, 0, 0]
    s0, t0 = 1 / (1 + loop0), loop0 / (1 + loop0)
    for inertia in (0.2, 0.5, 1.5):
        delta = i0 / inertia - 1.0
        assert abs(delta) <= r * (1 + 1e-12)
        loop = frequency_response(lead * control.tf([1.0], [inertia, 0.0, 0.0]), omega)[:, 0, 0]
        assert 1 / (1 + loop) == pytest.approx(s0 / (1 + delta * t0), rel=1e-12)


def test_radius_and_centre():
    rng = InertiaRange(0.2, 1.5)
    # g = I_0/I in [I_0/1.5, I_0/0.2] has centre 1 exactly when I_0 is the harmonic mean.
    g_min, g_max = rng.centre_gain_inertia / 1.5, rng.centre_gain_inertia / 0.2
    assert (g_min + g_max) / 2 == pytest.approx(1.0)
    assert rng.gain_radius == pytest.approx((g_max - g_min) / (g_max + g_min)) == pytest.approx(1.3 / 1.7)


def test_bound_function():
    assert robust_performance_bound([0.1, 0.2], [1.0, 0.0], 0.5) == pytest.approx(0.2)
    assert robust_performance_bound([0.1], [2.0], 0.5) == math.inf  # r |T0| >= 1: the condition fails


def test_design_beats_the_paper_lead_and_its_bound_holds(design):
    worst = design.worst_case
    assert worst.piece != "unstable" and worst.consistent
    assert worst.value < LEAD_BASELINE_WORST
    assert worst.value <= design.bound * (1 + BOUND_RTOL)  # the sufficient condition is sufficient
    assert design.conservatism >= 1 - BOUND_RTOL
    assert design.lower_gamma <= design.grid_gamma <= design.bound * (1 + BOUND_RTOL)
    # No design gets below |W(inf)| at any inertia.
    assert design.bound >= 3 / 15**2
    assert design.control_sensitivity <= design.max_control_sensitivity * (1 + 1e-3)


def test_design_bound_against_a_dense_sweep(design):
    # Independent: sample I and w densely on the returned (reduced) controller.
    c = design.controller.feedback
    omega = np.geomspace(0.05, 5e3, 4000)
    w = frequency_response(sensitivity_weight(), omega)[:, 0, 0]
    cr = frequency_response(c, omega)[:, 0, 0]
    sweep = max(float(np.max(np.abs(w / (1 + cr / (i * (1j * omega) ** 2))))) for i in np.geomspace(0.2, 1.5, 200))
    assert sweep <= design.worst_case.value * (1 + 1e-9)
    assert sweep == pytest.approx(design.worst_case.value, rel=1e-3)


def test_report(design):
    record = design.to_dict()
    for key in ("bound", "worst_case", "conservatism", "reduced_order", "solves"):
        assert key in record
    assert "conservatism" in str(design)


def test_tiny_gain_budget_is_infeasible():
    # C S_0 = I_0 s^2 T_0 and T_0(0) = 1 (S_0 has the double zero), so the budget forces
    # |T_0| <= c_max/(I_0 w^2): a bandwidth below sqrt(1e-6/0.35) = 1.7e-3 rad/s, which the
    # Laguerre basis (pole omega0 ~ 20 rad/s) with 4 functions cannot reach on the grid.
    with pytest.raises((InfeasibleDesignError,)):
        robust_youla_design((0.2, 1.5), basis_size=4, max_control_sensitivity=1e-6, grid_points=20)


def test_bad_options():
    with pytest.raises(InvalidArgumentError, match="^grid_points="):
        robust_youla_design((0.2, 1.5), grid_points=3)
    with pytest.raises(InvalidArgumentError, match="^max_control_sensitivity="):
        robust_youla_design((0.2, 1.5), max_control_sensitivity=0.0)
