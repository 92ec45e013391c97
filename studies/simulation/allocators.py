"""Torque-to-force allocation inside the simulated loop (Boulet and Hayward, Section 3).

:func:`make_allocator` returns a callable ``forces = allocator(J, tau)`` for a
batch (``J`` of shape (B, 2), ``tau`` of shape (B,)). The unlimited allocations
call the closed forms of :mod:`allocation.closed_forms` (Eqs. 8 and 9; Eq. 8
plus a preload along Eq. 10's direction); the limited ones go through
:func:`allocation.allocate` (the lexicographic allocation problem of :mod:`allocation.problem`), which also
serves the preload within the limits.

In the simulator's inner loop the per-call argument checks of the library
functions would cost more than the rest of a time step, so
:meth:`Allocator.pairwise` evaluates the same closed forms on the (2, B)
layout of the simulator without re-checking; ``tests/studies/test_allocators.py``
asserts that it agrees with :mod:`allocation.closed_forms` to round-off.

Names: ``two-norm`` (Eq. 8, Section 5's choice), ``inf-norm`` (Eq. 9),
``preload`` (Eq. 8 + F_pl n, Sec. 3.3), ``qp`` (least 2-norm within
+-510 N, Section 2's limits, and the torque error least when saturated).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from allocation import closed_forms
from allocation.kinematics import ACTUATOR_FORCE_LIMIT_N
from allocation.ladder import allocate
from hinfdesign.validation import require_choice, require_finite, require_positive

__all__ = ["ALLOCATION_NAMES", "Allocator", "make_allocator"]

ALLOCATION_NAMES = ("two-norm", "inf-norm", "preload", "qp")


@dataclass(frozen=True)
class Allocator:
    """Allocation ``name`` with its preload (N) and force limit (N) for the ``qp`` method."""

    name: str = "two-norm"
    preload: float = 0.0
    force_limit: float = ACTUATOR_FORCE_LIMIT_N

    def __post_init__(self):
        require_choice("allocation", self.name, ALLOCATION_NAMES)
        require_finite("preload", self.preload)
        require_positive("force_limit", self.force_limit)

    def __call__(self, J: np.ndarray, tau: np.ndarray) -> np.ndarray:
        if self.name == "two-norm":
            return closed_forms.min_two_norm_forces(J, tau)
        if self.name == "inf-norm":
            return closed_forms.min_inf_norm_forces(J, tau)
        if self.name == "preload":
            return closed_forms.two_norm_with_preload(J, tau, np.full(tau.shape, self.preload))
        limit = self.force_limit
        return allocate(J, tau, batch=True, norm="2", fmin=-limit, fmax=limit,
                        preload=self.preload if self.preload else None).forces

    def pairwise(self, j: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Forces (2, B) for the Jacobians ``j`` (2, B) and torques ``tau`` (B,), unchecked (module docstring).

        Parameters
        ----------
        j : numpy.ndarray, shape (2, B)
            Jacobians (Eq. 7), one column per joint.
        tau : numpy.ndarray, shape (B,)
            Torques.

        Returns
        -------
        numpy.ndarray, shape (2, B)
        """
        if self.name == "two-norm":  # Eq. 8
            return j * (tau / (j[0] * j[0] + j[1] * j[1]))
        if self.name == "inf-norm":  # Eq. 9
            return np.sign(j) * (tau / (np.abs(j[0]) + np.abs(j[1])))
        if self.name == "preload":  # Eq. 8 + F_pl n, n = [j2, -j1] / ||J|| (Eq. 10 as read in allocation)
            sq = j[0] * j[0] + j[1] * j[1]
            f = j * (tau / sq)
            scale = self.preload / np.sqrt(sq)
            return np.stack([f[0] + scale * j[1], f[1] - scale * j[0]])
        return self(j.T, tau).T

    def __str__(self) -> str:
        extra = {"preload": f" (preload {self.preload:g} N)",
                 "qp": f" (limits +-{self.force_limit:g} N)"}.get(self.name, "")
        return f"{self.name} allocation{extra}"


def make_allocator(name: str = "two-norm", *, preload: float = 0.0,
                   force_limit: float = ACTUATOR_FORCE_LIMIT_N) -> Allocator:
    """The allocator ``name`` (module docstring).

    Parameters
    ----------
    name : str, optional
        One of the allocators of the module docstring; default the minimum 2-norm (Eq. 8).
    preload : float, optional
        Internal force F_pl (N) along Eq. 10's direction.
    force_limit : float, optional
        Force bound (N) of the limited allocators.

    Returns
    -------
    Allocator

    Raises
    ------
    InvalidArgumentError
        For an unknown name or invalid preload or limit.
    """
    return Allocator(name=name, preload=preload, force_limit=force_limit)
