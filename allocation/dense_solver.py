"""General small allocation problems by DAQP, a dense active-set QP/LP solver, called directly.

Chosen after measurement (``shared/notes/peers.md``): DAQP answers these tiny
QPs in about 4 us, against 30-50 us for Clarabel set up directly and about
1 ms for a cvxpy re-solve. The problem is that of :mod:`allocation.problem`,
with the (reachable, :func:`allocation.problem.reachable_preload`) preload.
A vectorised screen first sorts the samples by route. Equalities among the
bounds are written as such: a locked force (``fmin_i = fmax_i``) and a
preload at the extreme ``d^T f`` the box allows, which is the box vertex
``f_i = fmax_i`` (``d_i > 0``) or ``fmin_i`` (``d_i < 0``) and replaces the
preload row. Then, per sample:

1. attainable, or not known to be unattainable: minimise the norm subject to
   ``J^T f = tau``, the box and the preload (2-norm a QP; infinity-norm,
   variables ``f, t``, and 1-norm, ``f, s``, LPs). DAQP's "infeasible" is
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
   :func:`_clearly_full_column_rank` or an SVD) the face is the point
   ``f_1`` and no more is solved. Otherwise the norm is minimised on the
   face, written with the fixed bounds and an orthonormal basis of the row
   space of ``E_R`` (:func:`_row_basis`): every equality row is then
   independent of the others and of the fixed bounds, and ``f_1`` satisfies
   them all, so the face is not empty up to round-off (the former
   ``J^T f = tau*`` beside bounds implying it was reported empty by DAQP,
   ~1 sample in 2000);
3. for the LP norms, the least 2-norm among the optimal forces, as in the
   other solvers: a QP over the LP's optimal face, read off its multipliers
   (:meth:`_Sample._least_two_norm`), skipped where the face is a point.

Singular Hessians (the LPs, stage 2's ``J P^2 J^T`` of rank n < m, the
1-norm tie-break) are given to DAQP as they are: its proximal-point
iterations solve them exactly (no ridge, so no bias), provided their stopping
step ``eta_prox`` is tight (DAQP's default 1e-6 stopped the least-error stage
early, torque errors of 1e-5 were seen).

Any DAQP exit flag other than optimal (or one of ``STEP1_DEFERRED`` in
step 1, which step 2 settles) raises :class:`~hinfdesign.errors.SolverError` with the flag:
a stage that should be feasible by construction but is reported infeasible
is a failure, not a reason to return another stage's forces.
"""

from __future__ import annotations

import numpy as np

from hinfdesign.errors import SolverError

from .problem import AllocationProblem, reachable_preload

__all__ = ["solve_dense", "FACE_DUAL", "LEAST_ERROR_DUAL", "FACE_RANK", "POINT_CERTIFICATE", "SCREEN_TOL",
           "PRELOAD_EXTREME", "STEP1_DEFERRED", "DAQP_SETTINGS", "DAQP_STATUS"]

_INF = 1e30  # DAQP's "no bound"
# Accuracy asked of DAQP: forces are exact solutions of the final active set
# up to primal_tol (N for forces of order 1e2 .. 1e3); eta_prox is the step
# at which its proximal iterations on singular Hessians stop (see above).
DAQP_SETTINGS = {"primal_tol": 1e-10, "iter_limit": 2000, "eta_prox": 1e-12}
# A multiplier of the LP above this marks its constraint as satisfied with
# equality on the whole optimal face (stage 3). The LP's multipliers are of
# order 1 (the epigraph rows' sum to 1 per variable, see _least_two_norm);
# DAQP's active-set multipliers carry round-off of ~1e-15, and dropping a
# genuine multiplier this small enlarges the face only to points whose norm
# exceeds the optimum by ~1e-10 x their distance to it.
FACE_DUAL = 1e-10
# A least-error multiplier above this, relative to the largest, fixes its bound
# or preload on the face (step 2). DAQP gives inactive constraints exactly 0
# and active ones round-off of ~1e-16 relative; leaving a genuine smaller one
# free loses nothing, since J^T f = tau* then implies it.
LEAST_ERROR_DUAL = 1e-9
# Singular values of the face's equality rows on the free forces below this
# times ||E||_F (all forces) are round-off of a dependent row (one implied by
# the fixed bounds); dropping one lets the torque move by at most this relative.
FACE_RANK = 1e-10
# A face is taken to be the point f1 without an SVD when the smallest singular value of its equality
# rows on the free forces certainly exceeds this times ||E|| (_clearly_full_column_rank).
POINT_CERTIFICATE = 1e-6
# The screen calls a torque out of reach only beyond an extreme by this,
# relative to 1 + the sum of the |terms| (the sum's round-off is ~m 1e-16 of it).
SCREEN_TOL = 1e-12
# Components of the unit preload direction up to this are taken as 0 when the preload is at the
# extreme of the box (_preload_at_extreme), and a preload within this (relative) of it is at it:
# fixing f_i for a round-off d_i would move it across its box for nothing.
PRELOAD_EXTREME = 1e-12
# Samples whose constraint data are built at once (bounds memory: CHUNK rows).
CHUNK = 1024

# DAQP's exit flags (daqp/include/constants.h): only 1 is accepted.
DAQP_STATUS = {1: "optimal", 2: "soft optimal", 3: "no freedom", 4: "optimal inexact", -1: "infeasible",
               -2: "cycling", -3: "unbounded", -4: "iteration limit", -5: "nonconvex",
               -6: "overdetermined initial active set", -7: "time limit", -8: "unsupported"}

# Exit flags of step 1 that hand the sample to step 2 rather than raise: infeasible (the torque is out
# of reach), overdetermined (more equalities than forces), and unbounded, cycling or the iteration limit,
# which a bounded problem can only reach through round-off on a thin feasible set (a torque within
# ~1e-9 of a box vertex's, seen 1 in 6000 samples). Step 2 solves the same problem and raises on failure.
STEP1_DEFERRED = (-1, -6, -3, -2, -4)

_EQUALITY, _VERTEX, _LEAST_ERROR = 0, 1, 2


def solve_dense(problem: AllocationProblem) -> np.ndarray:
    """Forces ``(N, m)`` solving every sample of ``problem``."""
    import daqp

    route, vertex = _screen(problem)
    out = np.empty((problem.size, problem.m))
    solver = _Sample(problem, daqp.solve)
    for start in range(0, problem.size, CHUNK):
        stop = min(problem.size, start + CHUNK)
        solver.load(start, stop)
        for k in range(start, stop):
            out[k] = solver.solve(k, route[k], vertex[k])
    return np.clip(out, problem.fmin, problem.fmax)


def _screen(problem: AllocationProblem):
    """The route of every sample and, for ``n = 1`` without preload, the box vertex nearest ``tau``.

    Per axis, ``J^T f`` over the box spans ``[sum_i min(J_ij fmin_i, J_ij fmax_i), sum_i max(...)]``: a
    torque outside is out of reach (for ``n = 1`` without preload, exactly then). For ``n >= 2`` the same
    test along ``y = tau`` (``tau^T J^T f <= sum_i max(y_i fmin_i, y_i fmax_i)`` with ``y = J tau``) catches
    most of the rest; the remainder is found out by DAQP in step 1.
    """
    J, tau = problem.J, problem.tau
    with np.errstate(invalid="ignore"):  # 0 * inf where a bound is absent and J_ij = 0: that term is 0
        a, b = J * problem.fmin[:, :, None], J * problem.fmax[:, :, None]
    a[J == 0.0], b[J == 0.0] = 0.0, 0.0
    t_lo, t_hi = np.minimum(a, b).sum(axis=1), np.maximum(a, b).sum(axis=1)
    route = np.full(problem.size, _EQUALITY, dtype=np.int8)
    vertex = np.zeros((problem.size, problem.m))
    if problem.n == 1 and not problem.has_preload:
        above, below = tau[:, 0] > t_hi[:, 0], tau[:, 0] < t_lo[:, 0]
        route[above | below] = _VERTEX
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
        route[out] = _LEAST_ERROR
    return route, vertex


class _Sample:
    """Constraint data for one (m, n, norm), built per chunk of samples; one sample's rows are views."""

    def __init__(self, problem: AllocationProblem, solve):
        self.p, self.solve_qp = problem, solve
        m, n = problem.m, problem.n
        self.m, self.n = m, n
        self.nx = m + {"2": 0, "inf": 1, "1": m}[problem.norm]
        w = np.ones(m) if problem.weights is None or problem.weights.ndim == 2 else problem.weights
        rows = n + (1 if problem.has_preload else 0)
        norm_rows = 0 if problem.norm == "2" else 2 * m
        self.A0 = np.zeros((rows + norm_rows, self.nx))
        self.sense0 = np.zeros(self.nx + rows + norm_rows, dtype=np.int32)
        self.upper0 = np.zeros(self.nx + rows + norm_rows)
        self.lower0 = np.zeros(self.nx + rows + norm_rows)
        self.cost = np.zeros(self.nx)
        self.H = np.zeros((self.nx, self.nx))
        if problem.norm == "2":
            self.H[:] = np.diag(w) if problem.weights is None or problem.weights.ndim == 1 else problem.weights
        else:
            aux = np.arange(m, self.nx)
            r = slice(rows, rows + m), slice(rows + m, rows + 2 * m)
            self.A0[r[0], :m] = np.diag(w)
            self.A0[r[1], :m] = -np.diag(w)
            self.A0[rows:, m:] = -1.0 if problem.norm == "inf" else -np.vstack([np.eye(m), np.eye(m)])
            self.upper0[self.nx + rows:] = 0.0
            self.lower0[self.nx + rows:] = -_INF
            self.upper0[aux], self.lower0[aux] = _INF, 0.0
            self.cost[aux] = 1.0
            self.H = None  # an LP: DAQP's proximal-point iterations solve it exactly, no ridge
        self.rows = rows
        self.tiebreak_H = np.eye(m)
        self.no_rows, self.zero_sense = np.zeros((0, m)), np.zeros(m, np.int32)
        prio = np.ones(n) if problem.priority is None else problem.priority
        self.prio2 = prio**2
        self.preload = reachable_preload(problem)
        self.box_lo, self.box_hi = np.maximum(problem.fmin, -_INF), np.minimum(problem.fmax, _INF)
        self.free_preload = np.zeros(problem.size, dtype=bool)
        if self.preload is not None:
            self._preload_at_extreme()
        self.locked = self.box_lo == self.box_hi
        self.all_locked = self.locked.all(axis=1)

    def _preload_at_extreme(self) -> None:
        """Where the preload is the extreme ``d^T f`` of the box, fix the box vertex attaining it, free its row.

        ``{f in box : d^T f >= max}`` is the face ``f_i = fmax_i`` (``d_i > 0``), ``fmin_i`` (``d_i < 0``):
        as bounds it is exact, where the single row ``d^T f >= max`` beside the bounds was reported
        infeasible by DAQP (round-off at a vertex, as for ``J^T f = tau*``).
        """
        p, d = self.p, self.p.preload_direction
        big = np.abs(d) > PRELOAD_EXTREME
        with np.errstate(invalid="ignore"):
            most = np.where(big, np.maximum(d * p.fmin, d * p.fmax), 0.0)
            least = np.where(big, np.minimum(d * p.fmin, d * p.fmax), 0.0)
        up, down = most.sum(axis=1), least.sum(axis=1)
        with np.errstate(invalid="ignore"):  # inf - inf where unbounded: NaN, never at the extreme
            top = self.preload >= up - PRELOAD_EXTREME * (1.0 + np.abs(most).sum(axis=1))
            bottom = self.preload <= down + PRELOAD_EXTREME * (1.0 + np.abs(least).sum(axis=1))
        top &= np.isfinite(up)
        bottom &= np.isfinite(down) & p.preload_exact & ~top
        for rows, sign in ((top, 1.0), (bottom, -1.0)):
            if np.any(rows):
                pin = big[rows]
                value = np.where(sign * d[rows] > 0, p.fmax[rows], p.fmin[rows])
                self.box_lo[rows] = np.where(pin, value, self.box_lo[rows])
                self.box_hi[rows] = np.where(pin, value, self.box_hi[rows])
        self.free_preload = top | bottom

    def load(self, start: int, stop: int) -> None:
        """Constraint matrices and bounds of samples ``start:stop`` (C-contiguous rows, as DAQP takes them)."""
        p, m, n, t0, c = self.p, self.m, self.n, self.nx, stop - start
        self.start = start
        self.A_all = np.array(np.broadcast_to(self.A0, (c,) + self.A0.shape))
        self.A_all[:, :n, :m] = np.transpose(p.J[start:stop], (0, 2, 1))
        self.upper_all, self.lower_all = np.tile(self.upper0, (c, 1)), np.tile(self.lower0, (c, 1))
        self.sense_all = np.tile(self.sense0, (c, 1))
        self.upper_all[:, :m], self.lower_all[:, :m] = self.box_hi[start:stop], self.box_lo[start:stop]
        self.upper_all[:, t0:t0 + n] = self.lower_all[:, t0:t0 + n] = p.tau[start:stop]
        self.sense_all[:, t0:t0 + n] = 5
        J, weighted = p.J[start:stop], p.J[start:stop] * self.prio2
        self.gram_all = np.einsum("kij,klj->kil", J, J)  # J J^T: the face's Gram matrix without a preload row
        self.H_all = np.einsum("kij,klj->kil", weighted, J)  # the least-error stage's J P^2 J^T and -J P^2 tau
        self.c_all = -np.einsum("kij,kj->ki", weighted, p.tau[start:stop])
        if self.preload is not None:
            self.A_all[:, n, :m] = p.preload_direction[start:stop]
            self.lower_all[:, t0 + n] = self.preload[start:stop]
            self.upper_all[:, t0 + n] = self.preload[start:stop] if p.preload_exact else _INF
            self.sense_all[:, t0 + n] = 5 if p.preload_exact else 0
            free = self.free_preload[start:stop]
            self.upper_all[free, t0 + n], self.lower_all[free, t0 + n], self.sense_all[free, t0 + n] = _INF, -_INF, 0
        self.sense_all[:, :m][self.locked[start:stop]] = 5

    def solve(self, k: int, route: int, vertex: np.ndarray) -> np.ndarray:
        i = k - self.start
        self.A, self.upper, self.lower, self.sense = self.A_all[i], self.upper_all[i], self.lower_all[i], \
            self.sense_all[i]
        if self.all_locked[k]:
            return self.lower[:self.m].copy()
        if route == _EQUALITY:
            x, flag = self._call(self.H, self.cost, self.A, self.upper, self.lower, self.sense,
                                 allow_infeasible=True)
            if flag == 1:
                return self._forces(x)
        J, locked = self.p.J[k], self.locked[k]
        if route == _VERTEX:
            fixed, f1, pin_preload = (J[:, 0] != 0.0) | locked, np.where(locked, self.lower[:self.m], vertex), False
        else:
            x, lam = self._least_error(k)
            lam = lam.tolist()  # short vectors: Python floats cost less than numpy calls here
            big = LEAST_ERROR_DUAL * max(map(abs, lam))
            pin = [1 if v > big else -1 if v < -big else 0 for v in lam[:self.m]]
            f1 = np.array([u if s > 0 else w if s < 0 else v for s, u, w, v in
                           zip(pin, self.upper[:self.m].tolist(), self.lower[:self.m].tolist(), x.tolist())])
            fixed = np.array(pin, dtype=bool) | locked
            pin_preload = self.preload is not None and abs(lam[self.m]) > big and not self.free_preload[k]
        free = np.flatnonzero(~fixed)
        if free.size == 0:
            return f1  # a box vertex
        exact = self.preload is not None and not self.free_preload[k] and (self.p.preload_exact or pin_preload)
        E = J.T if not exact else np.vstack([J.T, self.A[self.n, :self.m]])
        gram = self.gram_all[k - self.start] if not exact else E.T @ E
        if _clearly_full_column_rank(gram, free, E.shape[0]):
            return f1  # the equalities fix the free forces too: the face is the point f1
        basis = _row_basis(E, free)
        if len(basis) == free.size:
            return f1  # the equalities fix the free forces too: the face is the point f1
        self._restrict_to_face(f1, fixed, free, len(E), basis)
        x, _ = self._call(self.H, self.cost, self.A, self.upper, self.lower, self.sense,
                          stage="least norm on the least-error face")
        return self._forces(x)

    def _forces(self, x):
        return x[:self.m] if self.p.norm == "2" else self._least_two_norm(x, self.lam)

    def _least_error(self, k):
        """Forces and multipliers (box, then preload) of the least weighted torque error (step 2)."""
        m, n, t0, rows = self.m, self.n, self.nx, self.rows
        H, c = self.H_all[k - self.start], self.c_all[k - self.start]
        if rows == n:
            A, upper, lower, sense = self.no_rows, self.upper[:m], self.lower[:m], self.zero_sense
        else:
            A = np.ascontiguousarray(self.A[n:rows, :m])
            upper = np.concatenate([self.upper[:m], self.upper[t0 + n:t0 + rows]])
            lower = np.concatenate([self.lower[:m], self.lower[t0 + n:t0 + rows]])
            sense = np.concatenate([self.zero_sense, self.sense[t0 + n:t0 + rows]])
        x, _ = self._call(H, c, A, upper, lower, sense, stage="least torque error")
        return x, self.lam.copy()  # x is clipped to the box with the other forces (solve_dense)

    def _restrict_to_face(self, f1, fixed, free, replaced, basis):
        """Rewrite the sample's rows as the least-error face: fixed bounds, ``E_R f_R = E_R f1_R`` (step 2)."""
        m, t0, rank = self.m, self.nx, len(basis)
        self.upper[:m][fixed] = self.lower[:m][fixed] = f1[fixed]
        self.sense[:m][fixed] = 5
        self.A[:replaced, :m] = 0.0
        if rank:
            self.A[:rank, free] = basis
            self.upper[t0:t0 + rank] = self.lower[t0:t0 + rank] = basis @ f1[free]
            self.sense[t0:t0 + rank] = 5
        self.upper[t0 + rank:t0 + replaced], self.lower[t0 + rank:t0 + replaced] = _INF, -_INF
        self.sense[t0 + rank:t0 + replaced] = 0

    def _least_two_norm(self, x, lam):
        """Among forces with the optimal LP norm, the least 2-norm one (stage 3).

        The optimal face of an LP is the set of feasible points satisfying with
        equality every constraint whose multiplier (in any one optimal dual) is
        non-zero (complementary slackness). Written in ``f`` alone:

        - 1-norm: stationarity in ``s_i`` gives ``lam+_i + lam-_i + mu_i = 1``
          (rows ``w_i f_i - s_i <= 0``, ``-w_i f_i - s_i <= 0``, bound
          ``s_i >= 0``), so each ``s_i`` is pinned by some multiplier >= 1/3:
          ``f_i >= 0`` (``lam+``), ``f_i <= 0`` (``lam-``) or ``f_i = 0``;
        - infinity-norm: ``sum_i (lam+_i + lam-_i) = 1``; with ``a`` the row of
          largest multiplier, ``t = sigma_a w_a f_a``, the active rows are
          equalities ``sigma_i w_i f_i = t`` and the others ``|w_i f_i| <= t``;
        - box bounds, preload and torque rows with a multiplier are equalities.

        The tie-break is then a strictly convex QP in ``f`` (``H = I``) over
        that face: no slack on the norm, so the forces do not drift along
        near-ties, and the face contains the LP's own answer, so it is not
        empty. If the equalities fix ``f`` (a unique LP optimum, the generic
        case) the LP's forces are returned without a second solve.
        """
        p, m, n, rows, nx = self.p, self.m, self.n, self.rows, self.nx
        w = np.ones(m) if p.weights is None else p.weights
        gen = slice(nx, nx + rows)
        up = np.concatenate([self.upper[:m], self.upper[gen]])
        low = np.concatenate([self.lower[:m], self.lower[gen]])
        sense = np.concatenate([self.sense[:m], self.sense[gen]])
        mult = np.concatenate([lam[:m], lam[gen]])
        pin_up, pin_low = mult > FACE_DUAL, mult < -FACE_DUAL
        low[pin_up], up[pin_low] = up[pin_up], low[pin_low]
        sense[pin_up | pin_low] = 5
        plus, minus = lam[nx + rows:nx + rows + m] > FACE_DUAL, lam[nx + rows + m:] > FACE_DUAL
        base = self.A[:rows, :m]
        tight_rows = loose = None
        if p.norm == "1":
            zero = (lam[m:nx] < -FACE_DUAL) | (plus & minus)  # s_i >= 0 active
            low[:m][plus & ~zero] = np.maximum(low[:m][plus & ~zero], 0.0)
            up[:m][minus & ~zero] = np.minimum(up[:m][minus & ~zero], 0.0)
            low[:m][zero], up[:m][zero], sense[:m][zero] = 0.0, 0.0, 5
        else:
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
        if free.size == 0 or (len(eq_rows) >= free.size and _clearly_full_column_rank(eq_rows.T @ eq_rows, free,
                                                                                        len(eq_rows))):
            return x[:m]  # the LP optimum is unique
        A = [base]
        if tight_rows is not None:
            A += [tight_rows, eye[loose] - ref_row, -eye[loose] - ref_row]
            k = len(tight) + 2 * len(loose)
            up = np.concatenate([up, np.zeros(k)])
            low = np.concatenate([low, np.zeros(len(tight)), np.full(2 * len(loose), -_INF)])
            sense = np.concatenate([sense, np.full(len(tight), 5, np.int32), np.zeros(2 * len(loose), np.int32)])
        A = np.ascontiguousarray(np.vstack(A))
        equal = sense == 5
        fixing = np.vstack([np.eye(m)[equal[:m]], A[equal[m:]]])
        if len(fixing) >= m and np.linalg.matrix_rank(fixing) == m:
            return x[:m]  # the LP optimum is unique (below the certificate's resolution)
        f, _ = self._call(self.tiebreak_H, np.zeros(m), A, up, low, sense.astype(np.int32),
                          stage="least 2-norm tie-break")
        return f

    def _call(self, H, c, A, upper, lower, sense, *, allow_infeasible=False, stage="least norm"):
        x, _, flag, info = self.solve_qp(H, c, A, upper, lower, sense, **DAQP_SETTINGS)
        self.lam = np.asarray(info["lam"]) if flag == 1 else None
        if flag == 1 or (flag in STEP1_DEFERRED and allow_infeasible):
            return np.asarray(x), flag
        raise SolverError(f"DAQP did not solve an allocation ({stage})", solver="daqp",
                          status=DAQP_STATUS.get(flag, f"exit flag {flag}"))


def _clearly_full_column_rank(gram: np.ndarray, free: np.ndarray, rows: int) -> bool:
    """Whether ``E[:, free]`` certainly has full column rank, from ``gram = E^T E`` (no LAPACK call).

    ``lambda_min(G) >= det(G) / trace(G)^(r-1)`` for ``G = E_R^T E_R`` (the other eigenvalues are at most
    the trace); ``det`` is the product of the pivots of Gaussian elimination. The Gram matrix resolves
    singular values only down to ~1e-8 ||E||, so the certificate asks POINT_CERTIFICATE ||E||; what it
    does not certify goes to the SVD (:func:`_row_basis`).
    """
    r = free.size
    if r > rows:
        return False
    if r > 3:  # Cholesky by LAPACK beats r^3 / 3 Python operations here; the pivots are diag(L)^2
        from scipy.linalg import lapack

        sub = gram[np.ix_(free, free)]
        factor, info = lapack.dpotrf(sub, lower=1)
        if info != 0:
            return False
        det = float(np.prod(np.diag(factor))) ** 2
        return det > POINT_CERTIFICATE**2 * float(np.trace(gram)) * float(np.trace(sub)) ** (r - 1)
    full = gram.tolist()
    cols = free.tolist()
    G = [[full[a][b] for b in cols] for a in cols]
    trace = sum(G[i][i] for i in range(r))
    det = 1.0
    for k in range(r):
        pivot = G[k][k]
        if pivot <= 0.0:
            return False
        det *= pivot
        for i in range(k + 1, r):
            ratio = G[i][k] / pivot
            for j in range(k + 1, r):
                G[i][j] -= ratio * G[k][j]
    floor = POINT_CERTIFICATE**2 * sum(full[i][i] for i in range(len(full)))  # ||E||_F^2 = trace(E^T E)
    return det > floor * trace ** (r - 1)


def _row_basis(E: np.ndarray, free: np.ndarray) -> np.ndarray:
    """An orthonormal basis (rows) of the row space of ``E[:, free]``, singular values below FACE_RANK ||E|| dropped."""
    from scipy.linalg import lapack  # LAPACK's dgesdd without numpy.linalg's wrapper: half the time here

    sub = E[:, free]
    tol = FACE_RANK * float(np.sqrt((E * E).sum()))
    if free.size == 1:
        return np.ones((1, 1)) if float(np.sqrt((sub * sub).sum())) > tol else np.zeros((0, 1))
    _, sv, vt, info = lapack.dgesdd(sub, full_matrices=0)
    if info != 0:
        _, sv, vt = np.linalg.svd(sub, full_matrices=False)
    return vt[:int((sv > tol).sum())]
