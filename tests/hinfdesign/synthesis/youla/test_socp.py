"""Tests of the cutting-plane SOCP pieces (hinfdesign.synthesis.youla.socp, hinfdesign._convex)."""

import math

import numpy as np
import pytest

from hinfdesign._convex import minimize_max_norm
from hinfdesign.synthesis.problem import paper_problem
from hinfdesign.synthesis.youla.design import youla_synthesis
from hinfdesign.synthesis.youla.socp import _STOP_RTOL, _with_neighbours


@pytest.mark.parametrize("tolerance", [1e-9, 1e-11])
def test_min_max_norm_is_the_smallest_enclosing_circle(tolerance):
    # min_z max_k ||z - q_k|| (p_k = -q_k) is the radius of the smallest circle around the points q_k, z its
    # centre; for the vertices of an equilateral triangle it is their circumcircle: radius 2, centre (1, -0.5).
    centre = np.array([1.0, -0.5])
    angles = np.array([0.3, 0.3 + 2 * math.pi / 3, 0.3 + 4 * math.pi / 3])
    points = centre + 2.0 * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    found = minimize_max_norm(-points, np.broadcast_to(np.eye(2), (3, 2, 2)), what="test", tolerance=tolerance)
    assert found.status == "optimal"
    assert found.t == pytest.approx(2.0, rel=10 * tolerance)
    np.testing.assert_allclose(found.x, centre, atol=1e-8)  # a vertex solution: as accurate as t


def test_neighbour_cuts_are_log_midpoints_to_the_nearest_grid_points():
    # Each peak x between grid points l < x < r gains sqrt(x l) and sqrt(x r) (socp module docstring).
    grid = np.array([0.0, 1.0, 2.0, 8.0, math.inf])
    cuts = _with_neighbours(grid, np.array([4.0, 1.5]))
    np.testing.assert_allclose(np.sort(cuts), np.sort([4.0, 1.5, math.sqrt(8.0), math.sqrt(1.5), math.sqrt(32.0),
                                                       math.sqrt(3.0)]), rtol=1e-15)


def test_cutting_planes_stop_with_the_peak_on_the_grid_optimum():
    # The stop test of the module docstring: the last round's dense-grid peak meets its t to _STOP_RTOL (the grid
    # optimum is a lower bound on the basis optimum, the peak an upper bound), within the round limit.
    result = youla_synthesis(paper_problem(omega_a=15.0, b=2.5 * 15.0), basis_size=8)
    last = result.history[-1]
    assert last["dense_peak"] <= last["solver_t"] * (1 + _STOP_RTOL)
    assert len(result.history) <= 12
    assert result.gamma == pytest.approx(min(h["dense_peak"] for h in result.history), rel=1e-8)
