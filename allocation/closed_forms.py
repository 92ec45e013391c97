"""Closed-form force allocations without limits (Boulet and Hayward, Secs. 3.1-3.3).

Single joint (``n = 1``): ``J`` has shape ``(..., m)`` with ``m >= 2`` actuators
and ``tau = J^T f`` (Eq. 6) is a scalar per sample; leading dimensions are a
batch and broadcast against ``tau``.

Where a minimiser is not unique (the infinity norm when some ``j_i = 0``, the
1-norm when several ``|j_i|`` tie) every allocator in this package returns the
one of least 2-norm among the minimisers, so that all solvers agree.
"""

from __future__ import annotations

import numpy as np

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.validation import require_finite_array, require_in_range

__all__ = [
    "min_two_norm_forces",
    "weighted_two_norm_forces",
    "min_inf_norm_forces",
    "min_one_norm_forces",
    "preload_direction",
    "nullspace_direction",
    "two_norm_with_preload",
    "blended_forces",
]


def min_two_norm_forces(J, tau) -> np.ndarray:
    """Minimum 2-norm forces ``J (J^T J)^-1 tau = tau J / ||J||^2`` (Eq. 8).

    Their resultant is orthogonal to the nullspace of ``J^T`` (Sec. 3.1): no
    internal force.

    Parameters
    ----------
    J : array_like, shape (..., m)
        Jacobians of a one-degree-of-freedom joint (Eq. 7).
    tau : array_like, shape (...)
        Torques.

    Returns
    -------
    numpy.ndarray, shape (..., m)
    """
    j, t = _single_dof(J, tau)
    return j * (t / np.einsum("...i,...i->...", j, j))[..., None]


def weighted_two_norm_forces(J, tau, *, weights=None) -> np.ndarray:
    """Minimiser of ``f^T W f`` subject to ``J^T f = tau`` for ``J`` of shape ``(..., m, n)``.

    ``f = W^-1 J (J^T W^-1 J)^-1 tau`` (Eq. 8 with the metric ``W``; ``W = I``
    gives the pseudo-inverse).

    Parameters
    ----------
    J : array_like, shape (..., m, n)
        Jacobians, full column rank.
    tau : array_like, shape (..., n)
        Torques.
    weights : array_like, optional
        ``None``, a positive vector (the diagonal of ``W``) or a symmetric positive definite ``(m, m)`` matrix.

    Returns
    -------
    numpy.ndarray, shape (..., m)
    """
    j = require_finite_array("J", J)
    t = require_finite_array("tau", tau)
    if j.ndim < 2:
        raise InvalidArgumentError("J", J, "an array of shape (..., m, n)")
    winv_j = j if weights is None else _apply_inverse_metric(weights, j)
    gram = np.swapaxes(j, -1, -2) @ winv_j
    try:
        coef = np.linalg.solve(gram, t[..., None])
    except np.linalg.LinAlgError:
        raise InvalidArgumentError("J", J, "a Jacobian whose transpose has full row rank n") from None
    return (winv_j @ coef)[..., 0]


def min_inf_norm_forces(J, tau) -> np.ndarray:
    """Minimum infinity-norm forces ``tau sgn(J) / ||J||_1`` (Eq. 9, any ``m``).

    Proof: ``|J^T f| <= ||J||_1 ||f||_inf``, with equality only for
    ``f_i = ||f||_inf sgn(j_i)`` where ``j_i != 0``; so the least possible
    ``||f||_inf`` is ``|tau| / ||J||_1``. Actuators with ``j_i = 0`` may take any
    force within that magnitude; this returns 0 for them (the least 2-norm
    minimiser). Every other force has magnitude ``|tau| / ||J||_1``.

    Parameters
    ----------
    J : array_like, shape (..., m)
        Jacobians of a one-degree-of-freedom joint.
    tau : array_like, shape (...)
        Torques.

    Returns
    -------
    numpy.ndarray, shape (..., m)
    """
    j, t = _single_dof(J, tau)
    return np.sign(j) * (t / np.sum(np.abs(j), axis=-1))[..., None]


def min_one_norm_forces(J, tau) -> np.ndarray:
    """Minimum 1-norm forces: all the torque on the actuator of largest ``|j_i|``.

    ``|tau| = |sum j_i f_i| <= max|j_i| ||f||_1``, with equality when only
    actuators with ``|j_i| = max|j|`` work, with ``sgn(f_i) = sgn(j_i tau)``.
    Ties share the torque equally (the least 2-norm minimiser).

    Parameters
    ----------
    J : array_like, shape (..., m)
        Jacobians of a one-degree-of-freedom joint.
    tau : array_like, shape (...)
        Torques.

    Returns
    -------
    numpy.ndarray, shape (..., m)
    """
    j, t = _single_dof(J, tau)
    mag = np.abs(j)
    jmax = np.max(mag, axis=-1, keepdims=True)
    best = mag >= jmax * (1.0 - 4.0 * np.finfo(float).eps)
    count = np.sum(best, axis=-1, keepdims=True)
    return np.where(best, np.sign(j) * t[..., None] / (jmax * count), 0.0)


def preload_direction(J, gamma=None) -> np.ndarray:
    """Unit vector ``n`` spanning the nullspace of ``J^T`` for ``m = 2`` (Eq. 10).

    The printed Eq. 10 reads, with ``||J|| = (j1^2 + j2^2)^(1/2)``,

        gamma > 0:  n = [ j2 / ||J||,  -(1 + j2^2/j1^2)^(-1/2) ] = [ j2,   -|j1| ] / ||J||
        gamma <= 0: n = [ -(1 + j1^2/j2^2)^(-1/2), (1 + j2^2/j1^2)^(-1/2) ] = [ -|j2|, |j1| ] / ||J||

    Orthogonality to ``J`` fixes ``n`` up to sign as ``+-[j2, -j1] / ||J||``. On
    the valid range (see :mod:`allocation.kinematics`) ``j1 > 0`` for
    ``gamma > 0``, and ``j1 <= 0``, ``j2 <= 0`` for ``gamma <= 0``; so both
    printed cases are orthogonal to ``J`` as printed and both equal

        n = [j2, -j1] / ||J||,

    the reading taken here: one orientation, continuous in ``gamma``. With
    ``f_i > 0`` doing positive work as actuator ``i`` extends (the power balance
    behind Eqs. 5-6), a preload ``F_pl > 0`` along ``n`` sets both actuators
    against each other in tension when ``0 < gamma < psi`` (both ``n_i < 0``).

    Parameters
    ----------
    J : array_like, shape (..., 2)
        Jacobians (Eq. 7).
    gamma : array_like, optional
        When given, Eq. 10 is evaluated as printed, case by case; it agrees with
        the reading above on the joint's valid range.

    Returns
    -------
    numpy.ndarray, shape (..., 2)
    """
    j = require_finite_array("J", J)
    if j.ndim < 1 or j.shape[-1] != 2:
        raise InvalidArgumentError("J", J, "an array of shape (..., 2): Eq. 10 is for two actuators "
                                           "(use nullspace_direction for m = n + 1)")
    norm = _nonzero_rows(j, "J")
    j1, j2 = j[..., 0], j[..., 1]
    if gamma is None:
        return np.stack([j2, -j1], axis=-1) / norm[..., None]
    g = np.broadcast_to(require_finite_array("gamma", gamma), j1.shape)
    positive = np.stack([j2, -np.abs(j1)], axis=-1)
    non_positive = np.stack([-np.abs(j2), np.abs(j1)], axis=-1)
    return np.where((g > 0)[..., None], positive, non_positive) / norm[..., None]


def nullspace_direction(J) -> np.ndarray:
    """Unit vector spanning ``null(J^T)`` for ``J`` of shape ``(..., m, n)``, ``m = n + 1``.

    The generalised cross product of the columns of ``J``:
    ``n_i = (-1)^i det(J without row i)`` (rows counted from 0), normalised. For
    ``m = 2`` it is ``[j2, -j1] / ||J||``, the reading of Eq. 10 in
    :func:`preload_direction`, and it is continuous in ``J``.

    Parameters
    ----------
    J : array_like, shape (..., m, n) or (..., 2)
        Jacobians of full column rank.

    Returns
    -------
    numpy.ndarray, shape (..., m)
    """
    j = require_finite_array("J", J)
    if j.ndim < 2 or j.shape[-2] != j.shape[-1] + 1:
        raise InvalidArgumentError("J", J, "an array of shape (..., n + 1, n)")
    m = j.shape[-2]
    if m == 2:
        raw = np.stack([j[..., 1, 0], -j[..., 0, 0]], axis=-1)
    else:
        minors = [np.linalg.det(np.delete(j, i, axis=-2)) for i in range(m)]
        raw = np.stack([(-1.0) ** i * d for i, d in enumerate(minors)], axis=-1)
    norm = np.sqrt(np.einsum("...i,...i->...", raw, raw))
    scale = np.max(np.abs(j), axis=(-1, -2)) ** (m - 1)
    if np.any(norm <= 1e-12 * scale):
        raise InvalidArgumentError("J", J, "a Jacobian whose transpose has full row rank n")
    return raw / norm[..., None]


def two_norm_with_preload(J, tau, preload) -> np.ndarray:
    """Minimum 2-norm forces plus an internal force ``F_pl n`` (Eq. 8 + Sec. 3.3, ``m = 2``).

    ``J^T n = 0``, so the torque is unchanged and ``n^T f = F_pl``.

    Parameters
    ----------
    J : array_like, shape (..., 2)
        Jacobians.
    tau : array_like, shape (...)
        Torques.
    preload : array_like
        F_pl (N), broadcast against ``tau``.

    Returns
    -------
    numpy.ndarray, shape (..., 2)
    """
    f = min_two_norm_forces(J, tau)
    pl = require_finite_array("preload", preload)
    return f + pl[..., None] * preload_direction(J)


def blended_forces(J, tau, weight) -> np.ndarray:
    """A range of solutions (Sec. 3.3): ``weight * tau`` by Eq. 8 plus ``(1 - weight) * tau`` by Eq. 9.

    Both allocations are linear in ``tau``, so the blend produces ``tau``
    exactly; ``weight = 1`` is the 2-norm and ``weight = 0`` the infinity-norm.

    Parameters
    ----------
    J : array_like, shape (..., m)
        Jacobians.
    tau : array_like, shape (...)
        Torques.
    weight : float or array_like
        In [0, 1].

    Returns
    -------
    numpy.ndarray, shape (..., m)
    """
    w = require_in_range("weight", weight, 0.0, 1.0)
    t = require_finite_array("tau", tau)
    return min_two_norm_forces(J, w * t) + min_inf_norm_forces(J, (1.0 - w) * t)


def _single_dof(J, tau) -> tuple[np.ndarray, np.ndarray]:
    j = require_finite_array("J", J)
    t = require_finite_array("tau", tau)
    if j.ndim < 1 or j.shape[-1] < 2:
        raise InvalidArgumentError("J", J, "an array of shape (..., m) with m >= 2 actuators")
    _nonzero_rows(j, "J")
    try:
        shape = np.broadcast_shapes(j.shape[:-1], t.shape)
    except ValueError:
        raise InvalidArgumentError("tau", tau, f"a shape broadcastable to J's batch shape {j.shape[:-1]}") from None
    return np.broadcast_to(j, shape + j.shape[-1:]), np.broadcast_to(t, shape)


def _nonzero_rows(j: np.ndarray, name: str) -> np.ndarray:
    norm = np.sqrt(np.einsum("...i,...i->...", j, j))
    if np.any(norm == 0.0):
        raise InvalidArgumentError(name, j, "a Jacobian with J != 0 (J^T of rank 1)")
    return norm


def _apply_inverse_metric(weights, j: np.ndarray) -> np.ndarray:
    w = require_finite_array("weights", weights, ndim=(1, 2))
    m = j.shape[-2]
    if w.ndim == 1:
        if w.shape != (m,) or np.any(w <= 0):
            raise InvalidArgumentError("weights", weights, f"{m} positive numbers")
        return j / w[:, None]
    if w.shape != (m, m) or not np.allclose(w, w.T) or np.any(np.linalg.eigvalsh(w) <= 0):
        raise InvalidArgumentError("weights", weights, f"a symmetric positive definite {m} x {m} matrix")
    return np.linalg.solve(w, j)
