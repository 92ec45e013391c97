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

Reconstruction: both the explicit SGC formulas (M N' = I - X Y split by an
SVD) and a fixed-Lyapunov bounded-real LMI in the controller matrices
(X_cl = [[Y, Y - X^-1], [Y - X^-1, Y - X^-1]], Gahinet-Apkarian 1994 Sec. 4)
are tried, each certified on the exact problem; the better one is returned.

Measured (certified gamma / solver's minimum on the shifted problem):

================  =========  ======================  =====================================
problem           epsilon    certified (exact)       LMI minimum (shifted)
================  =========  ======================  =====================================
paper, b=3 w_a    0.1        gamma* (1 + 5.6e-3)     gamma* (1 + 1e-8)
paper, b=3 w_a    0.01       unstable                gamma* (1 + 2e-5)
paper, b=3 w_a    1e-3       Clarabel fails          (with X, Y <= 1e6 I: ~1e2)
paper, b=4 w_a    0.1        |W(inf)| (attained)     |W(inf)|
paper, b=2.5 w_a  0.1        |W(inf)| (1 + 7.8e-2)   |W(inf)| (1 + 4e-4)
mixed (W2, W3)    any        Clarabel fails          -
================  =========  ======================  =====================================

So the LMI's *value* converges to the optimum as epsilon -> 0, but
[[X, I], [I, Y]] has condition 2e9-8e11: the problem is singular (D12 = 0 for
the paper's weight) and the shifted weight modes need Lyapunov variables
growing as epsilon -> 0 (bounding them at 1e6 costs four orders of magnitude
in gamma at epsilon = 1e-3), so no reconstruction recovers a controller near
the LMI's value. The Youla method is the reference; this one is the
cross-check the issue asks for, with its bounds stated as above.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg

from .coprime import realize_common_denominator, split_imaginary_axis_factor
from .errors import InvalidArgumentError, SolverError
from .mixed_sensitivity import OBJECTIVES, MixedSensitivityProblem
from .synthesis_result import SynthesisResult, certify, finish_result
from .validation import require_positive

__all__ = ["GeneralizedPlant", "generalized_plant", "lmi_synthesis", "lmi_epsilon_sweep", "DEFAULT_BACKOFF",
           "DEFAULT_EPSILON"]

# Only epsilon ~ 0.1 omega0 gives a usable controller on the paper's problem (see the convergence table).
DEFAULT_EPSILON = 1e-1
DEFAULT_BACKOFF = 1e-2
# Strictness margin of the LMIs (normalised problem).
_MARGIN = 1e-8
_CLARABEL = {"tol_gap_abs": 1e-9, "tol_gap_rel": 1e-9, "tol_feas": 1e-9, "max_iter": 500}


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


def _status_ok(status: str) -> bool:
    import cvxpy as cp
    return status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE)


def _solve_sgc(p: GeneralizedPlant, backoff: float, notes: list, variable_bound: float | None = None):
    import cvxpy as cp
    a, t = scipy.linalg.matrix_balance(p.a, permute=False, separate=False)
    tv = np.diag(t)
    b1, b2 = p.b1 / tv[:, None], p.b2 / tv[:, None]
    c2 = p.c2 * tv[None, :]
    sigma = max(float(np.max(np.abs(p.d11))), float(np.max(np.abs(p.c1))), 1e-300)
    c1 = p.c1 * tv[None, :] / sigma
    d11, d12, d21 = p.d11 / sigma, p.d12 / sigma, p.d21
    n, nz = a.shape[0], c1.shape[0]
    x = cp.Variable((n, n), symmetric=True)
    y = cp.Variable((n, n), symmetric=True)
    ah = cp.Variable((n, n))
    bh = cp.Variable((n, 1))
    ch = cp.Variable((1, n))
    dh = cp.Variable((1, 1))
    gamma = cp.Variable()
    m11 = a @ x + x @ a.T + b2 @ ch + (b2 @ ch).T
    m21 = ah + (a + b2 @ dh @ c2).T
    m22 = a.T @ y + y @ a + bh @ c2 + (bh @ c2).T
    m31 = (b1 + b2 @ dh @ d21).T
    m32 = (y @ b1 + bh @ d21).T
    m41 = c1 @ x + d12 @ ch
    m42 = c1 + d12 @ dh @ c2
    m43 = d11 + d12 @ dh @ d21
    lmi = cp.bmat([[m11, m21.T, m31.T, m41.T],
                   [m21, m22, m32.T, m42.T],
                   [m31, m32, -gamma * np.eye(1), m43.T],
                   [m41, m42, m43, -gamma * np.eye(nz)]])
    lmi = 0.5 * (lmi + lmi.T)
    coupling = cp.bmat([[x, np.eye(n)], [np.eye(n), y]])
    coupling = 0.5 * (coupling + coupling.T)
    constraints = [lmi << -_MARGIN * np.eye(2 * n + 1 + nz), coupling >> _MARGIN * np.eye(2 * n),
                   ]
    if variable_bound is not None:
        constraints += [x << variable_bound * np.eye(n), y << variable_bound * np.eye(n)]
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="Solution may be inaccurate")
            stage1 = cp.Problem(cp.Minimize(gamma), constraints)
            stage1.solve(solver=cp.CLARABEL, **_CLARABEL)
            if not _status_ok(stage1.status):
                raise SolverError("the Gahinet-Apkarian LMI was not solved; increase epsilon or the back-off",
                                  solver="CLARABEL", status=str(stage1.status))
            gamma_min = float(gamma.value)
            status = str(stage1.status)
            if backoff > 0:
                stage2 = cp.Problem(cp.Minimize(cp.trace(x) + cp.trace(y)),
                                    constraints + [gamma <= gamma_min * (1 + backoff)])
                stage2.solve(solver=cp.CLARABEL, **_CLARABEL)
                if not _status_ok(stage2.status):
                    raise SolverError("the back-off LMI was not solved; increase the back-off", solver="CLARABEL",
                                      status=str(stage2.status))
                status = str(stage2.status)
    except cp.error.SolverError as exc:
        raise SolverError(f"Clarabel failed on the LMI: {exc}", solver="CLARABEL", status="exception") from None
    if status != cp.OPTIMAL:
        notes.append("CLARABEL reported an inaccurate solution of the LMI; the controller is certified "
                     "independently, but consider a larger epsilon or back-off")
    xv, yv = 0.5 * (x.value + x.value.T), 0.5 * (y.value + y.value.T)
    cond = float(np.linalg.cond(np.block([[xv, np.eye(n)], [np.eye(n), yv]])))
    mats = (a, b1, b2, c1, c2, d11, d12, d21)
    candidates = {"explicit": _explicit_controller(mats, xv, yv, ah.value, bh.value, ch.value, dh.value, notes)}
    try:
        candidates["fixed-lyapunov"] = _fixed_lyapunov_controller(mats, xv, yv)
    except SolverError as exc:
        notes.append(f"the fixed-Lyapunov reconstruction failed ({exc}); using the explicit formulas only")
    # controller input y and output u are unchanged by the state balancing of the plant
    return candidates, float(gamma.value) * sigma, gamma_min * sigma, status, cond


def _explicit_controller(mats, xv, yv, ahv, bhv, chv, dhv, notes):
    """SGC 1997 inverse change of variables with M N' = I - X Y split by an SVD (balanced factors)."""
    a, b1, b2, c1, c2, d11, d12, d21 = mats
    n = a.shape[0]
    u, s, vt = np.linalg.svd(np.eye(n) - xv @ yv)
    m_mat = u * np.sqrt(s)[None, :]
    n_mat = vt.T * np.sqrt(s)[None, :]
    if s.min() <= 1e-13 * s.max():
        notes.append(f"I - X Y is nearly singular (condition {s.max() / max(s.min(), 1e-300):.2g}); "
                     "increase the back-off")
    dk = dhv
    m_inv_t = np.linalg.inv(m_mat).T
    ck = (chv - dk @ c2 @ xv) @ m_inv_t
    bk = np.linalg.solve(n_mat, bhv - yv @ b2 @ dk)
    ak = np.linalg.solve(n_mat, ahv - n_mat @ bk @ c2 @ xv - yv @ b2 @ ck @ m_mat.T
                         - yv @ (a + b2 @ dk @ c2) @ xv) @ m_inv_t
    return ak, bk, ck, dk


def _fixed_lyapunov_controller(mats, xv, yv):
    r"""Controller from the bounded-real LMI with the closed-loop Lyapunov matrix fixed (Gahinet-Apkarian 1994, Sec. 4).

    X_cl = [[Y, Y - X^-1], [Y - X^-1, Y - X^-1]] has (X_cl^-1)_11 = X and is
    positive definite iff [[X, I], [I, Y]] is. With X_cl fixed the closed-loop
    bounded-real LMI is linear in Theta = [[A_K, B_K], [C_K, D_K]], solved
    without inverting the ill-conditioned M, N of the explicit formulas.
    """
    import cvxpy as cp
    a, b1, b2, c1, c2, d11, d12, d21 = mats
    n, nz, nw = a.shape[0], c1.shape[0], b1.shape[1]
    x_inv = np.linalg.inv(xv)
    e = yv - x_inv
    e = 0.5 * (e + e.T)
    p = np.block([[yv, e], [e, e]])
    theta = cp.Variable((n + 1, n + 1))
    gamma = cp.Variable()
    zero = np.zeros((n, n))
    a0 = np.block([[a, zero], [zero, zero]])
    bt = np.block([[zero, b2], [np.eye(n), np.zeros((n, 1))]])
    ct = np.block([[zero, np.eye(n)], [c2, np.zeros((1, n))]])
    b0 = np.vstack([b1, np.zeros((n, nw))])
    d21t = np.vstack([np.zeros((n, nw)), d21])
    c0 = np.hstack([c1, np.zeros((nz, n))])
    d12t = np.hstack([np.zeros((nz, n)), d12])
    acl = a0 + bt @ theta @ ct
    bcl = b0 + bt @ theta @ d21t
    ccl = c0 + d12t @ theta @ ct
    dcl = d11 + d12t @ theta @ d21t
    lmi = cp.bmat([[acl.T @ p + p @ acl, p @ bcl, ccl.T],
                   [bcl.T @ p, -gamma * np.eye(nw), dcl.T],
                   [ccl, dcl, -gamma * np.eye(nz)]])
    lmi = 0.5 * (lmi + lmi.T)
    prob = cp.Problem(cp.Minimize(gamma), [lmi << 0])
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="Solution may be inaccurate")
            prob.solve(solver=cp.CLARABEL, **_CLARABEL)
    except cp.error.SolverError as exc:
        raise SolverError(f"Clarabel failed: {exc}", solver="CLARABEL", status="exception") from None
    if not _status_ok(prob.status):
        raise SolverError("the fixed-Lyapunov LMI was not solved", solver="CLARABEL", status=str(prob.status))
    t = theta.value
    return t[:n, :n], t[:n, n:], t[n:, :n], t[n:, n:]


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
    started = time.perf_counter()
    backoff = float(backoff)
    if not 0 <= backoff < 1:
        raise InvalidArgumentError("backoff", backoff, "a number in [0, 1)")
    plant = generalized_plant(problem, epsilon=epsilon)
    notes: list[str] = []
    t0 = time.perf_counter()
    if variable_bound is not None:
        variable_bound = require_positive("variable_bound", variable_bound)
    candidates, solver_gamma, gamma_min, status, cond = _solve_sgc(plant, backoff, notes, variable_bound)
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
                         solver_status=status, solver_gamma=solver_gamma, solve_seconds=solve_seconds,
                         started=started, options=options, notes=notes, reduction_rtol=reduction_rtol)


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
