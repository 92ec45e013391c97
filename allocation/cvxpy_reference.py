"""The reference allocator: the lexicographic problem as cvxpy programs solved by Clarabel.

One set of problems is compiled per structure (m, n, norm, kind of weights,
which bounds are finite, kind of preload) with cvxpy ``Parameter``s, and
re-solved per sample (a DPP re-solve, no re-canonicalisation). Stages:

1. least weighted torque error ``|| P (J^T f - tau) ||_2`` over the box and
   the preload (whose force is first made reachable in the box:
   :func:`allocation.problem.reachable_preload`, a separable maximum);
2. if that error exceeds ``EXACT_TOL (1 + |tau|)`` the torque is not
   attainable (``saturated``) and the attainable torque is
   ``tau* = J^T f_1``; otherwise ``tau* = tau``. Minimise the norm with
   ``J^T f = tau`` exactly, or with ``|J^T f - tau*| <= BAND (1 + |tau*|)``
   per axis when saturated (a band rather than an error bound: a bound on
   the error would let ``f`` drift by the square root of the slack along
   the face that attains ``tau*``, a band only by the slack);
3. for the infinity- and 1-norm with an attainable torque, the least 2-norm
   forces whose norm is within ``NORM_SLACK`` (relative) of the optimum (ties,
   as everywhere here). When saturated the forces attaining ``tau*`` are
   generically a single point (a box face meets the preimage of a face of the
   attainable torque set in one point), and a tie-break inside the thin band
   only makes Clarabel inaccurate, so stage 3 is skipped there.

Clarabel runs with tolerances of 1e-8 (tighter ones make it report the thin
stage-2 and stage-3 problems inaccurate); any status but optimal raises
:class:`~hinfdesign.errors.SolverError` with that status.
"""

from __future__ import annotations

import numpy as np

from hinfdesign.errors import SolverError

from .problem import AllocationProblem, reachable_preload

__all__ = ["solve_reference", "EXACT_TOL", "BAND", "NORM_SLACK", "CLARABEL_SETTINGS"]

EXACT_TOL = 1e-7
BAND = 1e-8
NORM_SLACK = 1e-7
CLARABEL_SETTINGS = {"tol_gap_abs": 1e-8, "tol_gap_rel": 1e-8, "tol_feas": 1e-8, "max_iter": 200}

# A force within one of these (relative to 1 + |bound|) of a bound after stage 1 is taken as active when polishing.
POLISH_ACTIVE_TOLS = (1e-6, 1e-5, 1e-4, 1e-3)

_CACHE: dict = {}


def solve_reference(problem: AllocationProblem) -> tuple[np.ndarray, np.ndarray]:
    """Forces ``(N, m)`` and the saturated verdict ``(N,)`` of every sample, one cvxpy re-solve each."""
    preload = reachable_preload(problem)
    forces = np.empty((problem.size, problem.m))
    short = np.zeros(problem.size, dtype=bool)
    for k in range(problem.size):
        forces[k], short[k] = _solve_one(problem, k, None if preload is None else preload[k])
    return np.clip(forces, problem.fmin, problem.fmax), short


def _solve_one(problem: AllocationProblem, k: int, preload):
    lo_fin = np.isfinite(problem.fmin[k])
    hi_fin = np.isfinite(problem.fmax[k])
    key = (problem.m, problem.n, problem.norm, _weight_kind(problem.weights), tuple(lo_fin), tuple(hi_fin),
           None if preload is None else problem.preload_exact)
    stages = _CACHE.get(key)
    if stages is None:
        stages = _CACHE[key] = _Stages(problem, lo_fin, hi_fin, preload is not None)
    return stages.solve(problem, k, preload, lo_fin, hi_fin)


def _weight_kind(w):
    return "none" if w is None else ("diag" if w.ndim == 1 else "full")


class _Stages:
    def __init__(self, problem: AllocationProblem, lo_fin, hi_fin, with_preload: bool):
        import cvxpy as cp

        m, n = problem.m, problem.n
        self.cp = cp
        f = cp.Variable(m)
        self.J = cp.Parameter((m, n))
        self.PJ = cp.Parameter((m, n))        # J diag(priority): keeps the error DPP
        self.Ptau = cp.Parameter(n)
        self.target = cp.Parameter(n)
        self.band = cp.Parameter(nonneg=True)
        self.lo = cp.Parameter(int(lo_fin.sum()))
        self.hi = cp.Parameter(int(hi_fin.sum()))
        base = []
        if lo_fin.any():
            base.append(f[np.flatnonzero(lo_fin)] >= self.lo)
        if hi_fin.any():
            base.append(f[np.flatnonzero(hi_fin)] <= self.hi)
        if with_preload:
            self.d = cp.Parameter(m)
            self.F = cp.Parameter()
            base.append(self.d @ f == self.F if problem.preload_exact else self.d @ f >= self.F)
        torque = self.J.T @ f
        exact = [torque == self.target]
        banded = [torque - self.target <= self.band, self.target - torque <= self.band]
        if problem.norm == "2":
            self.L = cp.Parameter((m, m))     # W = L L^T
            norm = cp.sum_squares(self.L.T @ f)
        else:
            self.w = cp.Parameter(m, pos=True)
            norm = (cp.norm_inf if problem.norm == "inf" else cp.norm1)(cp.multiply(self.w, f))
        self.f, self.norm_expr = f, norm
        # the error's 2-norm, not its square: sharper near the optimum, so tau* is accurate
        self.error = cp.Problem(cp.Minimize(cp.norm(self.PJ.T @ f - self.Ptau, 2)), base)
        self.exact = cp.Problem(cp.Minimize(norm), base + exact)
        self.banded = cp.Problem(cp.Minimize(norm), base + banded)
        if problem.norm != "2":
            self.level = cp.Parameter(nonneg=True)
            tie = [norm <= self.level]
            self.tie_exact = cp.Problem(cp.Minimize(cp.sum_squares(f)), base + exact + tie)

    def solve(self, problem: AllocationProblem, k: int, preload, lo_fin, hi_fin, ties=False):
        J, tau = problem.J[k], problem.tau[k]
        prio = np.ones(problem.n) if problem.priority is None else problem.priority
        self.J.value, self.PJ.value, self.Ptau.value = J, J * prio, tau * prio
        if lo_fin.any():
            self.lo.value = problem.fmin[k][lo_fin]
        if hi_fin.any():
            self.hi.value = problem.fmax[k][hi_fin]
        if preload is not None:
            self.d.value, self.F.value = problem.preload_direction[k], preload
        w = problem.weights
        if problem.norm == "2":
            self.L.value = np.eye(problem.m) if w is None else (np.diag(np.sqrt(w)) if w.ndim == 1
                                                                 else np.linalg.cholesky(w))
        else:
            self.w.value = np.ones(problem.m) if w is None else w
        self._run(self.error)
        residual = self.error.value
        saturated = residual > EXACT_TOL * (1.0 + np.max(np.abs(tau)))
        if saturated:
            polished, exact = _polish(problem, k, self.f.value, preload, prio)
            if exact:  # the least-norm forces of least error on Clarabel's active set
                return polished, True
            self.target.value = J.T @ polished
            self.band.value = BAND * (1.0 + np.max(np.abs(self.target.value)))
            try:
                self._run(self.banded)
            except SolverError:  # a thin band Clarabel cannot resolve: stage 1's (generically unique) forces stand
                return polished, True
            return self.f.value.copy(), True
        else:
            self.target.value = tau
            main, tie = self.exact, getattr(self, "tie_exact", None)
        self._run(main)
        if tie is not None and ties:
            best = main.value
            self.level.value = best * (1.0 + NORM_SLACK) + NORM_SLACK * np.max(np.abs(self.f.value))
            self._run(tie)
        return self.f.value.copy(), bool(saturated)


    def _run(self, prob, settings=None):
        try:
            prob.solve(solver=self.cp.CLARABEL, **(settings or CLARABEL_SETTINGS))
        except self.cp.error.SolverError as exc:
            raise SolverError(f"Clarabel failed on an allocation: {exc}", solver="clarabel",
                              status="solver_error") from None
        if prob.status != self.cp.OPTIMAL:
            raise SolverError("Clarabel did not solve an allocation", solver="clarabel", status=str(prob.status))


def _polish(problem: AllocationProblem, k: int, f: np.ndarray, preload, prio):
    """Best of :func:`_polish_at` over widening active-set tolerances (an IPM stops short of its bounds)."""
    best, ok = f, False
    err = lambda x: np.linalg.norm(prio * (problem.J[k].T @ x - problem.tau[k]))
    for tol in POLISH_ACTIVE_TOLS:
        g, held = _polish_at(problem, k, f, preload, prio, tol)
        if held and (not ok or err(g) < err(best)):
            best, ok = g, True
    return best, ok


def _polish_at(problem: AllocationProblem, k: int, f: np.ndarray, preload, prio, active_tol):
    """Stage-1 forces refined on Clarabel's active set (an equality-constrained least squares).

    An interior-point optimum is accurate only to about the square root of its
    gap along directions where the error is quadratic, which would put ``tau*``
    off by ~1e-5. Fixing the forces Clarabel put on a bound (and the preload if
    it binds) and solving the remaining least squares exactly recovers
    ``tau*``; the refined point is kept only if it stays in the box and does not
    increase the error. ``lstsq`` returns the least 2-norm free forces, so the
    polished point is also stage 2's answer for the 2-norm; for the other
    norms it differs only where the least-error forces are not unique
    (degenerate data). Returns the forces and whether the polish held.
    """
    J, tau = problem.J[k], problem.tau[k]
    lo, hi = problem.fmin[k], problem.fmax[k]
    at_lo = f <= lo + active_tol * (1 + np.abs(lo))
    at_hi = f >= hi - active_tol * (1 + np.abs(hi))
    fixed = at_lo | at_hi
    g = np.where(at_lo, lo, np.where(at_hi, hi, f))
    free = ~fixed
    if free.any():
        A = (J[free] * prio).T                        # (n, free)
        rhs = prio * (tau - J[fixed].T @ g[fixed])
        if preload is not None:
            d = problem.preload_direction[k]
            gap = float(d @ f - preload)
            if problem.preload_exact or gap <= active_tol * (1 + abs(preload)):
                # null-space parametrisation of the binding preload row
                base = np.zeros(free.sum())
                df = d[free]
                if np.linalg.norm(df) > 0:
                    base = df * (preload - d[fixed] @ g[fixed]) / (df @ df)
                    basis = np.linalg.svd(df[None, :])[2][1:].T
                    z = np.linalg.lstsq(A @ basis, rhs - A @ base, rcond=None)[0]
                    g = g.copy()
                    g[free] = base + basis @ z
                    return _keep_better(problem, k, f, g, prio, active_tol)
            return f, False
        g = g.copy()
        g[free] = np.linalg.lstsq(A, rhs, rcond=None)[0]
    return _keep_better(problem, k, f, g, prio, active_tol)


def _keep_better(problem, k, f, g, prio, active_tol):
    J, tau = problem.J[k], problem.tau[k]
    lo, hi = problem.fmin[k], problem.fmax[k]
    inside = np.all(g >= lo - active_tol * (1 + np.abs(lo))) and np.all(g <= hi + active_tol * (1 + np.abs(hi)))
    err = lambda x: np.linalg.norm(prio * (J.T @ x - tau))
    f = np.clip(f, lo, hi)  # Clarabel's point may sit a hair outside the box, with a smaller error
    if inside and err(np.clip(g, lo, hi)) <= err(f) + 1e-12 * (1 + np.linalg.norm(tau)):
        return np.clip(g, lo, hi), True
    return f, False
