"""General small allocation problems by DAQP, a dense active-set QP/LP solver, called directly.

Chosen after measurement (``shared/notes/peers.md``): DAQP answers these tiny
QPs in about 4 us, against 30-50 us for Clarabel set up directly and about
1 ms for a cvxpy re-solve. Per sample (a Python loop over the batch):

1. the exact problem: minimise the norm subject to ``J^T f = tau``, the box
   and the (reachable, :func:`allocation.problem.reachable_preload`) preload;
   2-norm as a QP, infinity-norm (variables ``f, t``) and 1-norm
   (``f, s``) as LPs;
2. only if DAQP reports it infeasible: the least weighted torque error
   ``|| P (J^T f - tau) ||^2`` over the box and preload, giving the unique
   attainable torque ``tau*``; then step 1 with ``J^T f = tau*`` and, only
   if DAQP finds that equality at a boundary point empty (round-off, ~2 % of
   random saturated samples), with ``J^T f`` within ``TORQUE_BAND`` of
   ``tau*`` (a band lets the forces move by band / sigma, hence not first);
3. for the LP norms, the least 2-norm among the optimal forces, as in the
   other solvers: a QP over the LP's optimal face, read off its multipliers
   (:meth:`_Sample._least_two_norm`), skipped where the face is a point.

Singular Hessians (the LPs, stage 1's ``J P^2 J^T`` of rank n < m, the
1-norm tie-break) are given to DAQP as they are: its proximal-point
iterations solve them exactly (no ridge, so no bias), provided their stopping
step ``eta_prox`` is tight (DAQP's default 1e-6 stopped stage 1 early, torque
errors of 1e-5 were seen).

Any DAQP exit flag other than optimal (or infeasible in step 1, which is the
question asked) raises :class:`~hinfdesign.errors.SolverError` with the flag:
a stage that should be feasible by construction but is reported infeasible
is a failure, not a reason to return another stage's forces.
"""

from __future__ import annotations

import numpy as np

from hinfdesign.errors import SolverError

from .problem import AllocationProblem, reachable_preload

__all__ = ["solve_dense", "FACE_DUAL", "TORQUE_BAND", "DAQP_SETTINGS", "DAQP_STATUS"]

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
# Half-width of the band around tau* = J^T f_1 in a saturated step 1 when the
# equality is reported empty (relative to 1 + |tau*|): it moves f by at most
# TORQUE_BAND / sigma_min(J), ~1e-9 relative for well-conditioned J.
TORQUE_BAND = 1e-10

# DAQP's exit flags (daqp/include/constants.h): only 1 is accepted.
DAQP_STATUS = {1: "optimal", 2: "soft optimal", 3: "no freedom", 4: "optimal inexact", -1: "infeasible",
               -2: "cycling", -3: "unbounded", -4: "iteration limit", -5: "nonconvex",
               -6: "overdetermined initial active set", -7: "time limit", -8: "unsupported"}


def solve_dense(problem: AllocationProblem) -> np.ndarray:
    """Forces ``(N, m)`` solving every sample of ``problem``."""
    import daqp

    preload = reachable_preload(problem)
    out = np.empty((problem.size, problem.m))
    solver = _Sample(problem, daqp.solve)
    for k in range(problem.size):
        out[k] = solver.solve(k, None if preload is None else preload[k])
    return np.clip(out, problem.fmin, problem.fmax)


class _Sample:
    """Matrices for one (m, n, norm) reused across samples; rows are rewritten in place."""

    def __init__(self, problem: AllocationProblem, solve):
        self.p, self.solve_qp = problem, solve
        m, n = problem.m, problem.n
        self.m, self.n = m, n
        self.nx = m + {"2": 0, "inf": 1, "1": m}[problem.norm]
        w = np.ones(m) if problem.weights is None or problem.weights.ndim == 2 else problem.weights
        rows = n + (1 if problem.has_preload else 0)
        norm_rows = 0 if problem.norm == "2" else 2 * m
        self.A = np.zeros((rows + norm_rows, self.nx))
        self.sense = np.zeros(self.nx + rows + norm_rows, dtype=np.int32)
        self.upper = np.zeros(self.nx + rows + norm_rows)
        self.lower = np.zeros(self.nx + rows + norm_rows)
        self.cost = np.zeros(self.nx)
        self.H = np.zeros((self.nx, self.nx))
        if problem.norm == "2":
            self.H[:] = np.diag(w) if problem.weights is None or problem.weights.ndim == 1 else problem.weights
        else:
            aux = np.arange(m, self.nx)
            r = slice(rows, rows + m), slice(rows + m, rows + 2 * m)
            self.A[r[0], :m] = np.diag(w)
            self.A[r[1], :m] = -np.diag(w)
            self.A[rows:, m:] = -1.0 if problem.norm == "inf" else -np.vstack([np.eye(m), np.eye(m)])
            self.upper[self.nx + rows:] = 0.0
            self.lower[self.nx + rows:] = -_INF
            self.upper[aux], self.lower[aux] = _INF, 0.0
            self.cost[aux] = 1.0
            self.H = None  # an LP: DAQP's proximal-point iterations solve it exactly, no ridge
        self.rows = rows
        self.tiebreak_H = np.eye(m)
        self.tie_A = np.zeros((rows, m))
        prio = np.ones(n) if problem.priority is None else problem.priority
        self.prio2 = prio**2

    def solve(self, k: int, preload) -> np.ndarray:
        p, m, n = self.p, self.m, self.n
        J, tau = p.J[k], p.tau[k]
        lo, hi = np.maximum(p.fmin[k], -_INF), np.minimum(p.fmax[k], _INF)
        self.A[:n, :m] = J.T
        self.upper[:m], self.lower[:m] = hi, lo
        t0 = self.nx
        if preload is not None:
            self.A[n, :m] = p.preload_direction[k]
            self.lower[t0 + n] = preload
            self.upper[t0 + n] = preload if p.preload_exact else _INF
            self.sense[t0 + n] = 5 if p.preload_exact else 0
        self.upper[t0:t0 + n] = self.lower[t0:t0 + n] = tau
        self.sense[t0:t0 + n] = 5
        x, flag = self._call(self.H, self.cost, self.A, self.upper, self.lower, self.sense, allow_infeasible=True)
        if flag == -1:
            f1 = self._closest_torque(J, tau, lo, hi, preload)
            target = J.T @ f1
            self.upper[t0:t0 + n] = self.lower[t0:t0 + n] = target
            x, flag = self._call(self.H, self.cost, self.A, self.upper, self.lower, self.sense,
                                 allow_infeasible=True)
            if flag == -1:  # the equality at a boundary point is empty up to round-off: the band
                band = TORQUE_BAND * (1.0 + np.max(np.abs(target)))
                self.upper[t0:t0 + n], self.lower[t0:t0 + n] = target + band, target - band
                self.sense[t0:t0 + n] = 0
                x, flag = self._call(self.H, self.cost, self.A, self.upper, self.lower, self.sense,
                                     stage="least norm at the attainable torque")
        f = x[:m]
        if p.norm != "2":
            f = self._least_two_norm(x, self.lam, lo, hi)
        return f

    def _closest_torque(self, J, tau, lo, hi, preload):
        p, m, n = self.p, self.m, self.n
        H = (J * self.prio2) @ J.T
        c = -(J * self.prio2) @ tau
        A = self.A[n:self.rows, :m]
        upper = np.concatenate([hi, self.upper[self.nx + n:self.nx + self.rows]])
        lower = np.concatenate([lo, self.lower[self.nx + n:self.nx + self.rows]])
        sense = np.concatenate([np.zeros(m, np.int32), self.sense[self.nx + n:self.nx + self.rows]])
        x, _ = self._call(H, c, np.ascontiguousarray(A), upper, lower, sense, stage="least torque error")
        return np.clip(x, lo, hi)

    def _least_two_norm(self, x, lam, lo, hi):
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
        up = np.concatenate([hi, self.upper[gen]])
        low = np.concatenate([lo, self.lower[gen]])
        sense = np.concatenate([np.zeros(m, np.int32), self.sense[gen]])
        mult = np.concatenate([lam[:m], lam[gen]])
        pin_up, pin_low = mult > FACE_DUAL, mult < -FACE_DUAL
        low[pin_up], up[pin_low] = up[pin_up], low[pin_low]
        sense[pin_up | pin_low] = 5
        plus, minus = lam[nx + rows:nx + rows + m] > FACE_DUAL, lam[nx + rows + m:] > FACE_DUAL
        A = [self.A[:rows, :m]]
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
                A += [sign[tight, None] * eye[tight] - ref_row, eye[loose] - ref_row, -eye[loose] - ref_row]
                k = len(tight) + 2 * len(loose)
                up = np.r_[up, np.zeros(k)]
                low = np.r_[low, np.zeros(len(tight)), np.full(2 * len(loose), -_INF)]
                sense = np.r_[sense, np.full(len(tight), 5, np.int32), np.zeros(2 * len(loose), np.int32)]
        A = np.ascontiguousarray(np.vstack(A))
        equal = sense == 5
        fixing = np.vstack([np.eye(m)[equal[:m]], A[equal[m:]]])
        if len(fixing) >= m and np.linalg.matrix_rank(fixing) == m:
            return x[:m]  # the LP optimum is unique
        f, _ = self._call(self.tiebreak_H, np.zeros(m), A, up, low, sense.astype(np.int32),
                          stage="least 2-norm tie-break")
        return f

    def _call(self, H, c, A, upper, lower, sense, *, allow_infeasible=False, stage="least norm"):
        x, _, flag, info = self.solve_qp(H, c, A, upper, lower, sense, **DAQP_SETTINGS)
        self.lam = np.asarray(info["lam"]) if flag == 1 else None
        if flag == 1 or (flag == -1 and allow_infeasible):
            return np.asarray(x), flag
        raise SolverError(f"DAQP did not solve an allocation ({stage})", solver="daqp",
                          status=DAQP_STATUS.get(flag, f"exit flag {flag}"))
