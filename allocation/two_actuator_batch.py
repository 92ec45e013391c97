r"""The paper's joint in bulk: a batch of two-actuator problems with a common box, validated in one pass.

``allocate(J (N, 2), tau (N,), batch=True, fmin=a, fmax=b)`` with scalar limits
and the least 2-norm (the Monte Carlo, simulation and benchmark case) is solved
here without building the general :class:`~allocation.problem.AllocationProblem`
copies. The checks of :func:`~allocation.problem.build_problem` are made once
over the batch, on reductions rather than per row: the largest arm
``|J|_max = max(|j1|, |j2|)`` of every sample, whose smallest value must be
positive (``J^T`` of full rank) and whose extremes must be finite (NaN and inf
propagate through ``max`` and ``min``), the largest ``|tau|``, and the smaller arm
of each sample against the round-off rule of
:func:`~allocation.scaling.zero_roundoff_arms`.

The solver is :func:`allocation.solvers.nullspace.solve_nullspace`, on the data
as given. :mod:`allocation.scaling` would divide every sample by powers of two
first; for this closed form that changes no bit of the forces (every operation
of ``_two_actuators`` is a product, quotient, sum or clamp of homogeneous
terms, so an exact power-of-two change of units commutes with its rounding)
unless an intermediate leaves the normal float range. Data within
:data:`SAFE_EXPONENT` binary orders of one keep every intermediate normal
(``|J|^2`` and ``tau / |J|^2`` within 2^(+-3 SAFE_EXPONENT)), so this path takes only
such data; anything else, and every other option, returns ``None`` and takes the
general path. Saturation and active bounds are then judged exactly as
:func:`allocation.ladder.finish` judges them, in the units of the scaled problem
(with a common box its force unit ``s_F`` is one number).
"""

from __future__ import annotations

import math

import numpy as np

from allocation.problem import AllocationProblem, AllocationResult
from allocation.scaling import ARM_ROUNDOFF

__all__ = ["SAFE_EXPONENT", "allocate_two_actuator_batch"]

#: Data whose magnitudes lie in [2^-SAFE_EXPONENT, 2^SAFE_EXPONENT] (module docstring); 3 x 300 < 1022, the
#: exponent range of a normal double.
SAFE_EXPONENT = 300
_SAFE_HIGH = math.ldexp(1.0, SAFE_EXPONENT)
_SAFE_LOW = math.ldexp(1.0, -SAFE_EXPONENT)


def _scalar_bound(value, default: float) -> float | None:
    """A scalar limit as a float (``default`` when absent); None for anything else (the general path judges it)."""
    if value is None:
        return default
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        return None
    out = float(value)
    return None if math.isnan(out) or out == -default else out


def _in_safe_range(magnitude: float) -> bool:
    return magnitude == 0.0 or _SAFE_LOW <= magnitude <= _SAFE_HIGH


def allocate_two_actuator_batch(J, tau, *, batch, norm, fmin, fmax, method, others, saturation_tol: float,
                                active_tol: float) -> AllocationResult | None:
    """The result of ``allocate`` for a two-actuator batch with a common box, or None where it does not apply.

    Parameters
    ----------
    J, tau, batch, norm, fmin, fmax, method
        As :func:`allocation.allocate`.
    others : tuple
        The remaining options of :func:`allocation.allocate` (preload, weights, priority, previous,
        rate limit, time step): this path applies only when all are None.
    saturation_tol, active_tol : float
        :data:`allocation.ladder.SATURATION_TOL` and :data:`~allocation.ladder.ACTIVE_TOL`.

    Returns
    -------
    AllocationResult or None
        None when any condition of the module docstring fails; the general path then answers (and refuses
        what is invalid, with its own messages).
    """
    if batch is not True or str(norm) != "2" or method not in ("auto", "nullspace") or \
            any(o is not None for o in others):
        return None
    if not (isinstance(J, np.ndarray) and isinstance(tau, np.ndarray) and J.dtype == np.float64
            and tau.dtype == np.float64 and J.ndim == 2 and J.shape[1] == 2 and tau.shape == (J.shape[0],)
            and J.shape[0] > 0):
        return None
    lo, hi = _scalar_bound(fmin, -math.inf), _scalar_bound(fmax, math.inf)
    if lo is None or hi is None or not lo <= hi:
        return None
    finite = [abs(b) for b in (lo, hi) if math.isfinite(b)]
    if not finite or not all(_in_safe_range(b) for b in finite) or max(finite) == 0.0:
        return None  # no limit: the closed form's path; a zero box or extreme limits: the general path
    j1, j2 = J[:, 0], J[:, 1]
    a1, a2 = np.abs(j1), np.abs(j2)
    j_max = np.maximum(a1, a2)
    low, high = j_max.min(), j_max.max()
    t_abs = np.abs(tau)
    if not (_SAFE_LOW <= low and high <= _SAFE_HIGH and t_abs.max() <= _SAFE_HIGH):
        return None  # NaN, inf, a zero Jacobian or extreme data: the general path refuses or scales it
    np.minimum(a1, a2, out=a1)
    roundoff = a1 <= ARM_ROUNDOFF * j_max
    if roundoff.any():
        J = np.where(np.abs(J) <= (ARM_ROUNDOFF * j_max)[:, None], 0.0, J)   # as zero_roundoff_arms
        j1, j2 = J[:, 0], J[:, 1]
    size = J.shape[0]
    box = (size, 2)
    problem = AllocationProblem(J=J[:, :, None], tau=tau[:, None], norm="2", fmin=np.broadcast_to(lo, box),
                                fmax=np.broadcast_to(hi, box), weights=None, priority=None, preload_force=None,
                                preload_direction=None, preload_exact=False, batched=True, tau_shape=tau.shape,
                                force_shape=box)
    from allocation.solvers.nullspace import solve_nullspace

    forces = solve_nullspace(problem).forces
    return _finish(forces, j1, j2, tau, t_abs, j_max, lo, hi, saturation_tol=saturation_tol, active_tol=active_tol)


def _finish(forces, j1, j2, tau, t_abs, j_max, lo, hi, *, saturation_tol, active_tol) -> AllocationResult:
    """:func:`allocation.ladder.finish` for this batch: the same tolerances, with one force unit ``s_F``."""
    f1, f2 = forces[:, 0], forces[:, 1]
    torque = j1 * f1
    torque += j2 * f2
    error = torque - tau
    s_f = math.ldexp(1.0, min(math.frexp(max(abs(b) for b in (lo, hi) if math.isfinite(b)))[1], 1023))
    threshold = j_max * s_f                          # the torque unit s_F max|J_k| of the scaled problem
    threshold += t_abs
    threshold *= saturation_tol
    saturated = np.abs(error) > threshold
    # an absent bound gives -inf + inf = NaN, which no force reaches: never active
    at_low = lo + active_tol * (s_f + abs(lo))
    at_high = hi - active_tol * (s_f + abs(hi))
    active = (forces >= at_high).view(np.int8)
    active -= (forces <= at_low).view(np.int8)
    return AllocationResult(forces=forces, torque=torque, torque_error=error, saturated=saturated, active=active,
                            method="nullspace", norm="2")
