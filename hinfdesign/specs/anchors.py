r"""Anchors: the best PID of Eqs. (12)-(17) and the best lead of Eq. (22) at a certified margin.

Both families are tuned on the design model (:mod:`hinfdesign.specs.design_model`)
for one job: the least worst RMS tracking error along a sampled reference over a
set of inertias (:mod:`hinfdesign.specs.tracking`), subject to

    max over I in [I_min, I_max] of ||S_I||_inf <= S_max,

checked by the exact interval margin (:mod:`hinfdesign.specs.interval_margin`) at
every step, and certified (Hamiltonian norms) on the returned design.

Families
--------
- PID (Boulet and Hayward, Eqs. 12-17; :func:`hinfdesign.paper.servo.servo_pid_design`):
  closed-loop poles at w_p (-zeta +/- j sqrt(1 - zeta^2)) and -w_p, the paper's
  pattern (servo.py: zeta = 0.9, w_p = 10), designed for I_hat; parameters the pole
  scale w_p and the damping zeta, and the feedforward inertia I_ff.
- Lead (Eq. 22; :func:`hinfdesign.paper.analytic.lead_controller`): parameter omega_a,
  designed for I_hat, with the paper's feedforward I_ff = I_hat (Section 5) unless the
  feedforward is tuned too.

Method
------
For a fixed feedback the worst error is convex in I_ff (:mod:`hinfdesign.specs.tracking`),
so I_ff is always the exact minimax one when tuned. The bandwidth parameter (w_p or
omega_a) is bounded by the margin: from a feasible start it is raised geometrically
until peak |S| exceeds S_max (or the interval loses stability), and the crossing is
located by Brent's method (scipy.optimize.brentq) to ``bandwidth_rtol``; this is the
feasible range's upper end in the connected component of the start. The error is
evaluated there and at a few bandwidths spread geometrically below it; if one of those
beats the bound's, a bounded scalar search (Brent) refines it between its neighbours
(tracking improves with bandwidth in every case tried, so the bound is usually the answer,
but that is checked, not assumed). For the PID, zeta is scanned at a few
points of its bounds, each with its own bandwidth bound and the error there, and refined
by a bounded scalar search between the neighbours of the best (the bound on w_p has kinks
in zeta where the worst inertia moves from one end of the interval to the other). The
interior of the bandwidth range is sampled at the best damping; only if an interior
bandwidth beats the bound there is every damping's interior searched.
This is the fixed-structure tuning of :mod:`hinfdesign.robust.structured` (there for a
weighted sensitivity) with the job's objective and the certified interval margin as
the constraint.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import control
import numpy as np
import scipy.optimize

from hinfdesign.errors import InfeasibleDesignError, InvalidArgumentError
from hinfdesign.paper.analytic import lead_controller
from hinfdesign.paper.controllers import JointController
from hinfdesign.paper.servo import servo_pid_design
from hinfdesign.specs.design_model import DesignModel
from hinfdesign.specs.interval_margin import IntervalMargin, margin_over_interval, sensitivity_peak_over_interval
from hinfdesign.specs.tracking import TrackingErrors, check_reference, default_inertias, tracking_errors
from hinfdesign.validation import require_in_range, require_positive

__all__ = ["AnchorDesign", "pid_anchor_feedback", "best_pid", "best_lead"]

#: The PID family's damping range searched by default.
DEFAULT_DAMPING_BOUNDS = (0.5, 1.0)
_MAX_EXPANSIONS = 40
_EXPANSION = 1.5
# Relative tolerance of the bandwidth that minimises the error inside its feasible range (the worst RMS
# error changes by about 1e-3 of itself per 1e-3 of bandwidth, far below the error's own modelling accuracy).
_SEARCH_XATOL = 1e-3
# The outer damping search sees an infeasible damping as this (finite, so that Brent's steps stay defined).
_INFEASIBLE = 1e300
# Dampings scanned before the local search around the best (the bound on the scale has kinks in zeta).
_DAMPING_SCAN = 6
# Interior bandwidths, spread geometrically below the margin's bound, at which the error is compared with the bound's.
_INTERIOR_SAMPLES = 4


@dataclass(frozen=True)
class AnchorDesign:
    """A tuned PID or lead: its parameters, certified margin and worst tracking error.

    Attributes
    ----------
    structure : str
        "pid" or "lead".
    parameters : dict
        {"pole_scale": w_p, "damping": zeta} or {"omega_a": omega_a}.
    feedforward_inertia : float
        I_ff (the minimax one when tuned, else I_hat).
    feedback : control.TransferFunction
        C(s), designed for the model's I_hat.
    margin : IntervalMargin
        The exact, certified interval margin of C on the model.
    max_sensitivity : float
        The bound S_max it was tuned under.
    tracking : TrackingErrors
        The RMS errors at each inertia of the sample set.
    evaluations : int
        Tracking-error evaluations made by the search.
    """

    structure: str
    parameters: dict
    feedforward_inertia: float
    feedback: control.TransferFunction = field(repr=False)
    margin: IntervalMargin = field(repr=False)
    max_sensitivity: float
    tracking: TrackingErrors = field(repr=False)
    evaluations: int

    @property
    def worst_rms(self) -> float:
        return self.tracking.worst_rms

    @property
    def worst_inertia(self) -> float:
        return self.tracking.worst_inertia

    def joint_controller(self, inertia_est: float | None = None) -> JointController:
        """The design as a :class:`JointController` whose ``inertia_est`` is the feedforward inertia I_ff.

        The simulator adds ``inertia_est`` times the reference acceleration, so this runs the tuned
        feedforward; the feedback C is the one designed for the model's I_hat either way.

        Parameters
        ----------
        inertia_est : float, optional
            Override of I_ff (default :attr:`feedforward_inertia`).

        Returns
        -------
        JointController
        """
        i_ff = self.feedforward_inertia if inertia_est is None else require_positive("inertia_est", inertia_est)
        return JointController(name=f"anchor-{self.structure}", feedback=self.feedback, inertia_est=i_ff,
                               feedforward=True, design=self)

    def __str__(self) -> str:
        params = ", ".join(f"{k} = {v:.5g}" for k, v in self.parameters.items())
        return (f"best {self.structure} ({params}; I_ff = {self.feedforward_inertia:.4g}): worst RMS error "
                f"{1e3 * self.worst_rms:.4g} mrad at I = {self.worst_inertia:.4g}; certified peak |S| "
                f"{self.margin.peak_sensitivity:.5g} <= {self.max_sensitivity:g}")


def pid_anchor_feedback(pole_scale: float, damping: float, inertia_est: float) -> control.TransferFunction:
    """The servo PID with poles w_p (-zeta +/- j sqrt(1 - zeta^2)) and -w_p (module docstring).

    Parameters
    ----------
    pole_scale : float
        w_p > 0 (rad/s).
    damping : float
        zeta in (0, 1].
    inertia_est : float
        I_hat.

    Returns
    -------
    control.TransferFunction
        C(s) = I_hat (Kt_d s^2 + Kt_p s + Kt_i)/s of Eqs. (16)-(17).
    """
    scale = require_positive("pole_scale", pole_scale)
    zeta = require_in_range("damping", damping, 0.0, 1.0, low_open=True)
    pair = scale * complex(-zeta, math.sqrt(max(0.0, 1.0 - zeta * zeta)))
    return servo_pid_design(poles=(pair, pair.conjugate(), -scale), inertia_est=inertia_est).controller


class _Search:
    """One tuning run: the margin bound, the reference and the evaluation counter."""

    def __init__(self, model, t, r, inertias, max_sensitivity, tune_feedforward, bandwidth_rtol):
        self.model, self.t, self.r, self.inertias = model, t, r, inertias
        self.s_max, self.tune_feedforward, self.rtol = max_sensitivity, tune_feedforward, bandwidth_rtol
        self.evaluations = 0

    def excess(self, feedback) -> float:
        """peak |S| over the interval minus S_max (inf when not robustly stable)."""
        return sensitivity_peak_over_interval(self.model, feedback, certify=False).value - self.s_max

    def tracking(self, feedback) -> TrackingErrors:
        self.evaluations += 1
        i_ff = None if self.tune_feedforward else self.model.inertia_est
        return tracking_errors(self.model, feedback, self.t, self.r, inertias=self.inertias,
                               feedforward_inertia=i_ff)

    def bound(self, family, start: float) -> float:
        """The margin's bound on the bandwidth from a feasible start (module docstring)."""
        if not self.excess(family(start)) <= 0:
            raise InfeasibleDesignError(f"the start {start:g} rad/s already violates peak |S| <= {self.s_max:g} "
                                        "on the interval; start lower")
        lo, hi = start, start * _EXPANSION
        for _ in range(_MAX_EXPANSIONS):
            if not self.excess(family(hi)) <= 0:
                break
            lo, hi = hi, hi * _EXPANSION
        else:
            raise InfeasibleDesignError(f"peak |S| stays below {self.s_max:g} up to {hi:g} rad/s: "
                                        "the margin does not bound the bandwidth")
        upper = scipy.optimize.brentq(lambda w: min(self.excess(family(w)), 1.0), lo, hi, xtol=1e-12,
                                      rtol=self.rtol)
        # brentq's root is within its tolerance of the crossing, on either side: keep the feasible side
        upper = upper if self.excess(family(upper)) <= 0 else max(lo, upper * (1.0 - 2.0 * self.rtol))
        return upper if self.excess(family(upper)) <= 0 else lo

    def best_below(self, family, start: float, upper: float, at_upper: TrackingErrors
                   ) -> tuple[float, TrackingErrors]:
        """The bandwidth of least error in [start, upper]: seeded by interior samples, refined by Brent."""
        samples = {math.log(upper): at_upper}
        for w in np.geomspace(start, upper, _INTERIOR_SAMPLES + 1)[:-1]:
            samples[math.log(w)] = self.tracking(family(w))
        logs = sorted(samples)
        best = min(logs, key=lambda x: samples[x].worst_rms)
        if best == logs[-1]:
            return upper, at_upper
        k = logs.index(best)
        cache: dict[float, TrackingErrors] = {}

        def worst(log_w: float) -> float:
            cache[log_w] = self.tracking(family(math.exp(log_w)))
            return cache[log_w].worst_rms

        result = scipy.optimize.minimize_scalar(worst, bounds=(logs[max(k - 1, 0)], logs[k + 1]), method="bounded",
                                                options={"xatol": _SEARCH_XATOL})
        if cache[result.x].worst_rms < samples[best].worst_rms:
            return math.exp(result.x), cache[result.x]
        return math.exp(best), samples[best]


def _setup(model, t, r, inertias, max_sensitivity):
    if not isinstance(model, DesignModel):
        raise InvalidArgumentError("model", type(model).__name__, "a DesignModel")
    t, r = check_reference(t, r)
    s_max = require_in_range("max_sensitivity", max_sensitivity, 1.0, math.inf, low_open=True, high_open=True)
    return t, r, default_inertias(model) if inertias is None else inertias, s_max


def _finish(structure, parameters, feedback, model, search, tracking, s_max) -> AnchorDesign:
    margin = margin_over_interval(model, feedback, certify=True)
    return AnchorDesign(structure=structure, parameters=parameters, feedforward_inertia=tracking.feedforward_inertia,
                        feedback=feedback, margin=margin, max_sensitivity=s_max, tracking=tracking,
                        evaluations=search.evaluations)


def best_lead(model: DesignModel, t, r, *, max_sensitivity: float = 2.0, inertias=None,
              tune_feedforward: bool = False, start_omega_a: float = 5.0,
              bandwidth_rtol: float = 1e-6) -> AnchorDesign:
    """The lead of Eq. (22) of least worst RMS error under peak |S| <= S_max over the interval.

    Parameters
    ----------
    model : DesignModel
        The design model; the lead is designed for its I_hat.
    t, r : array_like
        The reference, uniformly sampled (s, rad).
    max_sensitivity : float, optional
        S_max > 1.
    inertias : sequence of float, optional
        The inertias the error is evaluated at; default 9 spread over the interval.
    tune_feedforward : bool, optional
        Tune I_ff (minimax) instead of the paper's I_ff = I_hat.
    start_omega_a : float, optional
        A feasible omega_a to start from (rad/s).
    bandwidth_rtol : float, optional
        Relative tolerance on omega_a.

    Returns
    -------
    AnchorDesign

    Raises
    ------
    InfeasibleDesignError
        If the start violates the bound, or the bound never limits omega_a.
    """
    t, r, inertias, s_max = _setup(model, t, r, inertias, max_sensitivity)
    start = require_positive("start_omega_a", start_omega_a)
    search = _Search(model, t, r, inertias, s_max, tune_feedforward, require_positive("bandwidth_rtol", bandwidth_rtol))
    family = lambda w: lead_controller(w, model.inertia_est)  # noqa: E731
    upper = search.bound(family, start)
    omega_a, tracking = search.best_below(family, start, upper, search.tracking(family(upper)))
    return _finish("lead", {"omega_a": omega_a}, lead_controller(omega_a, model.inertia_est), model, search,
                   tracking, s_max)


def best_pid(model: DesignModel, t, r, *, max_sensitivity: float = 2.0, inertias=None,
             tune_feedforward: bool = True, damping_bounds=DEFAULT_DAMPING_BOUNDS, start_scale: float = 5.0,
             bandwidth_rtol: float = 1e-6, damping_tol: float = 1e-3) -> AnchorDesign:
    """The servo PID of Eqs. (12)-(17) of least worst RMS error under peak |S| <= S_max over the interval.

    Parameters
    ----------
    model : DesignModel
        The design model; the PID is designed for its I_hat and realised with its velocity filter.
    t, r : array_like
        The reference, uniformly sampled (s, rad).
    max_sensitivity : float, optional
        S_max > 1.
    inertias : sequence of float, optional
        The inertias the error is evaluated at; default 9 spread over the interval.
    tune_feedforward : bool, optional
        Tune I_ff (minimax; default) instead of I_ff = I_hat.
    damping_bounds : (float, float), optional
        The damping's search interval, within (0, 1].
    start_scale : float, optional
        A feasible pole scale to start from (rad/s).
    bandwidth_rtol, damping_tol : float, optional
        Tolerances on the pole scale (relative) and the damping (absolute).

    Returns
    -------
    AnchorDesign

    Raises
    ------
    InfeasibleDesignError
        If at no damping of the bounds the start meets the bound and the bound limits the scale
        (a damping where it does not is skipped: the search treats it as infeasible).
    """
    t, r, inertias, s_max = _setup(model, t, r, inertias, max_sensitivity)
    start = require_positive("start_scale", start_scale)
    try:
        zeta_lo, zeta_hi = (float(z) for z in damping_bounds)
    except (TypeError, ValueError):
        raise InvalidArgumentError("damping_bounds", damping_bounds, "a pair (low, high) in (0, 1]") from None
    zeta_lo = require_in_range("damping_bounds", zeta_lo, 0.0, 1.0, low_open=True)
    zeta_hi = require_in_range("damping_bounds", zeta_hi, zeta_lo, 1.0)
    search = _Search(model, t, r, inertias, s_max, tune_feedforward, require_positive("bandwidth_rtol", bandwidth_rtol))
    bounds: dict[float, tuple[float, TrackingErrors]] = {}
    refused: list[str] = []

    def family(zeta: float):
        return lambda w: pid_anchor_feedback(w, zeta, model.inertia_est)

    def at_bound(zeta: float) -> float:
        try:
            upper = search.bound(family(zeta), start)
        except InfeasibleDesignError as exc:
            refused.append(f"damping {zeta:.4g}: {exc}")
            return _INFEASIBLE
        bounds[zeta] = (upper, search.tracking(family(zeta)(upper)))
        return bounds[zeta][1].worst_rms

    def below(zeta: float) -> float:
        if zeta not in bounds and at_bound(zeta) == _INFEASIBLE:
            return _INFEASIBLE
        interior[zeta] = search.best_below(family(zeta), start, *bounds[zeta])
        return interior[zeta][1].worst_rms

    interior: dict[float, tuple[float, TrackingErrors]] = {}
    tol = require_positive("damping_tol", damping_tol)

    def search_damping(objective) -> None:
        scan = np.linspace(zeta_lo, zeta_hi, _DAMPING_SCAN) if zeta_hi > zeta_lo else np.array([zeta_lo])
        values = [objective(float(z)) for z in scan]
        k = int(np.argmin(values))
        if scan.size > 1 and values[k] < _INFEASIBLE:
            scipy.optimize.minimize_scalar(objective, bounds=(scan[max(k - 1, 0)], scan[min(k + 1, scan.size - 1)]),
                                           method="bounded", options={"xatol": tol})

    search_damping(at_bound)
    if not bounds:
        raise InfeasibleDesignError("no damping in the bounds meets the margin: " + "; ".join(refused[:2]))
    best_zeta = min(bounds, key=lambda z: bounds[z][1].worst_rms)
    below(best_zeta)
    table = bounds
    if interior[best_zeta][0] < bounds[best_zeta][0]:
        # an interior bandwidth beats the bound at the best damping: search every damping's interior too
        search_damping(below)
        table = interior
    zeta = min(table, key=lambda z: table[z][1].worst_rms)
    scale, tracking = table[zeta]
    feedback = pid_anchor_feedback(scale, zeta, model.inertia_est)
    return _finish("pid", {"pole_scale": scale, "damping": zeta}, feedback, model, search, tracking, s_max)
