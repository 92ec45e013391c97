r"""The worst case over an inertia interval of |W S_I(j w)|, in closed form at each frequency.

Why the worst case over I is exact
----------------------------------
Write Ws2(s) = W(s) s^2 (the paper's W, Eq. 20, has exactly the plant's double
pole at 0, so Ws2 is bounded at 0) and S_I = I s^2/(I s^2 + C). At a fixed
frequency w, with c = C(j w),

    F(I, w) = |W S_I(j w)|^2 = I^2 |Ws2|^2 / |c - I w^2|^2
            = I^2 |Ws2|^2 / (I^2 w^4 - 2 I w^2 Re c + |c|^2),

a ratio of quadratics in the one real parameter. Its derivative in I has the
sign of |c|^2 - I w^2 Re c, so for fixed w the maximum over [I_min, I_max] is in
closed form: at I_max if Re c <= 0, otherwise at I*(w) = |c|^2/(w^2 Re c)
clipped to the interval. At an unclipped I* the value is

    Phi_free(w) = |Ws2|^2 |c|^2 / (w^4 (Im c)^2),

which is infinite exactly where some real I puts a closed-loop pole at j w
(c = I w^2), the rank-one real-parameter case of the structured singular value
(Zhou, Doyle and Glover, *Robust and Optimal Control*, 1996, Sec. 11.2;
the zero-exclusion principle of Barmish, *New Tools for Robustness of Linear
Systems*, 1994, for the stability part). The worst case is therefore the
supremum over w in [0, inf] of one continuous function Phi(w) = max_I F(I, w),
made of three rational pieces (F at I_min, F at I_max, Phi_free) that switch
where I*(w) = I_min or I_max. Its maximum is at a stationary point of one
piece, at a switching point, or at w = 0 or w = inf. For a controller given by
polynomials of moderate degree these are all roots of real polynomials in
u = w^2 (N' D - N D' = 0 for each piece N/D; |n|^2 - I u Re(n conj d) = 0 for
the switches), found on a frequency-scaled copy; every candidate is evaluated
on Phi directly, refined by a bounded scalar search, and joined by the local
maxima of Phi on a dense logarithmic grid (which alone carries high-order
controllers). The result is then certified independently: the Hamiltonian
norm (:func:`hinfdesign.numerics.norms.hinf_norm`) of W S_I at the worst inertia and at
both end points must not exceed it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.robust.inertia_range import InertiaRange
from hinfdesign.numerics.polynomials import frequency_scale, real_imag_parts, scaled, strip_common_origin_roots, tf_coefficients, trim
from hinfdesign.paper.weights import sensitivity_weight

__all__ = ["Envelope", "SensitivityEnvelope", "weight_times_s2"]

# Polynomial candidates are skipped above this degree in u = w^2 (np.roots loses accuracy);
# the grid and its refinement then carry the search.
_MAX_EXACT_DEGREE = 60
# Roots with |Im| below this (relative, on the scaled copy) count as real.
_REAL_ROOT_TOL = 1e-6


@dataclass(frozen=True)
class Envelope:
    """A worst case per sample: its values and the uncertain parameter that attains each.

    Attributes
    ----------
    value : numpy.ndarray
        The worst-case value at each sample (a squared or plain magnitude, as the producer states).
    maximiser : numpy.ndarray
        The parameter attaining it (an inertia, or a real perturbation delta).
    """

    value: np.ndarray
    maximiser: np.ndarray


def weight_times_s2(weight) -> tuple[np.ndarray, np.ndarray]:
    """Ws2 = W s^2 as (num, den), the weight's integrators cancelled exactly.

    Parameters
    ----------
    weight : control.TransferFunction or control.StateSpace
        W(s), with at most two poles at s = 0 (the plant's).

    Returns
    -------
    num, den : numpy.ndarray
        Coefficients of W s^2, highest power first.

    Raises
    ------
    InvalidArgumentError
        If W has more than two poles at s = 0.
    """
    num, den = tf_coefficients(weight)
    num2, den2 = strip_common_origin_roots(np.polymul(num, [1.0, 0.0, 0.0]), den)
    if den2[-1] == 0.0:
        raise InvalidArgumentError("weight", "more than two poles at s = 0",
                                   "a weight with at most the plant's double pole at s = 0")
    return num2, den2


class SensitivityEnvelope:
    """Phi(w) = max over I in [lo, hi] of |W S_I(j w)|^2 and the maximising I (module docstring).

    Built from polynomials (highest power first) for speed inside optimisers:
    controller n/d, and Ws2 = W s^2 = wn/wd (see :meth:`build`).
    """

    def __init__(self, n, d, wn, wd, lo, hi):
        self.n, self.d, self.wn, self.wd, self.lo, self.hi = n, d, wn, wd, lo, hi
        self.integrating = d[-1] == 0.0

    @classmethod
    def build(cls, num, den, inertia_range, weight=None) -> "SensitivityEnvelope":
        """The envelope of the controller num/den over ``inertia_range`` with ``weight``.

        Parameters
        ----------
        num, den : array_like
            The controller's coefficients, highest power first.
        inertia_range : InertiaRange or (float, float)
            [I_min, I_max].
        weight : control.TransferFunction, optional
            W(s); default Eq. (20) with the paper's values.

        Returns
        -------
        SensitivityEnvelope
        """
        rng = InertiaRange.of(inertia_range)
        wn, wd = weight_times_s2(sensitivity_weight() if weight is None else weight)
        return cls(trim(num), trim(den), wn, wd, rng.minimum, rng.maximum)

    def evaluate(self, omega) -> Envelope:
        """Phi(w) = max_I |W S_I(j w)|^2 and the maximising inertia at each ``omega`` (module docstring).

        Parameters
        ----------
        omega : array_like
            Frequencies (rad/s), >= 0.

        Returns
        -------
        Envelope
            ``value`` the squared magnitude Phi, ``maximiser`` the inertia attaining it.
        """
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        s = 1j * omega
        with np.errstate(divide="ignore", invalid="ignore"):
            ws2 = np.polyval(self.wn, s) / np.polyval(self.wd, s)
            c = np.polyval(self.n, s) / np.polyval(self.d, s)
            u = omega**2
            ratio = np.where(c.real > 0, np.abs(c) ** 2 / (u * c.real), np.inf)
            inertia = np.clip(np.where(np.isnan(ratio), np.inf, ratio), self.lo, self.hi)
            value = inertia**2 * np.abs(ws2) ** 2 / np.abs(c - inertia * u) ** 2
        at_zero = omega == 0.0
        if np.any(at_zero):  # c is real at w = 0: F increases in I; zero if C integrates
            c0 = np.polyval(self.n, 0.0) / np.polyval(self.d, 0.0) if not self.integrating else math.inf
            ws0 = np.polyval(self.wn, 0.0) / np.polyval(self.wd, 0.0)
            value[at_zero] = 0.0 if self.integrating else (self.hi * ws0 / c0) ** 2
            inertia[at_zero] = self.hi
        return Envelope(value=value, maximiser=inertia)

    def stationary_candidates(self) -> np.ndarray | None:
        """Positive frequencies where a piece of Phi is stationary or the pieces switch (module docstring).

        Returns
        -------
        numpy.ndarray or None
            The candidate frequencies (rad/s); None if a polynomial's degree in u = w^2 exceeds 60,
            where root finding is not trusted (the grid search then carries the maximum).
        """
        scale = frequency_scale(self.n, self.d, self.wn, self.wd, each="root")
        n, d, wn, wd = (scaled(p, scale) for p in (self.n, self.d, self.wn, self.wd))
        sq = _squared_magnitude_u
        n2, d2, a2, b2 = sq(n), sq(d), sq(wn), sq(wd)
        re_nd, im_nd2 = _cross_terms_u(n, d)
        pieces = []
        for inertia in (self.lo, self.hi):
            i_scaled = inertia * scale**2
            chi = np.polyadd(i_scaled * np.polymul([1.0, 0.0, 0.0], d), n)
            pieces.append((np.polymul(a2, d2), np.polymul(b2, sq(chi))))
        pieces.append((np.polymul(a2, n2), np.polymul(b2, np.polymul([1.0, 0.0, 0.0], im_nd2))))
        polys = [np.polysub(np.polymul(np.polyder(num), den), np.polymul(num, np.polyder(den)))
                 for num, den in pieces]
        polys += [np.polysub(n2, inertia * scale**2 * np.polymul([1.0, 0.0], re_nd)) for inertia in (self.lo, self.hi)]
        if max(trim(p).size for p in polys) - 1 > _MAX_EXACT_DEGREE:
            return None
        roots = [_positive_real_roots(p) for p in polys]
        u = np.concatenate(roots) if roots else np.zeros(0)
        return np.sqrt(u) * scale


def _even_part_u(poly_w: np.ndarray) -> np.ndarray:
    """Coefficients in u = w^2 of an even polynomial in w (highest power first)."""
    poly_w = trim(poly_w)
    if (poly_w.size - 1) % 2:
        poly_w = np.concatenate([[0.0], poly_w])
    return trim(poly_w[::2])


def _squared_magnitude_u(poly) -> np.ndarray:
    re, im = real_imag_parts(poly)
    return _even_part_u(np.polyadd(np.polymul(re, re), np.polymul(im, im)))


def _cross_terms_u(n, d) -> tuple[np.ndarray, np.ndarray]:
    """Re(n conj d) and Im(n conj d)^2 at s = j w, as polynomials in u = w^2."""
    nr, ni = real_imag_parts(n)
    dr, di = real_imag_parts(d)
    re = np.polyadd(np.polymul(nr, dr), np.polymul(ni, di))
    im = np.polysub(np.polymul(ni, dr), np.polymul(nr, di))
    return _even_part_u(re), _even_part_u(np.polymul(im, im))


def _positive_real_roots(poly) -> np.ndarray:
    poly = trim(poly)
    if poly.size <= 1 or not np.any(poly):
        return np.zeros(0)
    roots = np.roots(poly / np.max(np.abs(poly)))
    real = roots[np.abs(roots.imag) <= _REAL_ROOT_TOL * (1.0 + np.abs(roots))].real
    return real[real > 0]
