"""Tests of the convex robust-performance design: its derivation, its bound, the exact worst case and the
certified SCP refinement (hinfdesign.robust.robust_youla_refine)."""

import math

import control
import numpy as np
import pytest

from hinfdesign.paper.controllers import paper_controller
from hinfdesign.errors import InfeasibleDesignError, InvalidArgumentError
from hinfdesign.numerics.norms import frequency_response
from hinfdesign.robust.robust_youla import robust_performance_bound, robust_youla_design
from hinfdesign.robust.robust_youla_refine import real_delta_envelope
from hinfdesign.robust.robustness import InertiaRange, stable_inertia_intervals, worst_case_weighted_sensitivity
from hinfdesign.paper.weights import sensitivity_weight

# The paper lead's exact worst case on [0.2, 1.5] (closed form, test_robustness.lead_worst_case).
LEAD_BASELINE_WORST = 0.0479756995
# The bound is evaluated on a dense grid and the controller is reduced with rtol 1e-6, so the
# exact worst case may exceed the bound by about that much.
BOUND_RTOL = 1e-4


# The paper PID's (Eqs. 12-17, I_hat = sqrt(0.3)) exact worst case on [0.2, 1.5] is recomputed in the
# tests; this is its value (worst_case_weighted_sensitivity), for the docstrings: 0.02810884.
# The structured lead's exact worst case on [0.2, 1.5] (hinfdesign.robust.structured.structured_design,
# structure "lead", default options): too slow to recompute here.
STRUCTURED_LEAD_WORST = 0.018622


@pytest.fixture(scope="module")
def design():
    return robust_youla_design((0.2, 1.5), basis_size=12)


@pytest.fixture(scope="module")
def unrefined():
    return robust_youla_design((0.2, 1.5), basis_size=12, refine=False)


@pytest.fixture(scope="module")
def pid_worst():
    return worst_case_weighted_sensitivity(paper_controller("pid", inertia_est=math.sqrt(0.3)).feedback,
                                           (0.2, 1.5)).value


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
    for key in ("bound", "worst_case", "conservatism", "reduced_order", "solves", "unrefined_worst_case"):
        assert key in record
    assert len(record["refinement"]["history"]) == len(design.refinement.steps)
    assert "before refinement" in str(design) and "accepted" in str(design.refinement)
    assert "conservatism" in str(design)


def test_refinement_is_never_worse_and_its_history_is_certified(design, unrefined):
    # The bisection is deterministic, so the refinement starts from the unrefined design exactly.
    assert design.unrefined_worst_case == pytest.approx(unrefined.worst_case.value, rel=1e-9)
    assert unrefined.refinement is None and unrefined.unrefined_worst_case == unrefined.worst_case.value
    refinement = design.refinement
    assert refinement.initial_worst_case == pytest.approx(unrefined.worst_case.value, rel=1e-9)
    assert design.worst_case.value <= unrefined.worst_case.value
    assert design.worst_case.value == pytest.approx(refinement.worst_case, rel=1e-12)
    accepted = [step.worst_case for step in refinement.steps if step.accepted]
    assert accepted and all(later < earlier for earlier, later in zip(accepted, accepted[1:]))
    assert refinement.worst_case == min([refinement.initial_worst_case, *accepted])


def test_refined_design_beats_the_baselines(design, unrefined, pid_worst):
    # Measured: unrefined 0.028739 (1.6 % worse than the PID: the complex-delta bound it minimises is
    # nearly exact for it but 13x the exact worst case of the refined design); refined 0.016679.
    assert unrefined.worst_case.value > pid_worst  # why the refinement exists
    assert pid_worst == pytest.approx(0.02810884, rel=1e-6)
    assert design.worst_case.value < pid_worst < LEAD_BASELINE_WORST
    assert design.worst_case.value < STRUCTURED_LEAD_WORST
    assert design.worst_case.value >= 3 / 15**2  # |W(inf)|, Eq. (20): no design gets below it
    assert design.control_sensitivity <= design.max_control_sensitivity * (1 + 1e-3)


def test_refined_design_is_robustly_stable(design):
    # Exact (the polynomial stability set) and independently on a dense set of inertias (closed-loop poles).
    feedback = control.tf(design.controller.feedback)
    assert any(lo < 0.2 and 1.5 < hi for lo, hi in stable_inertia_intervals(feedback))
    n, d = feedback.num[0][0], feedback.den[0][0]
    for inertia in np.geomspace(0.2, 1.5, 300):
        poles = np.roots(np.polyadd(inertia * np.polymul([1.0, 0.0, 0.0], d), n))
        assert np.max(poles.real) < 0


def test_refined_design_keeps_the_complex_margin(design):
    # r |T_0| <= 1 - 0.05 on the design grid keeps the complex-delta bound finite (and >= the exact value).
    assert math.isfinite(design.bound)
    assert design.worst_case.value <= design.bound * (1 + BOUND_RTOL)


def test_real_only_refinement():
    # Without the complex margin the refinement optimises the real interval alone: measured 0.015918,
    # below the default's 0.016679; its complex-delta bound is then typically inf (r |T_0| > 1).
    real_only = robust_youla_design((0.2, 1.5), basis_size=12, complex_margin=None)
    assert real_only.worst_case.piece != "unstable" and real_only.worst_case.consistent
    assert real_only.worst_case.value < STRUCTURED_LEAD_WORST
    assert real_only.worst_case.value <= real_only.unrefined_worst_case


def test_real_delta_envelope_against_a_delta_sweep():
    # max over real |delta| <= r of |a|/|1 + delta t|: closed form against 20001 samples of delta.
    rng = np.random.default_rng(0)
    ws = rng.normal(size=50) + 1j * rng.normal(size=50)
    t = rng.normal(size=50) + 1j * rng.normal(size=50)
    deltas = np.linspace(-0.7, 0.7, 20001)
    sweep = np.max(np.abs(ws)[:, None] / np.abs(1 + deltas[None, :] * t[:, None]), axis=1)
    env = real_delta_envelope(ws, t, 0.7)
    value, delta = env.value, env.maximiser
    assert np.all(np.abs(delta) <= 0.7)
    assert np.all(value >= sweep * (1 - 1e-12))
    assert value == pytest.approx(sweep, rel=1e-4)  # the delta sample spacing 7e-5
    assert real_delta_envelope([1.0], [-2.0], 0.7).value[0] == math.inf  # 1 + 0.5 (-2) = 0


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
    with pytest.raises(InvalidArgumentError, match="^refine_iterations="):
        robust_youla_design((0.2, 1.5), refine_iterations=0)
    with pytest.raises(InvalidArgumentError, match="^complex_margin="):
        robust_youla_design((0.2, 1.5), complex_margin=1.5)
    with pytest.raises(InvalidArgumentError, match="^refine="):
        robust_youla_design((0.2, 1.5), refine="yes")
