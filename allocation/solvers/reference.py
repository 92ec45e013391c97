"""The reference allocator: the lexicographic problem as cvxpy programs solved by Clarabel.

One set of problems is compiled per structure (m, n, norm, kind of weights,
which bounds are finite, kind of preload) with cvxpy ``Parameter``s, and
re-solved per sample (a DPP re-solve, no re-canonicalisation). Each sample is
first scaled: forces by ``s`` (the largest finite ``|bound|``, else the
minimum 2-norm force), torques by ``s max|J|``, so that Clarabel's absolute
tolerances mean the same on the paper's joint (510 N, 0.03 m) as on unit data.
Stages (the problem of :mod:`allocation.problem`):

1. (saturated samples only) least weighted squared torque error ``|| P (J^T f - tau) ||_2`` over the
   box and the preload (whose force is first made reachable in the box,
   :func:`allocation.problem.reachable_preload`, a separable maximum). The
   attained torque ``tau* = J^T f_1`` is unique (a strictly convex function of
   the torque over the convex set of attainable torques), so the set of
   least-error forces is exactly ``{f in box and preload : J^T f = tau*}``;
2. this is tried first: minimise the norm with ``J^T f = tau`` as an
   equality; Clarabel's verdict (optimal or primal infeasible) is the
   feasible/infeasible verdict (a threshold on stage 1's squared error would
   be accurate only to the square root of its gap). Saturated: ``tau*`` lies on the
   boundary of the attainable set, where that preimage is generically a single
   point (and degenerate data, such as the paper's ``j1 = 0``, leave a face);
   an interior point cannot solve an equality whose feasible set has no
   interior in the box, so the norm is minimised with
   ``|J^T f - tau*| <= BAND (1 + |tau*|)`` per axis. Where the preimage is a
   point, the band moves ``f`` by about ``BAND / sigma``, far below the
   agreement asked (1e-6);
3. for the infinity- and 1-norm with an attainable torque, the least 2-norm
   forces whose norm is within ``NORM_SLACK`` (relative) of the optimum (ties,
   as everywhere here).

Nothing here uses the fast solvers' answers: the numbers are Clarabel's, at
tolerances ``CLARABEL_SETTINGS`` close to round-off (the scaled problems make
them attainable), except that a saturated sample whose stage-1 active set makes
the least-error point unique gets that point recomputed exactly on the active
set (from this sample's data and Clarabel's multipliers alone). Statuses are judged by
:mod:`hinfdesign.solver_status`: accepted passes; accepted with a note
(``optimal_inaccurate``) passes only where its point's constraints are checked
directly; infeasible is stage 2's verdict; anything else raises
:class:`~hinfdesign.errors.SolverError` with that status.
"""

from __future__ import annotations

from dataclasses import dataclass
import warnings

import numpy as np

from hinfdesign.errors import SolverError
from hinfdesign.solver_status import is_accepted, is_infeasible

from allocation.problem import AllocationProblem, reachable_preload

__all__ = ["ReferenceSolution", "solve_reference", "BAND", "NORM_SLACK", "CLARABEL_SETTINGS"]

# Half-width of the torque band of a saturated stage 2 (relative to 1 + |tau*|, scaled units):
# above stage 1's torque accuracy (~1e-11 at these tolerances), so the band is never empty.
BAND = 1e-10
# Slack on the optimal LP norm in the tie-break stage (relative).
NORM_SLACK = 1e-10
# Interior-point tolerances near round-off on the scaled problems (Clarabel's defaults are 1e-8):
# the optimum is then accurate to ~1e-10 relative, 1e4 below the agreement asked of the fast solvers.
CLARABEL_SETTINGS = {"tol_gap_abs": 1e-12, "tol_gap_rel": 1e-12, "tol_feas": 1e-12, "tol_ktratio": 1e-9,
                     "max_iter": 500}
THIN_SETTINGS = {"tol_gap_abs": 1e-9, "tol_gap_rel": 1e-9, "tol_feas": 1e-10, "tol_ktratio": 1e-7,
                 "max_iter": 500}

# The tie-break's feasible set is thin (the norm within NORM_SLACK of its optimum), so Clarabel
# sometimes stops at optimal_inaccurate; its point is accepted if it meets every constraint of the
# tie-break to this (scaled units, i.e. relative to the largest bound): 1e3 below the agreement asked.
VERIFY_TOL = 1e-9
# A stage-1 multiplier above this (relative to the largest) marks its constraint active on every optimum.
ACTIVE_DUAL = 1e-6
# Rank decisions of the polish (relative to the largest entry).
RANK_REL = 1e-9
# The polished point may leave the (scaled) box by this much, the IPM's feasibility scale, before being clipped.
POLISH_SLACK = 1e-8

_CACHE: dict = {}


def _null_basis(A: np.ndarray, m: int) -> np.ndarray:
    if A.shape[0] == 0:
        return np.eye(m)
    _, sv, vt = np.linalg.svd(A)
    rank = int(np.sum(sv > RANK_REL * sv[0]))
    return vt[rank:].T


@dataclass(frozen=True)
class ReferenceSolution:
    """The reference allocator's answer for every sample.

    Attributes
    ----------
    forces : numpy.ndarray
        Forces ``(N, m)``, clipped to the box.
    saturated : numpy.ndarray
        ``(N,)`` bool: the torque is out of reach (stage 2 was infeasible; stage 1 gave the forces).
    """

    forces: np.ndarray
    saturated: np.ndarray


def solve_reference(problem: AllocationProblem) -> ReferenceSolution:
    """Solve every sample of ``problem`` by the stages of the module docstring, one cvxpy re-solve each.

    Parameters
    ----------
    problem : AllocationProblem
        A validated allocation problem.

    Returns
    -------
    ReferenceSolution

    Raises
    ------
    SolverError
        Clarabel's status was not accepted (``status`` is cvxpy's; see the module docstring).
    """
    preload = reachable_preload(problem)
    forces = np.empty((problem.size, problem.m))
    short = np.zeros(problem.size, dtype=bool)
    for k in range(problem.size):
        forces[k], short[k] = _solve_one(problem, k, None if preload is None else preload[k])
    return ReferenceSolution(forces=np.clip(forces, problem.fmin, problem.fmax), saturated=short)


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


def _scales(problem: AllocationProblem, k: int):
    """Force scale ``s`` and torque scale ``s max|J|`` of sample ``k``."""
    bounds = np.abs(np.r_[problem.fmin[k], problem.fmax[k]])
    bounds = bounds[np.isfinite(bounds) & (bounds > 0)]
    J = problem.J[k]
    if bounds.size:
        s = float(bounds.max())
    else:  # no limits: the size of the minimum 2-norm forces
        s = float(np.linalg.norm(np.linalg.lstsq(J.T, problem.tau[k], rcond=None)[0])) or 1.0
    return s, s * float(np.max(np.abs(J)))


class _Stages:
    def __init__(self, problem: AllocationProblem, lo_fin, hi_fin, with_preload: bool):
        import cvxpy as cp

        m, n = problem.m, problem.n
        self.cp = cp
        x = cp.Variable(m)                    # scaled forces f / s
        self.J = cp.Parameter((m, n))         # s J / t
        self.PJ = cp.Parameter((m, n))        # s J diag(priority) / t: keeps the error DPP
        self.Ptau = cp.Parameter(n)
        self.target = cp.Parameter(n)
        self.band = cp.Parameter(nonneg=True)
        self.lo = cp.Parameter(int(lo_fin.sum()))
        self.hi = cp.Parameter(int(hi_fin.sum()))
        base = []
        self.lo_idx, self.hi_idx = np.flatnonzero(lo_fin), np.flatnonzero(hi_fin)
        self.lo_con = self.hi_con = self.pre_con = None
        if lo_fin.any():
            self.lo_con = x[self.lo_idx] >= self.lo
            base.append(self.lo_con)
        if hi_fin.any():
            self.hi_con = x[self.hi_idx] <= self.hi
            base.append(self.hi_con)
        if with_preload:
            self.d = cp.Parameter(m)
            self.F = cp.Parameter()
            self.pre_con = self.d @ x == self.F if problem.preload_exact else self.d @ x >= self.F
            base.append(self.pre_con)
        torque = self.J.T @ x
        exact = [torque == self.target]
        banded = [torque - self.target <= self.band, self.target - torque <= self.band]
        if problem.norm == "2":
            self.L = cp.Parameter((m, m))     # W = L L^T
            norm = cp.sum_squares(self.L.T @ x)
        else:
            self.w = cp.Parameter(m, pos=True)
            norm = (cp.norm_inf if problem.norm == "inf" else cp.norm1)(cp.multiply(self.w, x))
        self.x = x
        self.error = cp.Problem(cp.Minimize(cp.sum_squares(self.PJ.T @ x - self.Ptau)), base)
        self.exact = cp.Problem(cp.Minimize(norm), base + exact)
        self.banded = cp.Problem(cp.Minimize(norm), base + banded)
        self.tie = None
        if problem.norm != "2":
            self.level = cp.Parameter(nonneg=True)
            self.tie = cp.Problem(cp.Minimize(cp.sum_squares(x)), base + exact + [norm <= self.level])

    def solve(self, problem: AllocationProblem, k: int, preload, lo_fin, hi_fin):
        s, t = _scales(problem, k)
        J, tau = problem.J[k] * (s / t), problem.tau[k] / t
        prio = np.ones(problem.n) if problem.priority is None else problem.priority
        self.J.value, self.PJ.value, self.Ptau.value = J, J * prio, tau * prio
        if lo_fin.any():
            self.lo.value = problem.fmin[k][lo_fin] / s
        if hi_fin.any():
            self.hi.value = problem.fmax[k][hi_fin] / s
        if preload is not None:
            self.d.value, self.F.value = problem.preload_direction[k], preload / s
        w = problem.weights
        if problem.norm == "2":
            self.L.value = np.eye(problem.m) if w is None else (np.diag(np.sqrt(w)) if w.ndim == 1
                                                                 else np.linalg.cholesky(w))
        else:
            self.w.value = np.ones(problem.m) if w is None else w
        self.target.value = tau
        if self._run(self.exact, "least norm", allow_infeasible=True):
            if self.tie is not None:
                best = float(self.exact.value)
                self.level.value = best * (1.0 + NORM_SLACK) + NORM_SLACK * np.max(np.abs(self.x.value))
                self._run(self.tie, "least 2-norm among the optimal forces", THIN_SETTINGS,
                          verify=lambda: self._verify_tie(problem, k, s, lo_fin, hi_fin))
            return s * self.x.value, False
        self._run(self.error, "least torque error")
        polished = self._polish(J, tau, prio, problem.fmin[k] / s, problem.fmax[k] / s)
        if polished is not None:
            return s * polished, True
        self.target.value = J.T @ self.x.value
        self.band.value = BAND * (1.0 + np.max(np.abs(self.target.value)))
        self._run(self.banded, "least norm at the attainable torque", THIN_SETTINGS)
        return s * self.x.value, True

    def _polish(self, J, tau, prio, lo, hi):
        """Stage 1's point recomputed exactly on stage 1's own active set, where that set makes it unique.

        Complementary slackness: every least-error point satisfies, with
        equality, each constraint whose stage-1 multiplier is positive
        (``ACTIVE_DUAL`` relative to the largest). With ``A x = b`` those
        equalities, ``x = x0 + N z`` (``N`` a basis of ``null(A)``) and the
        error ``|| P (J^T (x0 + N z) - tau) ||`` is a least-squares problem in
        ``z``; if ``J^T N`` has full column rank its solution, hence the
        least-error point, is unique and is stage 2's answer too (for every
        norm). Returns ``None`` otherwise (a face of least-error points, as with
        the paper's ``j1 = 0``: stage 2 decides) or if the recomputed point
        leaves the box or the preload by more than ``POLISH_SLACK``.
        Uses nothing but this sample's data and Clarabel's multipliers.
        """
        m = J.shape[0]
        rows, rhs, duals = [], [], []
        for con, idx, bound, sign in ((self.lo_con, self.lo_idx, lo, -1.0), (self.hi_con, self.hi_idx, hi, 1.0)):
            if con is not None:
                for i, y in zip(idx, np.atleast_1d(con.dual_value)):
                    rows.append(np.eye(m)[i]), rhs.append(bound[i]), duals.append(abs(float(y)))
        if self.pre_con is not None:
            rows.append(self.d.value), rhs.append(float(self.F.value))
            duals.append(abs(float(self.pre_con.dual_value)))
        duals = np.asarray(duals)
        keep = duals > ACTIVE_DUAL * max(duals.max(initial=0.0), np.finfo(float).tiny)
        A, b = np.reshape(np.asarray(rows)[keep] if keep.any() else np.zeros((0, m)), (-1, m)), np.asarray(rhs)[keep]
        x0 = np.linalg.lstsq(A, b, rcond=None)[0] if len(b) else np.zeros(m)
        basis = _null_basis(A, m)
        if basis.shape[1]:
            G = (J * prio).T @ basis                                   # (n, free)
            if np.linalg.matrix_rank(G, tol=RANK_REL * max(np.abs(G).max(), 1.0)) < basis.shape[1]:
                return None
            x0 = x0 + basis @ np.linalg.lstsq(G, prio * (tau - J.T @ x0), rcond=None)[0]
        slack = POLISH_SLACK * (1.0 + np.abs(np.r_[lo, hi][np.isfinite(np.r_[lo, hi])]).max(initial=0.0))
        if np.any(x0 < lo - slack) or np.any(x0 > hi + slack):
            return None
        if self.pre_con is not None:
            gap = float(self.d.value @ x0 - self.F.value)
            if gap < -slack or (self.pre_con.__class__.__name__ == "Equality" and abs(gap) > slack):
                return None
        return np.clip(x0, lo, hi)

    def _verify_tie(self, problem: AllocationProblem, k: int, s: float, lo_fin, hi_fin) -> bool:
        """The tie-break's point meets the torque, box, preload and norm level to ``VERIFY_TOL`` (scaled)."""
        x = self.x.value
        if x is None:
            return False
        gaps = [np.abs(self.J.value.T @ x - self.target.value),
                problem.fmin[k][lo_fin] / s - x[lo_fin], x[hi_fin] - problem.fmax[k][hi_fin] / s]
        if self.pre_con is not None:
            gap = float(self.d.value @ x - self.F.value)
            gaps.append([abs(gap) if problem.preload_exact else -gap])
        w = self.w.value
        norm = np.max(w * np.abs(x)) if problem.norm == "inf" else np.sum(w * np.abs(x))
        gaps.append([norm - self.level.value])
        return max(float(np.max(g, initial=-np.inf)) for g in gaps) <= VERIFY_TOL

    def _run(self, prob, stage, settings=CLARABEL_SETTINGS, allow_infeasible=False, verify=None):
        """Solve; True if optimal, False if infeasible and ``allow_infeasible``; else SolverError.

        ``verify``, if given, is asked whether an ``optimal_inaccurate`` point
        is acceptable all the same (its constraints checked directly).
        """
        try:
            with warnings.catch_warnings():  # the status is judged below: cvxpy's warning about it is noise
                warnings.filterwarnings("ignore", message="Solution may be inaccurate", category=UserWarning)
                prob.solve(solver=self.cp.CLARABEL, **settings)
        except self.cp.error.SolverError as exc:
            raise SolverError(f"Clarabel failed on an allocation ({stage}): {exc}", solver="clarabel",
                              status="solver_error") from None
        if is_accepted(prob.status, strict=True):
            return True
        if verify is not None and is_accepted(prob.status) and verify():
            return True
        if allow_infeasible and is_infeasible(prob.status):
            return False
        raise SolverError(f"Clarabel did not solve an allocation ({stage})", solver="clarabel",
                              status=str(prob.status))
