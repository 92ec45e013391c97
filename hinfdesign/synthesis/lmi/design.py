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
certified on the exact, unshifted problem. For the strictly proper plant D22 = 0.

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

Solve and reconstruction (:mod:`hinfdesign.lmi_sgc`): the system matrix
[[A, B], [C, 0]] is diagonally balanced, stage 1 is re-solved once in
coordinates where its X, Y are balanced, the back-off stage is retried at a
larger back-off when Clarabel fails, and both the explicit SGC formulas and a
fixed-Lyapunov bounded-real LMI in the controller matrices (Gahinet-Apkarian
1994 Sec. 4) are tried in each coordinate system; every candidate is certified
on the exact problem and the best one is returned.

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
balancing Clarabel failed at every epsilon (:mod:`hinfdesign.lmi_sgc`).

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
from dataclasses import dataclass

import control
import numpy as np

from hinfdesign.numerics.coprime import realize_common_denominator, split_imaginary_axis_factor
from hinfdesign.errors import InvalidArgumentError, SolverError
from hinfdesign.synthesis.lmi.sgc import solve_sgc
from hinfdesign.synthesis.problem import OBJECTIVES, MixedSensitivityProblem
from hinfdesign.synthesis.result import SynthesisResult, certify, finish_result
from hinfdesign.validation import require_positive

__all__ = ["GeneralizedPlant", "generalized_plant", "lmi_synthesis", "lmi_epsilon_sweep", "DEFAULT_BACKOFF",
           "DEFAULT_EPSILON"]

# Only epsilon ~ 0.1 omega0 gives a usable controller on the paper's problem (see the convergence table).
DEFAULT_EPSILON = 1e-1
DEFAULT_BACKOFF = 1e-2


@dataclass(frozen=True)
class GeneralizedPlant:
    """P = (A, B1, B2, C1, C2, D11, D12, D21, D22) in scaled frequency (x = s/omega0).

    ``outputs`` names the rows of z; ``epsilon`` is the shift applied (scaled units).
    """

    a: np.ndarray
    b1: np.ndarray
    b2: np.ndarray
    c1: np.ndarray
    c2: np.ndarray
    d11: np.ndarray
    d12: np.ndarray
    d21: np.ndarray
    d22: np.ndarray
    outputs: tuple
    epsilon: float
    omega0: float
    gain0: float

    def state_space(self) -> control.StateSpace:
        """P as one StateSpace with inputs [w; u] and outputs [z; y] (for control.hinfsyn)."""
        b = np.hstack([self.b1, self.b2])
        c = np.vstack([self.c1, self.c2])
        d = np.block([[self.d11, self.d12], [self.d21, self.d22]])
        return control.ss(self.a, b, c, d)


def _shift_axis_poles(num, den, epsilon: float):
    axis, rest, roots = split_imaginary_axis_factor(den)
    if axis.size == 1:
        return num, den
    shifted = np.real(np.poly(roots - epsilon))
    return num, np.polymul(rest, shifted)


def generalized_plant(problem: MixedSensitivityProblem, *, epsilon: float = DEFAULT_EPSILON,
                      shift_plant: bool = False, rho: float = 0.0) -> GeneralizedPlant:
    """Build the scaled generalized plant of the module docstring.

    Parameters
    ----------
    epsilon : float
        Imaginary-axis poles of the weights are moved to -epsilon (relative to omega0).
    shift_plant : bool
        Also move the plant's imaginary-axis poles (the Riccati peer needs it).
    rho : float
        If > 0, append z = rho u (scaled) so that D12 has full column rank (Riccati peer).
    """
    epsilon = require_positive("epsilon", epsilon)
    fact = problem.factorization()
    n, d = fact.n, fact.d
    if n.size >= d.size:
        raise InvalidArgumentError("plant", "biproper", "a strictly proper plant for the LMI/Riccati methods "
                                   "(D22 = 0); use the Youla method")
    if shift_plant:
        n, d = _shift_axis_poles(n, d, epsilon)
    ag, bg, cg, _ = realize_common_denominator([n], d)
    weights = problem.scaled_weights(fact)
    blocks = []
    for name in OBJECTIVES:
        if name in weights:
            wn, wd = _shift_axis_poles(*weights[name], epsilon)
            if np.any(np.roots(wd).real > 0) if wd.size > 1 else False:
                raise InvalidArgumentError(name[:2], "unstable poles", "a weight with no right-half-plane poles")
            blocks.append((name, realize_common_denominator([wn], wd)))
    ng = ag.shape[0]
    sizes = [blk[1][0].shape[0] for blk in blocks]
    n_total = ng + sum(sizes)
    a = np.zeros((n_total, n_total))
    a[:ng, :ng] = ag
    b1 = np.zeros((n_total, 1))
    b2 = np.zeros((n_total, 1))
    b2[:ng] = bg
    rows_c1, rows_d11, rows_d12, outputs = [], [], [], []
    offset = ng
    for (name, (aw, bw, cw, dw)), size in zip(blocks, sizes):
        sl = slice(offset, offset + size)
        a[sl, sl] = aw
        c1 = np.zeros(n_total)
        c1[sl] = cw[0]
        if name == "w1_s":  # driven by o = G u + d
            a[sl, :ng] = bw @ cg
            b1[sl] = bw
            c1[:ng] = dw[0, 0] * cg[0]
            rows_d11.append(dw[0, 0])
            rows_d12.append(0.0)
        elif name == "w2_cs":  # driven by u
            b2[sl] = bw
            rows_d11.append(0.0)
            rows_d12.append(dw[0, 0])
        else:  # driven by G u
            a[sl, :ng] = bw @ cg
            c1[:ng] = dw[0, 0] * cg[0]
            rows_d11.append(0.0)
            rows_d12.append(0.0)
        rows_c1.append(c1)
        outputs.append(name)
        offset += size
    if rho > 0:
        rows_c1.append(np.zeros(n_total))
        rows_d11.append(0.0)
        rows_d12.append(float(rho))
        outputs.append("rho_u")
    c2 = -np.concatenate([cg[0], np.zeros(n_total - ng)])[None, :]
    return GeneralizedPlant(a=a, b1=b1, b2=b2, c1=np.array(rows_c1), c2=c2, d11=np.array(rows_d11)[:, None],
                            d12=np.array(rows_d12)[:, None], d21=np.array([[-1.0]]), d22=np.zeros((1, 1)),
                            outputs=tuple(outputs), epsilon=epsilon, omega0=fact.omega0, gain0=fact.gain0)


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
    SolverError
        If Clarabel fails on either LMI.
    """
    backoff = float(backoff)
    if not 0 <= backoff < 1:
        raise InvalidArgumentError("backoff", backoff, "a number in [0, 1)")
    plant = generalized_plant(problem, epsilon=epsilon)
    notes: list[str] = []
    t0 = time.perf_counter()
    if variable_bound is not None:
        variable_bound = require_positive("variable_bound", variable_bound)
    mats = (plant.a, plant.b1, plant.b2, plant.c1, plant.c2, plant.d11, plant.d12, plant.d21)
    candidates, solver_gamma, gamma_min, status, cond = solve_sgc(mats, backoff, notes, variable_bound)
    solve_seconds = time.perf_counter() - t0
    w0, g0 = plant.omega0, plant.gain0
    certified = {}
    for name, (ak, bk, ck, dk) in candidates.items():
        controller = control.ss(ak * w0, bk * w0, ck / g0, dk / g0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            certified[name] = (certify(problem, controller).gamma, controller)
    # both reconstructions are certified on the exact problem; the better one is returned
    chosen = min(certified, key=lambda k: certified[k][0])
    controller = certified[chosen][1]
    options = {"epsilon": epsilon, "backoff": backoff, "omega0": w0, "generalized_plant_order": plant.a.shape[0],
               "solver_gamma_min": gamma_min, "coupling_condition": cond, "reconstruction": chosen,
               "variable_bound": variable_bound,
               "certified_by_reconstruction": {k: v[0] for k, v in certified.items()}}
    return finish_result(method="lmi", problem=problem, controller=controller, solver="CLARABEL",
                         solver_status=status, solver_gamma=solver_gamma, solve_seconds=solve_seconds, options=options, notes=notes, reduction_rtol=reduction_rtol)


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
