"""Stage 3 of :mod:`allocation.solvers.dense`: the least 2-norm forces on the optimal face of an LP norm.

The infinity- and 1-norm problems are LPs (variables ``f, t`` and ``u, v``
with ``f = u - v``, :mod:`allocation.solvers.dense`), whose optimum need not
be unique; as the other solvers of the ladder, the dense solver returns the
least 2-norm one. The optimal face of an LP is the set of feasible points
satisfying with equality every constraint whose multiplier (in any one
optimal dual) is non-zero (complementary slackness).

The common case is settled from DAQP's answer alone: DAQP keeps its working
set linearly independent (its ``LDL'`` factor of the working set's rows has
no zero pivot when it reports optimal; a singular one is removed on the way),
and only working-set rows carry non-zero multipliers. So where ``nx``
(the number of LP variables) multipliers exceed ``FACE_DUAL``, their rows
have full rank, fix ``x``, and the face is the LP's own point: no QP is
built. Otherwise a QP (``H = I``) over the face is solved: for the 1-norm
directly in ``u, v`` (:func:`least_two_norm_split`), for the infinity-norm
in ``f`` alone (:func:`least_two_norm`), unless a rank certificate
(:mod:`allocation.solvers.dense_face`) shows the face is a point after all.
"""

from __future__ import annotations

import numpy as np

from allocation.solvers.daqp_call import NO_BOUND
from allocation.solvers.dense_face import clearly_full_column_rank

__all__ = ["least_two_norm", "least_two_norm_split", "FACE_DUAL"]

# A multiplier of the LP above this marks its constraint as satisfied with
# equality on the whole optimal face. The LP's multipliers are of order 1
# (the epigraph rows' sum to 1 per variable, see least_two_norm); DAQP's
# active-set multipliers carry round-off of ~1e-15, and dropping a genuine
# multiplier this small enlarges the face only to points whose norm exceeds
# the optimum by ~1e-10 x their distance to it.
FACE_DUAL = 1e-10
# Settle a unique optimum from the working set (tests switch it off to compare with the face construction).
_WORKING_SET_SHORTCUT = True


def least_two_norm_split(x, lam, A, upper, lower, sense, *, m, solve_qp):
    """Among forces with the optimal 1-norm, the least 2-norm one, from the LP in ``f = u - v``.

    The face fixes every bound and row with a multiplier at the side it marks.
    On it every point is optimal, so ``u_i v_i = 0`` (``w_i > 0``) and
    ``||u||^2 + ||v||^2 = ||f||^2``: the tie-break is the strictly convex QP
    ``min ||(u, v)||^2`` over the face, which contains the LP's own answer, so it
    is not empty.

    Parameters
    ----------
    x, lam : numpy.ndarray
        DAQP's optimum ``(u, v)`` and multipliers of the LP.
    A, upper, lower, sense : numpy.ndarray
        The LP's rows and its bounds and constraint types (variables, then rows).
    m : int
        Number of forces.
    solve_qp : callable
        ``solve_qp(H, c, A, upper, lower, sense, stage=...)`` returns the solution of a QP.

    Returns
    -------
    numpy.ndarray, shape (m,)
        The forces ``u - v``.
    """
    if _WORKING_SET_SHORTCUT and np.count_nonzero(np.abs(lam) > FACE_DUAL) >= len(x):
        return x[:m] - x[m:]  # 2 m independent working-set rows fix x: the LP optimum is unique
    up, low, sense = upper.copy(), lower.copy(), sense.copy()
    pin_up, pin_low = lam > FACE_DUAL, lam < -FACE_DUAL
    low[pin_up], up[pin_low] = up[pin_up], low[pin_low]
    sense[pin_up | pin_low] = 5
    uv = solve_qp(np.eye(2 * m), np.zeros(2 * m), A, up, low, sense, stage="least 2-norm tie-break")
    return uv[:m] - uv[m:]


def least_two_norm(x, lam, A, upper, lower, sense, *, m, rows, weights, solve_qp):
    """Among forces with the optimal infinity-norm, the least 2-norm one.

    Written in ``f`` alone, the LP's optimal face is:

    - stationarity in ``t`` gives ``sum_i (lam+_i + lam-_i) = 1`` (rows
      ``w_i f_i - t <= 0``, ``-w_i f_i - t <= 0``); with ``a`` the row of
      largest multiplier, ``t = sigma_a w_a f_a``, the active rows are
      equalities ``sigma_i w_i f_i = t`` and the others ``|w_i f_i| <= t``;
    - box bounds, preload and torque rows with a multiplier are equalities.

    The tie-break is then a strictly convex QP in ``f`` (``H = I``) over
    that face: no slack on the norm, so the forces do not drift along
    near-ties, and the face contains the LP's own answer, so it is not
    empty. If the equalities fix ``f`` (a unique LP optimum, the generic
    case) the LP's forces are returned without a second solve.

    Parameters
    ----------
    x, lam : numpy.ndarray
        DAQP's optimum and multipliers of the LP.
    A : numpy.ndarray
        The LP's rows: ``rows`` torque and preload rows, then the ``2 m`` epigraph rows.
    upper, lower, sense : numpy.ndarray
        Bounds and constraint types (variables, then rows).
    m : int
        Number of forces.
    rows : int
        Number of torque and preload rows.
    weights : numpy.ndarray or None
        The norm's weights ``w``.
    solve_qp : callable
        ``solve_qp(H, c, A, upper, lower, sense, stage=...)`` returns the forces of a QP.

    Returns
    -------
    numpy.ndarray, shape (m,)
    """
    nx = len(x)
    if _WORKING_SET_SHORTCUT and np.count_nonzero(np.abs(lam) > FACE_DUAL) >= nx:
        return x[:m]  # nx independent working-set rows fix x: the LP optimum is unique
    w = np.ones(m) if weights is None else weights
    gen = slice(nx, nx + rows)
    up = np.concatenate([upper[:m], upper[gen]])
    low = np.concatenate([lower[:m], lower[gen]])
    sense = np.concatenate([sense[:m], sense[gen]])
    mult = np.concatenate([lam[:m], lam[gen]])
    pin_up, pin_low = mult > FACE_DUAL, mult < -FACE_DUAL
    low[pin_up], up[pin_low] = up[pin_up], low[pin_low]
    sense[pin_up | pin_low] = 5
    plus, minus = lam[nx + rows:nx + rows + m] > FACE_DUAL, lam[nx + rows + m:] > FACE_DUAL
    base = A[:rows, :m]
    tight_rows = loose = None
    epi = np.maximum(lam[nx + rows:nx + rows + m], lam[nx + rows + m:])
    if lam[m] < -FACE_DUAL or np.any(plus & minus) or not np.any(plus | minus):  # t = 0: f = 0
        low[:m], up[:m], sense[:m] = 0.0, 0.0, 5
    else:
        a = int(np.argmax(epi))
        sign = np.where(plus, 1.0, -1.0)
        ref_row = np.zeros(m)
        ref_row[a] = sign[a] * w[a]
        tight = np.flatnonzero((plus | minus) & (np.arange(m) != a))
        loose = np.flatnonzero(~(plus | minus))
        eye = np.diag(w)
        tight_rows = sign[tight, None] * eye[tight] - ref_row
    equal = sense == 5
    free = np.flatnonzero(~equal[:m])
    eq_rows = base[equal[m:]] if tight_rows is None else np.concatenate([base[equal[m:]], tight_rows])
    if free.size == 0 or (len(eq_rows) >= free.size and clearly_full_column_rank(eq_rows.T @ eq_rows, free,
                                                                                   len(eq_rows))):
        return x[:m]  # the LP optimum is unique
    blocks = [base]
    if tight_rows is not None:
        blocks += [tight_rows, eye[loose] - ref_row, -eye[loose] - ref_row]
        k = len(tight) + 2 * len(loose)
        up = np.concatenate([up, np.zeros(k)])
        low = np.concatenate([low, np.zeros(len(tight)), np.full(2 * len(loose), -NO_BOUND)])
        sense = np.concatenate([sense, np.full(len(tight), 5, np.int32), np.zeros(2 * len(loose), np.int32)])
    A_face = np.ascontiguousarray(np.vstack(blocks))
    equal = sense == 5
    fixing = np.vstack([np.eye(m)[equal[:m]], A_face[equal[m:]]])
    if len(fixing) >= m and np.linalg.matrix_rank(fixing) == m:
        return x[:m]  # the LP optimum is unique (below the certificate's resolution)
    return solve_qp(np.eye(m), np.zeros(m), A_face, up, low, sense.astype(np.int32), stage="least 2-norm tie-break")
