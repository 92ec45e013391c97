"""``allocate``: one entry point over the solver ladder.

``method="auto"`` picks the fastest exact path that applies:

1. ``"closed_form"`` -- no limits and no preload: Eq. 8 (weighted, any n),
   Eq. 9 and the 1-norm form for ``n = 1`` (:mod:`allocation.closed_forms`);
2. ``"nullspace"`` -- ``m = n + 1``: the exact vectorised solver
   (:mod:`allocation.solvers.nullspace`); samples it leaves (saturated with
   ``n >= 2`` or with a minimum preload) go to DAQP, and ``method`` then reads
   ``"nullspace+daqp"``;
3. ``"daqp"`` -- anything else (:mod:`allocation.solvers.dense`);
4. ``"cvxpy"`` -- the Clarabel reference (:mod:`allocation.solvers.reference`),
   only on request.

Every path solves the problem in the unit-sized, power-of-two scaled units of
:mod:`allocation.scaling` (a batch of the paper's two-actuator joint with a
common box is validated in one pass and solved in its own units where that is
bit-for-bit the same, :mod:`allocation.two_actuator_batch`), so that the solvers' tolerances mean the same for a
Jacobian in metres, in millimetres or at 1e200; a sample DAQP fails on (an
iteration limit on badly conditioned data) is answered by the Clarabel
reference, and ``method`` then ends in ``"+clarabel"``.

The lexicographic problem every path solves is stated in
:mod:`allocation.problem`.
"""

from __future__ import annotations

import numpy as np

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.validation import require_choice

from allocation import closed_forms
from allocation.problem import AllocationProblem, AllocationResult, build_problem
from allocation.scaling import row_max_abs, sample_torque, scale_problem
from allocation.two_actuator_batch import allocate_two_actuator_batch

__all__ = ["allocate", "METHODS", "SATURATION_TOL", "closed_form_applies"]

METHODS = ("auto", "closed_form", "nullspace", "daqp", "cvxpy")
# A torque error above SATURATION_TOL (1 + max|tau|), or a preload short by
# SATURATION_TOL (1 + |F|), is reported as saturated. Every solver is accurate
# to about 1e-10 relative, so this only flags real shortfalls.
SATURATION_TOL = 1e-7
# A force within this (relative to 1 + |bound|) of a bound is reported active.
ACTIVE_TOL = 1e-9


def allocate(J, tau, *, batch=None, norm="2", fmin=None, fmax=None, preload=None, weights=None, priority=None,
             previous=None, rate_limit=None, dt=None, method="auto") -> AllocationResult:
    """Actuator forces producing the joint torques ``tau = J^T f`` (Eq. 6) under limits.

    Parameters
    ----------
    J : array_like, shape (m,), (m, n), (N, m) or (N, m, n)
        Jacobian(s) ``rho_dot = J gamma_dot`` (Eq. 5; Eq. 7 for the paper's joint).
    tau : array_like, shape (), (n,), (N,) or (N, n)
        Demanded joint torque(s).
    batch : bool, optional
        Whether the first axis of ``J`` and ``tau`` is a batch of problems:
        ``True`` reads ``J (N, m)`` / ``(N, m, n)`` with ``tau (N,)`` / ``(N, n)``,
        ``False`` reads ``J (m,)`` / ``(m, n)`` with ``tau ()`` / ``(n,)``. ``None``
        infers it where the shapes allow one reading only; a square 2-D ``J``
        with ``tau`` of its length (two samples of a two-actuator joint, or one
        two-torque problem) is then refused, so pass ``batch`` wherever the batch
        size varies (trajectories, chunks). :mod:`allocation.problem` states
        the shapes.
    norm : {"2", "inf", "1"}
        Objective: least (weighted) 2-norm (Eq. 8), infinity-norm (Eq. 9) or 1-norm.
    fmin, fmax : scalar or array_like (m,) or (N, m), optional
        Force limits in N (the paper's actuators reach 510 N); ``+-inf`` allowed.
    preload : float, array_like (N,) or :class:`~allocation.problem.Preload`, optional
        Minimum internal force ``n^T f >= F`` along Eq. 10's ``n`` (``m = n + 1``),
        or exact / along a given direction with ``Preload``.
    weights : array_like (m,) or (m, m), optional
        Positive weights of the norm (a positive definite ``W`` for the 2-norm).
    priority : array_like (n,), optional
        Positive weight of each torque axis in the error minimised when saturated.
    previous, rate_limit, dt : optional
        Previous forces, rate limits in N/s and time step in s: the box becomes
        ``[max(fmin, previous - rate dt), min(fmax, previous + rate dt)]``.
    method : {"auto", "closed_form", "nullspace", "daqp", "cvxpy"}

    Returns
    -------
    AllocationResult
        Forces, achieved torque and its error, ``saturated``, active bounds, the
        achieved preload and the solver that answered.

    Raises
    ------
    InvalidArgumentError
        Mismatched or ambiguous shapes, NaN, a rank-deficient ``J^T``, ``fmin > fmax``,
        non-positive weights, or a method that does not apply.
    SolverError
        A numerical solver failed; carries its status.
    """
    method = require_choice("method", method, METHODS)
    bulk = allocate_two_actuator_batch(J, tau, batch=batch, norm=norm, fmin=fmin, fmax=fmax, method=method,
                                       others=(preload, weights, priority, previous, rate_limit, dt),
                                       saturation_tol=SATURATION_TOL, active_tol=ACTIVE_TOL)
    if bulk is not None:
        return bulk
    problem = build_problem(J, tau, batch=batch, norm=norm, fmin=fmin, fmax=fmax, preload=preload, weights=weights,
                            priority=priority, previous=previous, rate_limit=rate_limit, dt=dt)
    return solve_problem(problem, method=method)


def closed_form_applies(problem: AllocationProblem) -> bool:
    """Whether a closed form solves ``problem``: no limits, no preload, and a closed form for this norm.

    Parameters
    ----------
    problem : AllocationProblem
        A validated problem.

    Returns
    -------
    bool
        True for the 2-norm, and for the infinity- and 1-norm with ``n = 1`` and diagonal (or no) weights.
    """
    if problem.has_limits or problem.has_preload:
        return False
    return problem.norm == "2" or (problem.n == 1 and (problem.weights is None or problem.weights.ndim == 1))


def solve_problem(problem: AllocationProblem, *, method: str = "auto") -> AllocationResult:
    """Solve a validated problem with ``method`` in scaled units (:mod:`allocation.scaling`) and assemble the result.

    Parameters
    ----------
    problem : AllocationProblem
        From :func:`allocation.problem.build_problem`.
    method : {"auto", "closed_form", "nullspace", "daqp", "cvxpy"}
        The rung of the ladder (module docstring); ``"auto"`` picks the fastest exact one.

    Returns
    -------
    AllocationResult

    Raises
    ------
    InvalidArgumentError
        A method that does not apply, or (``tau``) forces beyond the float range.
    SolverError
        A numerical solver failed; carries its status.
    """
    if method == "auto":
        method = ("closed_form" if closed_form_applies(problem)
                  else "nullspace" if problem.m == problem.n + 1 else "daqp")
    if method == "closed_form" and not closed_form_applies(problem):
        raise InvalidArgumentError("method", method, "used without limits or preload, and for the inf- or "
                                                     "1-norm with n = 1 and diagonal weights")
    scaled, force_scale, j_max = scale_problem(problem)
    forces, label = _solve_scaled(scaled, method)
    with np.errstate(over="ignore", invalid="ignore"):
        forces = forces * force_scale[:, None]
    if not np.isfinite(forces).all():
        k = int(np.argmax(~np.isfinite(forces).all(axis=1)))
        raise InvalidArgumentError("tau", sample_torque(problem, k),
                                   f"torques whose forces fit in a float (|f| <= {np.finfo(float).max:.3g} N); "
                                   f"sample {k} needs more on an actuator without a limit")
    return finish(problem, forces, label, force_scale=force_scale, torque_scale=force_scale * j_max)


def _solve_scaled(problem: AllocationProblem, method: str) -> tuple[np.ndarray, str]:
    """Forces ``(N, m)`` of a scaled problem by ``method``, and the label of the solver(s) that answered."""
    if method == "closed_form":
        return _closed_form(problem), "closed_form"
    if method == "nullspace":
        from allocation.solvers.nullspace import solve_nullspace

        sol = solve_nullspace(problem)
        forces, label = sol.forces, "nullspace"
        if not np.all(sol.solved):
            from allocation.solvers.dense import solve_dense_or_reference

            rest = ~sol.solved
            forces = forces.copy()
            forces[rest], fallback = solve_dense_or_reference(problem.subset(rest))
            label = "nullspace+daqp" + ("+clarabel" if fallback else "")
        return forces, label
    if method == "daqp":
        from allocation.solvers.dense import solve_dense_or_reference

        forces, fallback = solve_dense_or_reference(problem)
        return forces, "daqp" + ("+clarabel" if fallback else "")
    from allocation.solvers.reference import solve_reference

    return solve_reference(problem).forces, "cvxpy/clarabel"


def _closed_form(problem: AllocationProblem) -> np.ndarray:
    J, tau, w = problem.J, problem.tau, problem.weights
    if problem.norm == "2":
        if problem.n == 1 and w is None:
            return closed_forms.min_two_norm_forces(J[:, :, 0], tau[:, 0])
        return closed_forms.weighted_two_norm_forces(J, tau, weights=w)
    scale = np.ones(problem.m) if w is None else w
    # weighted norms: g = w f turns them into the unweighted ones with J / w
    form = closed_forms.min_inf_norm_forces if problem.norm == "inf" else closed_forms.min_one_norm_forces
    return form(J[:, :, 0] / scale, tau[:, 0]) / scale


def finish(problem: AllocationProblem, forces: np.ndarray, method: str, status: str = "optimal", *,
           force_scale: np.ndarray | None = None, torque_scale: np.ndarray | None = None) -> AllocationResult:
    """Achieved torque, error, saturation, active bounds and preload of ``forces``.

    The tolerances ``SATURATION_TOL`` and ``ACTIVE_TOL`` are relative to ``1 + |x|`` in units
    of ``force_scale`` and ``torque_scale`` (those of :mod:`allocation.scaling`: the force
    scale and it times max|J|); without them, in the problem's own units.

    Parameters
    ----------
    problem : AllocationProblem
        The problem the forces solve.
    forces : numpy.ndarray, shape (N, m)
        The solver's forces.
    method : str
        The solver's name, recorded in the result.
    status : str, optional
        The solver's status, recorded in the result.
    force_scale, torque_scale : numpy.ndarray, shape (N,), optional
        Units of the tolerances.

    Returns
    -------
    AllocationResult
        Unbatched (one sample) when the problem was.
    """
    s_f = np.ones(problem.size) if force_scale is None else force_scale
    s_t = np.ones(problem.size) if torque_scale is None else torque_scale
    torque = np.einsum("kij,ki->kj", problem.J, forces)
    error = torque - problem.tau
    scale = s_t + row_max_abs(problem.tau)
    saturated = row_max_abs(error) > SATURATION_TOL * scale
    active = np.zeros(forces.shape, dtype=np.int8)
    f_unit = s_f[:, None]
    with np.errstate(invalid="ignore"):  # -inf + inf where a bound is absent: NaN, never active
        active[forces <= problem.fmin + ACTIVE_TOL * (f_unit + np.abs(problem.fmin))] = -1
        active[forces >= problem.fmax - ACTIVE_TOL * (f_unit + np.abs(problem.fmax))] = 1
    achieved = met = None
    if problem.has_preload:
        achieved = np.einsum("ki,ki->k", problem.preload_direction, forces)
        want, slack = problem.preload_force, SATURATION_TOL * (s_f + np.abs(problem.preload_force))
        met = np.abs(achieved - want) <= slack if problem.preload_exact else achieved >= want - slack
        saturated = saturated | ~met
    if not problem.batched:
        forces, active, saturated = forces[0], active[0], bool(saturated[0])
        torque, error = torque.reshape(problem.tau_shape), error.reshape(problem.tau_shape)
        if achieved is not None:
            achieved, met = float(achieved[0]), bool(met[0])
    else:
        torque, error = torque.reshape(problem.tau_shape), error.reshape(problem.tau_shape)
    return AllocationResult(forces=forces, torque=torque, torque_error=error, saturated=saturated, active=active,
                            method=method, norm=problem.norm, preload=achieved, preload_met=met, status=status)
