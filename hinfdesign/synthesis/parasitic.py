r"""Parasitic controller modes far beyond a problem's frequencies, removed by singular perturbation.

Reference: Liu and Anderson, "Singular perturbation approximation of balanced
systems", Int. J. Control 50 (1989) 1379-1405; Zhou, Doyle and Glover (1996),
Sec. 7.2 (residualisation).

Regularised H-infinity solvers (a small control penalty rho, a shift epsilon)
return controllers with modes at |s| ~ omega0/rho^k: -4e9 rad/s against a
problem living below 1e2 rad/s, with realisation entries up to 1e13. Such a
mode does nothing at the problem's frequencies, but it makes the closed-loop
eigenvalue problem so ill-conditioned that round-off moves the slow
closed-loop poles by tens of rad/s (a stable loop computed as unstable).

With the fast modes split off by an ordered real Schur form and a Sylvester
equation (:func:`hinfdesign.numerics.reduction.stable_unstable_split` applied
to A + R I, whose "stable" part is the modes with Re < -R), the controller is
K = K_slow + C_f (sI - A_f)^-1 B_f and the fast part is replaced by its DC
value (residualisation):

    K_r = (A_s, B_s, C_s, D - C_f A_f^-1 B_f).

For |s| << R the error is C_f (sI - A_f)^-1 B_f + C_f A_f^-1 B_f =
s C_f A_f^-1 (sI - A_f)^-1 B_f, i.e. O(|s|/R); the result is certified as
itself by the caller.
"""

from __future__ import annotations

import numpy as np

from hinfdesign.numerics.reduction import stable_unstable_split

__all__ = ["PARASITIC_CUTOFF", "residualize_fast_modes"]

#: Modes faster than this (scaled units, i.e. times omega0) are parasitic: the certificate's frequency grid
#: ends at 1e5 omega0, and the residualisation error is O(omega/cutoff) below it.
PARASITIC_CUTOFF = 1e6


def residualize_fast_modes(a, b, c, d, *, cutoff: float):
    """(A, B, C, D) without the modes with Re(p) < -cutoff, residualised (module docstring).

    Parameters
    ----------
    a, b, c, d : array_like
        A controller realisation.
    cutoff : float
        Modes with real part below -cutoff (same units as A) are removed.

    Returns
    -------
    tuple of ndarray
        (A_s, B_s, C_s, D_r); the input when no mode is beyond the cutoff.
    """
    a, b, c, d = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (a, b, c, d))
    n = a.shape[0]
    if n == 0 or np.min(np.linalg.eigvals(a).real) >= -cutoff:
        return a, b, c, d
    (af, bf, cf, _), (a_s, b_s, c_s) = stable_unstable_split(a + cutoff * np.eye(n), b, c, d)
    if af.shape[0] == 0:
        return a, b, c, d
    af = af - cutoff * np.eye(af.shape[0])
    d_r = d - cf @ np.linalg.solve(af, bf)
    return a_s - cutoff * np.eye(a_s.shape[0]), b_s, c_s, d_r
