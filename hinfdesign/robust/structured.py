r"""Fixed-structure robust tuning: a PID or a lead controller against an inertia interval.

In the spirit of MATLAB's ``hinfstruct``/``systune`` (Apkarian and Noll,
"Nonsmooth H-infinity synthesis", IEEE TAC 51(1), 2006; Apkarian, Dao and
Noll, "Parametric robust structured control design", IEEE TAC 60(7), 2015):
the controller has a few physical parameters x and the objective is the
nonsmooth worst case

    J(x) = max over I in the set of ||W S_I(x)||_inf,

subject to robust stability on the whole interval (exact, polynomial) and a
gain constraint ||C S_{I_0}||_inf <= c_max (the torque per unit output
disturbance at the centre inertia I_0; its value at infinity is the
controller's high-frequency gain C(j inf)). The set is either the whole
interval [I_min, I_max], handled exactly in I by the closed-form envelope of
:mod:`hinfdesign.robust.robustness`, or a finite set of scenarios.

Structures (all parameters > 0, optimised in log coordinates within a box of
``box_decades`` around the start):

- ``"lead"``: C = K (s/z + 1)/(s/p + 1), x = (K, z, p) (Eq. 22 has
  K = I_hat omega_a^2/3, z = omega_a/3, p = 3 omega_a);
- ``"pid"``: C = K_p + K_i/s + K_d s/(s/w_f + 1), x = (K_p, K_i, K_d, w_f): the
  servo PID of Eqs. (16)-(17) with a derivative filter, which makes it proper
  (an ideal PID has unbounded high-frequency gain and violates any gain constraint).

Method: the frequency supremum is taken on a grid (a fixed logarithmic grid plus
one scaled to the closed-loop poles at I_min), the constraint by an exact penalty
(nonsmooth, so a large enough multiplier makes it exact; Clarke 1983), and J is
minimised by adaptive Nelder-Mead (scipy) from several starts: the paper's design
and seeded random perturbations. The exact worst case over the interval is then
computed (:func:`hinfdesign.robust.robustness.worst_case_weighted_sensitivity`); if it
exceeds the grid value, its frequency is added to the grid and the search is
resumed (a cutting plane in frequency), as systune does with its active set.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass

import control
import numpy as np
import scipy.optimize

from hinfdesign.analysis import stable_gain_intervals
from hinfdesign.paper.controllers import JointController
from hinfdesign.errors import InfeasibleDesignError, InvalidArgumentError
from hinfdesign.numerics.norms import NormCertificate, hinf_norm
from hinfdesign.robust.robustness import (InertiaRange, SensitivityEnvelope, WorstCaseSensitivity,
                         worst_case_weighted_sensitivity)
from hinfdesign.paper.servo import servo_pid_design
from hinfdesign.validation import require_choice, require_positive
from hinfdesign.paper.weights import PAPER_OMEGA_A, high_frequency_gain, sensitivity_weight

__all__ = ["STRUCTURES", "StructuredDesign", "structured_controller", "control_sensitivity",
           "default_control_sensitivity_limit", "structured_design"]

STRUCTURES = ("pid", "lead")
#: Most starts of the search: each is a full local search with its cutting-plane rounds, run one after another.
MAX_STARTS = 100
PARAMETER_NAMES = {"lead": ("gain", "zero", "pole"), "pid": ("kp", "ki", "kd", "derivative_pole")}
# The search stops when the grid objective changes by less than this (relative) across the simplex.
_FATOL_REL = 1e-9
_XATOL = 1e-7
# A cutting-plane round is needed when the exact worst case exceeds the grid value by more than this.
_CUT_RTOL = 1e-7
# Penalty multiplier on the relative violation of the gain constraint (times the start objective).
_PENALTY = 1e3
# The gain constraint is met when the certified peak is within this of c_max (grid vs certificate).
_CONSTRAINT_RTOL = 1e-6
_PID_FILTER_RAD_S = 50.0
_BASE_GRID = np.geomspace(1e-2, 1e4, 300)
_POLE_GRID = np.geomspace(1e-2, 1e2, 200)


@dataclass(frozen=True)
class StructuredDesign:
    """A fixed-structure controller tuned for the worst case over an inertia set.

    Attributes
    ----------
    structure : str
        "pid" or "lead".
    parameters : dict
        The tuned parameters (module docstring).
    controller : JointController
        Named ``structured-<structure>``; ``inertia_est`` = I_0 (the centre-gain inertia).
    objective : float
        J on the final frequency grid and set.
    worst_case : WorstCaseSensitivity
        The exact worst case over the whole interval (the check).
    control_sensitivity : float
        Certified ||C S_{I_0}||_inf, to compare with ``max_control_sensitivity``.
    start_objectives, final_objectives : tuple of float
        J at each start and at the end of each local search.
    """

    structure: str
    parameters: dict
    controller: JointController
    inertia_range: InertiaRange
    scenarios: tuple[float, ...] | None
    objective: float
    worst_case: WorstCaseSensitivity
    control_sensitivity: float
    max_control_sensitivity: float
    start_objectives: tuple[float, ...]
    final_objectives: tuple[float, ...]
    evaluations: int
    rounds: int
    seconds: float

    @property
    def constraint_satisfied(self) -> bool:
        return self.control_sensitivity <= self.max_control_sensitivity * (1 + _CONSTRAINT_RTOL)

    def to_dict(self) -> dict:
        """The design as a JSON-ready dict.

        Returns
        -------
        dict
        """
        return {"method": "structured", "structure": self.structure, "parameters": dict(self.parameters),
                "inertia_range": [self.inertia_range.minimum, self.inertia_range.maximum],
                "scenarios": None if self.scenarios is None else list(self.scenarios),
                "objective": self.objective, "worst_case": self.worst_case.to_dict(),
                "control_sensitivity": self.control_sensitivity,
                "max_control_sensitivity": self.max_control_sensitivity,
                "constraint_satisfied": self.constraint_satisfied,
                "start_objectives": list(self.start_objectives), "final_objectives": list(self.final_objectives),
                "evaluations": self.evaluations, "rounds": self.rounds, "seconds": self.seconds}

    def __str__(self) -> str:
        params = ", ".join(f"{k} = {v:.6g}" for k, v in self.parameters.items())
        return (f"structured {self.structure} ({params}): {self.worst_case}; ||C S_I0|| = "
                f"{self.control_sensitivity:.6g} (limit {self.max_control_sensitivity:.6g}); "
                f"{len(self.start_objectives)} starts, {self.evaluations} evaluations, {self.seconds:.3g} s")


def structured_controller(structure: str, parameters) -> control.TransferFunction:
    """C(s) of ``structure`` for a parameter vector or dict (module docstring).

    Parameters
    ----------
    structure : {"lead", "pid"}
        The controller structure.
    parameters : array_like or dict
        Its positive parameters, in the order of the module docstring or by name.

    Returns
    -------
    control.TransferFunction
    """
    structure = require_choice("structure", structure, STRUCTURES)
    names = PARAMETER_NAMES[structure]
    values = [parameters[n] for n in names] if isinstance(parameters, dict) else list(parameters)
    if len(values) != len(names) or not all(math.isfinite(v) and v > 0 for v in values):
        raise InvalidArgumentError("parameters", parameters, f"{len(names)} finite numbers > 0 ({', '.join(names)})")
    num, den = _polynomials(structure, np.asarray(values, dtype=float))
    return control.tf(num, den)


def _polynomials(structure: str, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    if structure == "lead":
        gain, zero, pole = x
        return np.array([gain / zero, gain]), np.array([1.0 / pole, 1.0])
    kp, ki, kd, wf = x
    return np.array([kp / wf + kd, kp + ki / wf, ki]), np.array([1.0 / wf, 1.0, 0.0])


def control_sensitivity(controller, inertia: float) -> control.TransferFunction:
    """C S_I = C/(1 + C/(I s^2)) = n I s^2/(I s^2 d + n) for C = n/d (no cancellation needed).

    Parameters
    ----------
    controller : control.TransferFunction
        C.
    inertia : float
        I > 0.

    Returns
    -------
    control.TransferFunction
    """
    inertia = require_positive("inertia", inertia)
    feedback = controller.feedback if isinstance(controller, JointController) else controller
    num, den = (np.atleast_1d(np.squeeze(p)) for p in (feedback.num[0][0], feedback.den[0][0]))
    chi = np.polyadd(inertia * np.polymul([1.0, 0.0, 0.0], den), num)
    return control.tf(inertia * np.polymul(num, [1.0, 0.0, 0.0]), chi)


@dataclass(frozen=True)
class _Split:
    """The two parts of J(x): performance on the grid (inf if not robustly stable) and the gain violation."""

    performance: float
    violation: float


class _Objective:
    """J(x) on a frequency grid, with exact robust stability and the exact penalty."""

    def __init__(self, structure, rng, scenarios, weight, c_max, omega_extra):
        self.structure, self.rng, self.scenarios, self.weight = structure, rng, scenarios, weight
        self.c_max = c_max
        self.omega_extra = np.asarray(omega_extra, dtype=float)
        self.floor = high_frequency_gain(weight)
        self.penalty = 0.0
        self.evaluations = 0
        probe = SensitivityEnvelope.build([1.0], [1.0], rng, weight)
        self.wn, self.wd = probe.wn, probe.wd

    def split(self, x) -> _Split:
        """(performance on the grid, relative violation of the gain constraint); inf if not robustly stable."""
        n, d = _polynomials(self.structure, np.exp(x))
        gains = stable_gain_intervals(np.polymul([1.0, 0.0, 0.0], d), n)  # g = 1/I
        g_lo, g_hi = 1.0 / self.rng.maximum, 1.0 / self.rng.minimum
        if not any(lo < g_lo and g_hi < hi for lo, hi in gains):
            return _Split(performance=math.inf, violation=math.inf)
        chi = np.polyadd(self.rng.minimum * np.polymul([1.0, 0.0, 0.0], d), n)
        omega = np.concatenate([_BASE_GRID, _POLE_GRID * np.max(np.abs(np.roots(chi))), self.omega_extra])
        if self.scenarios is None:
            values = SensitivityEnvelope(n, d, self.wn, self.wd, self.rng.minimum, self.rng.maximum
                                         ).evaluate(omega).value
            perf = math.sqrt(float(np.max(values)))
        else:
            perf = max(math.sqrt(float(np.max(SensitivityEnvelope(n, d, self.wn, self.wd, i, i).evaluate(omega).value)))
                       for i in self.scenarios)
        s = 1j * omega
        c = np.polyval(n, s) / np.polyval(d, s)
        centre = self.rng.centre_gain_inertia
        cs_peak = float(np.max(np.abs(c * centre * s**2 / (centre * s**2 + c))))
        cs_peak = max(cs_peak, abs(n[0] / d[0]) if n.size == d.size else 0.0)
        return _Split(performance=max(perf, self.floor), violation=max(0.0, cs_peak / self.c_max - 1.0))

    def __call__(self, x) -> float:
        self.evaluations += 1
        part = self.split(x)
        perf, violation = part.performance, part.violation
        return perf + self.penalty * violation if math.isfinite(perf) else 1e300


def structured_design(inertia_range, *, structure: str = "lead", weight=None, scenarios=None,
                      max_control_sensitivity: float | None = None, starts: int = 4, seed: int = 0,
                      box_decades: float = 3.0, max_evaluations: int = 3000, max_rounds: int = 4,
                      omega_a: float = PAPER_OMEGA_A) -> StructuredDesign:
    """Tune a PID or lead controller to minimise the worst case of ||W S_I||_inf over I.

    Parameters
    ----------
    inertia_range : InertiaRange, (I_min, I_max) or "I_MIN:I_MAX"
        The interval of inertias.
    structure : {"lead", "pid"}
        The controller structure (module docstring).
    weight : control.TransferFunction, optional
        W(s); default Eq. (20) with ``omega_a`` and b = 3 omega_a.
    scenarios : sequence of float, optional
        A finite set of inertias; default the whole interval (exact in I).
    max_control_sensitivity : float, optional
        c_max on ||C S_{I_0}||_inf; default :func:`default_control_sensitivity_limit`
        (the paper's lead designed for I_max).
    starts : int
        Number of starts: the paper's design, then seeded log-normal perturbations of it.
    seed : int
        Seed of the perturbations (the design is deterministic).
    box_decades : float
        Each parameter stays within this many decades of the paper's design.
    max_evaluations : int
        Per local search.
    max_rounds : int
        Cutting-plane rounds (exact check, then resume the search with the worst frequency added).
    omega_a : float
        The default weight's corner (rad/s).

    Returns
    -------
    StructuredDesign
        The tuned controller with its certified worst case and the search's record.

    Raises
    ------
    InvalidArgumentError
        Bad options.
    InfeasibleDesignError
        If no start is robustly stable on the interval, or the gain constraint
        is still violated (certified) after the last round.

    References
    ----------
    Apkarian and Noll, "Nonsmooth H-infinity synthesis", IEEE TAC 51(1), 2006 (the structured,
    fixed-order approach of MATLAB's ``hinfstruct``).
    """
    started = time.perf_counter()
    rng = InertiaRange.of(inertia_range)
    structure = require_choice("structure", structure, STRUCTURES)
    weight = sensitivity_weight(omega_a) if weight is None else weight
    if scenarios is not None:
        scenarios = tuple(sorted(require_positive("scenarios", s) for s in scenarios))
        if not scenarios:
            raise InvalidArgumentError("scenarios", scenarios, "a non-empty sequence of inertias > 0")
    for name, value, low, high in (("starts", starts, 1, MAX_STARTS), ("max_evaluations", max_evaluations, 10, None),
                                   ("max_rounds", max_rounds, 1, None)):
        if isinstance(value, bool) or not isinstance(value, int) or value < low or (high and value > high):
            raise InvalidArgumentError(name, value, f"an integer >= {low}" + (f" and <= {high}" if high else ""))
    box_decades = require_positive("box_decades", box_decades)
    i_hat = rng.geometric_mean
    lead_c = _lead_parameters(i_hat, omega_a)
    if max_control_sensitivity is None:
        max_control_sensitivity = default_control_sensitivity_limit(rng, omega_a=omega_a)
    c_max = require_positive("max_control_sensitivity", max_control_sensitivity)

    x_paper = np.log(lead_c if structure == "lead" else _pid_parameters(i_hat))
    bounds = [(x - box_decades * math.log(10), x + box_decades * math.log(10)) for x in x_paper]
    perturb = np.random.default_rng(seed)
    start_points = [x_paper] + [x_paper + perturb.normal(0.0, 0.5, x_paper.size) for _ in range(starts - 1)]

    objective = _Objective(structure, rng, scenarios, weight, c_max, omega_extra=[])
    start_values = [objective.split(x) for x in start_points]
    feasible = [v.performance for v in start_values if math.isfinite(v.performance)]
    if not feasible:
        raise InfeasibleDesignError(f"no start of the {structure} search is stable on I in {rng}")
    objective.penalty = _PENALTY * min(feasible)

    def search(x0):
        result = scipy.optimize.minimize(objective, x0, method="Nelder-Mead", bounds=bounds,
                                         options={"adaptive": True, "xatol": _XATOL, "maxfev": max_evaluations,
                                                  "fatol": _FATOL_REL * min(feasible)})
        return result.x, float(result.fun)

    finals = []
    best_x, best_f = None, math.inf
    for x0, start in zip(start_points, start_values):
        if not math.isfinite(start.performance):
            finals.append(math.inf)
            continue
        x, f = search(x0)
        finals.append(f)
        if f < best_f:
            best_x, best_f = x, f
    centre = rng.centre_gain_inertia
    rounds = 1
    while True:
        feedback = structured_controller(structure, np.exp(best_x))
        worst = worst_case_weighted_sensitivity(feedback, rng, weight=weight)
        cs = _peak(control_sensitivity(feedback, centre))
        perf_grid = objective.split(best_x).performance
        cuts = []
        if scenarios is None and worst.value > perf_grid * (1 + _CUT_RTOL) and math.isfinite(worst.frequency):
            cuts.append(worst.frequency)
        if cs.value > c_max * (1 + _CUT_RTOL) and math.isfinite(cs.peak_frequency):
            cuts.append(cs.peak_frequency)
        if not cuts or rounds >= max_rounds:
            break
        objective.omega_extra = np.concatenate([objective.omega_extra] + [
            w * np.array([0.98, 0.995, 1.0, 1.005, 1.02]) for w in cuts])
        best_x, best_f = search(best_x)
        rounds += 1
    if cs.value > c_max * (1 + _CONSTRAINT_RTOL):
        raise InfeasibleDesignError(f"the {structure} search ended with ||C S_I0||_inf = {cs.value:.6g} above "
                                    f"max_control_sensitivity={c_max:.6g} after {rounds} rounds")
    params = dict(zip(PARAMETER_NAMES[structure], (float(v) for v in np.exp(best_x))))
    controller = JointController(name=f"structured-{structure}", feedback=feedback, inertia_est=centre,
                                 feedforward=True, design=params)
    return StructuredDesign(structure=structure, parameters=params, controller=controller, inertia_range=rng,
                            scenarios=scenarios, objective=objective.split(best_x).performance, worst_case=worst,
                            control_sensitivity=cs.value, max_control_sensitivity=c_max,
                            start_objectives=tuple(v.performance for v in start_values), final_objectives=tuple(finals),
                            evaluations=objective.evaluations, rounds=rounds,
                            seconds=time.perf_counter() - started)


def default_control_sensitivity_limit(inertia_range, *, omega_a: float = PAPER_OMEGA_A) -> float:
    """||C S_{I_0}||_inf of the paper's lead (Eq. 22) designed for I_max: the default gain budget.

    The lead's gain is proportional to I_hat, so designing it for the heaviest
    load is the most gain the paper's method would spend on the interval; at
    this budget the paper's own heavy-load design is admissible.

    Parameters
    ----------
    inertia_range : InertiaRange or (float, float)
        [I_min, I_max]; I_0 is its harmonic-mean centre.
    omega_a : float, optional
        The lead's corner (rad/s).

    Returns
    -------
    float
    """
    rng = InertiaRange.of(inertia_range)
    reference = structured_controller("lead", _lead_parameters(rng.maximum, omega_a))
    return _peak(control_sensitivity(reference, rng.centre_gain_inertia)).value


def _peak(system) -> NormCertificate:
    """hinf_norm, with its disagreement warning folded into ``consistent`` (the value is the larger estimate)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return hinf_norm(system)


def _lead_parameters(i_hat: float, omega_a: float) -> np.ndarray:
    """Eq. (22): K = I_hat omega_a^2/3, zero omega_a/3, pole 3 omega_a."""
    return np.array([i_hat * omega_a**2 / 3.0, omega_a / 3.0, 3.0 * omega_a])


def _pid_parameters(i_hat: float) -> np.ndarray:
    """The servo PID (Eqs. 16-17) with a derivative filter at 5 times its 10 rad/s pole scale (servo.py)."""
    pid = servo_pid_design(inertia_est=i_hat)
    return np.array([i_hat * pid.kp, i_hat * pid.ki, i_hat * pid.kd, _PID_FILTER_RAD_S])

