r"""Robustness of a joint controller over an inertia interval [I_min, I_max]: exact worst cases.

A controller C = n/d designed for I_hat runs on the true plant 1/(I s^2),
I in [I_min, I_max]. This module computes, without sampling the parameter:

1. the *robust-stability set*: the exact intervals of I for which
   chi_I(s) = I s^2 d(s) + n(s) is Hurwitz (:func:`hinfdesign.analysis.stable_gain_intervals`
   with g = 1/I, the "foundation" analysis);
2. the *worst-case weighted sensitivity* max over I in [I_min, I_max] of ||W S_I||_inf,
   with the inertia and the frequency where it is attained;
3. the *robust-performance margin*: the largest factor by which the interval
   can grow about its centre (in the loop gain g = I_hat/I, as in
   :mod:`hinfdesign.robust_youla`) while the worst case stays below a level.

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
norm (:func:`hinfdesign.norms.hinf_norm`) of W S_I at the worst inertia and at
both end points must not exceed it.

Limits: |W S_I(j inf)| = |W(inf)| = b/omega_a^3 for every I and every proper C
(S_I(inf) = 1 because the plant has relative degree 2), so no controller gets
below it at any inertia (:mod:`hinfdesign.analytic`, item 3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
import scipy.optimize

from .analysis import stable_gain_intervals
from .controllers import JointController
from .errors import InvalidArgumentError
from .norms import NormCertificate, hinf_norm
from .polynomials import strip_common_origin_roots, tf_coefficients, trim
from .validation import require_positive
from .weights import sensitivity_weight

__all__ = [
    "InertiaRange",
    "WorstCaseSensitivity",
    "RobustnessAnalysis",
    "SensitivityEnvelope",
    "stable_inertia_intervals",
    "weighted_sensitivity",
    "weighted_sensitivity_envelope",
    "worst_case_weighted_sensitivity",
    "performance_margin",
    "robustness_analysis",
]

# The worst case and the Hamiltonian certificate must agree to this (relative); the
# certificate's own bracket is 1e-9 and the scalar refinement 1e-10 in log w.
_CERT_RTOL = 1e-6
# Polynomial candidates are skipped above this degree in u = w^2 (np.roots loses accuracy);
# the grid and its refinement then carry the search.
_MAX_EXACT_DEGREE = 60
# Roots with |Im| below this (relative, on the scaled copy) count as real.
_REAL_ROOT_TOL = 1e-6
_GRID_POINTS = 3000
_REFINE_TOP = 12


@dataclass(frozen=True)
class InertiaRange:
    """A closed interval [minimum, maximum] of true inertias, 0 < minimum <= maximum."""

    minimum: float
    maximum: float

    def __post_init__(self):
        lo = require_positive("inertia_min", self.minimum)
        hi = require_positive("inertia_max", self.maximum)
        if hi < lo:
            raise InvalidArgumentError("inertia_max", hi, f"a number >= inertia_min={lo:g}")

    @classmethod
    def parse(cls, value) -> "InertiaRange":
        """Accept an ``InertiaRange``, a pair (lo, hi) or the text "lo:hi"."""
        if isinstance(value, InertiaRange):
            return value
        if isinstance(value, str):
            parts = value.split(":")
            try:
                lo, hi = (float(p) for p in parts)
            except ValueError:
                raise InvalidArgumentError("inertia_range", value, "'I_MIN:I_MAX' with two numbers > 0") from None
            return cls(lo, hi)
        try:
            lo, hi = value
        except (TypeError, ValueError):
            raise InvalidArgumentError("inertia_range", value, "a pair (I_min, I_max) or 'I_MIN:I_MAX'") from None
        return cls(lo, hi)

    @property
    def geometric_mean(self) -> float:
        return math.sqrt(self.minimum * self.maximum)

    @property
    def centre_gain_inertia(self) -> float:
        """I_0 = 2 I_min I_max/(I_min + I_max): the inertia of the centre gain g_0 (harmonic mean)."""
        return 2.0 * self.minimum * self.maximum / (self.minimum + self.maximum)

    @property
    def gain_radius(self) -> float:
        """r = (g_max - g_min)/(g_max + g_min) = (I_max - I_min)/(I_max + I_min) < 1."""
        return (self.maximum - self.minimum) / (self.maximum + self.minimum)

    def __str__(self) -> str:
        return f"[{self.minimum:g}, {self.maximum:g}]"


@dataclass(frozen=True)
class WorstCaseSensitivity:
    """max over I in [I_min, I_max] of ||W S_I||_inf, with where it is attained.

    Attributes
    ----------
    value : float
        The worst case (inf if some I in the interval destabilises the loop).
    inertia, frequency : float
        The worst inertia and frequency (rad/s; inf when the peak is |W(inf)|).
    piece : str
        "interior" (I strictly inside), "minimum", "maximum", "infinity", or "unstable".
    certificate : NormCertificate or None
        Hamiltonian certificate of ||W S_I||_inf at the worst inertia.
    endpoint_values : tuple of float
        Certified ||W S_I||_inf at I_min and I_max.
    exact_candidates : bool
        Whether the polynomial stationary points were used (False: grid and refinement only).
    consistent : bool
        Whether the certificates agree with the search to 1e-6 relative.
    """

    inertia_range: InertiaRange
    value: float
    inertia: float
    frequency: float
    piece: str
    certificate: NormCertificate | None
    endpoint_values: tuple[float, float]
    exact_candidates: bool
    consistent: bool

    def to_dict(self) -> dict:
        return {"inertia_range": [self.inertia_range.minimum, self.inertia_range.maximum],
                "worst_case_gamma": self.value, "worst_case_inertia": self.inertia,
                "worst_case_frequency_rad_s": self.frequency, "piece": self.piece,
                "endpoint_gammas": list(self.endpoint_values), "exact_candidates": self.exact_candidates,
                "consistent": self.consistent}

    def __str__(self) -> str:
        if self.piece == "unstable":
            return f"worst case over I in {self.inertia_range}: inf (unstable at I = {self.inertia:.6g})"
        return (f"worst case over I in {self.inertia_range}: ||W S_I||_inf = {self.value:.8g} at I = "
                f"{self.inertia:.6g}, w = {self.frequency:.6g} rad/s ({self.piece})")


@dataclass(frozen=True)
class RobustnessAnalysis:
    """Robust stability and performance of one controller over an inertia interval."""

    controller: str
    inertia_est: float
    gamma_nominal: float
    weight_at_infinity: float
    stable_inertia_intervals: tuple[tuple[float, float], ...]
    robustly_stable: bool
    worst_case: WorstCaseSensitivity
    performance_level: float
    performance_margin: float

    @property
    def stable_inertia_ratios(self) -> tuple[tuple[float, float], ...]:
        return tuple((lo / self.inertia_est, hi / self.inertia_est) for lo, hi in self.stable_inertia_intervals)

    def to_dict(self) -> dict:
        out = {"controller": self.controller, "inertia_est": self.inertia_est,
               "gamma_nominal": self.gamma_nominal, "weight_at_infinity": self.weight_at_infinity,
               "stable_inertia_intervals": [list(iv) for iv in self.stable_inertia_intervals],
               "stable_inertia_ratios": [list(iv) for iv in self.stable_inertia_ratios],
               "robustly_stable": self.robustly_stable}
        out.update(self.worst_case.to_dict())
        out.update({"performance_level": self.performance_level, "performance_margin": self.performance_margin})
        return out

    def __str__(self) -> str:
        intervals = ", ".join(f"({lo:.6g}, {hi:.6g})" for lo, hi in self.stable_inertia_intervals) or "none"
        return (f"{self.controller} (I_hat = {self.inertia_est:g}): nominal ||W S|| = {self.gamma_nominal:.6g}; "
                f"{self.worst_case}; stable for I in {intervals}; robust-performance margin "
                f"{self.performance_margin:.4g} at level {self.performance_level:.6g}")


def _split(controller, inertia_est):
    if isinstance(controller, JointController):
        return controller.name, controller.feedback, controller.inertia_est
    if isinstance(controller, (control.TransferFunction, control.StateSpace)):
        est = math.nan if inertia_est is None else require_positive("inertia_est", inertia_est)
        return "controller", controller, est
    raise InvalidArgumentError("controller", type(controller).__name__,
                               "a JointController, control.TransferFunction or control.StateSpace")


def stable_inertia_intervals(controller) -> tuple[tuple[float, float], ...]:
    """Exact intervals of I in (0, inf) for which C/(I s^2) is stable.

    chi_I = I s^2 d + n = I (s^2 d + (1/I) n), so the g-intervals of
    ``stable_gain_intervals(s^2 d, n)`` map to I = 1/g.
    """
    _, feedback, _ = _split(controller, None)
    n, d = tf_coefficients(feedback)
    gains = stable_gain_intervals(np.polymul([1.0, 0.0, 0.0], d), n)
    return tuple(sorted((1.0 / hi if hi else math.inf, 1.0 / lo if lo else math.inf) for lo, hi in gains))


def _weight_times_s2(weight) -> tuple[np.ndarray, np.ndarray]:
    num, den = tf_coefficients(weight)
    num2, den2 = strip_common_origin_roots(np.polymul(num, [1.0, 0.0, 0.0]), den)
    if den2[-1] == 0.0:
        raise InvalidArgumentError("weight", "more than two poles at s = 0",
                                   "a weight with at most the plant's double pole at s = 0")
    return num2, den2


def weighted_sensitivity(controller, inertia: float, *, weight=None) -> control.TransferFunction:
    """Return W S_I with the weight's integrators cancelled exactly (a minimal SISO realisation).

    W S_I = Ws2 I d/(I s^2 d + n) with Ws2 = W s^2 (module docstring).
    """
    inertia = require_positive("inertia", inertia)
    _, feedback, _ = _split(controller, None)
    n, d = tf_coefficients(feedback)
    wn, wd = _weight_times_s2(sensitivity_weight() if weight is None else weight)
    chi = trim(np.polyadd(inertia * np.polymul([1.0, 0.0, 0.0], d), n))
    num, den = strip_common_origin_roots(inertia * np.polymul(wn, d), np.polymul(wd, chi))
    return control.tf(num, den)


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
        """Envelope of the controller num/den over ``inertia_range`` with ``weight`` (default Eq. 20)."""
        rng = InertiaRange.parse(inertia_range)
        wn, wd = _weight_times_s2(sensitivity_weight() if weight is None else weight)
        return cls(trim(num), trim(den), wn, wd, rng.minimum, rng.maximum)

    def evaluate(self, omega):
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
        return value, inertia

    def stationary_candidates(self) -> np.ndarray | None:
        """Positive frequencies where a piece is stationary or the pieces switch (None if degree too high)."""
        scale = _frequency_scale(self.n, self.d, self.wn, self.wd)
        n, d, wn, wd = (_scale(p, scale) for p in (self.n, self.d, self.wn, self.wd))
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


def weighted_sensitivity_envelope(controller, inertia_range, omega, *, weight=None) -> tuple[np.ndarray, np.ndarray]:
    """Return (max over I in the interval of |W S_I(j w)|, the maximising I) at each ``omega``."""
    lo_hi = InertiaRange.parse(inertia_range)
    _, feedback, _ = _split(controller, None)
    n, d = tf_coefficients(feedback)
    wn, wd = _weight_times_s2(sensitivity_weight() if weight is None else weight)
    value, inertia = SensitivityEnvelope(n, d, wn, wd, lo_hi.minimum, lo_hi.maximum).evaluate(omega)
    return np.sqrt(value), inertia


def worst_case_weighted_sensitivity(controller, inertia_range, *, weight=None,
                                    grid_points: int = _GRID_POINTS) -> WorstCaseSensitivity:
    """Exact max over I in [I_min, I_max] of ||W S_I||_inf (method in the module docstring).

    Parameters
    ----------
    controller : JointController, control.TransferFunction or control.StateSpace
        The feedback C(s) (a state-space controller is converted to a transfer function).
    inertia_range : InertiaRange, (I_min, I_max) or "I_MIN:I_MAX"
        The true inertias.
    weight : control.TransferFunction, optional
        W(s) with at most a double pole at 0; default Eq. (20) with omega_a = 15, b = 45.
    grid_points : int
        Size of the logarithmic grid joined to the exact candidates.

    Returns
    -------
    WorstCaseSensitivity
        ``value`` = inf, ``piece`` = "unstable" and ``inertia`` = a destabilising
        inertia in the interval if the loop is not stable on the whole interval.
    """
    rng = InertiaRange.parse(inertia_range)
    weight = sensitivity_weight() if weight is None else weight
    _, feedback, _ = _split(controller, None)
    intervals = stable_inertia_intervals(feedback)
    unstable_at = _first_unstable(intervals, rng)
    if unstable_at is not None:
        return WorstCaseSensitivity(inertia_range=rng, value=math.inf, inertia=unstable_at, frequency=math.nan,
                                    piece="unstable", certificate=None, endpoint_values=(math.inf, math.inf),
                                    exact_candidates=False, consistent=True)
    n, d = tf_coefficients(feedback)
    wn, wd = _weight_times_s2(weight)
    env = SensitivityEnvelope(n, d, wn, wd, rng.minimum, rng.maximum)
    w_inf = _weight_at_infinity(weight)

    omega = _grid(n, d, wn, wd, rng, grid_points)
    values, _ = env.evaluate(omega)
    candidates = [0.0]
    interior = np.flatnonzero((values[1:-1] >= values[:-2]) & (values[1:-1] >= values[2:])) + 1
    brackets = [(omega[i - 1], omega[i + 1]) for i in interior[np.argsort(-values[interior])][:_REFINE_TOP]]
    exact = env.stationary_candidates()
    if exact is not None:
        brackets += [(w * (1 - 1e-4), w * (1 + 1e-4)) for w in exact if w > 0]
    for lo_w, hi_w in brackets:
        candidates.append(_refine(env, lo_w, hi_w))
    cand = np.asarray(candidates)
    cand_values, cand_inertia = env.evaluate(cand)
    best = int(np.argmax(cand_values))
    value, frequency, inertia = math.sqrt(cand_values[best]), float(cand[best]), float(cand_inertia[best])
    piece = "minimum" if inertia == rng.minimum else "maximum" if inertia == rng.maximum else "interior"
    if w_inf >= value:
        value, frequency, piece = w_inf, math.inf, "infinity"

    endpoints = tuple(hinf_norm(weighted_sensitivity(feedback, i, weight=weight)).value
                      for i in (rng.minimum, rng.maximum))
    certificate = hinf_norm(weighted_sensitivity(feedback, inertia, weight=weight))
    best_certified = max(certificate.value, *endpoints)
    consistent = best_certified <= value * (1 + _CERT_RTOL) and certificate.consistent
    if best_certified > value:  # the search missed a peak the certificate found: report the larger
        value = best_certified
        if endpoints[0] == best_certified or endpoints[1] == best_certified:
            inertia = rng.minimum if endpoints[0] == best_certified else rng.maximum
            piece = "minimum" if inertia == rng.minimum else "maximum"
            frequency = hinf_norm(weighted_sensitivity(feedback, inertia, weight=weight)).peak_frequency
        else:
            frequency = certificate.peak_frequency
    return WorstCaseSensitivity(inertia_range=rng, value=float(value), inertia=inertia, frequency=frequency,
                                piece=piece, certificate=certificate, endpoint_values=endpoints,
                                exact_candidates=exact is not None, consistent=bool(consistent))


def performance_margin(controller, inertia_range, level: float, *, weight=None, inertia_centre=None,
                       rtol: float = 1e-4) -> float:
    """Largest k such that max ||W S_I||_inf <= level for g = I_c/I in g_0 [1 - k r, 1 + k r].

    The interval is scaled about its centre gain g_0 (I_0 = harmonic mean of the
    end points), r = (I_max - I_min)/(I_max + I_min); k r < 1 keeps g > 0, so
    the margin is at most 1/r. k >= 1 means robust performance at ``level`` holds on
    the given interval; the value is 0 if the level fails at I_0 itself.
    Bisection on k is valid because the scaled intervals are nested.
    """
    rng = InertiaRange.parse(inertia_range)
    level = require_positive("level", level)
    r = rng.gain_radius
    centre = rng.centre_gain_inertia if inertia_centre is None else require_positive("inertia_centre", inertia_centre)

    def worst(k: float) -> float:
        kr = min(k * r, 1.0 - 1e-9)
        return worst_case_weighted_sensitivity(controller, (centre / (1 + kr), centre / (1 - kr)),
                                               weight=weight, grid_points=800).value
    if worst(0.0) > level:
        return 0.0
    k_max = 1.0 / r if r > 0 else math.inf
    if r == 0 or worst(k_max) <= level:
        return k_max
    lo, hi = 0.0, k_max
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if worst(mid) <= level else (lo, mid)
    return lo


def robustness_analysis(controller, inertia_range, *, weight=None, performance_level: float | None = None,
                        inertia_est: float | None = None) -> RobustnessAnalysis:
    """Robust stability set, nominal and worst-case ||W S||_inf and robust-performance margin.

    ``performance_level`` defaults to the worst case itself (margin 1 by
    construction is uninformative, so then the margin is reported as NaN).
    """
    rng = InertiaRange.parse(inertia_range)
    name, feedback, est = _split(controller, inertia_est)
    weight = sensitivity_weight() if weight is None else weight
    intervals = stable_inertia_intervals(feedback)
    robust = _first_unstable(intervals, rng) is None
    nominal_inertia = est if math.isfinite(est) else rng.geometric_mean
    nominal = hinf_norm(weighted_sensitivity(feedback, nominal_inertia, weight=weight)).value \
        if any(lo < nominal_inertia < hi for lo, hi in intervals) else math.inf
    worst = worst_case_weighted_sensitivity(feedback, rng, weight=weight)
    if performance_level is None:
        level, margin = worst.value, math.nan
    else:
        level = require_positive("performance_level", performance_level)
        margin = performance_margin(feedback, rng, level, weight=weight)
    return RobustnessAnalysis(controller=name, inertia_est=nominal_inertia, gamma_nominal=nominal,
                              weight_at_infinity=_weight_at_infinity(weight), stable_inertia_intervals=intervals,
                              robustly_stable=robust, worst_case=worst, performance_level=level,
                              performance_margin=margin)


def _first_unstable(intervals, rng: InertiaRange) -> float | None:
    for lo, hi in intervals:
        if lo < rng.minimum and rng.maximum < hi:
            return None
    for lo, hi in intervals:  # a destabilising inertia: an interval edge inside [I_min, I_max]
        for edge in (lo, hi):
            if rng.minimum <= edge <= rng.maximum:
                return float(edge)
    return rng.minimum


def _weight_at_infinity(weight) -> float:
    num, den = tf_coefficients(weight)
    if num.size > den.size:
        raise InvalidArgumentError("weight", "improper", "a proper weight W(s)")
    return abs(num[0] / den[0]) if num.size == den.size else 0.0


def _refine(env: SensitivityEnvelope, lo_w: float, hi_w: float) -> float:
    lo_w, hi_w = max(lo_w, 1e-300), max(hi_w, 2e-300)
    result = scipy.optimize.minimize_scalar(lambda x: -env.evaluate(math.exp(x))[0][0],
                                            bounds=(math.log(lo_w), math.log(hi_w)), method="bounded",
                                            options={"xatol": 1e-10})
    return math.exp(result.x)


def _grid(n, d, wn, wd, rng: InertiaRange, points: int) -> np.ndarray:
    mags = []
    for inertia in (rng.minimum, rng.maximum):
        chi = trim(np.polyadd(inertia * np.polymul([1.0, 0.0, 0.0], d), n))
        mags.append(np.abs(np.roots(chi)))
    mags.append(np.abs(np.roots(wn)) if wn.size > 1 else np.ones(1))
    mags.append(np.abs(np.roots(wd)) if wd.size > 1 else np.ones(1))
    mags = np.concatenate(mags)
    mags = mags[mags > 0]
    return np.concatenate([[0.0], np.geomspace(mags.min() * 1e-3, mags.max() * 1e3, points)])


def _frequency_scale(*polys) -> float:
    roots = np.concatenate([np.abs(np.roots(trim(p))) for p in polys if trim(p).size > 1])
    roots = roots[roots > 0]
    return float(np.exp(np.mean(np.log(roots)))) if roots.size else 1.0


def _scale(poly, scale: float) -> np.ndarray:
    poly = trim(poly)
    out = poly * scale ** np.arange(poly.size - 1, -1, -1.0)
    return out / np.max(np.abs(out))


def _even_part_u(poly_w: np.ndarray) -> np.ndarray:
    """Coefficients in u = w^2 of an even polynomial in w (highest power first)."""
    poly_w = trim(poly_w)
    if (poly_w.size - 1) % 2:
        poly_w = np.concatenate([[0.0], poly_w])
    return trim(poly_w[::2])


def _real_imag_w(poly) -> tuple[np.ndarray, np.ndarray]:
    poly = trim(poly)
    degree = poly.size - 1
    real, imag = np.zeros(poly.size), np.zeros(poly.size)
    for index, c in enumerate(poly):
        unit = (1j) ** (degree - index)
        real[index], imag[index] = c * unit.real, c * unit.imag
    return real, imag


def _squared_magnitude_u(poly) -> np.ndarray:
    re, im = _real_imag_w(poly)
    return _even_part_u(np.polyadd(np.polymul(re, re), np.polymul(im, im)))


def _cross_terms_u(n, d) -> tuple[np.ndarray, np.ndarray]:
    """Re(n conj d) and Im(n conj d)^2 at s = j w, as polynomials in u = w^2."""
    nr, ni = _real_imag_w(n)
    dr, di = _real_imag_w(d)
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
