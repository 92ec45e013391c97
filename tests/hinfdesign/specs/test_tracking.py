"""Tests of the linear tracking error along a sampled reference and its minimax feedforward.

Reference values: ``control.forced_response`` of each inertia's error transfer function
``DesignModel.tracking_error`` (one system per inertia, no stacking, balancing or split into
E_0 and E_1), the closed form e = 0 of a rigid joint with exact feedforward (design_model
docstring: e/r = s^2 d_C (I - I_ff) q/chi when m = q = 1), and a brute-force feedforward grid.
"""

import control
import numpy as np
import pytest

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.paper.analytic import lead_controller
from hinfdesign.specs.design_model import DesignModel
from hinfdesign.specs.tracking import default_inertias, tracking_errors

from tests.hinfdesign.specs.helpers import quintic_move, servo_pid

MODEL = DesignModel(0.2, 1.5)
T, R = quintic_move()
INERTIAS = (0.2, 0.5, 0.9, 1.5)


def direct_rms(model, feedback, inertias, feedforward):
    return np.array([np.sqrt(np.mean(control.forced_response(
        model.tracking_error(feedback, inertia=i, feedforward_inertia=feedforward), T=T, U=R).outputs ** 2))
        for i in inertias])


@pytest.mark.parametrize("feedback", [servo_pid(22.0, MODEL.inertia_est).controller,
                                      lead_controller(20.0, MODEL.inertia_est)])
def test_rms_errors_match_forced_response_of_each_inertias_loop(feedback):
    got = tracking_errors(MODEL, feedback, T, R, inertias=INERTIAS, feedforward_inertia=0.7)
    assert got.inertias == INERTIAS and got.feedforward_inertia == 0.7
    assert np.allclose(got.rms, direct_rms(MODEL, feedback, INERTIAS, 0.7), rtol=1e-7, atol=0)
    assert got.worst_rms == max(got.rms) and got.worst_inertia == INERTIAS[int(np.argmax(got.rms))]


def test_a_rigid_joint_with_exact_feedforward_tracks_exactly():
    """Bare model, one inertia: the minimax I_ff is I itself and the error vanishes (closed form)."""
    bare = DesignModel.bare((0.7, 0.7), inertia_est=0.5)
    for feedback in (servo_pid(10.0, 0.5).controller, lead_controller(15.0, 0.5)):
        got = tracking_errors(bare, feedback, T, R, inertias=(0.7,))
        assert got.feedforward_inertia == pytest.approx(0.7, rel=1e-6)
        assert got.worst_rms < 1e-7 * np.max(np.abs(R))
        assert tracking_errors(bare, feedback, T, R, inertias=(0.7,), feedforward_inertia=0.5).worst_rms > 1e-4


def test_minimax_feedforward_beats_a_dense_grid_of_feedforwards():
    """The worst RMS error on a grid of I_ff, from forced responses of E_0 and E_1 per inertia, is never lower."""
    feedback = servo_pid(22.0, MODEL.inertia_est).controller
    best = tracking_errors(MODEL, feedback, T, R, inertias=INERTIAS)
    parts = [[control.forced_response(part, T=T, U=R).outputs for part in MODEL.tracking_parts(feedback, inertia=i)]
             for i in INERTIAS]
    grid = np.linspace(0.0, 3.0, 3001)
    worst = np.max([np.sqrt(np.mean((e0[None, :] - grid[:, None] * e1[None, :]) ** 2, axis=1)) for e0, e1 in parts],
                   axis=0)
    assert best.worst_rms <= np.min(worst) * (1 + 1e-9)
    k = int(np.argmin(worst))
    assert grid[k - 1] <= best.feedforward_inertia <= grid[k + 1]


def test_default_inertias_span_the_interval_linearly():
    assert default_inertias(MODEL) == pytest.approx(tuple(np.linspace(0.2, 1.5, 9)), rel=1e-15)


def test_a_reference_offset_from_zero_starts_at_rest():
    """The loop starts at rest at r(0): a constant offset changes nothing (e/r has the factor s^2)."""
    feedback = lead_controller(20.0, MODEL.inertia_est)
    base = tracking_errors(MODEL, feedback, T, R, inertias=INERTIAS, feedforward_inertia=0.5)
    shifted = tracking_errors(MODEL, feedback, T, R + 1.3, inertias=INERTIAS, feedforward_inertia=0.5)
    assert np.allclose(shifted.rms, base.rms, rtol=1e-9, atol=0)


@pytest.mark.parametrize("t, r, name", [
    (np.array([0.0, 0.1, 0.3, 0.4]), np.zeros(4), "t"),
    (np.arange(5) * 0.1, np.zeros(4), "r"),
    (np.arange(5) * 0.1, np.array([0.0, np.nan, 0.0, 0.0, 0.0]), "r"),
])
def test_bad_references_are_refused_by_name(t, r, name):
    with pytest.raises(InvalidArgumentError, match=f"^{name}="):
        tracking_errors(MODEL, lead_controller(), t, r)


def test_bad_feedforward_and_inertias_are_refused():
    with pytest.raises(InvalidArgumentError, match="feedforward_inertia"):
        tracking_errors(MODEL, lead_controller(), T, R, feedforward_inertia=-0.1)
    with pytest.raises(InvalidArgumentError, match="inertias"):
        tracking_errors(MODEL, lead_controller(), T, R, inertias=(0.5, -1.0))
