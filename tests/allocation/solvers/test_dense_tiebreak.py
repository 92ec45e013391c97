"""Stage 3 of the dense solver: the least 2-norm forces on the optimal face of an LP norm.

Expected values are closed forms written beside each case; the fast path (uniqueness read off
DAQP's working set) is checked against the full face construction it skips.
"""

import numpy as np
import pytest

from allocation import build_problem
from allocation.solvers.dense import solve_dense
import allocation.solvers.dense_tiebreak as tiebreak

# DAQP's forces are exact solutions of its final active set up to primal_tol = 1e-10 (allocation.solvers.daqp_call).
FORCE_TOL = 1e-8


def test_one_norm_tie_takes_the_least_two_norm():
    # min |f1| + |f2| s.t. f1 + f2 = 1, |f| <= 1: every f >= 0 on the line ties at 1; the least 2-norm
    # point of that segment is its midpoint (0.5, 0.5).
    f = solve_dense(build_problem(np.array([[[1.0], [1.0]]]), np.array([[1.0]]), norm="1", fmin=-1.0, fmax=1.0))
    np.testing.assert_allclose(f, [[0.5, 0.5]], atol=FORCE_TOL)


@pytest.mark.parametrize("fmin, fmax, tau, expected", [
    # f = u - v with u in [max(fmin, 0), max(fmax, 0)], v in [max(-fmax, 0), max(-fmin, 0)]: a positive-only
    # box (v = 0), a negative-only one (u = 0) and a one-sided one. Every f on f1 + f2 = tau within the box
    # and of one sign ties; the least 2-norm one is (tau / 2, tau / 2).
    (0.2, 1.0, 1.0, [0.5, 0.5]),
    (-1.0, -0.2, -1.0, [-0.5, -0.5]),
    (-np.inf, 1.0, -3.0, [-1.5, -1.5]),
])
def test_one_norm_tie_in_a_one_signed_box(fmin, fmax, tau, expected):
    f = solve_dense(build_problem(np.array([[[1.0], [1.0]]]), np.array([[tau]]), norm="1", fmin=fmin, fmax=fmax))
    np.testing.assert_allclose(f, [expected], atol=FORCE_TOL)


def test_inf_norm_tie_takes_the_least_two_norm():
    # min max|f_i| s.t. f1 = 0.5 (J = e1), |f| <= 1: optimum t = 0.5 with f2, f3 anywhere in [-0.5, 0.5];
    # the least 2-norm one is (0.5, 0, 0).
    J = np.array([[[1.0], [0.0], [0.0]]])
    f = solve_dense(build_problem(J, np.array([[0.5]]), norm="inf", fmin=-1.0, fmax=1.0))
    np.testing.assert_allclose(f, [[0.5, 0.0, 0.0]], atol=FORCE_TOL)


@pytest.mark.parametrize("norm", ["inf", "1"])
def test_working_set_shortcut_equals_the_face_construction(norm, monkeypatch):
    # Random m = 8, n = 3 (as `jointdesign bench allocation`): almost every LP optimum is unique and
    # settled by the working set; the answers must equal those of the full construction of the face.
    rng = np.random.default_rng(93)
    p = build_problem(rng.normal(size=(100, 8, 3)), rng.normal(size=(100, 3)), norm=norm, fmin=-1.0, fmax=1.0)
    fast = solve_dense(p)
    monkeypatch.setattr(tiebreak, "_WORKING_SET_SHORTCUT", False)
    full = solve_dense(p)
    np.testing.assert_allclose(fast, full, atol=FORCE_TOL)
