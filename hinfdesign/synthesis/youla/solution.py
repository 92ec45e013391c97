"""The certified optimum of the Youla convex program over one basis (shared by the design and its starts)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["BasisSolution"]


@dataclass(frozen=True)
class BasisSolution:
    """The certified optimum of the convex program over one basis.

    Attributes
    ----------
    basis : LaguerreBasis or OrthonormalBasis
        In scaled frequency.
    coefficients : ndarray
    certified_gamma : float
        Certified norm of the design (:func:`~hinfdesign.synthesis.result.certify`).
    solver_gamma : float
        The convex program's own optimum (information only).
    status : str
    history : tuple of dict
    solve_seconds : float
    lmi_states : int or None
        States of the bounded-real LMI (KYP formulation only).
    grid_x : ndarray or None
        The SOCP's final grid with its cuts (scaled frequency; SOCP only).
    """

    basis: object
    coefficients: np.ndarray
    certified_gamma: float
    solver_gamma: float
    status: str
    history: tuple
    solve_seconds: float
    lmi_states: int | None = None
    grid_x: np.ndarray | None = None

    def __repr__(self) -> str:
        return (f"BasisSolution(size={self.basis.size}, certified_gamma={self.certified_gamma:.10g}, "
                f"status={self.status!r})")
