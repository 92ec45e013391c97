r"""Robustness of a joint controller over an inertia interval [I_min, I_max]: exact worst cases.

A controller C = n/d designed for I_hat runs on the true plant 1/(I s^2),
I in [I_min, I_max]. This module computes, without sampling the parameter:

1. the *robust-stability set*: the exact intervals of I for which
   chi_I(s) = I s^2 d(s) + n(s) is Hurwitz (:func:`hinfdesign.analysis.stable_inertia_intervals`:
   the exact gain intervals of :func:`hinfdesign.analysis.stable_gain_intervals` with g = 1/I);
2. the *worst-case weighted sensitivity* max over I in [I_min, I_max] of ||W S_I||_inf,
   with the inertia and the frequency where it is attained;
3. the *robust-performance margin*: the largest factor by which the interval
   can grow about its centre (in the loop gain g = I_hat/I, as in
   :mod:`hinfdesign.robust.robust_youla`) while the worst case stays below a level.

The worst case over I is exact: :mod:`hinfdesign.robust.envelope` derives the
closed-form maximum over I at each frequency that this search runs on.

Limits: |W S_I(j inf)| = |W(inf)| = b/omega_a^3 for every I and every proper C
(S_I(inf) = 1 because the plant has relative degree 2), so no controller gets
below it at any inertia (:mod:`hinfdesign.paper.analytic`, item 3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
import scipy.optimize

from hinfdesign.analysis import stable_inertia_intervals  # re-exported: the one definition
from hinfdesign.paper.controllers import JointController
from hinfdesign.errors import InvalidArgumentError
from hinfdesign.robust.inertia_range import InertiaRange
from hinfdesign.numerics.norms import NormCertificate, hinf_norm
from hinfdesign.numerics.polynomials import strip_common_origin_roots, tf_coefficients, trim
from hinfdesign.robust.envelope import Envelope, SensitivityEnvelope, weight_times_s2
from hinfdesign.validation import require_positive
from hinfdesign.paper.weights import high_frequency_gain, sensitivity_weight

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
_GRID_POINTS = 3000
_REFINE_TOP = 12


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
        """The worst case as a JSON-ready dict.

        Returns
        -------
        dict
        """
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
        """The analysis as a JSON-ready dict.

        Returns
        -------
        dict
        """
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


def weighted_sensitivity(controller, inertia: float, *, weight=None) -> control.TransferFunction:
    """W S_I with the weight's integrators cancelled exactly (a minimal SISO realisation).

    W S_I = Ws2 I d/(I s^2 d + n) with Ws2 = W s^2 (module docstring).

    Parameters
    ----------
    controller : JointController or control.TransferFunction or control.StateSpace
        The controller C = n/d.
    inertia : float
        I > 0.
    weight : control.TransferFunction, optional
        W(s); default Eq. (20) with the paper's values.

    Returns
    -------
    control.TransferFunction
    """
    inertia = require_positive("inertia", inertia)
    _, feedback, _ = _split(controller, None)
    n, d = tf_coefficients(feedback)
    wn, wd = weight_times_s2(sensitivity_weight() if weight is None else weight)
    chi = trim(np.polyadd(inertia * np.polymul([1.0, 0.0, 0.0], d), n))
    num, den = strip_common_origin_roots(inertia * np.polymul(wn, d), np.polymul(wd, chi))
    return control.tf(num, den)


def weighted_sensitivity_envelope(controller, inertia_range, omega, *, weight=None) -> Envelope:
    """max over I in the interval of |W S_I(j w)|, and the maximising I, at each ``omega``.

    Parameters
    ----------
    controller : JointController or control.TransferFunction or control.StateSpace
        The controller C.
    inertia_range : InertiaRange or (float, float)
        The interval of inertias.
    omega : array_like
        Frequencies (rad/s).
    weight : control.TransferFunction, optional
        W(s); default Eq. (20) with the paper's values.

    Returns
    -------
    Envelope
        ``value`` = max_I |W S_I(j w)| (not squared), ``maximiser`` = the maximising I.

    References
    ----------
    :mod:`hinfdesign.robust.envelope` (the closed form of the maximum over I).
    """
    lo_hi = InertiaRange.of(inertia_range)
    _, feedback, _ = _split(controller, None)
    n, d = tf_coefficients(feedback)
    wn, wd = weight_times_s2(sensitivity_weight() if weight is None else weight)
    env = SensitivityEnvelope(n, d, wn, wd, lo_hi.minimum, lo_hi.maximum).evaluate(omega)
    return Envelope(value=np.sqrt(env.value), maximiser=env.maximiser)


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
    rng = InertiaRange.of(inertia_range)
    weight = sensitivity_weight() if weight is None else weight
    _, feedback, _ = _split(controller, None)
    intervals = stable_inertia_intervals(feedback)
    unstable_at = _first_unstable(intervals, rng)
    if unstable_at is not None:
        return WorstCaseSensitivity(inertia_range=rng, value=math.inf, inertia=unstable_at, frequency=math.nan,
                                    piece="unstable", certificate=None, endpoint_values=(math.inf, math.inf),
                                    exact_candidates=False, consistent=True)
    n, d = tf_coefficients(feedback)
    wn, wd = weight_times_s2(weight)
    env = SensitivityEnvelope(n, d, wn, wd, rng.minimum, rng.maximum)
    w_inf = high_frequency_gain(weight)

    omega = _grid(n, d, wn, wd, rng, grid_points)
    values = env.evaluate(omega).value
    candidates = [0.0]
    interior = np.flatnonzero((values[1:-1] >= values[:-2]) & (values[1:-1] >= values[2:])) + 1
    brackets = [(omega[i - 1], omega[i + 1]) for i in interior[np.argsort(-values[interior])][:_REFINE_TOP]]
    exact = env.stationary_candidates()
    if exact is not None:
        brackets += [(w * (1 - 1e-4), w * (1 + 1e-4)) for w in exact if w > 0]
    for lo_w, hi_w in brackets:
        candidates.append(_refine(env, lo_w, hi_w))
    cand = np.asarray(candidates)
    cand_env = env.evaluate(cand)
    cand_values, cand_inertia = cand_env.value, cand_env.maximiser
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

    Parameters
    ----------
    controller : JointController or control.TransferFunction or control.StateSpace
        The controller C.
    inertia_range : InertiaRange or (float, float)
        [I_min, I_max].
    level : float
        The performance level on max_I ||W S_I||_inf.
    weight : control.TransferFunction, optional
        W(s); default Eq. (20).
    inertia_centre : float, optional
        I_c; default I_0.
    rtol : float, optional
        Relative width of the final bracket on k.

    Returns
    -------
    float
        k in [0, 1/r].
    """
    rng = InertiaRange.of(inertia_range)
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

    Parameters
    ----------
    controller : JointController or control.TransferFunction or control.StateSpace
        The controller C.
    inertia_range : InertiaRange or (float, float)
        [I_min, I_max].
    weight : control.TransferFunction, optional
        W(s); default Eq. (20).
    performance_level : float, optional
        The level of :func:`performance_margin`; default the worst case itself (margin 1 by
        construction is uninformative, so then the margin is reported as NaN).
    inertia_est : float, optional
        I_hat for the nominal norm and the ratios (a bare transfer function only; a
        :class:`JointController` brings its own); default the interval's geometric mean.

    Returns
    -------
    RobustnessAnalysis
    """
    rng = InertiaRange.of(inertia_range)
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
                              weight_at_infinity=high_frequency_gain(weight), stable_inertia_intervals=intervals,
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


def _refine(env: SensitivityEnvelope, lo_w: float, hi_w: float) -> float:
    lo_w, hi_w = max(lo_w, 1e-300), max(hi_w, 2e-300)
    result = scipy.optimize.minimize_scalar(lambda x: -env.evaluate(math.exp(x)).value[0],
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
