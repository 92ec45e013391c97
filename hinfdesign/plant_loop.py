r"""Exact loop analysis of any SISO plant G and controller C in unity feedback.

With G = n_G/d_G and C = n_C/d_C the loop L = G C = q/p has q = n_G n_C and
p = d_G d_C (no cancellation), the closed-loop characteristic polynomial is
chi = p + q, S = p/chi and T = q/chi. The gain margins are the ends of the
interval of loop-gain factors g around 1 for which p + g q is Hurwitz, found
exactly by :func:`hinfdesign.analysis.stable_gain_intervals`; the phase margin
uses the exact crossovers of :func:`hinfdesign.analysis.phase_margin`; the
peaks of |S| and |T| are certified by :func:`hinfdesign.numerics.norms.hinf_norm`.
References: Skogestad and Postlethwaite, *Multivariable Feedback Control*
(2005), Sec. 2.4 (margins) and 4.7 (internal stability from chi).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hinfdesign.analysis import LoopMargins, loop_margins, stable_gain_intervals
from hinfdesign.errors import InvalidArgumentError
from hinfdesign.numerics.polynomials import is_hurwitz, tf_coefficients, trim

__all__ = ["PlantLoopAnalysis", "analyze_plant_loop"]


@dataclass(frozen=True)
class PlantLoopAnalysis(LoopMargins):
    """Margins, peaks and closed-loop poles of the loop G C.

    Gain margins are factors on the loop gain: the loop stays stable for every
    factor in (gain_margin_lower, gain_margin); ``inf`` / 0 where there is no limit,
    nan when the loop is unstable at factor 1.
    """

    stable_gain_intervals: tuple[tuple[float, float], ...]

    def to_dict(self) -> dict:
        return {**self.margins_dict(), "stable_gain_intervals": [list(iv) for iv in self.stable_gain_intervals]}

    def __str__(self) -> str:
        return (f"loop {'stable' if self.stable else 'UNSTABLE'}; gain margin {self.gain_margin_db:.3g} dB / "
                f"{self.gain_margin_lower_db:.3g} dB; phase margin {self.phase_margin_deg:.4g} deg at "
                f"{self.crossover_rad_s:.4g} rad/s; peak |S| {self.peak_sensitivity:.4g}, "
                f"peak |T| {self.peak_complementary:.4g}")


def analyze_plant_loop(plant, controller) -> PlantLoopAnalysis:
    """Analyse the unity-feedback loop of ``plant`` and ``controller`` (module docstring).

    Parameters
    ----------
    plant, controller : control.TransferFunction or control.StateSpace
        SISO G(s) and C(s); the controller acts on the error r - y.

    Raises
    ------
    InvalidArgumentError
        For a non-SISO system, or when the loop is not well posed (1 + G C = 0 at infinity).
    """
    n_g, d_g = tf_coefficients(plant)
    n_c, d_c = tf_coefficients(controller)
    q, p = trim(np.polymul(n_g, n_c)), trim(np.polymul(d_g, d_c))
    chi = trim(np.polyadd(p, q))
    if chi.size < max(p.size, q.size) or not np.any(chi):
        raise InvalidArgumentError("controller", "1 + G C = 0 at infinite frequency", "a well-posed loop")
    if not np.any(q):
        return _open_loop_analysis(p)
    return PlantLoopAnalysis(**loop_margins(p, q), stable_gain_intervals=stable_gain_intervals(p, q))


def _open_loop_analysis(p: np.ndarray) -> PlantLoopAnalysis:
    """The loop of a zero controller (or plant): L = 0, so chi = p, S = 1 and T = 0 at every frequency.

    No loop gain factor g changes p + g 0 = p: every g > 0 is stabilising when p is Hurwitz
    (gain margins 0 and inf) and none is otherwise; |L| never crosses 1 (phase margin inf);
    the peak of |S| = 1 is its value at infinity, as :func:`hinfdesign.numerics.norms.hinf_norm`
    reports a constant gain.
    """
    stable = is_hurwitz(p)
    return PlantLoopAnalysis(stable=stable, gain_margin=math.inf if stable else math.nan,
                             gain_margin_lower=0.0 if stable else math.nan, phase_margin_deg=math.inf,
                             crossover_rad_s=math.nan, peak_sensitivity=1.0 if stable else math.inf,
                             peak_sensitivity_rad_s=math.inf if stable else math.nan,
                             peak_complementary=0.0 if stable else math.inf,
                             closed_loop_poles=tuple(complex(z) for z in np.roots(p)),
                             stable_gain_intervals=((0.0, math.inf),) if stable else ())
