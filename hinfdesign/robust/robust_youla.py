r"""Convex robust-performance design over an inertia interval, via the Youla parameter.

Reference: Boyd and Barratt, *Linear Controller Design: Limits of Performance*
(1991), Ch. 10 (robustness specifications that are convex in Q) and Ch. 15
(Ritz approximation); Zhou, Doyle and Glover (1996), Sec. 9.3 (robust
performance with a multiplicative perturbation); Doyle, Francis and
Tannenbaum, *Feedback Control Theory* (1992), Sec. 4.4 (the condition
| W1 S | + | W2 T | < 1).

Derivation
----------
A true inertia I multiplies the loop C/(I_c s^2) by g = I_c/I. Let the interval
[I_min, I_max] give g in [g_min, g_max] and write g = g_0 (1 + delta) with
g_0 = (g_min + g_max)/2 and |delta| <= r = (g_max - g_min)/(g_max + g_min) < 1.
Choosing I_c = I_0 = 2 I_min I_max/(I_min + I_max) makes g_0 = 1, so the centre
plant is G_0 = 1/(I_0 s^2) and r = (I_max - I_min)/(I_max + I_min). With
L_0 = C G_0, S_0 = 1/(1 + L_0), T_0 = L_0 S_0:

    S_g = 1/(1 + (1 + delta) L_0) = S_0 / (1 + delta T_0).

If |W S_0| + gamma r |T_0| <= gamma on the imaginary axis, then r |T_0| < 1
(W S_0 != 0 except at isolated points) and

    |W S_g| <= |W S_0| / (1 - r |T_0|) <= gamma   for every |delta| <= r;

and 1 + delta T_0 never vanishes on the axis, so by continuity in delta from
the stable nominal loop (zero exclusion) the loop is stable for every g in the
interval. S_0 and T_0 are affine in Q (:func:`hinfdesign.synthesis.youla.design.youla_affine_maps`),
so for fixed gamma the condition is a second-order cone constraint at each
grid frequency. The weight is W of Eq. (20), omega_a = 15, b = 45 by default.

Since S_g(inf) = 1 for every g, no design gets below |W(inf)| = b/omega_a^3.
A gain budget ||C S_0||_inf <= c_max (the same as in :mod:`hinfdesign.robust.structured`)
keeps the design from buying robustness with unbounded high-frequency gain.

Algorithm: bisection on gamma over one compiled cvxpy problem (gamma a
Parameter); each solve minimises t subject to |W S_0| + gamma r |T_0| <= t,
so a feasible solve (t <= gamma) also gives its design's own bound
max_w |W S_0|/(1 - r |T_0|) <= gamma, which tightens the upper end. When the
bound of the result on a dense grid exceeds the grid value, the dense peaks
are added to the grid (cutting planes) and the bisection is resumed. The
design is then reduced (balanced truncation) and its exact worst case over
the interval is computed (:mod:`hinfdesign.robust.robustness`); the ratio of the
bound to it is the conservatism of the sufficient condition.

The complex-disc bound is nearly exact for its own optimum (conservatism 1.001
on [0.2, 1.5]) but not for better designs: delta is real, so the exact
condition |W S_0| <= gamma |1 + delta T_0| for real delta in [-r, r] admits
designs whose complex bound is far above their worst case. With ``refine=True``
(the default) a sequential convex refinement on that exact condition,
certified by the exact worst case after every step
(:mod:`hinfdesign.robust.robust_youla_refine`), starts from the bisection's design.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass

import control
import cvxpy as cp
import numpy as np

from hinfdesign.paper.controllers import JointController
from hinfdesign.errors import InfeasibleDesignError, InvalidArgumentError, SolverError
from hinfdesign._convex import solve_with_clarabel
from hinfdesign.solver_status import is_accepted, is_infeasible
from hinfdesign.synthesis.problem import paper_problem
from hinfdesign.numerics.reduction import reduce_controller
from hinfdesign.robust.robust_youla_refine import RobustRefinement, refine_robust_youla
from hinfdesign.robust.robustness import InertiaRange, WorstCaseSensitivity, worst_case_weighted_sensitivity
from hinfdesign.robust.structured import default_control_sensitivity_limit
from hinfdesign.validation import require_positive
from hinfdesign.paper.weights import PAPER_OMEGA_A, weight_at_infinity
from hinfdesign.synthesis.youla.design import youla_affine_maps

__all__ = ["RobustYoulaDesign", "robust_performance_bound", "robust_youla_design"]

# Bisection stops when the bracket [lower, upper] is this narrow (relative).
_BISECTION_RTOL = 1e-3
# A dense-grid bound above the grid bound by more than this triggers a cutting-plane round.
_CUT_RTOL = 1e-3
_MAX_ROUNDS = 4
_DENSE_POINTS = 2000
_PEAKS_PER_ROUND = 8
# The refinement keeps r |T_0| <= 1 - this on its grid: robust stability against complex gain errors
# |delta| <= r/(1 - 0.05) (phase as well as magnitude), so the bound stays finite. On [0.2, 1.5] it costs
# 5 % of the exact worst case (0.01668 against 0.01592 without it, basis 12).
_COMPLEX_MARGIN = 0.05


@dataclass(frozen=True)
class RobustYoulaDesign:
    """A robust-performance design over an inertia interval (module docstring).

    Attributes
    ----------
    controller : JointController
        The reduced controller, ``inertia_est`` = I_0 (centre gain).
    bound : float
        max_w |W S_0|/(1 - r |T_0|) of the design on a dense grid: the guaranteed level.
    grid_gamma : float
        The bisection's upper end (the bound on the design grid).
    lower_gamma : float
        The largest gamma found infeasible on the grid (a lower bound for this basis and condition only).
    worst_case : WorstCaseSensitivity
        The exact worst case of the reduced controller over the interval.
    unrefined_worst_case : float
        The exact worst case of the bisection's design (before the refinement).
    refinement : RobustRefinement or None
        The certified SCP refinement (:mod:`hinfdesign.robust.robust_youla_refine`), None if ``refine=False``.
    conservatism : float
        bound / worst_case.value (>= 1 when the reduction error is negligible; inf when
        r |T_0| >= 1 somewhere, which a refined design may reach since it is certified exactly).
    """

    controller: JointController
    inertia_range: InertiaRange
    centre_inertia: float
    radius: float
    bound: float
    grid_gamma: float
    lower_gamma: float
    worst_case: WorstCaseSensitivity
    unrefined_worst_case: float
    refinement: RobustRefinement | None
    control_sensitivity: float
    max_control_sensitivity: float
    basis_size: int
    full_order: int
    reduced_order: int
    solves: int
    rounds: int
    seconds: float

    @property
    def conservatism(self) -> float:
        return self.bound / self.worst_case.value

    def to_dict(self) -> dict:
        """The design as a JSON-ready dict.

        Returns
        -------
        dict
        """
        return {"method": "youla", "inertia_range": [self.inertia_range.minimum, self.inertia_range.maximum],
                "centre_inertia": self.centre_inertia, "radius": self.radius, "bound": self.bound,
                "grid_gamma": self.grid_gamma, "lower_gamma": self.lower_gamma,
                "worst_case": self.worst_case.to_dict(), "conservatism": self.conservatism,
                "unrefined_worst_case": self.unrefined_worst_case,
                "refinement": None if self.refinement is None else self.refinement.to_dict(),
                "control_sensitivity": self.control_sensitivity,
                "max_control_sensitivity": self.max_control_sensitivity, "basis_size": self.basis_size,
                "full_order": self.full_order, "reduced_order": self.reduced_order, "solves": self.solves,
                "rounds": self.rounds, "seconds": self.seconds}

    def __str__(self) -> str:
        return (f"robust Youla design on I in {self.inertia_range} (I_0 = {self.centre_inertia:.6g}, "
                f"r = {self.radius:.4g}): bound {self.bound:.6g}, exact worst case {self.worst_case.value:.6g} "
                f"(conservatism {self.conservatism:.4g}; {self.unrefined_worst_case:.6g} before refinement); "
                f"order {self.reduced_order} (from {self.full_order}); {self.solves} SOCP solves"
                f"{'' if self.refinement is None else f' + {len(self.refinement.steps)} SCP steps'}, "
                f"{self.seconds:.3g} s")


def robust_performance_bound(weighted_s, complementary, radius: float) -> float:
    """The sufficient robust-performance bound max_k |W S_0| / (1 - r |T_0|) over the samples.

    Parameters
    ----------
    weighted_s, complementary : array_like
        W S_0 and T_0 at the samples.
    radius : float
        r, the relative radius of the gain interval (module docstring).

    Returns
    -------
    float
        The bound; inf where r |T_0| >= 1 (the sufficient condition fails).

    References
    ----------
    Doyle, Francis and Tannenbaum, *Feedback Control Theory*, 1992, Sec. 4.4.
    """
    ws, t = np.abs(np.asarray(weighted_s)), np.abs(np.asarray(complementary))
    margin = 1.0 - radius * t
    if np.any(margin <= 0):
        return math.inf
    return float(np.max(ws / margin))


@dataclass(frozen=True)
class _LevelSolution:
    """One SOCP solve at a level gamma: the optimal t (inf if infeasible) and the coefficients (None if infeasible)."""

    t: float
    coefficients: np.ndarray | None


class _Problem:
    """min t s.t. |W S_0| + gamma r |T_0| <= t, |C S_0| <= c_max on a grid; gamma a cvxpy Parameter."""

    def __init__(self, maps, radius, floor, c_max):
        ws_a, ws_b = maps.weighted["w1_s"]
        t_a, t_b = maps.maps["T"]
        cs_a, cs_b = maps.maps["CS"]
        finite = np.all(np.isfinite(ws_b), axis=1) & np.all(np.isfinite(cs_b), axis=1)
        ws_a, ws_b, t_a, t_b, cs_a, cs_b = (x[finite] for x in (ws_a, ws_b, t_a, t_b, cs_a, cs_b))
        ws_a, ws_b = ws_a / floor, ws_b / floor  # gamma in units of |W(inf)|
        cs_a, cs_b = cs_a / c_max, cs_b / c_max
        scale = np.linalg.norm(np.vstack([ws_b, t_b]), axis=0)
        scale[scale == 0] = 1.0
        self.scale = scale
        self.c = cp.Variable(ws_b.shape[1])
        self.t = cp.Variable()
        self.gamma = cp.Parameter(nonneg=True)

        def modulus(a, b):
            b = b / scale
            return cp.norm(cp.vstack([a.real + b.real @ self.c, a.imag + b.imag @ self.c]), 2, axis=0)
        constraints = [modulus(ws_a, ws_b) + radius * self.gamma * modulus(t_a, t_b) <= self.t,
                       modulus(cs_a, cs_b) <= 1.0]
        self.problem = cp.Problem(cp.Minimize(self.t), constraints)

    def solve(self, gamma_units: float) -> _LevelSolution:
        self.gamma.value = gamma_units
        solve_with_clarabel(self.problem, what=f"the robust Youla SOCP at gamma = {gamma_units:.6g} |W(inf)|",
                            max_iter=300)
        status = self.problem.status
        if is_infeasible(status):
            return _LevelSolution(t=math.inf, coefficients=None)  # the gain budget alone cannot be met
        if not is_accepted(status):
            raise SolverError("robust Youla SOCP did not solve", solver="CLARABEL", status=str(status))
        return _LevelSolution(t=float(self.t.value), coefficients=np.asarray(self.c.value) / self.scale)


def robust_youla_design(inertia_range, *, omega_a: float = PAPER_OMEGA_A, b: float | None = None,
                        max_control_sensitivity: float | None = None, basis_size: int = 16,
                        basis_pole: float | None = None, grid_points: int = 200,
                        bisection_rtol: float = _BISECTION_RTOL, reduction_rtol: float = 1e-6,
                        refine: bool = True, refine_iterations: int = 20,
                        complex_margin: float | None = _COMPLEX_MARGIN) -> RobustYoulaDesign:
    """Minimise the robust-performance bound over I in [I_min, I_max] by bisection on gamma.

    Parameters
    ----------
    inertia_range : InertiaRange, (I_min, I_max) or "I_MIN:I_MAX"
        The interval of inertias.
    omega_a, b : float
        Weight of Eq. (20) (b defaults to 3 omega_a).
    max_control_sensitivity : float, optional
        c_max on ||C S_0||_inf; default :func:`hinfdesign.robust.structured.default_control_sensitivity_limit`.
    basis_size, basis_pole : int, float
        Laguerre basis of Q (:func:`hinfdesign.synthesis.youla.design.youla_affine_maps`).
    grid_points : int
        Initial logarithmic grid (plus 0 and inf), 1e-3 to 1e3 times the problem's omega0.
    bisection_rtol : float
        Relative width of the final gamma bracket.
    reduction_rtol : float
        Balanced-truncation tolerance of the returned controller.
    refine : bool
        Run the certified SCP refinement on the exact real-interval worst case
        (:mod:`hinfdesign.robust.robust_youla_refine`) from the bisection's design; the
        best certified design is returned, so it is never worse.
    refine_iterations : int
        Maximum SCP steps.
    complex_margin : float or None
        The refinement keeps r |T_0| <= 1 - complex_margin on its grid (complex-gain robust
        stability, finite bound); None optimises for the real interval only.

    Returns
    -------
    RobustYoulaDesign
        The full and reduced controllers, the bound, the exact worst case of the reduced one
        and the refinement's record.

    Raises
    ------
    InvalidArgumentError
        Bad options; an interval with r >= 1 cannot occur (I_min > 0).
    InfeasibleDesignError
        If the gain budget cannot be met with any gamma.
    SolverError
        If Clarabel fails.

    References
    ----------
    Boyd and Barratt, *Linear Controller Design*, 1991, Chs. 10 and 15; the module docstring's derivation.
    """
    started = time.perf_counter()
    rng = InertiaRange.of(inertia_range)
    omega_a = require_positive("omega_a", omega_a)
    b = 3.0 * omega_a if b is None else require_positive("b", b)
    if isinstance(grid_points, bool) or not isinstance(grid_points, int) or grid_points < 10:
        raise InvalidArgumentError("grid_points", grid_points, "an integer >= 10")
    bisection_rtol = require_positive("bisection_rtol", bisection_rtol)
    if not isinstance(refine, bool):
        raise InvalidArgumentError("refine", refine, "True or False")
    if isinstance(refine_iterations, bool) or not isinstance(refine_iterations, int) or refine_iterations < 1:
        raise InvalidArgumentError("refine_iterations", refine_iterations, "an integer >= 1")
    if complex_margin is not None and not 0 < complex_margin < 1:
        raise InvalidArgumentError("complex_margin", complex_margin, "None or a number in (0, 1)")
    c_max = default_control_sensitivity_limit(rng, omega_a=omega_a) if max_control_sensitivity is None \
        else require_positive("max_control_sensitivity", max_control_sensitivity)
    centre, radius = rng.centre_gain_inertia, rng.gain_radius
    floor = weight_at_infinity(omega_a, b)
    problem = paper_problem(omega_a=omega_a, b=b, inertia_est=centre)
    omega0 = problem.omega0
    omega = np.concatenate([[0.0], omega0 * np.geomspace(1e-3, 1e3, grid_points), [math.inf]])
    dense = np.concatenate([[0.0], omega0 * np.geomspace(1e-4, 1e4, _DENSE_POINTS)])
    dense_maps = youla_affine_maps(problem, dense, basis_size=basis_size, basis_pole=basis_pole)

    def dense_bound(coefficients):
        ws_a, ws_b = dense_maps.weighted["w1_s"]
        t_a, t_b = dense_maps.maps["T"]
        return robust_performance_bound(ws_a + ws_b @ coefficients, t_a + t_b @ coefficients, radius)

    lower, upper, best, solves, rounds = 1.0, math.inf, None, 0, 0
    while True:
        rounds += 1
        maps = youla_affine_maps(problem, omega, basis_size=basis_size, basis_pole=basis_pole)
        socp = _Problem(maps, radius, floor, c_max)
        gamma = 4.0 if upper == math.inf else upper
        if best is not None:  # the grid grew: re-check the incumbent level
            upper = math.inf
        while upper == math.inf or upper - lower > bisection_rtol * upper:
            level = socp.solve(gamma)
            t_value, coefficients = level.t, level.coefficients
            solves += 1
            if coefficients is None:
                raise InfeasibleDesignError(f"no controller meets max_control_sensitivity={c_max:.6g}")
            if t_value <= gamma:
                ws_a, ws_b = maps.weighted["w1_s"]
                t_a, t_b = maps.maps["T"]
                finite = np.isfinite(ws_a)
                own = robust_performance_bound((ws_a + ws_b @ coefficients)[finite],
                                               (t_a + t_b @ coefficients)[finite], radius) / floor
                upper, best = min(gamma, max(own, lower)), coefficients
            else:
                lower = gamma
            if solves > 200:
                raise SolverError("robust Youla bisection did not converge", solver="CLARABEL", status="max_iter")
            gamma = 2.0 * gamma if upper == math.inf else 0.5 * (lower + upper)
        bound = dense_bound(best)
        if bound <= upper * floor * (1 + _CUT_RTOL) or rounds >= _MAX_ROUNDS:
            break
        ws_a, ws_b = dense_maps.weighted["w1_s"]
        t_a, t_b = dense_maps.maps["T"]
        ratio = np.abs(ws_a + ws_b @ best) / np.maximum(1e-300, 1 - radius * np.abs(t_a + t_b @ best))
        peaks = dense[np.argsort(-ratio)[:_PEAKS_PER_ROUND]]
        omega = np.unique(np.concatenate([omega, peaks]))

    def reduce_and_certify(coefficients):
        full = maps.controller(coefficients)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            reduced = reduce_controller(full, rtol=reduction_rtol)
        return full, reduced, worst_case_weighted_sensitivity(control.tf(reduced.system), rng, weight=problem.w1)

    full, reduced, worst = reduce_and_certify(best)
    unrefined_worst, refinement = worst.value, None
    if refine:
        refinement = refine_robust_youla(problem, best, omega=omega, radius=radius, centre_inertia=centre,
                                         floor=floor, c_max=c_max, certify=lambda c: reduce_and_certify(c)[2],
                                         basis_size=basis_size, basis_pole=basis_pole, dense_omega=dense,
                                         max_iterations=refine_iterations, complex_margin=complex_margin)
        if refinement.worst_case < worst.value:
            best = refinement.coefficients
            full, reduced, worst = reduce_and_certify(best)
    bound = dense_bound(best)
    controller = JointController(name="robust-youla", feedback=reduced.system, inertia_est=centre,
                                 feedforward=True, design={"coefficients": best})
    cs_a, cs_b = dense_maps.maps["CS"]
    cs_peak = float(np.max(np.abs(cs_a + cs_b @ best)))
    return RobustYoulaDesign(controller=controller, inertia_range=rng, centre_inertia=centre, radius=radius,
                             bound=bound, grid_gamma=upper * floor, lower_gamma=lower * floor, worst_case=worst,
                             unrefined_worst_case=unrefined_worst, refinement=refinement,
                             control_sensitivity=cs_peak, max_control_sensitivity=c_max,
                             basis_size=basis_size, full_order=full.nstates, reduced_order=reduced.order,
                             solves=solves, rounds=rounds, seconds=time.perf_counter() - started)
