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

A badly conditioned LMI reconstruction gives the same kind of mode in the
right half-plane (+1.3e7 rad/s on RobustAndOptimalControl.jl's DC-servo
problem at omega0 = 10 rad/s), which destabilises the loop although the
controller's in-band response is the optimal one.

With the fast modes split off by an ordered real Schur form and a Sylvester
equation (:func:`hinfdesign.numerics.reduction.stable_unstable_split` applied
to sigma A + R I, whose "stable" part is the modes with Re(p) < -R for sigma
= 1 and Re(p) > R for sigma = -1; the same similarity transforms A), the
controller is K = K_slow + C_f (sI - A_f)^-1 B_f and the
fast part, stable or not, is replaced by its DC value (residualisation):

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


def _residualize_beyond(a, b, c, d, cutoff: float, sigma: float):
    """Residualise the modes with sigma Re(p) < -cutoff (the "stable" part of sigma A + cutoff I)."""
    (tf, bf, cf, _), (ts, b_s, c_s) = stable_unstable_split(sigma * a + cutoff * np.eye(a.shape[0]), b, c, d)
    if tf.shape[0] == 0:
        return a, b, c, d
    af = sigma * (tf - cutoff * np.eye(tf.shape[0]))
    a_s = sigma * (ts - cutoff * np.eye(ts.shape[0]))
    return a_s, b_s, c_s, d - cf @ np.linalg.solve(af, bf)


def residualize_fast_modes(a, b, c, d, *, cutoff: float):
    """(A, B, C, D) without the modes with |Re(p)| > cutoff, residualised (module docstring).

    Parameters
    ----------
    a, b, c, d : array_like
        A controller realisation.
    cutoff : float
        Modes with real part beyond +-cutoff (same units as A) are removed, stable or not.

    Returns
    -------
    tuple of ndarray
        (A_s, B_s, C_s, D_r); the input when no mode is beyond the cutoff.
    """
    a, b, c, d = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (a, b, c, d))
    if a.shape[0] == 0 or np.max(np.abs(np.linalg.eigvals(a).real)) <= cutoff:
        return a, b, c, d
    for sigma in (1.0, -1.0):  # fast stable modes (Re < -cutoff), then fast unstable ones (Re > cutoff)
        if a.shape[0]:
            a, b, c, d = _residualize_beyond(a, b, c, d, cutoff, sigma)
    return a, b, c, d
