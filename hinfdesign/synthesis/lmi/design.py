r"""Full-order LMI H-infinity synthesis of the generalized plant, with the epsilon-shift it needs.

References: Gahinet and Apkarian, "A linear matrix inequality approach to
H-infinity control", Int. J. Robust Nonlinear Control 4 (1994) 421-448;
Scherer, Gahinet and Chilali, "Multiobjective output-feedback control via LMI
optimization", IEEE TAC 42 (1997) 896-911 (the change of variables used here).

Generalized plant (output disturbance w = d, o = d + G u, measurement
y = -o, control u = K y, i.e. u = C (r - y) with C = K):

    z1 = W1 o,   z2 = W2 u,   z3 = W3 G u.

The weights' imaginary-axis poles (W1 = Eq. 20 has 1/s^2) are modes of the
generalized plant that no controller can stabilise, which this formulation
requires; they are shifted to -epsilon w_s (+ j w), w_s the LMI's frequency scale. The shifted weight is
smaller, so the LMI's gamma is below the exact one; the returned controller is
certified on the exact, unshifted problem. A biproper plant (D22 != 0) is
designed on its loop-shifted plant (D22 = 0) and the controller recovered as
K = K0 (I + D22 K0)^-1 (:mod:`hinfdesign.synthesis.generalized_plant`; Zhou,
Doyle and Glover 1996, Sec. 17.2), which leaves the closed loop unchanged.

With variables X, Y, A^, B^, C^, D^ (SGC 1997, Sec. IV) the bound
||T_zw||_inf < gamma is the LMI

    [[A X + X A' + B2 C^ + (.)',   *,                              *,        *      ],
     [A^ + (A + B2 D^ C2)',        A' Y + Y A + B^ C2 + (.)',       *,        *      ],
     [(B1 + B2 D^ D21)',           (Y B1 + B^ D21)',               -gamma I, *      ],
     [C1 X + D12 C^,               C1 + D12 D^ C2,                 D11 + D12 D^ D21, -gamma I]] < 0,
    [[X, I], [I, Y]] > 0,

and the controller is recovered from M N' = I - X Y (SVD split for conditioning).
Minimising gamma drives I - X Y towards singularity, so a second solve fixes
gamma <= (1 + backoff) gamma_min and minimises trace(X + Y).

Frequency scales: the LMI's conditioning depends on the scale w_s of x = s/w_s
much more than on the problem's omega0 (S&P Example 2.11 S/KS: LMI minimum
1.46 at w_s = 1 rad/s, 1.36608 at 10, Clarabel fails at 100; reference
1.36593). The generalized plant is built at w_s = 3 w_b, w_b and 10 w_b in
turn, w_b the geometric mean of the pole and zero magnitudes of G and the
weights that are at least 1e-3 times the largest (so a W1 pole at 2e-7 rad/s
does not pull the scale decades below the loop's frequencies); while the best
certified gamma comes from the largest (smallest) scale tried, one more scale
3 times larger (smaller) is tried, twice at most (an S/KS/T problem whose W3
pole is at 5000 rad/s is best solved at 440 rad/s); a scale where
Clarabel fails is skipped, and no further scale is tried once a certified
gamma is within 1e-4 of an exact lower bound
(:func:`hinfdesign.synthesis.bounds.lower_bound`).

Each stable weight is realised in balanced coordinates (measured on the suite:
an unstable-plant S/KS/T problem from 1.8e-3 to 1.5e-4 above its reference,
python-control's design 2 with |W1(0)| = 1e8 from 0.3 to 2.8 above: neither
realisation solves that one).

Solve and reconstruction (:mod:`hinfdesign.synthesis.lmi.sgc`): the system matrix
[[A, B], [C, 0]] is diagonally balanced, stage 1 is re-solved once in
coordinates where its X, Y are balanced, the back-off stage is retried at a
larger back-off when Clarabel fails, and both the explicit SGC formulas and a
fixed-Lyapunov bounded-real LMI in the controller matrices (Gahinet-Apkarian
1994 Sec. 4) are tried in each coordinate system, then the level gamma is
bisected between the LMI's minimum and the best certified gamma with the
certificate as judge; every candidate is certified
on the exact problem and the best one is returned, after its modes beyond
1e6 omega0 (artefacts of a nearly singular I - X Y) are residualised
(:mod:`hinfdesign.synthesis.parasitic`). If no candidate stabilises the exact
loop, :class:`~hinfdesign.errors.SolverError` is raised with the LMI's status.

Measured on the paper's problem with the solve at its own omega0 (certified
gamma / solver's minimum on the shifted problem):

================  =========  ======================  =====================================
problem           epsilon    certified (exact)       LMI minimum (shifted)
================  =========  ======================  =====================================
paper, b=3 w_a    0.1        gamma* (1 + 2.0e-2)     gamma* (1 + 3e-8)
paper, b=3 w_a    0.01       gamma* (1 + 4.7e-3)     gamma* (1 + 2e-5)
paper, b=3 w_a    1e-3       unstable                gamma* (1 + 0.13)
paper, b=4 w_a    0.1        |W(inf)| (attained)     |W(inf)|
paper, b=2.5 w_a  0.1        |W(inf)| (1 + 0.22)     |W(inf)| (1 + 5e-4)
paper, b=2.5 w_a  0.01       |W(inf)| (1 + 8.6e-3)   |W(inf)| (1 + 2.5e-3)
mixed (W2, W3)    0.1        0.949                   0.20041
mixed (W2, W3)    0.01       0.893                   0.20053
mixed (W2, W3)    1e-3       0.21251                 0.20953
================  =========  ======================  =====================================

Mixed case (issue 4; omega0 = 202 rad/s, so epsilon = 0.1 moves the 1/s^2
of W1 to -20 rad/s, beyond omega_a = 15): the shifted W1 is pointwise below
W1 (|j w + e|^2 >= w^2) and the full-order LMI attains the shifted optimum,
so its minimum is a *lower bound* on the exact optimum, while every certified
gamma is an upper bound. At epsilon = 1e-3 this brackets the exact optimum in
[0.2095, 0.2125], against the interpolation bound 0.2 = |W3(0)| and Youla's
0.2135 (N = 16, pole 15). At larger epsilon the shifted problem no longer
asks for the low-frequency gain that W1's double pole needs, and the
controllers certify far worse (0.56-0.95). Before the system-matrix
balancing Clarabel failed at every epsilon (:mod:`hinfdesign.synthesis.lmi.sgc`).

On the paper's problem [[X, I], [I, Y]] has condition 1e9-1e11: the problem
is singular (D12 = 0 for the paper's weight) and the shifted weight modes
need Lyapunov variables growing as epsilon -> 0, so no reconstruction
recovers a controller near the LMI's value at epsilon = 1e-3. The Youla
method is the reference; this one is the cross-check the issue asks for, with
its bounds stated as above.
"""

from __future__ import annotations

import time
import warnings

import dataclasses

import control
import numpy as np

from hinfdesign.errors import InfeasibleDesignError, InvalidArgumentError, SolverError
from hinfdesign.numerics.polynomials import geometric_mean_magnitude, tf_coefficients, trim
from hinfdesign.synthesis.generalized_plant import generalized_plant, undo_loop_shift
from hinfdesign.synthesis.lmi.sgc import solve_sgc
from hinfdesign.synthesis.parasitic import PARASITIC_CUTOFF, residualize_fast_modes
from hinfdesign.synthesis.problem import MixedSensitivityProblem
from hinfdesign.synthesis.bounds import lower_bound
from hinfdesign.synthesis.result import SynthesisResult, certify, finish_result
from hinfdesign.validation import require_positive

__all__ = ["lmi_synthesis", "lmi_epsilon_sweep", "lmi_frequency_scales", "DEFAULT_BACKOFF", "DEFAULT_EPSILON"]

# Only epsilon ~ 0.1 omega0 gives a usable controller on the paper's problem (see the convergence table).
DEFAULT_EPSILON = 1e-1
DEFAULT_BACKOFF = 1e-2
# Frequency scales tried, relative to the geometric mean of the problem's poles and zeros (module docstring).
_SCALE_FACTORS = (3.0, 1.0, 10.0)
_SLOW_ROOT_RATIO = 1e-3
# While the best certified gamma comes from the largest (smallest) scale tried, one more scale _SCALE_STEP times
# larger (smaller) is tried, at most _SCALE_EXTENSIONS times.
_SCALE_STEP = 3.0
_SCALE_EXTENSIONS = 2
# No further scale once the certified gamma is this close above an exact lower bound.
_STOP_RTOL = 1e-4


def lmi_synthesis(problem: MixedSensitivityProblem, *, epsilon: float = DEFAULT_EPSILON,
                  backoff: float = DEFAULT_BACKOFF, variable_bound: float | None = None,
                  reduction_rtol: float = 1e-4, scales: tuple | None = None) -> SynthesisResult:
    """Full-order LMI synthesis (module docstring); gamma certified on the exact, unshifted problem.

    Parameters
    ----------
    epsilon : float
        Shift of the weights' imaginary-axis poles, relative to the LMI's frequency scale (> 0).
    backoff : float
        Relative gamma back-off of the conditioning solve, in [0, 1).
    variable_bound : float, optional
        If given, X, Y <= variable_bound I (balanced, normalised plant). Measured on the
        paper's problem: 1e6 makes epsilon = 1e-3 solvable but only at gamma ~ 1e2, i.e.
        the optimum needs ||X||, ||Y|| > 1e6 there (module docstring).
    scales : tuple of float, optional
        Frequency scales (rad/s) of the generalized plant, each solved in turn; by default
        :func:`lmi_frequency_scales`.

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
    certified, solutions, failures, best_at = {}, [], [], {}
    queue, extensions = list(scales), 0
    t0 = time.perf_counter()
    while queue:
        w_lmi = queue.pop(0)
        plant = generalized_plant(problem, epsilon=epsilon, omega0=w_lmi, balanced_weights=True)
        before = set(certified)
        judge = _Judge(problem, plant, f"omega {w_lmi:.4g}", certified, notes)
        try:
            solution = solve_sgc(plant.loop_shifted(), backoff, notes, variable_bound, judge=judge)
        except (SolverError, InfeasibleDesignError) as exc:
            failures.append(exc)
            notes.append(f"the LMI at frequency scale {w_lmi:.4g} rad/s failed: {exc}")
            best_at[w_lmi] = np.inf
            continue
        for name, shifted in solution.candidates.items():
            judge(shifted, name)
        solutions.append((w_lmi, plant, solution))
        best_at[w_lmi] = min((certified[k][0] for k in set(certified) - before), default=np.inf)
        if min(best_at.values()) <= target:
            break
        if extend and not queue and extensions < _SCALE_EXTENSIONS:
            queue = _extended_scale(best_at)
            extensions += len(queue)
    solve_seconds = time.perf_counter() - t0
    scales = tuple(best_at)
    solve_seconds = time.perf_counter() - t0
    if not solutions:
        raise failures[-1]
    stable = {k: v for k, v in certified.items() if np.isfinite(v[0])}
    if not stable:
        w_lmi, plant, solution = solutions[0]
        raise SolverError(f"the LMI was solved (gamma {solution.solver_gamma:.6g} on the epsilon-shifted plant) but "
                          "no reconstructed controller stabilises the exact loop; change epsilon or the back-off",
                          solver="CLARABEL", status=solution.status)
    # every reconstruction is certified on the exact problem; the best one is returned
    chosen = min(stable, key=lambda k: stable[k][0])
    w_lmi, plant, solution = next(item for item in solutions if chosen.endswith(f"omega {item[0]:.4g}"))
    options = {"epsilon": epsilon, "backoff": backoff, "omega0": w_lmi, "scales": scales,
               "generalized_plant_order": plant.a.shape[0],
               "solver_gamma_min": min(item[2].gamma_min for item in solutions),
               "coupling_condition": solution.coupling_condition,
               "reconstruction": chosen, "variable_bound": variable_bound, "loop_shift_d22": float(plant.d22[0, 0]),
               "certified_by_reconstruction": {k: v[0] for k, v in certified.items()}}
    return finish_result(method="lmi", problem=problem, controller=stable[chosen][1], solver="CLARABEL",
                         solver_status=solution.status, solver_gamma=solution.solver_gamma,
                         solve_seconds=solve_seconds, options=options, notes=notes, reduction_rtol=reduction_rtol)


class _Judge:
    """Certifies controllers of one scaled generalized plant on the exact problem, keeping every verdict."""

    def __init__(self, problem, plant, where: str, certified: dict, notes: list):
        self.problem, self.plant, self.where, self.certified, self.notes = problem, plant, where, certified, notes
        self.seen = {}

    def __call__(self, shifted, name: str) -> float:
        if id(shifted) in self.seen:
            return self.seen[id(shifted)]
        gamma = self.seen[id(shifted)] = self._certify(shifted, name)
        return gamma

    def _certify(self, shifted, name: str) -> float:
        try:
            k = undo_loop_shift(shifted, self.plant.d22)
        except SolverError as exc:
            self.notes.append(f"candidate {name!r} ({self.where}) dropped: {exc}")
            return np.inf
        ak, bk, ck, dk = residualize_fast_modes(k.a, k.b, k.c, k.d, cutoff=PARASITIC_CUTOFF)
        if ak.shape[0] < k.a.shape[0]:
            self.notes.append(f"candidate {name!r} ({self.where}): {k.a.shape[0] - ak.shape[0]} mode(s) beyond "
                              f"{PARASITIC_CUTOFF:g} omega0 residualised")
        w0, g0 = self.plant.omega0, self.plant.gain0
        controller = control.ss(ak * w0, bk * w0, ck / g0, dk / g0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            gamma = certify(self.problem, controller).gamma
        self.certified[f"{name}, {self.where}"] = (gamma, controller)
        return gamma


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
    bound = lower_bound(problem)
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
    """One LMI design per epsilon, for the epsilon -> 0 convergence table; a failed solve is skipped with a warning."""
    out = []
    for eps in epsilons:
        try:
            out.append(lmi_synthesis(problem, epsilon=eps, backoff=backoff))
        except SolverError as exc:
            warnings.warn(f"LMI at epsilon={eps:g} failed: {exc}", RuntimeWarning, stacklevel=2)
    return tuple(out)
