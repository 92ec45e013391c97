r"""Full-order LMI H-infinity synthesis of the generalized plant, certified on the exact problem.

References: Gahinet and Apkarian, "A linear matrix inequality approach to
H-infinity control", Int. J. Robust Nonlinear Control 4 (1994) 421-448;
Scherer, Gahinet and Chilali, "Multiobjective output-feedback control via LMI
optimization", IEEE TAC 42 (1997) 896-911 (the change of variables used here);
Sefton and Glover, Systems & Control Letters 14 (1990) 295-306 (the optimal
S/KS controller contains the poles of W1, :mod:`hinfdesign.synthesis.lmi.weight_states`).

Generalized plant (output disturbance w = d, o = d + G u, measurement
y = -o, control u = K y, i.e. u = C (r - y) with C = K):

    z1 = W1 o,   z2 = W2 u,   z3 = W3 G u.

The weights' imaginary-axis poles (W1 = Eq. 20 has 1/s^2) are modes of the
generalized plant that no controller can stabilise, which this formulation
requires; they are shifted to -epsilon w_s (+ j w), w_s the LMI's frequency
scale. The shifted weight is pointwise smaller (|j w + e| >= |w|), so the
LMI's minimum is a lower bound on the exact optimum while every certified
gamma is an upper bound. A biproper plant (D22 != 0) is designed on its
loop-shifted plant (D22 = 0) and the controller recovered as
K = K0 (I + D22 K0)^-1 (:mod:`hinfdesign.synthesis.generalized_plant`; Zhou,
Doyle and Glover 1996, Sec. 17.2), which leaves the closed loop unchanged.

With variables X, Y, A^, B^, C^, D^ (SGC 1997, Sec. IV) the bound
||T_zw||_inf < gamma is the LMI

    [[A X + X A' + B2 C^ + (.)',   *,                              *,        *      ],
     [A^ + (A + B2 D^ C2)',        A' Y + Y A + B^ C2 + (.)',       *,        *      ],
     [(B1 + B2 D^ D21)',           (Y B1 + B^ D21)',               -gamma I, *      ],
     [C1 X + D12 C^,               C1 + D12 D^ C2,                 D11 + D12 D^ D21, -gamma I]] < 0,
    [[X, I], [I, Y]] > 0,

and the controller is recovered from M N' = I - X Y (:mod:`hinfdesign.synthesis.lmi.sgc`:
scaling, gamma minimisation, conditioning solves, level bisection, two reconstructions).

Formulations, tried in turn:

1. *W1's states measured* (:mod:`hinfdesign.synthesis.lmi.weight_states`), every
   weight in its controllable canonical form. W1 is a filter of y, so the
   controller can run a copy of it; measuring its states leaves the optimum
   unchanged and keeps the copy out of the LMI's unknowns. Without it the
   optimal closed loop has near-uncontrollable, near-unobservable modes at the
   W1 poles (Sefton and Glover 1990), which an interior-point solver meets as
   unbounded X, Y: its minimum then stops well above the optimum whenever
   |W1(0)| is large (a near-integrator in W1).
2. *Every stable weight balanced, nothing measured*, only while the best
   certified gamma differs from the smallest LMI minimum by more than
   ``_FALLBACK_GAP`` relative. The rule: the minimum is a lower bound of the
   shifted problem and a certified gamma an upper bound of the exact one, so
   a gap above it says the reconstruction lost what the LMI reached, and a
   certified gamma below the minimum says the minimum itself is inaccurate;
   either is a property of the realisation, which the second formulation
   changes (companion forms of weights with widely spread poles have entries
   spanning many decades; balanced ones do not).

Frequency scales: the LMI's conditioning depends on the scale w_s of
x = s/w_s much more than on the problem's omega0. The generalized plant is
built at w_s = 3 w_b, w_b and 10 w_b in turn, w_b the geometric mean of the
pole and zero magnitudes of G and the weights that are at least 1e-3 times
the largest (a W1 pole at 2e-7 rad/s must not pull the scale decades below
the loop's frequencies); while the best certified gamma comes from the
largest (smallest) scale tried, one more scale 3 times larger (smaller) is
tried, twice at most. A scale where Clarabel fails is skipped. No further
scale is tried once the best certified gamma is within ``_STOP_RTOL`` of an
exact lower bound (:func:`hinfdesign.synthesis.bounds.lower_bound`), or
within [1 - ``_GAP_FLOOR``, 1 + ``_GAP_STOP``] times the smallest LMI minimum
(a certified gamma further below that minimum shows an inaccurate solve, which
is not trusted).

Every candidate controller is certified on the exact problem
(:func:`hinfdesign.synthesis.result.certify`) after its modes beyond 1e6
omega0 (artefacts of a nearly singular I - X Y) are residualised
(:mod:`hinfdesign.synthesis.parasitic`); the best one is returned with its
certified gamma, never the solver's. If no candidate stabilises the exact
loop, :class:`~hinfdesign.errors.SolverError` is raised with the LMI's status.
A problem with D12 = 0 (no W2) is a singular H-infinity problem whose optimum
needs unbounded X, Y as epsilon -> 0, so epsilon is not taken small
(:data:`DEFAULT_EPSILON`); the Youla method is the reference there.
"""

from __future__ import annotations

import time
import warnings

import dataclasses
from dataclasses import dataclass, field

import control
import numpy as np

from hinfdesign.errors import InfeasibleDesignError, InvalidArgumentError, SolverError
from hinfdesign.numerics.polynomials import geometric_mean_magnitude, tf_coefficients, trim
from hinfdesign.synthesis.generalized_plant import generalized_plant, undo_loop_shift
from hinfdesign.synthesis.lmi.sgc import solve_sgc
from hinfdesign.synthesis.lmi.weight_states import measure_weight_states
from hinfdesign.synthesis.parasitic import PARASITIC_CUTOFF, residualize_fast_modes
from hinfdesign.synthesis.problem import MixedSensitivityProblem
from hinfdesign._convex import single_threaded_blas
from hinfdesign.synthesis.result import DEFAULT_REDUCTION_RTOL, SynthesisResult, certify, finish_result
from hinfdesign.validation import require_positive

__all__ = ["lmi_synthesis", "lmi_epsilon_sweep", "lmi_frequency_scales", "DEFAULT_BACKOFF", "DEFAULT_EPSILON"]

# The shift of imaginary-axis weight poles relative to w_s (module docstring; lmi_epsilon_sweep measures others).
DEFAULT_EPSILON = 1e-1
DEFAULT_BACKOFF = 1e-2
# Frequency scales tried, relative to the geometric mean of the problem's poles and zeros (module docstring).
_SCALE_FACTORS = (3.0, 1.0, 10.0)
_SLOW_ROOT_RATIO = 1e-3
# While the best certified gamma comes from the largest (smallest) scale tried, one more scale _SCALE_STEP times
# larger (smaller) is tried, at most _SCALE_EXTENSIONS times.
_SCALE_STEP = 3.0
_SCALE_EXTENSIONS = 2
# No further scale once the certified gamma is within _STOP_RTOL above an exact lower bound (the acceptance of the
# LMI is 1e-3; a tenth of it leaves the reconstruction's loss room), or within [1 - _GAP_FLOOR, 1 + _GAP_STOP]
# times the smallest LMI minimum (module docstring): the LMI's minimum is a lower bound on the epsilon-shifted
# problem, so a certified gamma that close to it cannot improve by more than the gap at another scale. A certified
# gamma further below the minimum than _GAP_FLOOR (ten times Clarabel's relative accuracy at its tolerance
# on these programs) shows an inaccurate minimum, which is not trusted as a stop.
_STOP_RTOL = 1e-4
_GAP_STOP = 1e-4
_GAP_FLOOR = 1e-5
# The second formulation is tried only while the certified gamma is further than this from the smallest LMI
# minimum, above (a reconstruction lost accuracy) or below (the LMI's minimum is inaccurate): half the
# _GAP_STOP, so that the fallback runs whenever the first formulation alone could not have stopped the scales.
_FALLBACK_GAP = 5e-5


@single_threaded_blas
def lmi_synthesis(problem: MixedSensitivityProblem, *, epsilon: float = DEFAULT_EPSILON,
                  backoff: float = DEFAULT_BACKOFF, variable_bound: float | None = None,
                  reduction_rtol: float = DEFAULT_REDUCTION_RTOL, scales: tuple | None = None,
                  controller_only: bool = False) -> SynthesisResult:
    """Full-order LMI synthesis (module docstring); gamma certified on the exact, unshifted problem.

    Parameters
    ----------
    epsilon : float
        Shift of the weights' imaginary-axis poles, relative to the LMI's frequency scale (> 0).
    backoff : float
        Relative gamma back-off of the conditioning solve, in [0, 1).
    variable_bound : float, optional
        If given, X, Y <= variable_bound I (balanced, normalised plant): better conditioned solves,
        at the price of the optimum wherever it needs larger ||X||, ||Y|| (the paper's problem at
        epsilon = 1e-3 needs more than 1e6).
    scales : tuple of float, optional
        Frequency scales (rad/s) of the generalized plant, each solved in turn; by default
        :func:`lmi_frequency_scales`.
    controller_only : bool
        Return ``(controller, certificate)`` of the chosen full-order design instead of a result: no order
        search, no lower bound (a start for another design, e.g. the lowest-order search's).

    Raises
    ------
    InfeasibleDesignError
        If Clarabel proves the LMI infeasible at every scale.
    SolverError
        If Clarabel fails on the LMI at every scale, or no reconstructed controller stabilises
        the exact loop (``status`` is Clarabel's).
    """
    backoff = float(backoff)
    if not 0 <= backoff < 1:
        raise InvalidArgumentError("backoff", backoff, "a number in [0, 1)")
    if variable_bound is not None:
        variable_bound = require_positive("variable_bound", variable_bound)
    extend = scales is None
    scales = lmi_frequency_scales(problem) if scales is None else \
        tuple(require_positive("scales", w) for w in np.atleast_1d(np.asarray(scales, dtype=float)))
    if not scales:
        raise InvalidArgumentError("scales", scales, "at least one positive frequency scale")
    notes: list[str] = []
    problem = _certification_problem(problem, scales[0], notes)
    target = _stop_level(problem)
    run = _Run(problem=problem, epsilon=epsilon, backoff=backoff, variable_bound=variable_bound, notes=notes)
    t0 = time.perf_counter()
    for formulation in _FORMULATIONS:
        run.over_scales(formulation, scales, extend, target)
        if run.best() <= target or abs(run.best() / run.gamma_min() - 1) <= _FALLBACK_GAP:
            break
    solve_seconds = time.perf_counter() - t0
    if not run.solutions:
        raise run.failures[-1]
    stable = {k: v for k, v in run.certified.items() if np.isfinite(v[0]) and v[2] in run.solutions}
    if not stable:
        plant, solution = next(iter(run.solutions.values()))
        raise SolverError(f"the LMI was solved (gamma {solution.solver_gamma:.6g} on the epsilon-shifted plant) but "
                          "no reconstructed controller stabilises the exact loop; change epsilon or the back-off",
                          solver="CLARABEL", status=solution.status)
    # every reconstruction is certified on the exact problem; the best one is returned
    chosen = min(stable, key=lambda k: stable[k][0])
    if controller_only:
        return stable[chosen][1], stable[chosen][3]
    plant, solution = run.solutions[stable[chosen][2]]
    w_lmi = plant.omega0
    options = {"epsilon": epsilon, "backoff": backoff, "variable_bound": variable_bound,
               "reduction_rtol": reduction_rtol, "scales": None if extend else tuple(scales)}
    outputs = {"omega0": w_lmi, "scales": tuple(w for w, label in run.tried if label == _FORMULATIONS[0].label),
               "formulations": tuple(dict.fromkeys(label for _, label in run.tried)),
               "generalized_plant_order": plant.a.shape[0], "formulation": stable[chosen][2][1],
               "solver_gamma_min": run.gamma_min(), "coupling_condition": solution.coupling_condition,
               "reconstruction": chosen, "loop_shift_d22": float(plant.d22[0, 0]),
               "certified_by_reconstruction": {k: v[0] for k, v in run.certified.items()}}
    return finish_result(method="lmi", problem=problem, controller=stable[chosen][1], solver="CLARABEL",
                         solver_status=solution.status, solver_gamma=solution.solver_gamma,
                         solve_seconds=solve_seconds, options=options, outputs=outputs, notes=notes,
                         reduction_rtol=reduction_rtol, certificate=stable[chosen][3])


@dataclass(frozen=True)
class _Formulation:
    """How the generalized plant is posed to the LMI (module docstring)."""

    label: str
    balanced_weights: bool
    measured: tuple


@dataclass
class _Run:
    """The solves of one :func:`lmi_synthesis` call: every certified candidate, keyed by reconstruction and origin."""

    problem: MixedSensitivityProblem
    epsilon: float
    backoff: float
    variable_bound: float | None
    notes: list
    certified: dict = field(default_factory=dict)
    solutions: dict = field(default_factory=dict)
    failures: list = field(default_factory=list)
    tried: list = field(default_factory=list)

    def best(self) -> float:
        return min((v[0] for v in self.certified.values()), default=np.inf)

    def gamma_min(self) -> float:
        """The smallest LMI minimum over the solves (on the epsilon-shifted plants)."""
        return min((solution.gamma_min for _, solution in self.solutions.values()), default=np.inf)

    def over_scales(self, formulation: _Formulation, scales, extend: bool, target: float) -> None:
        """Solve at each scale (extended as in the module docstring) until the stop level is reached."""
        best_at, queue, extensions = {}, list(scales), 0
        while queue:
            w_lmi = queue.pop(0)
            origin = (w_lmi, formulation.label)
            self.tried.append(origin)
            plant = generalized_plant(self.problem, epsilon=self.epsilon, omega0=w_lmi,
                                      balanced_weights=formulation.balanced_weights)
            measured, weight_filter = measure_weight_states(plant, formulation.measured)
            before = set(self.certified)
            judge = _Judge(self, origin, plant, measured.d22, weight_filter)
            try:
                solution = solve_sgc(measured.loop_shifted(), self.backoff, self.notes, self.variable_bound,
                                     judge=judge)
            except (SolverError, InfeasibleDesignError) as exc:
                self.failures.append(exc)
                self.notes.append(f"the LMI at frequency scale {w_lmi:.4g} rad/s ({formulation.label}) failed: {exc}")
                best_at[w_lmi] = np.inf
                continue
            for name, shifted in solution.candidates.items():
                judge(shifted, name)
            self.solutions[origin] = (plant, solution)
            best_at[w_lmi] = min((self.certified[k][0] for k in set(self.certified) - before), default=np.inf)
            if self.best() <= target or self.gamma_min() * (1 - _GAP_FLOOR) <= self.best() <= \
                    self.gamma_min() * (1 + _GAP_STOP):
                break
            if extend and not queue and extensions < _SCALE_EXTENSIONS:
                queue = _extended_scale(best_at)
                extensions += len(queue)


class _Judge:
    """Certifies controllers of one generalized plant on the exact problem, keeping every verdict in the run."""

    def __init__(self, run: _Run, origin: tuple, plant, d22, weight_filter):
        self.run, self.origin, self.plant, self.d22, self.weight_filter = run, origin, plant, d22, weight_filter
        self.where = f"omega {origin[0]:.4g}, {origin[1]}"
        self.seen = {}

    def __call__(self, shifted, name: str) -> float:
        if id(shifted) not in self.seen:  # the controller is kept with its verdict, so its id stays its own
            self.seen[id(shifted)] = (shifted, self._certify(shifted, name))
        return self.seen[id(shifted)][1]

    def _certify(self, shifted, name: str) -> float:
        notes = self.run.notes
        try:
            k = undo_loop_shift(shifted, self.d22)
        except SolverError as exc:
            notes.append(f"candidate {name!r} ({self.where}) dropped: {exc}")
            return np.inf
        if self.weight_filter is not None:
            k = self.weight_filter.close(k)
        ak, bk, ck, dk = residualize_fast_modes(k.a, k.b, k.c, k.d, cutoff=PARASITIC_CUTOFF)
        if ak.shape[0] < k.a.shape[0]:
            notes.append(f"candidate {name!r} ({self.where}): {k.a.shape[0] - ak.shape[0]} mode(s) beyond "
                         f"{PARASITIC_CUTOFF:g} omega0 residualised")
        w0, g0 = self.plant.omega0, self.plant.gain0
        controller = control.ss(ak * w0, bk * w0, ck / g0, dk / g0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            cert = certify(self.run.problem, controller)
        self.run.certified[f"{name}, {self.where}"] = (cert.gamma, controller, self.origin, cert)
        return cert.gamma


def _extended_scale(best_at: dict) -> list:
    """One more scale, ``_SCALE_STEP`` beyond the tried ones, if the best certified gamma came from an end scale."""
    if not np.isfinite(min(best_at.values())):
        return []
    best = min(best_at, key=best_at.get)
    if best == max(best_at):
        return [best * _SCALE_STEP]
    if best == min(best_at):
        return [best / _SCALE_STEP]
    return []


def _stop_level(problem: MixedSensitivityProblem) -> float:
    """The certified gamma at which no further scale is tried: _STOP_RTOL above an exact lower bound, else 0."""
    bound = problem.interpolation_bound
    return bound.value * (1 + _STOP_RTOL) if bound.exact else 0.0


def lmi_frequency_scales(problem: MixedSensitivityProblem) -> tuple[float, ...]:
    """The LMI's own frequency scales (rad/s): ``_SCALE_FACTORS`` times a base scale (module docstring).

    The base is the geometric mean of the pole and zero magnitudes of G and the weights that are at
    least ``_SLOW_ROOT_RATIO`` times the largest: near-integrators (a W1 pole at 2e-7 rad/s) would
    otherwise pull it decades below the frequencies where the loop is shaped.
    """
    systems = (problem.plant, *problem.weights().values())
    roots = np.concatenate([np.roots(trim(p)) for system in systems for p in tf_coefficients(system)
                            if trim(p).size > 1] or [np.zeros(0)])
    mags = np.abs(roots[np.isfinite(roots)])
    mags = mags[mags > 0]
    if mags.size == 0:
        return tuple(_SCALE_FACTORS)
    base = geometric_mean_magnitude(mags[mags >= _SLOW_ROOT_RATIO * mags.max()])
    return tuple(base * f for f in _SCALE_FACTORS)


def _certification_problem(problem: MixedSensitivityProblem, omega0: float, notes: list) -> MixedSensitivityProblem:
    """``problem``, or the same problem at ``omega0`` if its coprime factors fail at its own frequency scale."""
    try:
        problem.factorization()
    except InfeasibleDesignError as exc:
        notes.append(f"certified at omega0 = {omega0:.6g} rad/s: the coprime factors fail at the problem's "
                     f"omega0 = {problem.omega0:.6g} ({exc})")
        return dataclasses.replace(problem, omega0=omega0)
    return problem


def lmi_epsilon_sweep(problem: MixedSensitivityProblem, epsilons=(1e-1, 1e-2, 1e-3, 1e-4), *,
                      backoff: float = DEFAULT_BACKOFF) -> tuple[SynthesisResult, ...]:
    """One LMI design per epsilon (epsilon -> 0 convergence); a failed solve is skipped with a warning."""
    out = []
    for eps in epsilons:
        try:
            out.append(lmi_synthesis(problem, epsilon=eps, backoff=backoff))
        except SolverError as exc:
            warnings.warn(f"LMI at epsilon={eps:g} failed: {exc}", RuntimeWarning, stacklevel=2)
    return tuple(out)


# Tried in turn (module docstring): the measured W1 states in the weights' canonical realisations, then every
# weight balanced and nothing measured.
_FORMULATIONS = (_Formulation("measured W1 states", balanced_weights=False, measured=("w1_s",)),
                 _Formulation("balanced weights", balanced_weights=True, measured=()))
