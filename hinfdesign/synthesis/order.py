r"""The lowest-order controller whose certified gamma is within a tolerance of the full-order design.

A synthesis returns a certified full-order controller C of order n with gamma_full.
:func:`lowest_order_controller` searches the orders r = n_u, n_u + 1, ... (n_u: the
controller's non-stable modes, which are kept whole) up to the generalized plant's
order (the order of the central Riccati controller, Doyle, Glover, Khargonekar and
Francis 1989, which always suffices for the optimum up to the tolerance) and
returns the first controller whose certified gamma is at most

    target = gamma_full (1 + gamma_tol),
    or, when the lower bound is the exact optimum (an infimum or an attained optimum),
    target = max(gamma_lower (1 + gamma_tol), gamma_full).

At each order the candidates are, from the minimal realisation of C (Zhou, Doyle
and Glover 1996, Ch. 7 and 19; Anderson and Liu 1989):

1. balanced truncation;
2. balanced residualisation (singular perturbation, which keeps the DC gain: the
   integral action and low-frequency gain the weights ask for);
3. Enns' frequency-weighted balanced truncation with the closed-loop weight
   V = G/(1 + G C), for which ||(C - C_r) V||_inf < 1 guarantees stability of the
   reduced loop.

each also from C with its modes slower than 1e-2 omega0 kept whole (integral action and its
regularised stand-ins, which otherwise hold the largest Hankel singular values and spoil the
balancing), and each of those with its modes beyond 1e3 omega0 replaced by their DC gain. Each is
screened on a frequency grid (stability of the loop exactly, then the grid
maximum, a lower bound on its gamma: a candidate above the target is dropped without
a certificate); the best screened one is certified once
(:func:`hinfdesign.synthesis.result.certify`). When it misses the target but is
within ``_REFINE_REACH`` of it (or whatever its distance when the poles are held in a band,
where the truncations of a wide-band controller are poor starts), it is refined at fixed order by a nonsmooth descent
(:func:`hinfdesign.synthesis.fixed_order.refine_fixed_order`) and the refined
controller, screened, is certified once. With ``max_pole`` (the band where Tustin at
the loop's rate is faithful, :func:`hinfdesign.synthesis.sampled.controller_band`)
each candidate with a pole beyond it is replaced by two in-band versions, its fast modes
replaced by their DC gain (:func:`hinfdesign.synthesis.sampled.within_band`) or its fast
poles moved to the band's edge with their DC gains kept
(:func:`hinfdesign.synthesis.fixed_order.clip_poles`), and every refinement keeps its
poles inside the band.

When no order up to the cap meets the target and no band is imposed, the full-order LMI
design (of the generalized plant's order, Gahinet and Apkarian 1994) and its own reductions
are tried; failing those, the orders above the cap are searched by bisection over the same
reductions, and failing those the full controller is returned (with its certificate, not recomputed): without a band the returned
controller always meets the tolerance, the cap being the order the search tries first, not a
promise. With a band, the certified in-band candidate with the smallest gamma is returned and
``within_tolerance`` is False; the full controller is returned only when it is itself within
the cap and the band, or when no candidate stabilises.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass

import control
import numpy as np

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.numerics.polynomials import tf_coefficients
from hinfdesign.numerics.reduction import (ReducedSystem, reduce_controller, reductions, split_modes,
                                           stable_unstable_split)
from hinfdesign.synthesis.fixed_order import SLOW_FRACTION, GridObjective, clip_poles, refine_fixed_order
from hinfdesign.synthesis.result import DEFAULT_REDUCTION_RTOL, Certificate, certify
from hinfdesign.synthesis.sampled import certify_sampled, controller_band, fastest_pole, within_band
from hinfdesign.validation import require_positive

__all__ = ["DEFAULT_GAMMA_TOL", "OrderCandidate", "LowestOrder", "lowest_order_controller", "lowest_order",
           "at_rate", "generalized_plant_order"]

#: Relative tolerance on the certified gamma of the returned controller (module docstring); every method's
#: ``reduction_rtol`` default.
DEFAULT_GAMMA_TOL = DEFAULT_REDUCTION_RTOL
# A screened candidate within this relative distance of the target is refined at fixed order.
_REFINE_REACH = 0.1
# The screening grid: this many points over this many decades either side of the problem's scale.
_SCREEN_POINTS = 400
_SCREEN_DECADES = 5.0
# Modes beyond this times the problem's frequency scale are residualised in a second start for the reductions
# (a parasitic pole far above the loop otherwise holds the largest Hankel singular values).
_PARASITIC_FRACTION = 1e3


@dataclass(frozen=True)
class OrderCandidate:
    """One controller tried by the search.

    Attributes
    ----------
    order : int
    how : str
        "truncate", "residualize", "weighted" (Enns), "refined" or "full".
    screened : float
        The grid maximum (a lower bound on gamma; inf: the loop is unstable).
    gamma : float
        The certified gamma, NaN when the candidate was not certified.
    """

    order: int
    how: str
    screened: float
    gamma: float = math.nan

    def __str__(self) -> str:
        certified = f", certified {self.gamma:.7g}" if math.isfinite(self.gamma) else ""
        return f"order {self.order} {self.how}: grid {self.screened:.7g}{certified}"


@dataclass(frozen=True)
class LowestOrder:
    """The search's answer (module docstring).

    Attributes
    ----------
    controller : control.StateSpace
        The returned controller.
    certificate : Certificate
        Its certificate.
    full_order, order : int
        Orders of the full and returned controllers.
    full_gamma : float
        Certified gamma of the full-order controller.
    target : float
        The gamma the returned controller had to meet.
    gamma_tol : float
    max_order : int
        The cap: the generalized plant's order.
    max_pole : float or None
        The band (rad/s) the controller's poles were kept in, if any.
    within_tolerance : bool
        Whether the returned gamma meets the target.
    candidates : tuple of OrderCandidate
        Every controller tried, in order.
    """

    controller: control.StateSpace
    certificate: Certificate
    full_order: int
    order: int
    full_gamma: float
    target: float
    gamma_tol: float
    max_order: int
    max_pole: float | None
    within_tolerance: bool
    candidates: tuple = ()

    @property
    def gamma(self) -> float:
        return self.certificate.gamma

    def reduced_system(self) -> ReducedSystem:
        """As a :class:`~hinfdesign.numerics.reduction.ReducedSystem` (no a-priori bound: NaN)."""
        return ReducedSystem(system=self.controller, order=self.order, original_order=self.full_order,
                             error_bound=0.0 if self.order == self.full_order else math.nan,
                             hankel_singular_values=np.zeros(0))

    def to_dict(self) -> dict:
        return {"full_order": self.full_order, "full_gamma": self.full_gamma, "order": self.order,
                "gamma": self.gamma, "target": self.target, "gamma_tol": self.gamma_tol,
                "max_order": self.max_order, "max_pole": self.max_pole, "within_tolerance": self.within_tolerance,
                "candidates": [str(c) for c in self.candidates]}

    def __str__(self) -> str:
        met = "within" if self.within_tolerance else "NOT within"
        return (f"order {self.order} at gamma {self.gamma:.7g} ({met} {self.gamma_tol:g} of the target "
                f"{self.target:.7g}); full order {self.full_order} at {self.full_gamma:.7g}")


def generalized_plant_order(problem) -> int:
    """States of the generalized plant: the plant's order plus each weight's (the Riccati controller's order)."""
    systems = [problem.plant, *problem.weights().values()]
    return int(sum(len(tf_coefficients(system)[1]) - 1 for system in systems))


def _target(full_gamma: float, gamma_tol: float, lower: float | None, lower_exact: bool) -> float:
    if lower_exact and lower is not None and lower > 0:
        return max(lower * (1.0 + gamma_tol), full_gamma)
    return full_gamma * (1.0 + gamma_tol)


def _closed_loop_weight(problem, controller):
    """V = G/(1 + G C): the map from a controller output perturbation to its input (stable if the loop is)."""
    try:
        weight = control.feedback(control.ss(problem.plant), controller)
    except (ValueError, np.linalg.LinAlgError):
        return None
    a = np.asarray(weight.A, dtype=float)
    if a.size and np.max(np.linalg.eigvals(a).real) >= 0.0:
        return None
    return weight


def _slow_split(problem, controller):
    """(K_slow, K_rest) with K = K_slow + K_rest: the non-stable modes and those slower than
    ``_SLOW_FRACTION`` omega0 (integral action and its regularised stand-ins) are kept whole."""
    a, b, c, d = (np.asarray(m, dtype=float) for m in (controller.A, controller.B, controller.C, controller.D))
    slow = SLOW_FRACTION * problem.omega0
    (a1, b1, c1, d1), (a2, b2, c2) = split_modes(a, b, c, d, lambda re, im: re < 0.0 and np.hypot(re, im) >= slow)
    rest = control.ss(a1, b1, c1, d1)
    kept = control.ss(a2, b2, c2, np.zeros((1, 1))) if a2.size else None
    return kept, rest


def _non_stable_order(system) -> int:
    a = np.asarray(system.A, dtype=float)
    return int(stable_unstable_split(a, system.B, system.C, system.D)[1][0].shape[0]) if a.size else 0


class _Candidates:
    """The reductions of the module docstring at any order, each start balanced once.

    From the controller itself and, when it has any, with its slow modes kept whole
    (:func:`_slow_split`); each also without its parasitic modes. A start whose kept
    modes alone exceed the order gives nothing at that order.
    """

    def __init__(self, problem, controller, weight, max_order: int):
        kept, rest = _slow_split(problem, controller)
        starts = [("", None, controller)] + ([] if kept is None else [(" slow kept", kept, rest)])
        fast = _PARASITIC_FRACTION * problem.omega0
        starts += [(label + " without parasitics", k, within_band(r, fast)) for label, k, r in starts
                   if fastest_pole(r) > fast]
        variants = [("truncate", "truncate", None), ("residualize", "residualize", None)]
        if weight is not None:
            variants.append(("weighted", "truncate", weight))
        self.table = []  # (how, kept, fixed order, {order: reduced system})
        for label, kept, start in starts:
            fixed = _non_stable_order(start) + (0 if kept is None else int(kept.nstates))
            orders = list(range(0, max(max_order - fixed, -1) + 1))
            for how, method, input_weight in variants:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", RuntimeWarning)
                    try:
                        reduced = reductions(start, orders, method=method, input_weight=input_weight)
                    except (ArithmeticError, np.linalg.LinAlgError, ValueError):
                        continue
                self.table.append((how + label, kept, fixed, {r: red.system for r, red in zip(orders, reduced)}))

    def at(self, order: int):
        """(how, controller) of every reduction to ``order`` states."""
        for how, kept, fixed, systems in self.table:
            system = systems.get(order - fixed)
            if system is not None:
                yield how, system if kept is None else control.parallel(kept, system)


def _certified(problem, controller):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        try:
            return certify(problem, controller)
        except (ArithmeticError, np.linalg.LinAlgError):  # no coprime factors of this candidate
            return None


def lowest_order_controller(problem, controller, certificate: Certificate, *, gamma_tol: float = DEFAULT_GAMMA_TOL,
                            lower: float | None = None, lower_exact: bool = False,
                            max_pole: float | None = None) -> LowestOrder:
    """Search the lowest-order controller within ``gamma_tol`` of ``controller`` (module docstring).

    Parameters
    ----------
    problem : MixedSensitivityProblem
    controller : control.StateSpace
        The certified full-order controller.
    certificate : Certificate
        Its certificate (not recomputed).
    gamma_tol : float
        Relative tolerance on gamma.
    lower, lower_exact : float, bool
        The lower bound on the optimum and whether it is the optimum.
    max_pole : float, optional
        Keep every controller pole modulus at most this (rad/s).

    Returns
    -------
    LowestOrder
    """
    gamma_tol = require_positive("gamma_tol", gamma_tol)
    if max_pole is not None:
        max_pole = require_positive("max_pole", max_pole)
    controller = control.ss(controller)
    full_order = int(controller.nstates)
    cap = generalized_plant_order(problem)
    full_gamma = certificate.gamma
    target = _target(full_gamma, gamma_tol, lower, lower_exact)
    common = {"full_order": full_order, "full_gamma": full_gamma, "target": target, "gamma_tol": gamma_tol,
              "max_order": cap, "max_pole": max_pole}
    in_band = max_pole is None or fastest_pole(controller) <= max_pole
    if not certificate.closed_loop_stable:
        return LowestOrder(controller=controller, certificate=certificate, order=full_order, within_tolerance=False,
                           **common)
    omega = problem.omega0 * np.geomspace(10 ** -_SCREEN_DECADES, 10 ** _SCREEN_DECADES, _SCREEN_POINTS)
    if math.isfinite(certificate.peak_frequency) and certificate.peak_frequency > 0:
        omega = np.sort(np.append(omega, certificate.peak_frequency))
    objective = GridObjective(problem, omega, max_pole=max_pole)
    unstable = _non_stable_order(controller)
    minimal = reduce_controller(controller, rtol=1.0, order=int(controller.nstates)).order
    weight = _closed_loop_weight(problem, controller)
    search = _Search(problem, objective, target)
    candidates = _Candidates(problem, controller, weight, min(cap, minimal))
    refined_orders = set()
    for order in range(unstable, min(cap, minimal) + 1):
        if order == full_order and in_band:
            break  # the full controller itself, certified already
        screened = []
        for how, candidate in candidates.at(order):
            if max_pole is not None and fastest_pole(candidate) > max_pole:
                clipped = clip_poles(candidate, max_pole, problem.omega0)
                if clipped is not None:
                    screened.append((objective(clipped), how + " clipped to band", clipped))
                candidate, how = within_band(candidate, max_pole), how + " in band"
            screened.append((objective(candidate), how, candidate))
        screened = sorted((s for s in screened if math.isfinite(s[0])), key=lambda s: s[0])
        if not screened:
            continue
        value, how, candidate = screened[0]
        found = search.consider(how, candidate, value)
        refine = value <= target * (1.0 + _REFINE_REACH) or max_pole is not None
        if found is None and refine and candidate.nstates not in refined_orders:
            refined_orders.add(int(candidate.nstates))
            # restarts stop half-way into the tolerance: the search wants the order, not the last digit
            refined = refine_fixed_order(objective, candidate, good_enough=full_gamma * (1.0 + 0.5 * gamma_tol))
            found = None if refined is None else search.consider("refined", refined, objective(refined))
        if found is not None:
            return LowestOrder(controller=found[1], certificate=found[0], order=int(found[1].nstates),
                               within_tolerance=True, candidates=tuple(search.tried), **common)
    if max_pole is None and full_order > cap:
        found = _from_central_order_design(problem, search, cap, gamma_tol=gamma_tol, lower=lower,
                                           lower_exact=lower_exact)
        if found is not None:
            return LowestOrder(controller=found[1], certificate=found[0], order=int(found[1].nstates),
                               within_tolerance=True, candidates=tuple(search.tried), **common)
    if max_pole is None and min(cap, minimal) + 1 < min(minimal, full_order):
        found = _above_cap(problem, controller, weight, objective, search, first=min(cap, minimal) + 1,
                           last=min(minimal, full_order) - 1)
        if found is not None:
            return LowestOrder(controller=found[1], certificate=found[0], order=int(found[1].nstates),
                               within_tolerance=True, candidates=tuple(search.tried), **common)
    if in_band and (full_order <= cap or max_pole is None):
        search.tried.append(OrderCandidate(order=full_order, how="full", screened=math.nan, gamma=full_gamma))
        return LowestOrder(controller=controller, certificate=certificate, order=full_order, within_tolerance=True,
                           candidates=tuple(search.tried), **common)
    best = search.best_certified()
    if best is None:
        tried = tuple(search.tried)
        return LowestOrder(controller=controller, certificate=certificate, order=full_order,
                           within_tolerance=in_band, candidates=tried, **common)
    cert, candidate = best
    return LowestOrder(controller=candidate, certificate=cert, order=int(candidate.nstates),
                       within_tolerance=cert.gamma <= target, candidates=tuple(search.tried), **common)


def _from_central_order_design(problem, search, cap: int, *, gamma_tol: float, lower, lower_exact: bool):
    """(certificate, controller) at most the cap's order from the LMI design, when it meets the search's target.

    The full-order LMI controller has the generalized plant's order (Gahinet and Apkarian 1994), and a
    controller of that order meets any level above the optimum: when the reductions of a higher-order design
    miss the target, the LMI design and its own reductions are the candidates that keep the cap. None when the
    LMI fails or misses the target.
    """
    from hinfdesign.errors import JointDesignError
    from hinfdesign.synthesis.lmi.design import lmi_synthesis

    try:
        controller, cert = lmi_synthesis(problem, controller_only=True)
    except (JointDesignError, ArithmeticError, np.linalg.LinAlgError):
        return None
    order = int(control.ss(controller).nstates)
    search.tried.append(OrderCandidate(order=order, how="lmi", screened=math.nan, gamma=cert.gamma))
    if order > cap or not cert.closed_loop_stable or not cert.gamma <= search.target:
        return None
    lower_order = lowest_order_controller(problem, controller, cert, gamma_tol=gamma_tol, lower=lower,
                                          lower_exact=lower_exact)
    search.tried.extend(lower_order.candidates)
    if lower_order.certificate.closed_loop_stable and lower_order.gamma <= search.target:
        return lower_order.certificate, lower_order.controller
    return cert, controller


def _above_cap(problem, controller, weight, objective, search, *, first: int, last: int):
    """(certificate, controller) of the lowest order in [first, last] that meets the target, by bisection.

    A reduction keeps more of the controller the more states it keeps, so the orders that meet the target are
    (up to the candidates' accidents) those above some order: bisection finds it in log2(last - first + 1) steps.
    """
    candidates = _Candidates(problem, controller, weight, last)

    def attempt(order):
        screened = sorted(((objective(c), how, c) for how, c in candidates.at(order)), key=lambda t: t[0])
        for value, how, candidate in screened[:1]:
            if math.isfinite(value):
                return search.consider(how, candidate, value)
        return None

    best, lo, hi = None, first, last
    while lo <= hi:
        mid = (lo + hi) // 2
        found = attempt(mid)
        if found is None:
            lo = mid + 1
        else:
            best, hi = found, mid - 1
    return best


class _Search:
    """The candidates tried: each screened on the grid, certified once when the screen admits it."""

    def __init__(self, problem, objective, target: float):
        self.problem, self.objective, self.target = problem, objective, target
        self.tried: list[OrderCandidate] = []
        self.certified: list = []  # (certificate, controller)
        self.uncertified: list = []  # (screened, how, controller)

    def consider(self, how: str, candidate, screened: float):
        """(certificate, candidate) when ``candidate`` is certified within the target, else None."""
        order = int(candidate.nstates)
        if not screened <= self.target:
            self.tried.append(OrderCandidate(order=order, how=how, screened=screened))
            if math.isfinite(screened):
                self.uncertified.append((screened, how, candidate))
            return None
        cert = _certified(self.problem, candidate)
        gamma = cert.gamma if cert is not None else math.inf
        self.tried.append(OrderCandidate(order=order, how=how, screened=screened, gamma=gamma))
        if cert is None or not cert.closed_loop_stable:
            return None
        self.certified.append((cert, candidate))
        return (cert, candidate) if gamma <= self.target else None

    def best_certified(self):
        """The certified candidate of least gamma; failing that, the best screened one, certified now."""
        if not self.certified and self.uncertified:
            screened, how, candidate = min(self.uncertified, key=lambda u: u[0])
            cert = _certified(self.problem, candidate)
            self.tried.append(OrderCandidate(order=int(candidate.nstates), how=how, screened=screened,
                                             gamma=math.inf if cert is None else cert.gamma))
            if cert is not None and cert.closed_loop_stable:
                self.certified.append((cert, candidate))
        return min(self.certified, key=lambda c: c[0].gamma) if self.certified else None


def lowest_order(result, *, gamma_tol: float = DEFAULT_GAMMA_TOL, rate_hz: float | None = None):
    """``result`` with the lowest-order controller at ``gamma_tol`` and, with ``rate_hz``, inside its Tustin band.

    The search starts from ``result.controller`` and its certificate (module docstring);
    with ``rate_hz`` the returned controller's poles stay within
    :func:`hinfdesign.synthesis.sampled.controller_band` and its sampled loop is certified
    (:func:`hinfdesign.synthesis.sampled.certify_sampled`).

    Parameters
    ----------
    result : SynthesisResult
    gamma_tol : float
        Relative tolerance on gamma (module docstring).
    rate_hz : float, optional
        The loop's sample rate.

    Returns
    -------
    SynthesisResult
        With ``reduced``, ``certificate_reduced``, ``order_search`` and ``sampled`` set.
    """
    if not hasattr(result, "certificate"):
        raise InvalidArgumentError("result", type(result).__name__, "a SynthesisResult")
    band = None if rate_hz is None else controller_band(rate_hz)
    search = lowest_order_controller(result.problem, result.controller, result.certificate, gamma_tol=gamma_tol,
                                     lower=result.gamma_lower, lower_exact=result.gamma_lower_exact, max_pole=band)
    sampled = None if rate_hz is None else certify_sampled(result.problem, search.controller, rate_hz=rate_hz,
                                                           gamma_continuous=search.gamma)
    return dataclasses.replace(result, reduced=search.reduced_system(), certificate_reduced=search.certificate,
                               order_search=search, sampled=sampled)


def at_rate(result, *, rate_hz: float, gamma_tol: float | None = None):
    """``result`` for a loop sampled at ``rate_hz``: its controller inside the Tustin band, the sampled loop certified.

    The result's own lowest-order controller is kept when its poles are already in the band
    (:func:`hinfdesign.synthesis.sampled.controller_band`) and it was searched at
    ``gamma_tol``; otherwise the search is run again with the band (:func:`lowest_order`).

    Parameters
    ----------
    result : SynthesisResult
    rate_hz : float
        The loop's sample rate.
    gamma_tol : float, optional
        The tolerance of the search (default: the one ``result`` was searched at).

    Returns
    -------
    SynthesisResult
        With ``sampled`` set.
    """
    band = controller_band(rate_hz)
    search = result.order_search
    tol = gamma_tol if gamma_tol is not None else (search.gamma_tol if search is not None else DEFAULT_GAMMA_TOL)
    if search is not None and search.gamma_tol == tol and fastest_pole(result.reduced.system) <= band:
        sampled = certify_sampled(result.problem, result.reduced.system, rate_hz=rate_hz,
                                  gamma_continuous=result.certificate_reduced.gamma)
        return dataclasses.replace(result, sampled=sampled)
    return lowest_order(result, gamma_tol=tol, rate_hz=rate_hz)
