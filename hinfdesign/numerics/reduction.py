r"""Controller order reduction: balanced truncation with the Glover/Enns error bound.

Reference: Zhou, Doyle and Glover (1996), Ch. 7: for a stable G with Hankel
singular values sigma_1 >= ... >= sigma_n, the balanced truncation G_r of
order r satisfies ||G - G_r||_inf <= 2 (sigma_{r+1} + ... + sigma_n) (counting
each distinct value once; summing all is a valid, slightly looser bound).

Youla controllers are non-minimal: the base controller, the coprime factors and
the Q-basis all contribute states, and at an exactly representable optimum
many of them cancel. Non-minimal modes have zero Hankel singular values, so
balanced truncation removes them (exact pole-zero cancellation, error bound 0)
before any approximation. An unstable part (poles with Re >= -margin) is split
off by an ordered Schur decomposition and a Sylvester equation and kept whole.

The square-root method is used (Gramian factors from eigendecompositions,
clipped at zero), so rank-deficient Gramians are handled. Two closed-loop-aware
variants serve controller reduction (Zhou, Doyle and Glover 1996, Ch. 7 and 19):

- balanced residualisation (singular perturbation; Liu and Anderson 1989): the
  discarded states are set to their steady state, which keeps the DC gain
  exactly and obeys the same error bound;
- frequency-weighted balanced truncation (Enns 1984): with an input weight V the
  controllability Gramian is that of C V (the (1,1) block of the Gramian of the
  cascade), so the truncation error is small where V is large. For a controller C
  in a loop with G the weight V = G/(1 + G C) makes ||(C - C_r) V||_inf < 1 a
  small-gain guarantee that C_r still stabilises (Anderson and Liu 1989). Enns'
  method has no a-priori error bound; the reported bound is then NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.numerics.polynomials import geometric_mean_magnitude
from hinfdesign.validation import require_choice, require_positive

__all__ = ["ReducedSystem", "reduce_controller", "balanced_realization", "stable_unstable_split", "split_modes",
           "REDUCTION_METHODS"]

#: How the discarded balanced states are removed: truncated or residualised (module docstring).
REDUCTION_METHODS = ("truncate", "residualize")
# Balanced states with a Hankel singular value below this (relative to the largest) are non-minimal.
_NONMINIMAL_RTOL = 1e-14

# Poles with Re(p) >= -_STABILITY_MARGIN * (1 + |p|) are kept in the unstable part.
_STABILITY_MARGIN = 1e-9


@dataclass(frozen=True)
class ReducedSystem:
    """A reduced-order system with its a-priori error bound.

    Attributes
    ----------
    system : control.StateSpace
        The reduced system (balanced stable part plus the unreduced unstable part).
    order, original_order : int
    error_bound : float
        Bound on ||original - reduced||_inf (2 x tail sum of Hankel singular values).
    hankel_singular_values : ndarray
        Of the stable part, in descending order.
    """

    system: control.StateSpace
    order: int
    original_order: int
    error_bound: float
    hankel_singular_values: np.ndarray

    def __str__(self) -> str:
        return f"reduced order {self.order} (from {self.original_order}), ||error||_inf <= {self.error_bound:.3g}"


def stable_unstable_split(a, b, c, d):
    """Additive split G = G_stable + G_unstable by a block-diagonalising similarity (D kept in the stable part).

    The modes with Re(p) < -1e-9 (1 + |p|) are the stable part (:func:`split_modes`).

    Parameters
    ----------
    a, b, c, d : array_like
        A state-space realisation of G.

    Returns
    -------
    stable : tuple of numpy.ndarray
        (As, Bs, Cs, Ds), the open-left-half-plane modes.
    unstable : tuple of numpy.ndarray
        (Au, Bu, Cu), the remaining modes.
    """
    return split_modes(a, b, c, d, lambda re, im: re < -_STABILITY_MARGIN * (1.0 + np.hypot(re, im)))


def split_modes(a, b, c, d, select):
    """Additive split G = G_1 + G_2, G_1 holding the modes for which ``select(re, im)`` is true (D kept in G_1).

    An ordered real Schur form puts the selected eigenvalues first and a Sylvester
    equation decouples the two diagonal blocks.

    Parameters
    ----------
    a, b, c, d : array_like
        A state-space realisation of G.
    select : callable
        ``select(re, im) -> bool`` for an eigenvalue re + j im (scipy.linalg.schur's ``sort``).

    Returns
    -------
    selected : tuple of numpy.ndarray
        (A1, B1, C1, D).
    rest : tuple of numpy.ndarray
        (A2, B2, C2).
    """
    a = np.asarray(a, dtype=float)
    b, c, d = (np.asarray(x, dtype=float) for x in (b, c, d))
    n = a.shape[0]
    if n == 0:
        return (a, b, c, d), (np.zeros((0, 0)), np.zeros((0, b.shape[1])), np.zeros((c.shape[0], 0)))
    t, z, k = scipy.linalg.schur(a, output="real", sort=select)
    bt, ct = z.T @ b, c @ z
    if k == n or k == 0:
        if k == n:
            return (t, bt, ct, d), (np.zeros((0, 0)), np.zeros((0, b.shape[1])), np.zeros((c.shape[0], 0)))
        return (np.zeros((0, 0)), np.zeros((0, b.shape[1])), np.zeros((c.shape[0], 0)), d), (t, bt, ct)
    a11, a12, a22 = t[:k, :k], t[:k, k:], t[k:, k:]
    x = scipy.linalg.solve_sylvester(a11, -a22, -a12)  # a11 x - x a22 + a12 = 0 decouples the blocks
    b1 = bt[:k] - x @ bt[k:]
    c2 = ct[:, k:] + ct[:, :k] @ x
    return (a11, b1, ct[:, :k], d), (a22, bt[k:], c2)


def _sqrt_factor(gramian: np.ndarray) -> np.ndarray:
    w, v = np.linalg.eigh(0.5 * (gramian + gramian.T))
    return v * np.sqrt(np.clip(w, 0.0, None))[None, :]


def _controllability_gramian(a, b, weight):
    """P of (a, b), or with an input weight V = (av, bv, cv, dv) the (1,1) block of the Gramian of G V (Enns 1984)."""
    if weight is None:
        return scipy.linalg.solve_continuous_lyapunov(a, -b @ b.T)
    av, bv, cv, dv = weight
    n, nv = a.shape[0], av.shape[0]
    a_aug = np.block([[a, b @ cv], [np.zeros((nv, n)), av]])
    b_aug = np.vstack([b @ dv, bv])
    return scipy.linalg.solve_continuous_lyapunov(a_aug, -b_aug @ b_aug.T)[:n, :n]


def _balanced_truncation(a, b, c, d, order: int | None, rtol: float, atol: float, *, method: str = "truncate",
                         weight=None):
    """Balanced truncation in the frequency scale s = w s' of the poles' geometric mean.

    G(w s') = C (s' I - A/w)^-1 (B/w) + D has the same Hankel singular values, and the
    Gramians of A/w are far better conditioned when the poles span many decades.
    """
    n = a.shape[0]
    if n == 0:
        return (a, b, c, d), np.zeros(0), 0.0
    w = geometric_mean_magnitude(np.linalg.eigvals(a))
    if weight is not None:
        av, bv, cv, dv = weight
        weight = (av / w, bv / w, cv, dv)
    (ar, br, cr, dr), hsv, bound = _scaled_balanced_truncation(a / w, b / w, c, d, order, rtol, atol,
                                                               method=method, weight=weight)
    return (ar * w, br * w, cr, dr), hsv, bound


def _scaled_balanced_truncation(a, b, c, d, order, rtol, atol, *, method, weight):
    p = _controllability_gramian(a, b, weight)
    q = scipy.linalg.solve_continuous_lyapunov(a.T, -c.T @ c)
    lp, lq = _sqrt_factor(p), _sqrt_factor(q)
    u, hsv, vt = np.linalg.svd(lq.T @ lp)
    if order is None:
        tails = 2.0 * np.concatenate([np.cumsum(hsv[::-1])[::-1], [0.0]])
        scale = max(hsv[0], abs(float(d.ravel()[0])) if d.size else 0.0, 1e-300)
        allowed = max(rtol * scale, atol)
        order = int(np.flatnonzero(tails <= allowed)[0])
    minimal = int(np.count_nonzero(hsv > hsv[0] * _NONMINIMAL_RTOL)) if hsv[0] > 0 else 0
    order = min(order, minimal)
    bound = math.nan if weight is not None else float(2.0 * np.sum(hsv[order:]))
    kept = minimal if method == "residualize" else order
    if kept == 0:
        return (np.zeros((0, 0)), np.zeros((0, b.shape[1])), np.zeros((c.shape[0], 0)), d), hsv, bound
    s_inv = 1.0 / np.sqrt(hsv[:kept])
    t_r = lp @ vt[:kept].T * s_inv[None, :]
    t_l = lq @ u[:, :kept] * s_inv[None, :]
    ab, bb, cb = t_l.T @ a @ t_r, t_l.T @ b, c @ t_r
    if method == "residualize" and order < kept:
        return _residualize(ab, bb, cb, d, order), hsv, bound
    return (ab, bb, cb, d), hsv, bound


def _residualize(a, b, c, d, order: int):
    """Singular perturbation of the states after ``order``: x2 at its steady state (Liu and Anderson 1989)."""
    a11, a12, a21, a22 = a[:order, :order], a[:order, order:], a[order:, :order], a[order:, order:]
    b1, b2, c1, c2 = b[:order], b[order:], c[:, :order], c[:, order:]
    x21 = np.linalg.solve(a22, a21)
    x2b = np.linalg.solve(a22, b2)
    return a11 - a12 @ x21, b1 - a12 @ x2b, c1 - c2 @ x21, d - c2 @ x2b


def _ss_matrices(system):
    if isinstance(system, control.TransferFunction):
        system = control.ss(system)
    if not isinstance(system, control.StateSpace):
        raise InvalidArgumentError("system", type(system).__name__, "a control.StateSpace or TransferFunction")
    return tuple(np.asarray(x, dtype=float) for x in (system.A, system.B, system.C, system.D))


def reduce_controller(system, *, rtol: float = 1e-6, atol: float = 0.0, order: int | None = None,
                      method: str = "truncate", input_weight=None) -> ReducedSystem:
    """Reduce ``system`` by balanced truncation of its stable part (module docstring).

    Parameters
    ----------
    system : control.StateSpace or control.TransferFunction
        The controller.
    rtol, atol : float
        Keep the smallest order whose error bound is <= max(rtol * max(sigma_1, |D|), atol).
    order : int, optional
        Force the order of the stable part instead.
    method : {"truncate", "residualize"}
        Truncate the discarded balanced states or set them to their steady state.
    input_weight : control.StateSpace or control.TransferFunction, optional
        A stable input weight V for Enns' frequency-weighted balancing (module docstring).

    Returns
    -------
    ReducedSystem
        The reduced system, its orders, the Hankel singular values and the a-priori error
        bound ||G - G_r||_inf <= 2 (sigma_{r+1} + ... + sigma_n).

    References
    ----------
    Zhou, Doyle and Glover, *Robust and Optimal Control*, 1996, Ch. 7 (balanced truncation and its bound)
    and Ch. 19 (controller reduction); Enns, "Model reduction with balanced realizations: an error bound
    and a frequency weighted generalization", IEEE CDC 1984; Liu and Anderson, "Singular perturbation
    approximation of balanced systems", Int. J. Control 50(4), 1989; Anderson and Liu, "Controller
    reduction: concepts and approaches", IEEE TAC 34(8), 1989.
    """
    rtol = require_positive("rtol", rtol)
    method = require_choice("method", method, REDUCTION_METHODS)
    a, b, c, d = _ss_matrices(system)
    weight = None if input_weight is None else _ss_matrices(input_weight)
    (as_, bs, cs, ds), (au, bu, cu) = stable_unstable_split(a, b, c, d)
    (ar, br, cr, dr), hsv, bound = _balanced_truncation(as_, bs, cs, ds, order, rtol, atol, method=method,
                                                        weight=weight)
    k, m = ar.shape[0], au.shape[0]
    a_out = scipy.linalg.block_diag(ar, au) if k + m else np.zeros((0, 0))
    b_out = np.vstack([br, bu])
    c_out = np.hstack([cr, cu])
    reduced = control.ss(a_out, b_out, c_out, dr)
    return ReducedSystem(system=reduced, order=k + m, original_order=a.shape[0], error_bound=bound,
                         hankel_singular_values=hsv)


def balanced_realization(system) -> control.StateSpace:
    """A balanced realisation of the stable part, the unstable part appended unchanged.

    Parameters
    ----------
    system : control.StateSpace or control.TransferFunction
        The system.

    Returns
    -------
    control.StateSpace
        The same order, up to exactly non-minimal modes, which are removed.
    """
    a, b, c, d = _ss_matrices(system)
    (as_, bs, cs, ds), (au, bu, cu) = stable_unstable_split(a, b, c, d)
    (ar, br, cr, dr), _, _ = _balanced_truncation(as_, bs, cs, ds, as_.shape[0], 1.0, 0.0)
    k, m = ar.shape[0], au.shape[0]
    a_out = scipy.linalg.block_diag(ar, au) if k + m else np.zeros((0, 0))
    return control.ss(a_out, np.vstack([br, bu]), np.hstack([cr, cu]), dr)
