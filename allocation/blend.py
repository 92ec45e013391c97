"""The Sec. 3.3 blend of the 2-norm and infinity-norm allocations, as an allocation result.

Section 3.3 of Boulet and Hayward mixes the two closed forms,
``f = a f_2 + (1 - a) f_inf`` with ``a`` in [0, 1] (:func:`allocation.closed_forms.blended_forces`);
both produce the demanded torque, so the blend does too. It has no limits; an
optional preload adds ``F n`` along Eq. 10's internal-force direction, which
leaves the torque unchanged because ``J^T n = 0``.
"""

from __future__ import annotations

import numpy as np

from allocation.closed_forms import blended_forces, preload_direction
from allocation.problem import AllocationResult

__all__ = ["blended_allocation"]


def blended_allocation(J, tau, *, weight: float, preload: float | None = None) -> AllocationResult:
    """Forces ``a f_2 + (1 - a) f_inf (+ F n)`` for a two-actuator joint (Sec. 3.3, Eqs. 8-10).

    Parameters
    ----------
    J : array_like, shape (2,) or (N, 2)
        Jacobian(s) of the joint (Eq. 7).
    tau : float or array_like (N,)
        Demanded torque(s) in N m.
    weight : float
        The blend ``a`` in [0, 1]: 1 is the 2-norm solution (Eq. 8), 0 the infinity norm (Eq. 9).
    preload : float, optional
        Internal force ``F`` added along Eq. 10's ``n``.

    Returns
    -------
    AllocationResult
        With ``method = "closed_form"`` and ``norm = "blend"``; never saturated (no limits).
    """
    forces = blended_forces(J, tau, weight)
    if preload is not None:
        forces = forces + preload * preload_direction(J)
    torque = np.sum(np.asarray(J, float) * forces, axis=-1)
    saturated = np.zeros(np.shape(torque), bool)
    return AllocationResult(forces=forces, torque=torque, torque_error=torque - np.asarray(tau, float),
                            saturated=saturated, active=np.zeros(np.shape(forces), int), method="closed_form",
                            norm="blend")
