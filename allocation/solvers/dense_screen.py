"""Vectorised screening of a batch before the per-sample DAQP stages of :mod:`allocation.solvers.dense`.

Two decisions are taken for all samples at once, with numpy only:

- the route of each sample (:func:`screen`): ``EQUALITY`` (attainable, or not
  known to be unattainable: step 1), ``LEAST_ERROR`` (certainly out of reach:
  step 2 directly) or ``VERTEX`` (``n = 1`` without preload, out of reach: the
  face is the box vertex nearest ``tau``, no solve);
- where the (reachable) preload is at the extreme ``d^T f`` that the box
  allows (:func:`preload_at_extreme`): the box vertex attaining it is written
  as locked forces, and the preload row is freed.
"""

from __future__ import annotations

import numpy as np

from allocation.problem import AllocationProblem

__all__ = ["screen", "preload_at_extreme", "EQUALITY", "VERTEX", "LEAST_ERROR", "SCREEN_TOL", "PRELOAD_EXTREME"]

EQUALITY, VERTEX, LEAST_ERROR = 0, 1, 2
# The screen calls a torque out of reach only beyond an extreme by this,
# relative to 1 + the sum of the |terms| (the sum's round-off is ~m 1e-16 of it).
SCREEN_TOL = 1e-12
# Components of the unit preload direction up to this are taken as 0 when the preload is at the
# extreme of the box (preload_at_extreme), and a preload within this (relative) of it is at it:
# fixing f_i for a round-off d_i would move it across its box for nothing.
PRELOAD_EXTREME = 1e-12


def screen(problem: AllocationProblem):
    """The route of every sample and, for ``n = 1`` without preload, the box vertex nearest ``tau``.

    Per axis, ``J^T f`` over the box spans ``[sum_i min(J_ij fmin_i, J_ij fmax_i), sum_i max(...)]``: a
    torque outside is out of reach (for ``n = 1`` without preload, exactly then). For ``n >= 2`` the same
    test along ``y = tau`` (``tau^T J^T f <= sum_i max(y_i fmin_i, y_i fmax_i)`` with ``y = J tau``) catches
    most of the rest; the remainder is found out by DAQP in step 1.

    Parameters
    ----------
    problem : AllocationProblem
        A validated problem.

    Returns
    -------
    route : numpy.ndarray, shape (N,)
        ``EQUALITY``, ``VERTEX`` or ``LEAST_ERROR`` per sample.
    vertex : numpy.ndarray, shape (N, m)
        The nearest box vertex where the route is ``VERTEX``.
    """
    J, tau = problem.J, problem.tau
    with np.errstate(invalid="ignore"):  # 0 * inf where a bound is absent and J_ij = 0: that term is 0
        a, b = J * problem.fmin[:, :, None], J * problem.fmax[:, :, None]
    a[J == 0.0], b[J == 0.0] = 0.0, 0.0
    t_lo, t_hi = np.minimum(a, b).sum(axis=1), np.maximum(a, b).sum(axis=1)
    route = np.full(problem.size, EQUALITY, dtype=np.int8)
    vertex = np.zeros((problem.size, problem.m))
    if problem.n == 1 and not problem.has_preload:
        above, below = tau[:, 0] > t_hi[:, 0], tau[:, 0] < t_lo[:, 0]
        route[above | below] = VERTEX
        j = J[:, :, 0]
        to_max = (j > 0) == above[:, None]
        vertex = np.where(j == 0.0, 0.0, np.where(to_max, problem.fmax, problem.fmin))
    else:
        slack = SCREEN_TOL * (1.0 + np.abs(a).sum(axis=1) + np.abs(b).sum(axis=1))
        out = np.any((tau > t_hi + slack) | (tau < t_lo - slack), axis=1)
        if problem.n > 1:  # also along tau itself: y^T tau beyond the box's support sum_i max(y^T J_i f_i)
            with np.errstate(invalid="ignore"):
                y = np.einsum("kij,kj->ki", J, tau)
                a, b = y * problem.fmin, y * problem.fmax
            a[y == 0.0], b[y == 0.0] = 0.0, 0.0
            reach = np.maximum(a, b).sum(axis=1)
            out |= np.einsum("kj,kj->k", tau, tau) > reach + SCREEN_TOL * (1.0 + np.abs(a).sum(axis=1)
                                                                          + np.abs(b).sum(axis=1))
        route[out] = LEAST_ERROR
    return route, vertex


def preload_at_extreme(problem: AllocationProblem, preload: np.ndarray, box_lo: np.ndarray,
                       box_hi: np.ndarray) -> np.ndarray:
    """Where the preload is the extreme ``d^T f`` of the box, fix the box vertex attaining it.

    ``{f in box : d^T f >= max}`` is the face ``f_i = fmax_i`` (``d_i > 0``), ``fmin_i`` (``d_i < 0``):
    as bounds it is exact, where the single row ``d^T f >= max`` beside the bounds was reported
    infeasible by DAQP (round-off at a vertex, as for ``J^T f = tau*``).

    Parameters
    ----------
    problem : AllocationProblem
        A validated problem with a preload.
    preload : numpy.ndarray, shape (N,)
        The preload to enforce (:func:`allocation.problem.reachable_preload`).
    box_lo, box_hi : numpy.ndarray, shape (N, m)
        The box, modified in place where the preload is at its extreme.

    Returns
    -------
    numpy.ndarray, shape (N,)
        Bool: where the preload row is freed (the vertex carries it).
    """
    p, d = problem, problem.preload_direction
    big = np.abs(d) > PRELOAD_EXTREME
    with np.errstate(invalid="ignore"):
        most = np.where(big, np.maximum(d * p.fmin, d * p.fmax), 0.0)
        least = np.where(big, np.minimum(d * p.fmin, d * p.fmax), 0.0)
    up, down = most.sum(axis=1), least.sum(axis=1)
    with np.errstate(invalid="ignore"):  # inf - inf where unbounded: NaN, never at the extreme
        top = preload >= up - PRELOAD_EXTREME * (1.0 + np.abs(most).sum(axis=1))
        bottom = preload <= down + PRELOAD_EXTREME * (1.0 + np.abs(least).sum(axis=1))
    top &= np.isfinite(up)
    bottom &= np.isfinite(down) & p.preload_exact & ~top
    for rows, sign in ((top, 1.0), (bottom, -1.0)):
        if np.any(rows):
            pin = big[rows]
            value = np.where(sign * d[rows] > 0, p.fmax[rows], p.fmin[rows])
            box_lo[rows] = np.where(pin, value, box_lo[rows])
            box_hi[rows] = np.where(pin, value, box_hi[rows])
    return top | bottom
