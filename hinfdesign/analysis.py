r"""Loop analysis of a joint controller against the true inertia I (exact, polynomial-based).

For G_I(s) = 1/(I s^2) and C = n_C/d_C the closed-loop characteristic
polynomial is chi(s) = I s^2 d_C(s) + n_C(s). A gain factor g on the loop
(g = I_hat/I is what a mis-estimated inertia does) gives
p(s) + g q(s) with p = I s^2 d_C, q = n_C. The set of g in (0, inf) for which
it is Hurwitz changes only where a root crosses the imaginary axis, i.e. at
p(j w) + g q(j w) = 0 for real w, so g = -p(jw)/q(jw) must be real:

    Im(p(j w) conj(q(j w))) = 0,

a real polynomial equation in w (w = 0 always solves it: g = -p(0)/q(0)), plus
the gain where the leading coefficient vanishes. Between consecutive
breakpoints stability is constant and is decided at one interior point. This
gives the exact stable intervals (no grid), hence both gain margins and the
set of stable inertia ratios I/I_hat. The phase margin uses the exact
crossovers, the positive roots of |n_L(jw)|^2 - |d_L(jw)|^2; the peaks of |S|
and |T| are certified by :func:`hinfdesign.numerics.norms.hinf_norm`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import control
import numpy as np

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.paper.controllers import JointController
from hinfdesign.paper.plant import PAPER_INERTIA_ESTIMATE
from hinfdesign.numerics.norms import hinf_norm
from hinfdesign.numerics.polynomials import (frequency_scale, is_hurwitz, nonnegative_real_roots, real_imag_parts,
                                             scale_polynomial, scaled, tf_coefficients, trim)
from hinfdesign.validation import (require_continuous_time, require_finite_array, require_instance,
                                   require_positive)

__all__ = [
    "LoopAnalysis",
    "LoopMargins",
    "loop_margins",
    "LoopResponse",
    "stable_gain_intervals",
    "stable_inertia_intervals",
    "stable_inertia_ratios",
    "phase_margin",
    "closed_loop_polynomial",
    "sensitivity_functions",
    "loop_response",
    "analyze_loop",
]


@dataclass(frozen=True)
class LoopMargins:
    """The margins, peaks and closed-loop poles of a loop, with their dB forms and JSON entries.

    Gain margins are factors on the loop gain: the loop stays stable for every
    factor in (gain_margin_lower, gain_margin); ``inf`` / 0 where there is no limit.
    """

    stable: bool
    gain_margin: float
    gain_margin_lower: float
    phase_margin_deg: float
    crossover_rad_s: float
    peak_sensitivity: float
    peak_sensitivity_rad_s: float
    peak_complementary: float
    closed_loop_poles: tuple[complex, ...]

    @property
    def gain_margin_db(self) -> float:
        return _db(self.gain_margin)

    @property
    def gain_margin_lower_db(self) -> float:
        return _db(self.gain_margin_lower)

    def margins_dict(self) -> dict:
        return {"stable": self.stable, "gain_margin": self.gain_margin, "gain_margin_db": self.gain_margin_db,
                "gain_margin_lower": self.gain_margin_lower, "gain_margin_lower_db": self.gain_margin_lower_db,
                "phase_margin_deg": self.phase_margin_deg, "crossover_rad_s": self.crossover_rad_s,
                "peak_sensitivity": self.peak_sensitivity, "peak_sensitivity_rad_s": self.peak_sensitivity_rad_s,
                "peak_complementary": self.peak_complementary,
                "closed_loop_poles": [complex(p) for p in self.closed_loop_poles]}


@dataclass(frozen=True)
class LoopAnalysis(LoopMargins):
    """Margins and peaks of the loop C(s)/(I s^2) for one true inertia I.

    Gain margins are factors on the loop gain: the loop stays stable for every
    factor in (gain_margin_lower, gain_margin); ``inf`` / 0 where there is no limit.
    """

    controller: str
    inertia: float
    inertia_est: float
    stable_inertia_ratios: tuple[tuple[float, float], ...]

    def to_dict(self) -> dict:
        """The analysis as a dict of its fields (poles as Python complex numbers, for :mod:`studies.jsonio`).

        Returns
        -------
        dict
        """
        return {"controller": self.controller, "inertia": self.inertia, "inertia_est": self.inertia_est,
                **self.margins_dict(), "stable_inertia_ratios": [list(iv) for iv in self.stable_inertia_ratios]}

    def __str__(self) -> str:
        ratios = ", ".join(f"({lo:.6g}, {hi:.6g})" for lo, hi in self.stable_inertia_ratios) or "none"
        return (f"{self.controller} loop at I = {self.inertia:g} (I_hat = {self.inertia_est:g}): "
                f"{'stable' if self.stable else 'UNSTABLE'}; gain margin {self.gain_margin_db:.3g} dB / "
                f"{self.gain_margin_lower_db:.3g} dB; phase margin {self.phase_margin_deg:.4g} deg at "
                f"{self.crossover_rad_s:.4g} rad/s; peak |S| {self.peak_sensitivity:.4g}; "
                f"stable for I/I_hat in {ratios}")


@dataclass(frozen=True)
class LoopResponse:
    """Frequency responses L, S, T on a frequency grid (rad/s)."""

    omega: np.ndarray
    loop: np.ndarray
    sensitivity: np.ndarray
    complementary: np.ndarray


def _db(factor: float) -> float:
    if factor == math.inf:
        return math.inf
    if factor == 0.0:
        return -math.inf
    return 20.0 * math.log10(factor) if factor > 0 else math.nan


def stable_gain_intervals(p, q) -> tuple[tuple[float, float], ...]:
    """Exact intervals of g in (0, inf) for which p(s) + g q(s) is Hurwitz (module docstring).

    Parameters
    ----------
    p, q : array_like
        Real polynomial coefficients, highest power first.

    Returns
    -------
    tuple of (float, float)
        Disjoint open intervals (lo, hi), sorted; hi may be inf; empty if no g > 0 stabilises.
    """
    p, q = trim(p), trim(q)
    omega0 = frequency_scale(p, q)
    p_s, q_s = scaled(p, omega0), scaled(q, omega0)
    gain_unit = np.max(np.abs(scale_polynomial(p, omega0))) / np.max(np.abs(scale_polynomial(q, omega0)))
    pr, pi = real_imag_parts(p_s)
    qr, qi = real_imag_parts(q_s)
    crossing = np.polysub(np.polymul(pi, qr), np.polymul(pr, qi))
    breakpoints = []
    omegas = nonnegative_real_roots(crossing) if np.any(crossing) else np.zeros(1)
    for w in np.concatenate([omegas, [0.0]]):
        pw, qw = np.polyval(p_s, 1j * w), np.polyval(q_s, 1j * w)
        if abs(qw) > 1e-14:
            g = -pw / qw
            if g.real > 0 and abs(g.imag) <= 1e-6 * abs(g):
                breakpoints.append(g.real)
    if p_s.size == q_s.size and q_s[0] != 0:
        g = -p_s[0] / q_s[0]
        if g > 0:
            breakpoints.append(g)
    edges = np.unique(np.concatenate([[0.0], np.asarray(breakpoints, dtype=float), [math.inf]]))
    intervals: list[list[float]] = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        mid = (hi / 2 if lo == 0 else 2 * lo if hi == math.inf else math.sqrt(lo * hi)) if (lo or hi != math.inf) else 1.0
        if is_hurwitz(np.polyadd(p_s, mid * q_s)):
            if intervals and intervals[-1][1] == lo:
                intervals[-1][1] = hi
            else:
                intervals.append([lo, hi])
    return tuple((float(lo * gain_unit), float(hi * gain_unit)) for lo, hi in intervals)


def closed_loop_polynomial(controller, inertia: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The characteristic polynomial of C/(I s^2) and its two parts.

    Parameters
    ----------
    controller : JointController or control.TransferFunction or control.StateSpace
        The controller C = n_C / d_C.
    inertia : float
        I > 0.

    Returns
    -------
    chi, p, q : numpy.ndarray
        chi = p + q with p = I s^2 d_C and q = n_C.
    """
    inertia = require_positive("inertia", inertia)
    num_c, den_c = tf_coefficients(_feedback(controller))
    p = inertia * np.polymul([1.0, 0.0, 0.0], den_c)
    return trim(np.polyadd(p, num_c)), p, num_c


def stable_inertia_intervals(feedback, *, inertia_unit: float = 1.0) -> tuple[tuple[float, float], ...]:
    """Exact intervals of I / ``inertia_unit`` in (0, inf) for which the loop C/(I s^2) is stable.

    With I = rho I_u (I_u = ``inertia_unit``) the characteristic polynomial is
    rho I_u s^2 d_C + n_C, i.e. the gain factor g = 1/rho on the loop C/(I_u s^2), so
    the rho-intervals are the images of the g-intervals of :func:`stable_gain_intervals`
    (p = I_u s^2 d_C, q = n_C) under g -> 1/g.

    Parameters
    ----------
    feedback : JointController or control.TransferFunction or control.StateSpace
        The controller C (a :class:`JointController`'s feedback part).
    inertia_unit : float, optional
        The unit of the intervals: 1.0 gives inertias, I_hat gives ratios I / I_hat.

    Returns
    -------
    tuple of (float, float)
        Disjoint open intervals (lo, hi), sorted; hi may be inf.
    """
    _, p, q = closed_loop_polynomial(feedback, inertia_unit)
    gains = stable_gain_intervals(p, q)
    return tuple(sorted((1.0 / hi if hi else math.inf, 1.0 / lo if lo else math.inf) for lo, hi in gains))


def stable_inertia_ratios(controller: JointController) -> tuple[tuple[float, float], ...]:
    """Exact intervals of I/I_hat in (0, inf) for which the loop C/(I s^2) is stable.

    Parameters
    ----------
    controller : JointController
        The controller, with its design inertia I_hat.

    Returns
    -------
    tuple of (float, float)
        :func:`stable_inertia_intervals` in units of I_hat.
    """
    return stable_inertia_intervals(controller, inertia_unit=controller.inertia_est)


def phase_margin(num_l, den_l) -> tuple[float, float]:
    """The phase margin of L = num/den at its exact crossovers.

    The margin is the smallest 180 + arg L(j w_c) (wrapped to (-180, 180]) over all
    crossovers |L(j w_c)| = 1, the positive roots of |num(j w)|^2 - |den(j w)|^2.

    Parameters
    ----------
    num_l, den_l : array_like
        Loop numerator and denominator, highest power first.

    Returns
    -------
    margin : float
        Degrees; inf when |L| never crosses 1.
    crossover : float
        The crossover of the smallest margin (rad/s); nan when there is none.
    """
    num_l, den_l = trim(num_l), trim(den_l)
    omega0 = frequency_scale(num_l, den_l)
    n_s, d_s = scale_polynomial(num_l, omega0), scale_polynomial(den_l, omega0)
    unit = np.max(np.abs(d_s))
    n_s, d_s = n_s / unit, d_s / unit
    nr, ni = real_imag_parts(n_s)
    dr, di = real_imag_parts(d_s)
    magnitude_gap = np.polysub(np.polyadd(np.polymul(nr, nr), np.polymul(ni, ni)),
                               np.polyadd(np.polymul(dr, dr), np.polymul(di, di)))
    best = (math.inf, math.nan)
    for w in nonnegative_real_roots(magnitude_gap):
        if w == 0.0:
            continue
        value = np.polyval(n_s, 1j * w) / np.polyval(d_s, 1j * w)
        margin = 180.0 + math.degrees(np.angle(value))
        margin = (margin + 180.0) % 360.0 - 180.0 if margin > 180.0 else margin
        if margin < best[0]:
            best = (margin, float(w * omega0))
    return best


def sensitivity_functions(controller, inertia: float) -> tuple[control.TransferFunction, control.TransferFunction]:
    """S and T of the loop C/(I s^2), formed from polynomials without cancellation.

    Parameters
    ----------
    controller : JointController or control.TransferFunction or control.StateSpace
        The controller C.
    inertia : float
        I > 0.

    Returns
    -------
    sensitivity, complementary : control.TransferFunction
        S = p / chi and T = q / chi (:func:`closed_loop_polynomial`).
    """
    chi, p, q = closed_loop_polynomial(controller, inertia)
    return control.tf(p, chi), control.tf(q, chi)


def loop_response(controller, inertia: float, omega) -> LoopResponse:
    """L, S and T of the loop C/(I s^2) at the frequencies ``omega``.

    Parameters
    ----------
    controller : JointController or control.TransferFunction or control.StateSpace
        The controller C.
    inertia : float
        I > 0.
    omega : array_like
        Frequencies (rad/s), one-dimensional, finite.

    Returns
    -------
    LoopResponse

    Raises
    ------
    InvalidArgumentError
        If ``omega`` or ``inertia`` is invalid.
    """
    omega = require_finite_array("omega", omega, ndim=(1,))
    inertia = require_positive("inertia", inertia)
    num_c, den_c = tf_coefficients(_feedback(controller))
    s = 1j * omega
    loop = np.polyval(num_c, s) / (np.polyval(den_c, s) * inertia * s**2)
    return LoopResponse(omega=omega, loop=loop, sensitivity=1.0 / (1.0 + loop), complementary=loop / (1.0 + loop))


def loop_margins(p, q) -> dict:
    """The :class:`LoopMargins` fields of the loop L = q/p (chi = p + q, S = p/chi, T = q/chi), exactly.

    Gain margins from :func:`stable_gain_intervals`, the phase margin from
    :func:`phase_margin`, the peaks of |S| and |T| certified by :func:`hinf_norm`
    (inf when the loop is unstable). The loop is first divided through by the power of two
    nearest chi's largest coefficient, which changes no ratio and rounds nothing: the figures
    are those of L whatever the units of C and G (an I_hat of 1e-20 gives coefficients near 1e-20).
    """
    largest = float(np.max(np.abs(np.polyadd(p, q))))
    scale = math.ldexp(1.0, math.frexp(largest)[1]) if largest > 0 and math.isfinite(largest) else 1.0
    p, q = np.asarray(p, float) / scale, np.asarray(q, float) / scale
    chi = trim(np.polyadd(p, q))
    stable = is_hurwitz(chi)
    upper, lower = math.nan, math.nan
    for lo, hi in stable_gain_intervals(p, q):
        if lo < 1.0 < hi:
            lower, upper = lo, hi
    pm, crossover = phase_margin(q, p)
    if stable:
        s_cert, t_cert = hinf_norm(control.tf(p, chi)), hinf_norm(control.tf(q, chi))
        peak_s, peak_s_w, peak_t = s_cert.value, s_cert.peak_frequency, t_cert.value
    else:
        peak_s, peak_s_w, peak_t = math.inf, math.nan, math.inf
    return {"stable": stable, "gain_margin": upper, "gain_margin_lower": lower, "phase_margin_deg": pm,
            "crossover_rad_s": crossover, "peak_sensitivity": peak_s, "peak_sensitivity_rad_s": peak_s_w,
            "peak_complementary": peak_t, "closed_loop_poles": tuple(complex(z) for z in np.roots(chi))}


def analyze_loop(controller, *, inertia: float | None = None, inertia_est: float | None = None) -> LoopAnalysis:
    """Analyse ``controller`` on the true inertia ``inertia`` (default: its I_hat).

    Parameters
    ----------
    controller : JointController or control.TransferFunction or control.StateSpace
        The controller C(s) (u = C (r - y)): a :class:`JointController` with its design
        inertia I_hat, or a continuous-time SISO python-control system.
    inertia : float, optional
        The true inertia I.
    inertia_est : float, optional
        I_hat, the unit of the stable inertia ratios: default the JointController's own, or
        the paper's 0.71 (Section 5) for a bare LTI controller, which carries none.

    Returns
    -------
    LoopAnalysis
        Stability, both gain margins and the phase margin (exact, module docstring),
        the peaks of |S| and |T| certified by :func:`hinfdesign.numerics.norms.hinf_norm`,
        the closed-loop poles and the exact stable set of inertia ratios.

    Raises
    ------
    InvalidArgumentError
        If ``controller`` is neither, is discrete-time or not SISO, or an inertia is not positive.
    """
    controller = _joint(controller, inertia_est)
    inertia = controller.inertia_est if inertia is None else require_positive("inertia", inertia)
    _, p, q = closed_loop_polynomial(controller, inertia)
    return LoopAnalysis(controller=controller.name, inertia=inertia, inertia_est=controller.inertia_est,
                        **loop_margins(p, q), stable_inertia_ratios=stable_inertia_ratios(controller))


def _joint(controller, inertia_est: float | None) -> JointController:
    """``controller`` as a JointController: an LTI C(s) named "C", checked SISO and continuous-time."""
    require_instance("controller", controller, (JointController, control.TransferFunction, control.StateSpace),
                     "a JointController (paper_controller(...)) or a SISO control.TransferFunction/StateSpace")
    if isinstance(controller, JointController):
        if inertia_est is None:
            return controller
        return dataclasses.replace(controller, inertia_est=require_positive("inertia_est", inertia_est))
    require_continuous_time("controller", controller)
    if controller.ninputs != 1 or controller.noutputs != 1:
        raise InvalidArgumentError("controller", f"{controller.noutputs}x{controller.ninputs} system",
                                   "a SISO system (1x1)")
    estimate = PAPER_INERTIA_ESTIMATE if inertia_est is None else require_positive("inertia_est", inertia_est)
    return JointController(name="C", feedback=controller, inertia_est=estimate)


def _feedback(controller):
    return controller.feedback if isinstance(controller, JointController) else controller
