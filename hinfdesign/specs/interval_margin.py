r"""The exact peaks of |S| and |T| over a whole inertia interval, and robust stability on it.

On the design model (:mod:`hinfdesign.specs.design_model`) the loop at the true
inertia I is g L with L = n/d the loop at I_hat and g = I_hat/I in
[g_min, g_max] = [I_hat/I_max, I_hat/I_min].

Robust stability
----------------
The characteristic polynomial chi_g = d + g n has real coefficients, affine in g,
and (the plant being strictly proper) a leading coefficient that does not vanish
for g > 0, so its roots move continuously with g and can leave the open left
half-plane only through the imaginary axis. A root at j w means
d(j w) + g n(j w) = 0, i.e. g = -d(j w)/n(j w) real, i.e.

    Im(d(j w) conj(n(j w))) = 0,

a real polynomial in w (the zero-exclusion principle: Barmish, *New Tools for
Robustness of Linear Systems*, 1994, Ch. 7; Frazer and Duncan 1929). Its real
roots give the finitely many crossing gains g_k = -d(j w_k)/n(j w_k) > 0, so chi_g is
Hurwitz for every g in [g_min, g_max] iff it is Hurwitz at one g of the interval
and no g_k lies in it. :func:`hinfdesign.analysis.stable_gain_intervals` computes
exactly these breakpoints and the stable intervals between them; the interval is
robustly stable iff it lies inside one of them.

The worst case over g at one frequency
--------------------------------------
At a fixed w let L = L(j w). Then

    |1 + g L|^2 = 1 + 2 g Re L + g^2 |L|^2 = |L|^2 (g - g*)^2 + (Im L)^2/|L|^2,
    g* = -Re L/|L|^2 = -Re(n conj d)/|n|^2,

a convex quadratic in g, so over [g_min, g_max] it is least at g* clipped to the
interval, and max_g |S_g(j w)| = 1/|1 + g_c L| with g_c = clip(g*, g_min, g_max). For
T, with h = 1/g,

    1/|T_g|^2 = |1 + g L|^2/(g^2 |L|^2) = |h + L|^2/|L|^2 = ((h - h*)^2 + (Im L)^2)/|L|^2,
    h* = -Re L,

convex in h, so max_g |T_g(j w)| = |L|/|h_c + L| with h_c = clip(-Re L, 1/g_max, 1/g_min).
Unclipped, both worst cases equal |L|/|Im L| = |n| |d|/|Im(n conj d)|, infinite exactly
at a crossing (the rank-one real structured singular value: Zhou, Doyle and Glover,
*Robust and Optimal Control*, 1996, Sec. 11.2). This is the closed form of
:mod:`hinfdesign.robust.envelope` written in the loop gain, which makes it hold for any
plant whose uncertainty is a gain factor.

The peak over frequency
-----------------------
Each worst case Phi(w) is continuous and made of three rational pieces in w (the
end-point values at g_min and g_max, and the free value), which switch where g* (or
h*) crosses an end of its interval. Its maximum over w in (0, inf) is therefore at a
stationary point of a piece (N' D - N D' = 0 for the piece N/D of Phi^2), at a switch
(Re(n conj d) + g_end |n|^2 = 0 for S, Re(n conj d) + |d|^2/g_end = 0 for T), or at the
ends (|S| -> 1 and |T| -> 0 as w -> inf for a strictly proper loop; |S| -> 0 as w -> 0
for a loop with a double integrator). Those candidates are the positive real roots of
real polynomials, found on a frequency-scaled copy; they are joined by the local
maxima of Phi on a dense logarithmic grid, every candidate is refined by a bounded
scalar search on Phi itself, and the largest value is the peak. The Hamiltonian
H-infinity norm (:func:`hinfdesign.numerics.norms.hinf_norm`, independent of all this)
of S_g and T_g at the worst g and at both end points must not exceed it: each is a
lower bound of the true peak, so agreement certifies the value from below.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
import scipy.optimize

from hinfdesign.analysis import stable_gain_intervals
from hinfdesign.numerics.norms import hinf_norm
from hinfdesign.numerics.polynomials import frequency_scale, real_imag_parts, scale_polynomial, trim
from hinfdesign.specs.design_model import DesignModel
from hinfdesign.validation import require_finite_array

__all__ = ["IntervalPeak", "IntervalEnvelope", "IntervalMargin", "robust_stability", "interval_envelope",
           "interval_margin"]

_GRID_POINTS = 1000
# The candidates (grid maxima and polynomial roots) refined by a scalar search, the largest first.
_REFINED = 6
_GRID_DECADES = 4.0
# Roots with |Im| below this (relative) count as real, on the scaled copy.
_REAL_ROOT_TOL = 1e-6
# The Hamiltonian norm may exceed the envelope's peak by this much (its bracket and the refinement's tolerance).
_CERT_RTOL = 1e-6


@dataclass(frozen=True)
class IntervalPeak:
    """The largest |S| (or |T|) over the interval and all frequencies, where it is attained.

    Attributes
    ----------
    value : float
        The peak; inf when the interval is not robustly stable.
    frequency : float
        Where it is attained (rad/s); nan when not stable.
    inertia : float
        The true inertia I = I_hat/g attaining it.
    certificate : float
        The largest Hamiltonian H-infinity norm at the worst inertia and both ends (<= value).
    """

    value: float
    frequency: float
    inertia: float
    certificate: float

    def __str__(self) -> str:
        return f"{self.value:.6g} at {self.frequency:.5g} rad/s, I = {self.inertia:.5g}"


@dataclass(frozen=True, eq=False)
class IntervalEnvelope:
    """max over the interval of |S_g(j w)| and |T_g(j w)| on a frequency grid, and the maximising inertias."""

    omega: np.ndarray
    sensitivity: np.ndarray
    sensitivity_inertia: np.ndarray
    complementary: np.ndarray
    complementary_inertia: np.ndarray

    def __repr__(self) -> str:
        return f"IntervalEnvelope({self.omega.size} frequencies, max |S| {np.max(self.sensitivity):.5g})"


@dataclass(frozen=True)
class IntervalMargin:
    """Robust stability and the exact peaks of |S| and |T| over [I_min, I_max] (module docstring).

    Attributes
    ----------
    robustly_stable : bool
        Whether the loop is stable for every inertia of the interval.
    stable_gain_intervals : tuple of (float, float)
        The exact open intervals of g = I_hat/I in (0, inf) where the loop is stable.
    gain_range : (float, float)
        (g_min, g_max) of the interval.
    sensitivity, complementary : IntervalPeak
        The peaks of |S| and |T| over the interval.
    """

    robustly_stable: bool
    stable_gain_intervals: tuple[tuple[float, float], ...]
    gain_range: tuple[float, float]
    sensitivity: IntervalPeak
    complementary: IntervalPeak

    @property
    def peak_sensitivity(self) -> float:
        return self.sensitivity.value

    @property
    def peak_complementary(self) -> float:
        return self.complementary.value

    def __str__(self) -> str:
        if not self.robustly_stable:
            return f"NOT robustly stable on g in [{self.gain_range[0]:.5g}, {self.gain_range[1]:.5g}]"
        return f"robustly stable; peak |S| {self.sensitivity}; peak |T| {self.complementary}"


def robust_stability(n, d, gain_range) -> tuple[bool, tuple[tuple[float, float], ...]]:
    """Whether d + g n is Hurwitz for every g in [g_min, g_max] (module docstring), exactly.

    Parameters
    ----------
    n, d : array_like
        The loop L = n/d, coefficients highest power first.
    gain_range : (float, float)
        [g_min, g_max], 0 < g_min <= g_max.

    Returns
    -------
    robustly_stable : bool
    intervals : tuple of (float, float)
        The stable open g-intervals of :func:`hinfdesign.analysis.stable_gain_intervals`.
    """
    g_min, g_max = gain_range
    intervals = stable_gain_intervals(d, n)
    return any(lo < g_min and g_max < hi for lo, hi in intervals), intervals


class _Worst:
    """The closed forms of the module docstring on L = n/d over [g_min, g_max]."""

    def __init__(self, n, d, gain_range):
        self.n, self.d = trim(n), trim(d)
        self.g_min, self.g_max = gain_range

    def loop(self, omega):
        s = 1j * np.asarray(omega, dtype=float)
        return np.polyval(self.n, s) / np.polyval(self.d, s)

    def sensitivity(self, omega):
        loop = self.loop(omega)
        with np.errstate(divide="ignore", invalid="ignore"):
            g = np.clip(np.nan_to_num(-loop.real / np.abs(loop) ** 2, nan=self.g_max), self.g_min, self.g_max)
            return 1.0 / np.abs(1.0 + g * loop), g

    def complementary(self, omega):
        loop = self.loop(omega)
        h = np.clip(-loop.real, 1.0 / self.g_max, 1.0 / self.g_min)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.nan_to_num(np.abs(loop) / np.abs(h + loop), nan=0.0), 1.0 / h

    def candidates(self, which: str) -> np.ndarray:
        """Stationary points of the pieces of Phi^2 and the switches (module docstring), in rad/s."""
        scale = frequency_scale(self.n, self.d)
        n, d = scale_polynomial(self.n, scale), scale_polynomial(self.d, scale)
        unit = max(np.max(np.abs(n)), np.max(np.abs(d)))
        n, d = n / unit, d / unit
        nr, ni = real_imag_parts(n)
        dr, di = real_imag_parts(d)
        mag_n = np.polyadd(np.polymul(nr, nr), np.polymul(ni, ni))
        mag_d = np.polyadd(np.polymul(dr, dr), np.polymul(di, di))
        re_nd = np.polyadd(np.polymul(nr, dr), np.polymul(ni, di))
        im_nd = np.polysub(np.polymul(ni, dr), np.polymul(nr, di))
        pieces = [(np.polymul(mag_n, mag_d), np.polymul(im_nd, im_nd))]
        switches = []
        for g in (self.g_min, self.g_max):
            chi_r, chi_i = real_imag_parts(np.polyadd(d, g * n))
            mag_chi = np.polyadd(np.polymul(chi_r, chi_r), np.polymul(chi_i, chi_i))
            pieces.append((mag_d if which == "S" else g * g * mag_n, mag_chi))
            switches.append(np.polyadd(re_nd, g * mag_n) if which == "S" else np.polyadd(re_nd, mag_d / g))
        polys = [np.polysub(np.polymul(np.polyder(top), bottom), np.polymul(top, np.polyder(bottom)))
                 for top, bottom in pieces] + switches
        roots = [_positive_real_roots(p) for p in polys]
        return np.concatenate(roots) * scale if roots else np.zeros(0)


def _positive_real_roots(poly) -> np.ndarray:
    poly = trim(poly)
    if poly.size <= 1:
        return np.zeros(0)
    roots = np.roots(poly / np.max(np.abs(poly)))
    real = roots[np.abs(roots.imag) <= _REAL_ROOT_TOL * (1.0 + np.abs(roots))].real
    return real[real > 0]


def interval_envelope(model: DesignModel, feedback, omega) -> IntervalEnvelope:
    """The worst |S| and |T| over the model's interval at each frequency, in closed form (module docstring).

    Parameters
    ----------
    model : DesignModel
        The design model and its interval.
    feedback : control.TransferFunction or control.StateSpace
        The controller C.
    omega : array_like
        Frequencies (rad/s), one-dimensional, finite, > 0.

    Returns
    -------
    IntervalEnvelope

    Raises
    ------
    InvalidArgumentError
        If ``omega`` is not a finite one-dimensional array.
    """
    omega = require_finite_array("omega", omega, ndim=(1,))
    worst = _Worst(*model.loop_polynomials(feedback), model.gain_range)
    s_val, s_gain = worst.sensitivity(omega)
    t_val, t_gain = worst.complementary(omega)
    return IntervalEnvelope(omega=omega, sensitivity=s_val, sensitivity_inertia=model.inertia_est / s_gain,
                            complementary=t_val, complementary_inertia=model.inertia_est / t_gain)


def interval_margin(model: DesignModel, feedback, *, grid_points: int = _GRID_POINTS,
                    certify: bool = True) -> IntervalMargin:
    """Robust stability and the exact peaks of |S| and |T| over the model's inertia interval.

    Parameters
    ----------
    model : DesignModel
        The design model and its interval [I_min, I_max].
    feedback : control.TransferFunction or control.StateSpace
        The controller C (an ideal PID is realised with the model's velocity filter).
    grid_points : int, optional
        Size of the logarithmic grid that joins the polynomial candidates.
    certify : bool, optional
        Compute the Hamiltonian certificates (``IntervalPeak.certificate``; nan when False, for use
        inside optimisers, whose final answer is then certified).

    Returns
    -------
    IntervalMargin
        With infinite peaks when the interval is not robustly stable.
    """
    n, d = model.loop_polynomials(feedback)
    stable, intervals = robust_stability(n, d, model.gain_range)
    if not stable:
        unstable = IntervalPeak(value=math.inf, frequency=math.nan, inertia=math.nan, certificate=math.inf)
        return IntervalMargin(robustly_stable=False, stable_gain_intervals=intervals, gain_range=model.gain_range,
                              sensitivity=unstable, complementary=unstable)
    worst = _Worst(n, d, model.gain_range)
    scale = frequency_scale(n, d)
    grid = np.geomspace(scale * 10 ** -_GRID_DECADES, scale * 10 ** _GRID_DECADES, int(grid_points))
    peaks = {}
    for which, evaluate in (("S", worst.sensitivity), ("T", worst.complementary)):
        value, w, g = _peak(evaluate, grid, worst.candidates(which))
        peaks[which] = IntervalPeak(value=value, frequency=w, inertia=model.inertia_est / g,
                                    certificate=_certificate(n, d, which, (g, *model.gain_range)) if certify
                                    else math.nan)
    return IntervalMargin(robustly_stable=True, stable_gain_intervals=intervals, gain_range=model.gain_range,
                          sensitivity=peaks["S"], complementary=peaks["T"])


def _peak(evaluate, grid: np.ndarray, candidates: np.ndarray) -> tuple[float, float, float]:
    """The maximum of Phi over the grid's local maxima and the candidates, the largest refined (module docstring)."""
    values = evaluate(grid)[0]
    interior = np.flatnonzero((values[1:-1] >= values[:-2]) & (values[1:-1] >= values[2:])) + 1
    step = math.log(grid[1] / grid[0])
    points = np.concatenate([grid[interior], candidates[(candidates > grid[0]) & (candidates < grid[-1])]])
    best = int(np.argmax(values))
    best_value, best_w = float(values[best]), float(grid[best])
    if points.size:
        at_points = evaluate(points)[0]
        for w in points[np.argsort(-at_points)][:_REFINED]:
            result = scipy.optimize.minimize_scalar(lambda x: -evaluate(np.array([math.exp(x)]))[0][0],
                                                    bounds=(math.log(w) - step, math.log(w) + step),
                                                    method="bounded", options={"xatol": 1e-11})
            value, w_opt = max((-float(result.fun), float(math.exp(result.x))),
                               (float(evaluate(np.array([w]))[0][0]), float(w)))
            if value > best_value:
                best_value, best_w = value, w_opt
    return best_value, best_w, float(evaluate(np.array([best_w]))[1][0])


def _certificate(n, d, which: str, gains) -> float:
    """The largest Hamiltonian norm of S_g = d/(d + g n) (or T_g = g n/(d + g n)) over ``gains``."""
    norms = []
    for g in gains:
        chi = np.polyadd(d, g * n)
        system = control.tf(d, chi) if which == "S" else control.tf(g * n, chi)
        norms.append(hinf_norm(system).value)
    return float(max(norms))
