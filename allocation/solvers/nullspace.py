"""Exact vectorised allocation for a one-dimensional nullspace (``m = n + 1``).

Every ``f`` with ``J^T f = tau`` is ``f = p + alpha n`` with ``p`` the minimum
2-norm forces (Eq. 8) and ``n`` the unit nullspace vector (Eq. 10 for the
paper's joint). Each box limit and the preload bound ``alpha`` to an interval
``[lo, hi]``; the torque is attainable iff it is not empty. Over it:

- 2-norm ``f^T W f`` is a parabola in ``alpha``: the optimum is a clamp;
- infinity- and 1-norm are convex and piecewise linear in ``alpha``: the
  optimum is among their breakpoints and ``lo``, ``hi``; ties (a flat piece)
  go to the least 2-norm point, a clamp of ``alpha = 0`` (``p`` is orthogonal
  to ``n``).

When the interval is empty and ``n = 1`` (``m = 2``), the closest attainable
torque is ``tau* = clamp(tau, tau_lo, tau_hi)``, with ``tau_lo, tau_hi`` the
extremes of ``J^T f`` over the box (a box vertex, ``sum_i max(j_i fmin_i,
j_i fmax_i)``) or, with an exact preload, over the segment ``alpha = F``; the
forces are then the norm-optimal ones producing ``tau*``. Saturated samples
with ``n >= 2``, or with a minimum preload, are left for the general solver
(``solved`` is false there): no per-sample loop here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hinfdesign.errors import InvalidArgumentError

from allocation.closed_forms import nullspace_direction
from allocation.problem import AllocationProblem, reachable_preload

__all__ = ["NullspaceSolution", "solve_nullspace"]

# Two values of a piecewise-linear norm closer than this (relative) are a tie.
_TIE_REL = 1e-12


@dataclass(frozen=True)
class NullspaceSolution:
    """Forces ``(N, m)`` and where they are final (``solved``); the rest needs the general solver."""

    forces: np.ndarray
    solved: np.ndarray

    def __str__(self) -> str:
        return f"NullspaceSolution({int(self.solved.sum())} of {self.solved.size} solved)"


def solve_nullspace(problem: AllocationProblem) -> NullspaceSolution:
    """Solve every sample of ``problem`` (``m = n + 1``) exactly where the answer is a clamp or a breakpoint.

    Parameters
    ----------
    problem : AllocationProblem
        A validated problem with ``m = n + 1``.

    Returns
    -------
    NullspaceSolution
        Forces, and where they are final; the rest goes to :func:`allocation.solvers.dense.solve_dense`.
    """
    if problem.m != problem.n + 1:
        raise InvalidArgumentError("method", "nullspace", f"used with m = n + 1 actuators, got m={problem.m}, "
                                                          f"n={problem.n}")
    if problem.m == 2 and problem.norm == "2" and problem.weights is None and not problem.has_preload:
        return NullspaceSolution(forces=_two_actuators(problem), solved=np.ones(problem.size, dtype=bool))
    J = problem.J
    null = _null(J)
    preload = reachable_preload(problem)
    f, feasible = _forces_for_torque(problem, J, problem.tau, null, preload, collapse=False)
    solved = feasible.copy()
    if problem.n == 1 and not (problem.has_preload and not problem.preload_exact):
        short = ~feasible
        if np.any(short):
            sub = problem.subset(short)
            sub_null = null[short]
            sub_pre = None if preload is None else preload[short]
            target = _closest_torque(sub, sub_null, sub_pre)
            f[short], _ = _forces_for_torque(sub, sub.J, target, sub_null, sub_pre, collapse=True)
            solved[:] = True
    return NullspaceSolution(forces=np.clip(f, problem.fmin, problem.fmax), solved=solved)


def _two_actuators(problem: AllocationProblem) -> np.ndarray:
    """Least 2-norm forces for ``m = 2``, ``n = 1`` without preload, on 1-D arrays (the paper's joint).

    The same method as the general path, written out: ``tau* = clamp(tau,
    tau_lo, tau_hi)`` (``tau* = tau`` when attainable), ``f = p + u [j2, -j1]``
    with ``p = J tau* / ||J||^2``, and ``u`` the clamp of 0 (``p`` is orthogonal
    to the nullspace) to the interval the box allows; at a saturated ``tau*``
    that interval is a point up to round-off, and its midpoint is taken.
    """
    j1, j2 = problem.J[:, 0, 0], problem.J[:, 1, 0]
    lo1, lo2, hi1, hi2 = problem.fmin[:, 0], problem.fmin[:, 1], problem.fmax[:, 0], problem.fmax[:, 1]
    with np.errstate(invalid="ignore"):  # 0 * inf where a bound is absent and j_i = 0: that term is 0
        terms = [np.where(j1 > 0, j1 * hi1, j1 * lo1), np.where(j2 > 0, j2 * hi2, j2 * lo2),
                 np.where(j1 > 0, j1 * lo1, j1 * hi1), np.where(j2 > 0, j2 * lo2, j2 * hi2)]
    for term in terms:
        term[np.isnan(term)] = 0.0
    t_hi, t_lo = terms[0] + terms[1], terms[2] + terms[3]
    scale = np.clip(problem.tau[:, 0], t_lo, t_hi)
    scale /= j1 * j1 + j2 * j2
    p1, p2 = j1 * scale, j2 * scale
    low1, high1 = _step_interval(p1, j2, lo1, hi1)
    low2, high2 = _step_interval(p2, -j1, lo2, hi2)
    low, high = np.maximum(low1, low2), np.minimum(high1, high2)
    u = np.minimum(np.maximum(0.0, low), high)
    empty = low > high
    if np.any(empty):
        u[empty] = 0.5 * (low[empty] + high[empty])
    out = np.empty((problem.size, 2))
    np.clip(p1 + u * j2, lo1, hi1, out=out[:, 0])
    np.clip(p2 - u * j1, lo2, hi2, out=out[:, 1])
    return out


def _step_interval(base, step, lower, upper):
    """``[lo, hi]`` of ``u`` with ``lower <= base + u step <= upper`` (1-D arrays).

    ``step = 0`` (the other ``j_i`` is 0) leaves ``u`` free: ``base`` is then
    ``tau* / j_i``, inside the box because ``tau*`` is attainable (a round-off
    outside it is clipped, not reported as an empty interval).
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        a = (lower - base) / step
        b = (upper - base) / step
    low, high = np.minimum(a, b), np.maximum(a, b)
    zero = step == 0
    if np.any(zero):
        low[zero], high[zero] = -np.inf, np.inf
    return low, high


def _null(J: np.ndarray) -> np.ndarray:
    if J.shape[1] == 2:  # [j2, -j1] / ||J||, Eq. 10 as read in closed_forms.preload_direction
        j1, j2 = J[:, 0, 0], J[:, 1, 0]
        norm = np.hypot(j1, j2)
        return np.stack([j2 / norm, -j1 / norm], axis=1)
    return nullspace_direction(J)


def _particular(J: np.ndarray, tau: np.ndarray) -> np.ndarray:
    if J.shape[2] == 1:
        j = J[:, :, 0]
        return j * (tau[:, 0] / np.einsum("ki,ki->k", j, j))[:, None]
    gram = np.einsum("kij,kil->kjl", J, J)
    return np.einsum("kij,kj->ki", J, np.linalg.solve(gram, tau[:, :, None])[:, :, 0])


def _interval(base: np.ndarray, step: np.ndarray, lower: np.ndarray, upper: np.ndarray, *, attainable=False):
    """``[lo, hi]`` of ``x`` with ``lower <= base + x step <= upper`` for every component.

    A component with ``step = 0`` leaves ``x`` free if ``base`` is within its bounds, else empties the
    interval; with ``attainable`` (the torque is known attainable) it always leaves ``x`` free, as
    ``base`` is then within its bounds up to round-off, which the final clip removes (as in
    :func:`_step_interval`).
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        a = (lower - base) / step
        b = (upper - base) / step
    inside = True if attainable else (lower <= base) & (base <= upper)
    low = np.where(step > 0, a, np.where(step < 0, b, np.where(inside, -np.inf, np.inf)))
    high = np.where(step > 0, b, np.where(step < 0, a, np.where(inside, np.inf, -np.inf)))
    return low.max(axis=1), high.min(axis=1)


def _forces_for_torque(problem, J, tau, null, preload, *, collapse):
    p = _particular(J, tau)
    lo, hi = _interval(p, null, problem.fmin, problem.fmax, attainable=collapse)
    if preload is not None:
        # d = +-n, and d^T p = 0, so d^T f = s alpha
        s = np.einsum("ki,ki->k", problem.preload_direction, null)
        a0 = preload / s
        if problem.preload_exact:
            lo, hi = np.maximum(lo, a0), np.minimum(hi, a0)
        else:
            lo, hi = np.where(s > 0, np.maximum(lo, a0), lo), np.where(s < 0, np.minimum(hi, a0), hi)
    feasible = lo <= hi
    if collapse:  # tau* sits on the boundary: the interval is a point up to round-off
        mid = 0.5 * (lo + hi)
        lo, hi = np.where(feasible, lo, mid), np.where(feasible, hi, mid)
    else:  # out of reach: alpha = 0, finite placeholder forces that the caller does not use (``solved``)
        lo, hi = np.where(feasible, lo, 0.0), np.where(feasible, hi, 0.0)
    alpha = _best_alpha(problem, p, null, lo, hi)
    return p + alpha[:, None] * null, feasible


def _best_alpha(problem, p, null, lo, hi):
    w = problem.weights
    if problem.norm == "2":
        if w is None:
            target = np.zeros(p.shape[0])
        elif w.ndim == 1:
            target = -np.einsum("ki,ki->k", w * null, p) / np.einsum("ki,ki->k", w * null, null)
        else:
            wn = null @ w
            target = -np.einsum("ki,ki->k", wn, p) / np.einsum("ki,ki->k", wn, null)
        return np.clip(target, lo, hi)
    c = p if w is None else p * w
    s = null if w is None else null * w
    with np.errstate(divide="ignore", invalid="ignore"):
        if problem.norm == "inf":
            # crossings of +-(c_i + alpha s_i) with +-(c_j + alpha s_j), zeros included (i = j)
            plus = -(c[:, :, None] + c[:, None, :]) / (s[:, :, None] + s[:, None, :])
            minus = -(c[:, :, None] - c[:, None, :]) / (s[:, :, None] - s[:, None, :])
            breaks = np.concatenate([plus.reshape(len(c), -1), minus.reshape(len(c), -1)], axis=1)
        else:
            breaks = -c / s
    cand = np.concatenate([breaks, lo[:, None], hi[:, None]], axis=1)
    fallback = np.clip(0.0, lo, hi)[:, None]
    cand = np.clip(np.where(np.isfinite(cand), cand, fallback), lo[:, None], hi[:, None])
    values = np.abs(c[:, None, :] + cand[:, :, None] * s[:, None, :])
    values = values.max(axis=2) if problem.norm == "inf" else values.sum(axis=2)
    best = values.min(axis=1, keepdims=True)
    tie = values <= best * (1.0 + _TIE_REL) + _TIE_REL * np.abs(c).max(axis=1, keepdims=True)
    a = np.where(tie, cand, np.inf).min(axis=1)
    b = np.where(tie, cand, -np.inf).max(axis=1)
    return np.clip(0.0, a, b)


def _closest_torque(problem, null, preload):
    """``tau*`` nearest to ``tau`` among the torques the box (and an exact preload) allow, ``n = 1``."""
    j = problem.J[:, :, 0]
    tau = problem.tau[:, 0]
    if preload is None:
        with np.errstate(invalid="ignore"):
            hi = np.where(j > 0, j * problem.fmax, np.where(j < 0, j * problem.fmin, 0.0)).sum(axis=1)
            lo = np.where(j > 0, j * problem.fmin, np.where(j < 0, j * problem.fmax, 0.0)).sum(axis=1)
    else:  # exact preload: f = t u + alpha0 n with u = J / ||J||^2, alpha0 fixed (and reachable in the box)
        s = np.einsum("ki,ki->k", problem.preload_direction, null)
        u = j / np.einsum("ki,ki->k", j, j)[:, None]
        lo, hi = _interval((preload / s)[:, None] * null, u, problem.fmin, problem.fmax, attainable=True)
    return np.clip(tau, lo, hi)[:, None]
