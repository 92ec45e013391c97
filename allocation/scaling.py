r"""Per-sample scaling of an allocation problem to unit size, and back.

Every solver of :mod:`allocation.solvers` has tolerances of the form
``tol (1 + |x|)``: meaningful for data of order one, not for a Jacobian in
millimetres (``|J|`` ~ 50) or in metres at 1e200, nor for torques near the
largest float. Each sample ``k`` is therefore solved in the units

    J~ = J / s_J,   f~ = f / s_F,   tau~ = tau / (s_F s_J),   bounds~ = bounds / s_F,   F~ = F / s_F,

with ``s_J`` the power of two just above ``max |J_k|`` and ``s_F`` that just above
the force scale: the largest finite ``|bound|`` or preload, or else
``max |tau_k| / max |J_k|`` (the size of the minimum 2-norm forces). Powers of two
make the change of units exact in floating point (no round-off is added, and a
problem multiplied by powers of two is solved to the same bits). The problem of :mod:`allocation.problem` is invariant under
this change: ``J~^T f~ = tau~`` is ``J^T f = tau`` divided by ``s_F s_J``, the box
and preload are divided by ``s_F``, the torque error by ``s_F s_J`` for every
axis alike (so ``priority`` keeps its meaning), every norm of ``f`` by ``s_F``
(weights unchanged), and the preload direction, a unit vector of
``null(J^T) = null(J~^T)``, is unchanged. The forces are ``f = s_F f~``.

Two limits of the floating-point range are checked here: forces of size
``max|tau| / max|J|`` that do not fit in a float (refused, naming ``tau``) and
moment arms of round-off size next to the largest (``|J_ki| <= ARM_ROUNDOFF
max|J_k|``), which are zero up to the round-off of the kinematics (``sin(pi)``
is 1.2e-16, not 0) and are set to zero so that no norm puts a finite force on
an actuator that produces no torque.
"""

from __future__ import annotations

import numpy as np

from hinfdesign.errors import InvalidArgumentError

__all__ = ["ARM_ROUNDOFF", "row_max_abs", "scale_problem", "sample_torque", "zero_roundoff_arms"]

#: Moment arms at most this times the largest of their sample are round-off: 64 ulps.
ARM_ROUNDOFF = 64 * np.finfo(float).eps
_LARGEST = np.finfo(float).max


def row_max_abs(a: np.ndarray) -> np.ndarray:
    """``max |a[k]|`` over all but the first axis.

    On long batches a loop over the few trailing entries: numpy's reductions over short
    trailing axes cost ~15 times more than elementwise maxima of the columns; short
    batches take the one reduction (fewer calls).
    """
    flat = a.reshape(a.shape[0], -1)
    if flat.shape[1] > 16 or flat.shape[0] < 256:
        return np.max(np.abs(flat), axis=1)
    out = np.abs(flat[:, 0])
    for c in range(1, flat.shape[1]):
        np.maximum(out, np.abs(flat[:, c]), out=out)
    return out


def _finite_row_max(bound: np.ndarray) -> np.ndarray:
    """Largest finite ``|bound|`` per row, 0 where none is finite."""
    mags = np.abs(bound)
    mags[mags == np.inf] = 0.0
    return row_max_abs(mags)


def zero_roundoff_arms(j3: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``J (N, m, n)`` with the entries of round-off size (module docstring) set to exactly zero, and max|J_k|."""
    big = row_max_abs(j3)
    small = np.abs(j3) <= (ARM_ROUNDOFF * big)[:, None, None]
    return (np.where(small, 0.0, j3) if small.any() else j3), big   # exact zeros stay zero


def _power_of_two(x: np.ndarray) -> np.ndarray:
    """``2^e`` with ``x / 2^e`` in [0.5, 1) (in [0.5, 2) near the largest float; ``x > 0`` finite)."""
    return np.ldexp(1.0, np.minimum(np.frexp(x)[1], 1023))


def sample_torque(problem, k: int):
    """The torque of sample ``k`` as the user gave it (a float for one joint), for error messages."""
    return float(problem.tau[k, 0]) if problem.n == 1 else problem.tau[k]


def scale_problem(problem):
    """``(scaled problem, s_F (N,), max|J_k| (N,))`` of the module docstring; refuses forces beyond the float range.

    Raises
    ------
    InvalidArgumentError
        (``tau``) where the minimum 2-norm forces ``|tau| / |J|`` of an unlimited sample exceed
        the largest float, so that no answer is representable.
    """
    from dataclasses import replace

    j_max = row_max_abs(problem.J)                                     # > 0: J^T has full rank
    s_j = _power_of_two(j_max)
    s_f = np.maximum(_finite_row_max(problem.fmin), _finite_row_max(problem.fmax))
    if problem.preload_force is not None:
        s_f = np.maximum(s_f, np.abs(problem.preload_force))
    free = s_f == 0.0
    if free.any():
        t_max = row_max_abs(problem.tau)
        with np.errstate(over="ignore"):
            natural = t_max / j_max
        if np.any(free & ~np.isfinite(natural)):
            k = int(np.argmax(free & ~np.isfinite(natural)))
            raise InvalidArgumentError("tau", sample_torque(problem, k),
                                       f"torques whose forces fit in a float: |tau| / max|J| <= {_LARGEST:.3g} "
                                       f"without force limits (max|J| = {j_max[k]:.3g})")
        with np.errstate(over="ignore"):
            s_f = np.where(free, np.where(natural > 0, natural, 1.0 / j_max), s_f)
    s_f = _power_of_two(s_f)                                           # s_f <= the largest float: finite
    with np.errstate(over="ignore", under="ignore"):
        tau = problem.tau / s_f[:, None] / s_j[:, None]               # two exact divisions: no overflow of s_F s_J
    if not np.isfinite(tau).all():
        k = int(np.argmax(~np.isfinite(tau).all(axis=1)))
        raise InvalidArgumentError("tau", sample_torque(problem, k),
                                   f"torques within {_LARGEST:.3g} times the force limits times max|J| "
                                   f"({s_f[k]:.3g} N x {j_max[k]:.3g} m)")
    scaled = replace(problem, J=problem.J / s_j[:, None, None], tau=tau, fmin=problem.fmin / s_f[:, None],
                     fmax=problem.fmax / s_f[:, None],
                     preload_force=None if problem.preload_force is None else problem.preload_force / s_f)
    return scaled, s_f, j_max
