"""General small allocation problems by DAQP, a dense active-set QP/LP solver, called directly.

Chosen after measurement (``shared/notes/peers.md``): DAQP answers these tiny
QPs in about 4 us, against 30-50 us for Clarabel set up directly and about
1 ms for a cvxpy re-solve. Per sample (a Python loop over the batch):

1. the exact problem: minimise the norm subject to ``J^T f = tau``, the box
   and the (reachable, :func:`allocation.problem.reachable_preload`) preload;
   2-norm as a QP, infinity-norm (variables ``f, t``) and 1-norm
   (``f, s``) as LPs;
2. only if DAQP reports it infeasible: the least weighted torque error
   ``|| P (J^T f - tau) ||^2`` over the box and preload (a QP whose singular
   Hessian gets a tiny ridge, ``STAGE1_REGULARISATION``), giving the unique
   attainable torque ``tau*``; then step 1 with ``J^T f = tau*`` (a band
   around ``tau*`` would let ill-conditioned ``J`` move the forces by
   band / sigma_min; should round-off make the equality infeasible, the
   least-error forces stand: generically the only forces attaining ``tau*``,
   see :mod:`allocation.cvxpy_reference`);
3. for the LP norms, the least 2-norm among the optimal forces (a QP with the
   norm bounded by its optimum plus ``NORM_SLACK``), as in the other solvers;
   should DAQP find that thin set empty (round-off), the LP's optimum stands.

Any DAQP exit flag other than optimal (or infeasible where that is the
question) raises :class:`~hinfdesign.errors.SolverError` with the flag.
"""

from __future__ import annotations

import numpy as np

from hinfdesign.errors import SolverError

from .problem import AllocationProblem, reachable_preload

__all__ = ["solve_dense", "TORQUE_BAND", "NORM_SLACK", "DAQP_SETTINGS"]

_INF = 1e30  # DAQP's "no bound"
# Accuracy asked of DAQP: forces are exact solutions of the final active set
# up to this feasibility slack (N for forces of order 1e2 .. 1e3).
DAQP_SETTINGS = {"primal_tol": 1e-10, "iter_limit": 2000}
# Band around the attainable torque tau* in stage 2 (relative to 1 + |tau*|):
# DAQP's proximal iterations give tau* to about 1e-10; a band much tighter
# than that makes stage 2 falsely infeasible.
TORQUE_BAND = 1e-9
# Stage 1's Hessian J P^2 J^T has rank n < m; DAQP's automatic proximal
# iterations stop early on it (errors of 1e-5 were seen), so a ridge of this
# size relative to its trace is added (smaller ones trip DAQP's singularity
# test): it moves tau* by ~1e-9 relative.
STAGE1_REGULARISATION = 1e-9
# Slack on the optimal LP norm in the tie-break stage (relative).
NORM_SLACK = 1e-9

_FLAGS = {1: "optimal", 2: "soft optimal", -1: "infeasible", -2: "cycling", -3: "unbounded",
          -4: "iteration limit", -5: "nonconvex", -6: "initial active set infeasible"}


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
            # a tiny ridge: DAQP cycles on some of these LPs with H = 0; as a
            # Tikhonov term it also leans towards the least-norm optimum
            self.H[:] = STAGE1_REGULARISATION * np.eye(self.nx)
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
            self.upper[t0:t0 + n] = self.lower[t0:t0 + n] = J.T @ f1
            x, flag = self._call(self.H, self.cost, self.A, self.upper, self.lower, self.sense,
                                 allow_infeasible=True)
            if flag == -1:  # tau* lies on the boundary: round-off may empty the equality; f1 is then
                return f1   # the generic unique answer (see allocation.cvxpy_reference)
        f = x[:m]
        if p.norm != "2":
            f = self._least_two_norm(x, lo, hi)
        return f

    def _closest_torque(self, J, tau, lo, hi, preload):
        p, m, n = self.p, self.m, self.n
        H = (J * self.prio2) @ J.T
        H[np.diag_indices(m)] += STAGE1_REGULARISATION * np.trace(H)
        c = -(J * self.prio2) @ tau
        A = self.A[n:self.rows, :m]
        upper = np.concatenate([hi, self.upper[self.nx + n:self.nx + self.rows]])
        lower = np.concatenate([lo, self.lower[self.nx + n:self.nx + self.rows]])
        sense = np.concatenate([np.zeros(m, np.int32), self.sense[self.nx + n:self.nx + self.rows]])
        x, _ = self._call(H, c, np.ascontiguousarray(A), upper, lower, sense)
        return np.clip(x, lo, hi)

    def _least_two_norm(self, x, lo, hi):
        """Among forces with the optimal LP norm, the least 2-norm one (stage 3)."""
        p, m, n = self.p, self.m, self.n
        w = np.ones(m) if p.weights is None else p.weights
        gen = slice(self.nx, self.nx + self.rows)
        if p.norm == "inf":
            level = np.max(w * np.abs(x[:m])) * (1.0 + NORM_SLACK) + NORM_SLACK * np.max(np.abs(x[:m]))
            upper = np.concatenate([np.minimum(hi, level / w), self.upper[gen]])
            lower = np.concatenate([np.maximum(lo, -level / w), self.lower[gen]])
            sense = np.concatenate([np.zeros(m, np.int32), self.sense[gen]])
            f, flag = self._call(self.tiebreak_H, np.zeros(m), np.ascontiguousarray(self.A[:self.rows, :m]),
                                 upper, lower, sense, allow_infeasible=True)
            return x[:m] if flag == -1 else f
        level = np.sum(w * np.abs(x[:m])) * (1.0 + NORM_SLACK) + NORM_SLACK * np.max(np.abs(x[:m]))
        A = np.vstack([self.A, np.r_[np.zeros(m), np.ones(m)]])
        H = np.zeros((self.nx, self.nx))
        H[:m, :m] = np.eye(m)
        H[m:, m:] = STAGE1_REGULARISATION * np.eye(m)  # a singular Hessian makes DAQP cycle here
        upper = np.r_[self.upper, level]
        lower = np.r_[self.lower, -_INF]
        upper[:m], lower[:m] = hi, lo
        sense = np.r_[self.sense, 0].astype(np.int32)
        y, flag = self._call(H, np.zeros(self.nx), A, upper, lower, sense, allow_infeasible=True)
        return x[:m] if flag == -1 else y[:m]

    def _call(self, H, c, A, upper, lower, sense, *, allow_infeasible=False):
        x, _, flag, _ = self.solve_qp(H, c, A, upper, lower, sense, **DAQP_SETTINGS)
        if flag == 1 or flag == 2 or (flag == -1 and allow_infeasible):
            return np.asarray(x), flag
        raise SolverError("DAQP did not solve an allocation", solver="daqp",
                          status=_FLAGS.get(flag, f"exit flag {flag}"))
