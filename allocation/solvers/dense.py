"""General small allocation problems by DAQP, a dense active-set QP/LP solver, called directly.

Chosen after measurement (``shared/notes/peers.md``): DAQP answers these tiny
QPs in about 4 us, against 30-50 us for Clarabel set up directly and about
1 ms for a cvxpy re-solve. The problem is that of :mod:`allocation.problem`,
with the (reachable, :func:`allocation.problem.reachable_preload`) preload.
A vectorised screen first sorts the samples by route (:mod:`allocation.solvers.dense_screen`). Equalities among the
bounds are written as such: a locked force (``fmin_i = fmax_i``) and a
preload at the extreme ``d^T f`` the box allows, which is the box vertex
``f_i = fmax_i`` (``d_i > 0``) or ``fmin_i`` (``d_i < 0``) and replaces the
preload row. Then, per sample:

1. attainable, or not known to be unattainable: minimise the norm subject to
   ``J^T f = tau``, the box and the preload (2-norm a QP; infinity-norm,
   variables ``f, t``, and 1-norm, ``f = u - v``, LPs). DAQP's "infeasible" is
   the verdict that the torque is out of reach, and so is "overdetermined
   initial active set" (more equalities than forces: torque rows, an exact
   preload, locked forces), which step 2 then settles; so are the flags a
   bounded problem reaches only by round-off (``STEP1_DEFERRED``);
2. out of reach: the set of least-error forces is the face
   ``{f in box and preload : J^T f = tau*}`` of the unique attainable torque
   ``tau*``. It is found as:

   - ``n = 1`` without preload, by the screen: ``tau`` beyond the extremes
     ``sum_i max(j_i fmin_i, j_i fmax_i)`` (or the ``min``) of ``J^T f``; the
     face is the box vertex there, with every ``f_i`` of a ``j_i = 0`` free;
   - otherwise, by the least weighted torque error ``|| P (J^T f - tau) ||^2``
     over the box and preload (forces ``f_1``, multipliers ``lam_1``). The
     multipliers of one optimum hold for every optimum (the dual solution
     does not depend on the primal one), so a bound or preload with a
     non-zero ``lam_1`` is tight on the whole face (complementary
     slackness) and is fixed as an equality;

   on the free forces ``R``, the face is ``E_R f_R = E_R f_1,R`` with
   ``E = [J^T; d^T]`` (the preload row where it is an equality). Where
   ``E_R`` has full column rank (the generic saturated case, certified by
   :func:`~allocation.solvers.dense_face.clearly_full_column_rank` or an SVD) the face is the point
   ``f_1`` and no more is solved. Otherwise the norm is minimised on the
   face, written with the fixed bounds and an orthonormal basis of the row
   space of ``E_R`` (:func:`~allocation.solvers.dense_face.row_basis`): every equality row is then
   independent of the others and of the fixed bounds, and ``f_1`` satisfies
   them all, so the face is not empty up to round-off (the former
   ``J^T f = tau*`` beside bounds implying it was reported empty by DAQP,
   ~1 sample in 2000);
3. for the LP norms, the least 2-norm among the optimal forces, as in the
   other solvers: a QP over the LP's optimal face, read off its multipliers
   (:mod:`allocation.solvers.dense_tiebreak`), skipped where DAQP's working set shows
   the face is a point.

The 1-norm LP is ``min sum_i w_i (u_i + v_i)`` with ``u_i`` in
``[max(fmin_i, 0), max(fmax_i, 0)]`` and ``v_i`` in ``[max(-fmax_i, 0),
max(-fmin_i, 0)]``: these bounds give exactly ``f = u - v`` in the box, and
as ``w_i > 0`` every optimum has ``u_i v_i = 0``, so ``sum_i w_i |f_i|`` is
its cost. Only the torque and preload rows are rows (an epigraph ``f, s``
has ``2 m`` more): DAQP solves it in about half the time.

Singular Hessians (the LPs, stage 2's ``J P^2 J^T`` of rank n < m) are given to DAQP as they are: its proximal-point
iterations solve them exactly (no ridge, so no bias), provided their stopping
step ``eta_prox`` is tight (DAQP's default 1e-6 stopped the least-error stage
early, torque errors of 1e-5 were seen).

Any DAQP exit flag other than optimal (or one of ``STEP1_DEFERRED`` in
step 1, which step 2 settles) raises :class:`~hinfdesign.errors.SolverError` with the flag:
a stage that should be feasible by construction but is reported infeasible
is a failure, not a reason to return another stage's forces (:mod:`allocation.solvers.daqp_call`).
"""

from __future__ import annotations

import numpy as np

from hinfdesign.errors import SolverError

from allocation.solvers.daqp_call import DAQP_SETTINGS, NO_BOUND as _INF, STEP1_DEFERRED, call_daqp
from allocation.solvers.dense_face import FACE_RANK, POINT_CERTIFICATE, clearly_full_column_rank, row_basis
from allocation.solvers.dense_screen import (EQUALITY as _EQUALITY, PRELOAD_EXTREME, SCREEN_TOL,
                           VERTEX as _VERTEX, preload_at_extreme, screen)
from allocation.solvers.dense_tiebreak import FACE_DUAL, least_two_norm, least_two_norm_split
from allocation.problem import AllocationProblem, reachable_preload

__all__ = ["solve_dense", "solve_dense_or_reference", "FACE_DUAL", "LEAST_ERROR_DUAL", "FACE_RANK",
           "POINT_CERTIFICATE", "SCREEN_TOL", "PRELOAD_EXTREME", "STEP1_DEFERRED", "DAQP_SETTINGS"]

# A least-error multiplier above this, relative to the largest, fixes its bound
# or preload on the face (step 2). DAQP gives inactive constraints exactly 0
# and active ones round-off of ~1e-16 relative; leaving a genuine smaller one
# free loses nothing, since J^T f = tau* then implies it.
LEAST_ERROR_DUAL = 1e-9
# Samples whose constraint data are built at once (bounds memory: CHUNK rows).
CHUNK = 1024


def solve_dense(problem: AllocationProblem) -> np.ndarray:
    """Solve every sample of ``problem`` by the DAQP stages of the module docstring.

    Parameters
    ----------
    problem : AllocationProblem
        A validated problem.

    Returns
    -------
    numpy.ndarray, shape (N, m)
        The forces, clipped to the box.

    Raises
    ------
    SolverError
        DAQP returned a flag the stage does not accept (:mod:`allocation.solvers.daqp_call`).
    """
    return _solve(problem, fallback=False)[0]


def solve_dense_or_reference(problem: AllocationProblem) -> tuple[np.ndarray, int]:
    """Forces by DAQP, the samples it fails on by the Clarabel reference; and how many those were.

    :func:`allocation.solvers.reference.solve_reference` solves the same lexicographic
    problem (about 1 ms a sample), so a DAQP failure (an iteration limit or cycling on
    badly scaled data) never fails a solvable problem; a Clarabel failure still raises.

    Parameters
    ----------
    problem : AllocationProblem
        A validated problem.

    Returns
    -------
    forces : numpy.ndarray, shape (N, m)
    fallbacks : int
        Samples answered by the Clarabel reference.
    """
    return _solve(problem, fallback=True)


def _solve(problem: AllocationProblem, *, fallback: bool) -> tuple[np.ndarray, int]:
    import daqp

    route, vertex = screen(problem)
    route = route.tolist()  # Python ints: the per-sample loop compares them
    out = np.empty((problem.size, problem.m))
    failed = np.zeros(problem.size, dtype=bool)
    solver = _Sample(problem, daqp.solve)
    for start in range(0, problem.size, CHUNK):
        stop = min(problem.size, start + CHUNK)
        solver.load(start, stop)
        for k in range(start, stop):
            try:
                out[k] = solver.solve(k, route[k], vertex)
            except SolverError:
                if not fallback:
                    raise
                failed[k] = True
    if failed.any():
        from allocation.solvers.reference import solve_reference

        out[failed] = solve_reference(problem.subset(failed)).forces
    return np.clip(out, problem.fmin, problem.fmax), int(failed.sum())


class _Sample:
    """Constraint data for one (m, n, norm), built per chunk of samples; one sample's rows are views."""

    def __init__(self, problem: AllocationProblem, solve):
        self.p, self.solve_qp = problem, solve
        m, n = problem.m, problem.n
        self.m, self.n = m, n
        self.nx = m + {"2": 0, "inf": 1, "1": m}[problem.norm]
        w = np.ones(m) if problem.weights is None or problem.weights.ndim == 2 else problem.weights
        rows = n + (1 if problem.has_preload else 0)
        norm_rows = 2 * m if problem.norm == "inf" else 0
        self.A0 = np.zeros((rows + norm_rows, self.nx))
        self.sense0 = np.zeros(self.nx + rows + norm_rows, dtype=np.int32)
        self.upper0 = np.zeros(self.nx + rows + norm_rows)
        self.lower0 = np.zeros(self.nx + rows + norm_rows)
        self.cost = np.zeros(self.nx)
        self.H = np.zeros((self.nx, self.nx))
        if problem.norm == "2":
            self.H[:] = np.diag(w) if problem.weights is None or problem.weights.ndim == 1 else problem.weights
        elif problem.norm == "1":
            self.cost[:] = np.concatenate([w, w])  # f = u - v, u, v >= 0: sum_i w_i (u_i + v_i) (see above)
            self.H = None
        else:
            aux = np.arange(m, self.nx)
            r = slice(rows, rows + m), slice(rows + m, rows + 2 * m)
            self.A0[r[0], :m] = np.diag(w)
            self.A0[r[1], :m] = -np.diag(w)
            self.A0[rows:, m:] = -1.0
            self.upper0[self.nx + rows:] = 0.0
            self.lower0[self.nx + rows:] = -_INF
            self.upper0[aux], self.lower0[aux] = _INF, 0.0
            self.cost[aux] = 1.0
            self.H = None  # an LP: DAQP's proximal-point iterations solve it exactly, no ridge
        self.rows = rows
        self.no_rows, self.zero_sense = np.zeros((0, m)), np.zeros(m, np.int32)
        prio = np.ones(n) if problem.priority is None else problem.priority
        self.prio2 = prio**2
        self.preload = reachable_preload(problem)
        # C order: a row is passed to DAQP as bounds (step 2), and DAQP reads the buffer ignoring strides
        self.box_lo = np.ascontiguousarray(np.maximum(problem.fmin, -_INF))
        self.box_hi = np.ascontiguousarray(np.minimum(problem.fmax, _INF))
        self.free_preload = np.zeros(problem.size, dtype=bool)
        if self.preload is not None:
            self.free_preload = preload_at_extreme(problem, self.preload, self.box_lo, self.box_hi)
        self.locked = self.box_lo == self.box_hi
        self.all_locked = self.locked.all(axis=1)

    def load(self, start: int, stop: int) -> None:
        """Constraint matrices and bounds of samples ``start:stop`` (C-contiguous rows, as DAQP takes them)."""
        p, m, n, t0, c = self.p, self.m, self.n, self.nx, stop - start
        self.start = start
        self.A_all = np.array(np.broadcast_to(self.A0, (c,) + self.A0.shape))
        self.A_all[:, :n, :m] = np.transpose(p.J[start:stop], (0, 2, 1))
        self.upper_all, self.lower_all = np.tile(self.upper0, (c, 1)), np.tile(self.lower0, (c, 1))
        self.sense_all = np.tile(self.sense0, (c, 1))
        lo, hi = self.box_lo[start:stop], self.box_hi[start:stop]
        if p.norm == "1":  # u in [max(lo, 0), max(hi, 0)], v in [max(-hi, 0), max(-lo, 0)]: exactly f in [lo, hi]
            self.A_all[:, :n, m:] = -self.A_all[:, :n, :m]
            self.upper_all[:, :m], self.lower_all[:, :m] = np.maximum(hi, 0.0), np.maximum(lo, 0.0)
            self.upper_all[:, m:2 * m], self.lower_all[:, m:2 * m] = np.maximum(-lo, 0.0), np.maximum(-hi, 0.0)
        else:
            self.upper_all[:, :m], self.lower_all[:, :m] = hi, lo
        self.upper_all[:, t0:t0 + n] = self.lower_all[:, t0:t0 + n] = p.tau[start:stop]
        self.sense_all[:, t0:t0 + n] = 5
        J, weighted = p.J[start:stop], p.J[start:stop] * self.prio2
        self.gram_all = np.einsum("kij,klj->kil", J, J)  # J J^T: the face's Gram matrix without a preload row
        self.H_all = np.einsum("kij,klj->kil", weighted, J)  # the least-error stage's J P^2 J^T and -J P^2 tau
        self.c_all = -np.einsum("kij,kj->ki", weighted, p.tau[start:stop])
        if self.preload is not None:
            self.A_all[:, n, :m] = p.preload_direction[start:stop]
            if p.norm == "1":
                self.A_all[:, n, m:] = -p.preload_direction[start:stop]
            self.lower_all[:, t0 + n] = self.preload[start:stop]
            self.upper_all[:, t0 + n] = self.preload[start:stop] if p.preload_exact else _INF
            self.sense_all[:, t0 + n] = 5 if p.preload_exact else 0
            free = self.free_preload[start:stop]
            self.upper_all[free, t0 + n], self.lower_all[free, t0 + n], self.sense_all[free, t0 + n] = _INF, -_INF, 0
        self.sense_all[:, :m][self.locked[start:stop]] = 5
        if p.norm == "1":
            self.sense_all[:, m:2 * m][self.locked[start:stop]] = 5

    def solve(self, k: int, route: int, vertex: np.ndarray) -> np.ndarray:
        """Forces of sample ``k`` (of the loaded chunk) on its ``route``; ``vertex`` as from the screen, (N, m)."""
        i = k - self.start
        self.A, self.upper, self.lower, self.sense = self.A_all[i], self.upper_all[i], self.lower_all[i], \
            self.sense_all[i]
        if self.all_locked[k]:
            return self.box_lo[k].copy()
        if route == _EQUALITY:
            x, flag = self._call(self.H, self.cost, self.A, self.upper, self.lower, self.sense,
                                 allow_infeasible=True)
            if flag == 1:
                return self._forces(x)
        J, locked = self.p.J[k], self.locked[k]
        if route == _VERTEX:
            fixed, f1, pin_preload = (J[:, 0] != 0.0) | locked, np.where(locked, self.box_lo[k], vertex[k]), False
        else:
            x, lam = self._least_error(k, self.box_hi[k], self.box_lo[k])
            lam = lam.tolist()  # short vectors: Python floats cost less than numpy calls here
            big = LEAST_ERROR_DUAL * max(map(abs, lam))
            pin = [1 if v > big else -1 if v < -big else 0 for v in lam[:self.m]]
            f1 = np.array([u if s > 0 else w if s < 0 else v for s, u, w, v in
                           zip(pin, self.box_hi[k].tolist(), self.box_lo[k].tolist(), x.tolist())])
            fixed = np.array(pin, dtype=bool) | locked
            pin_preload = self.preload is not None and abs(lam[self.m]) > big and not self.free_preload[k]
        free = np.flatnonzero(~fixed)
        if free.size == 0:
            return f1  # a box vertex
        exact = self.preload is not None and not self.free_preload[k] and (self.p.preload_exact or pin_preload)
        E = J.T if not exact else np.vstack([J.T, self.A[self.n, :self.m]])
        gram = self.gram_all[k - self.start] if not exact else E.T @ E
        if clearly_full_column_rank(gram, free, E.shape[0]):
            return f1  # the equalities fix the free forces too: the face is the point f1
        basis = row_basis(E, free)
        if len(basis) == free.size:
            return f1  # the equalities fix the free forces too: the face is the point f1
        self._restrict_to_face(f1, fixed, free, len(E), basis)
        x, _ = self._call(self.H, self.cost, self.A, self.upper, self.lower, self.sense,
                          stage="least norm on the least-error face")
        return self._forces(x)

    def _forces(self, x):
        if self.p.norm == "2":
            return x[:self.m]
        if self.p.norm == "1":
            return least_two_norm_split(x, self.lam, self.A, self.upper, self.lower, self.sense, m=self.m,
                                        solve_qp=self._tiebreak_qp)
        return least_two_norm(x, self.lam, self.A, self.upper, self.lower, self.sense, m=self.m, rows=self.rows,
                              weights=self.p.weights, solve_qp=self._tiebreak_qp)

    def _least_error(self, k, box_hi, box_lo):
        """Forces and multipliers (box, then preload) of the least weighted torque error (step 2)."""
        m, n, t0, rows = self.m, self.n, self.nx, self.rows
        H, c = self.H_all[k - self.start], self.c_all[k - self.start]
        if rows == n:
            A, upper, lower, sense = self.no_rows, box_hi, box_lo, self.zero_sense
        else:
            A = np.ascontiguousarray(self.A[n:rows, :m])
            upper = np.concatenate([box_hi, self.upper[t0 + n:t0 + rows]])
            lower = np.concatenate([box_lo, self.lower[t0 + n:t0 + rows]])
            sense = np.concatenate([self.zero_sense, self.sense[t0 + n:t0 + rows]])
        x, _ = self._call(H, c, A, upper, lower, sense, stage="least torque error")
        return x, self.lam.copy()  # x is clipped to the box with the other forces (solve_dense)

    def _restrict_to_face(self, f1, fixed, free, replaced, basis):
        """Rewrite the sample's rows as the least-error face: fixed bounds, ``E_R f_R = E_R f1_R`` (step 2)."""
        m, t0, rank = self.m, self.nx, len(basis)
        if self.p.norm == "1":  # f = u - v: u_i, v_i fixed at the parts of f1_i
            self.upper[:m][fixed] = self.lower[:m][fixed] = np.maximum(f1[fixed], 0.0)
            self.upper[m:2 * m][fixed] = self.lower[m:2 * m][fixed] = np.maximum(-f1[fixed], 0.0)
            self.sense[m:2 * m][fixed] = 5
            self.A[:replaced, m:] = 0.0
            if rank:
                self.A[:rank, m + free] = -basis
        else:
            self.upper[:m][fixed] = self.lower[:m][fixed] = f1[fixed]
        self.sense[:m][fixed] = 5
        self.A[:replaced, :m] = 0.0
        if rank:
            self.A[:rank, free] = basis
            self.upper[t0:t0 + rank] = self.lower[t0:t0 + rank] = basis @ f1[free]
            self.sense[t0:t0 + rank] = 5
        self.upper[t0 + rank:t0 + replaced], self.lower[t0 + rank:t0 + replaced] = _INF, -_INF
        self.sense[t0 + rank:t0 + replaced] = 0

    def _call(self, H, c, A, upper, lower, sense, *, allow_infeasible=False, stage="least norm"):
        x, flag, self.lam = call_daqp(self.solve_qp, H, c, A, upper, lower, sense,
                                      allow_infeasible=allow_infeasible, stage=stage)
        return x, flag

    def _tiebreak_qp(self, H, c, A, upper, lower, sense, *, stage):
        return self._call(H, c, A, upper, lower, sense, stage=stage)[0]
