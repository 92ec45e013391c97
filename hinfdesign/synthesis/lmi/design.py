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
requires; they are shifted to -epsilon omega0 (+ j w). The shifted weight is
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

Solve and reconstruction (:mod:`hinfdesign.synthesis.lmi.sgc`): the system matrix
[[A, B], [C, 0]] is diagonally balanced, stage 1 is re-solved once in
coordinates where its X, Y are balanced, the back-off stage is retried at a
larger back-off when Clarabel fails, and both the explicit SGC formulas and a
fixed-Lyapunov bounded-real LMI in the controller matrices (Gahinet-Apkarian
1994 Sec. 4) are tried in each coordinate system; every candidate is certified
on the exact problem and the best one is returned, after its modes beyond
1e6 omega0 (artefacts of a nearly singular I - X Y) are residualised
(:mod:`hinfdesign.synthesis.parasitic`). If no candidate stabilises the exact
loop, :class:`~hinfdesign.errors.SolverError` is raised with the LMI's status.

Measured (certified gamma / solver's minimum on the shifted problem):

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

import control
import numpy as np

from hinfdesign.errors import InvalidArgumentError, SolverError
from hinfdesign.synthesis.generalized_plant import generalized_plant, undo_loop_shift
from hinfdesign.synthesis.lmi.sgc import solve_sgc
from hinfdesign.synthesis.parasitic import PARASITIC_CUTOFF, residualize_fast_modes
from hinfdesign.synthesis.problem import MixedSensitivityProblem
from hinfdesign.synthesis.result import SynthesisResult, certify, finish_result
from hinfdesign.validation import require_positive

__all__ = ["lmi_synthesis", "lmi_epsilon_sweep", "DEFAULT_BACKOFF", "DEFAULT_EPSILON"]

# Only epsilon ~ 0.1 omega0 gives a usable controller on the paper's problem (see the convergence table).
DEFAULT_EPSILON = 1e-1
DEFAULT_BACKOFF = 1e-2


def lmi_synthesis(problem: MixedSensitivityProblem, *, epsilon: float = DEFAULT_EPSILON,
                  backoff: float = DEFAULT_BACKOFF, variable_bound: float | None = None,
                  reduction_rtol: float = 1e-4) -> SynthesisResult:
    """Full-order LMI synthesis (module docstring); gamma certified on the exact, unshifted problem.

    Parameters
    ----------
    epsilon : float
        Shift of the weights' imaginary-axis poles, relative to omega0 (> 0).
    backoff : float
        Relative gamma back-off of the conditioning solve, in [0, 1).
    variable_bound : float, optional
        If given, X, Y <= variable_bound I (balanced, normalised plant). Measured on the
        paper's problem: 1e6 makes epsilon = 1e-3 solvable but only at gamma ~ 1e2, i.e.
        the optimum needs ||X||, ||Y|| > 1e6 there (module docstring).

    Raises
    ------
    InfeasibleDesignError
        If Clarabel proves the LMI infeasible.
    SolverError
        If Clarabel fails on the LMI, or no reconstructed controller stabilises the exact loop
        (``status`` is Clarabel's).
    """
    backoff = float(backoff)
    if not 0 <= backoff < 1:
        raise InvalidArgumentError("backoff", backoff, "a number in [0, 1)")
    if variable_bound is not None:
        variable_bound = require_positive("variable_bound", variable_bound)
    plant = generalized_plant(problem, epsilon=epsilon)
    notes: list[str] = []
    if plant.biproper:
        notes.append(f"biproper plant: designed on the loop-shifted plant (D22 = {float(plant.d22[0, 0]):.6g} "
                     "removed), K = K0 (1 + D22 K0)^-1")
    t0 = time.perf_counter()
    solution = solve_sgc(plant.loop_shifted(), backoff, notes, variable_bound)
    solve_seconds = time.perf_counter() - t0
    w0, g0 = plant.omega0, plant.gain0
    certified = {}
    for name, shifted in solution.candidates.items():
        try:
            k = undo_loop_shift(shifted, plant.d22)
        except SolverError as exc:
            notes.append(f"candidate {name!r} dropped: {exc}")
            continue
        ak, bk, ck, dk = residualize_fast_modes(k.a, k.b, k.c, k.d, cutoff=PARASITIC_CUTOFF)
        if ak.shape[0] < k.a.shape[0]:
            notes.append(f"candidate {name!r}: {k.a.shape[0] - ak.shape[0]} mode(s) beyond "
                         f"{PARASITIC_CUTOFF:g} omega0 residualised")
        controller = control.ss(ak * w0, bk * w0, ck / g0, dk / g0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            certified[name] = (certify(problem, controller).gamma, controller)
    stable = {k: v for k, v in certified.items() if np.isfinite(v[0])}
    if not stable:
        raise SolverError(f"the LMI was solved (gamma {solution.solver_gamma:.6g} on the epsilon-shifted plant) but "
                          "no reconstructed controller stabilises the exact loop; change epsilon or the back-off",
                          solver="CLARABEL", status=solution.status)
    # every reconstruction is certified on the exact problem; the best one is returned
    chosen = min(stable, key=lambda k: stable[k][0])
    options = {"epsilon": epsilon, "backoff": backoff, "omega0": w0, "generalized_plant_order": plant.a.shape[0],
               "solver_gamma_min": solution.gamma_min, "coupling_condition": solution.coupling_condition,
               "reconstruction": chosen, "variable_bound": variable_bound, "loop_shift_d22": float(plant.d22[0, 0]),
               "certified_by_reconstruction": {k: v[0] for k, v in certified.items()}}
    return finish_result(method="lmi", problem=problem, controller=stable[chosen][1], solver="CLARABEL",
                         solver_status=solution.status, solver_gamma=solution.solver_gamma,
                         solve_seconds=solve_seconds, options=options, notes=notes, reduction_rtol=reduction_rtol)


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
