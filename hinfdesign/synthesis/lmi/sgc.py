r"""The Scherer-Gahinet-Chilali LMI of full-order H-infinity synthesis: scaling, solves, controller recovery.

References: Scherer, Gahinet and Chilali, "Multiobjective output-feedback
control via LMI optimization", IEEE TAC 42 (1997) 896-911, Sec. IV (the
change of variables); Gahinet and Apkarian, Int. J. Robust Nonlinear Control
4 (1994) 421-448, Sec. 4 (fixed-Lyapunov reconstruction); Moore (1981) and
Laub et al. (1987) for the balancing of two Gramian-like matrices; Parlett
and Reinsch (1969) for diagonal balancing (LAPACK gebal).

The LMI itself is written out in :mod:`hinfdesign.synthesis.lmi.design`. This
module solves it for a generalized plant with D22 = 0 and one control input
but any number of measurements (measured weight states are extra rows of C2,
:mod:`hinfdesign.synthesis.lmi.weight_states`), in these steps:

1. *Diagonal balancing of the system matrix* [[A, B], [C, 0]] (not A alone)
   and normalisation of z by its largest C1/D11 entry.
2. *Stage 1, gamma minimisation, then re-balancing.* The stage-1 X, Y are
   balanced (T^-1 X T^-T = T' Y T = Sigma, Sigma^2 = eig(X Y)) and stage 1 is
   solved again in those coordinates (``_REBALANCE_PASSES`` times); each
   pass's controller is a candidate.
3. *Stage 2, conditioning.* gamma <= (1 + backoff) gamma_min, minimise
   trace(X + Y) (and once more at ``_FINE_BACKOFF_RATIO`` times the back-off,
   one more candidate); if Clarabel fails, the back-off is multiplied by
   ``_BACKOFF_GROWTH`` (at most ``_BACKOFF_RETRIES`` times), and if every
   attempt fails the stage-1 variables are used (each recorded in the notes).

4. *Level bisection* (when the caller passes a ``judge`` that certifies a
   controller on the exact problem): between the LMI's minimum and the best
   certified gamma, each level's conditioning solve (minimise max(lambda_max(X),
   lambda_max(Y))) gives one more candidate;
   an accepted level lowers the upper end to the smaller of the level and its
   certified gamma, a failed one raises the lower end (``_BISECTION_STEPS``
   solves at most). Each level's programs are compiled once (the level is a
   cvxpy Parameter, DPP) and re-solved.

Every candidate controller (explicit SGC formulas and fixed-Lyapunov LMI, for
each coordinate system, and the bisection's) is returned; the caller certifies each on the exact
problem and keeps the best.

Why: the weights' companion realisations put entries spanning many decades
into C1 (an effort weight at 1e-5, a roll-off weight at 1e3), and balancing A
alone leaves them there, so the interior point diverges; balancing the whole
system matrix brings B and C to the scale of A. The stage-1 X, Y then still
spread over decades (their product's eigenvalues are the closed loop's
Hankel-like singular values), which the conditioning solve cannot absorb;
re-solving in coordinates where they are balanced equalises them.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg

from hinfdesign.errors import InfeasibleDesignError, InvalidArgumentError, SolverError
from hinfdesign._convex import solve_with_clarabel
from hinfdesign.solver_status import NOTED, is_accepted, verdict
from hinfdesign.synthesis.generalized_plant import GeneralizedPlant, StateSpaceMatrices

__all__ = ["SgcSolution", "solve_sgc", "system_balancing", "lyapunov_balancing"]

# Strictness margin of the LMIs (normalised problem): ten times Clarabel's feasibility tolerance
# (hinfdesign._convex.CLARABEL_TOLERANCE), so that a solution the solver calls feasible is strictly feasible.
_MARGIN = 1e-8
# Re-solves of stage 1 in coordinates where its X, Y are balanced: one pass brings the Sigma of a badly
# scaled first solve to within the spread of the plant's own balancing; further passes start from an already
# balanced pair, so they change little and cost a full solve each.
_REBALANCE_PASSES = 1
# A failed conditioning solve is retried at a back-off this many times larger, at most this many times: the
# back-off bounds the gamma given away, so the retries stay below (1 + backoff) * 25 of the minimum.
_BACKOFF_GROWTH = 5.0
_BACKOFF_RETRIES = 2
# An extra stage 2 at this fraction of the back-off gives one more candidate (explicit formulas): the certified
# gamma of a well-conditioned reconstruction follows the back-off, that of an ill-conditioned one does not, and
# only certification tells which, so both are offered.
_FINE_BACKOFF_RATIO = 0.1
# Level bisection (step 4): at most this many conditioning solves, down to this relative bracket (a tenth of the
# LMI's 1e-3 acceptance, well above Clarabel's tolerance).
_BISECTION_STEPS = 8
_BISECTION_RTOL = 1e-5


@dataclass(frozen=True)
class SgcSolution:
    """What :func:`solve_sgc` returns.

    Attributes
    ----------
    candidates : dict
        Name -> :class:`StateSpaceMatrices`, controllers in the plant's (scaled) units.
    solver_gamma : float
        gamma of the variables the candidates were built from.
    gamma_min : float
        Smallest stage-1 gamma (the LMI's minimum on the given plant).
    status : str
        Clarabel's status of the last solve used.
    coupling_condition : float
        Condition number of [[X, I], [I, Y]] (last pass).
    """

    candidates: dict
    solver_gamma: float
    gamma_min: float
    status: str
    coupling_condition: float


@dataclass(frozen=True)
class _LmiVariables:
    """Values of the SGC variables X, Y (symmetrised), A^, B^, C^, D^."""

    x: np.ndarray
    y: np.ndarray
    ah: np.ndarray
    bh: np.ndarray
    ch: np.ndarray
    dh: np.ndarray


@dataclass(frozen=True)
class _Stage2:
    values: _LmiVariables
    gamma: float
    status: str


def system_balancing(a, b, c) -> np.ndarray:
    """Diagonal state scaling t (x = diag(t) x') balancing the system matrix [[A, B], [C, 0]].

    Parlett-Reinsch balancing (scipy.linalg.matrix_balance) of the square
    matrix [[A, |B|], [|C|, 0]], |B| the row norms of B and |C| the column norms
    of C; only the state part of the scaling is used, relative to the extra
    coordinate, so inputs and outputs are unchanged.
    """
    n = a.shape[0]
    square = np.zeros((n + 1, n + 1))
    square[:n, :n] = a
    square[:n, n] = np.linalg.norm(b, axis=1)
    square[n, :n] = np.linalg.norm(c, axis=0)
    _, (scale, _) = scipy.linalg.matrix_balance(square, permute=False, separate=True)
    return scale[:n] / scale[n]


def lyapunov_balancing(xv: np.ndarray, yv: np.ndarray) -> np.ndarray:
    """T with T^-1 X T^-T = T' Y T = Sigma (diagonal); X, Y positive definite.

    With X = R R' (Cholesky) and R' Y R = U Sigma^2 U', T = R U Sigma^-1/2
    (the square-root balancing of Laub et al. 1987 applied to X and Y).
    """
    r = np.linalg.cholesky(0.5 * (xv + xv.T))
    w, u = np.linalg.eigh(r.T @ (0.5 * (yv + yv.T)) @ r)
    sigma = np.sqrt(np.maximum(w, 1e-300))
    return r @ u / np.sqrt(sigma)[None, :]


def _transform(plant: GeneralizedPlant, t: np.ndarray) -> GeneralizedPlant:
    """The plant in coordinates x = T x'."""
    t_inv = np.linalg.inv(t)
    return replace(plant, a=t_inv @ plant.a @ t, b1=t_inv @ plant.b1, b2=t_inv @ plant.b2, c1=plant.c1 @ t,
                   c2=plant.c2 @ t)


class _SgcProgram:
    """The SGC LMI (module docstring of :mod:`hinfdesign.synthesis.lmi.design`) as cvxpy variables and constraints."""

    def __init__(self, plant: GeneralizedPlant, variable_bound: float | None):
        import cvxpy as cp
        a, b1, b2, c1, c2, d11, d12, d21 = _matrices(plant)
        n, nz, nw = a.shape[0], c1.shape[0], b1.shape[1]
        self.x = x = cp.Variable((n, n), symmetric=True)
        self.y = y = cp.Variable((n, n), symmetric=True)
        nu, ny = b2.shape[1], c2.shape[0]
        self.ah, self.bh = ah, bh = cp.Variable((n, n)), cp.Variable((n, ny))
        self.ch, self.dh = ch, dh = cp.Variable((nu, n)), cp.Variable((nu, ny))
        self.gamma = gamma = cp.Variable()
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
                       [m31, m32, -gamma * np.eye(nw), m43.T],
                       [m41, m42, m43, -gamma * np.eye(nz)]])
        coupling = cp.bmat([[x, np.eye(n)], [np.eye(n), y]])
        self.constraints = [0.5 * (lmi + lmi.T) << -_MARGIN * np.eye(2 * n + nw + nz),
                            0.5 * (coupling + coupling.T) >> _MARGIN * np.eye(2 * n)]
        if variable_bound is not None:
            self.constraints += [x << variable_bound * np.eye(n), y << variable_bound * np.eye(n)]

        # the level of the conditioning solves, a parameter: each program below is compiled once (DPP) and
        # re-solved at every level of the back-off and the bisection
        self.level = cp.Parameter(nonneg=True, value=1.0)
        bound = cp.Variable()
        eye = np.eye(n)
        self._programs = {
            "gamma": (self.gamma, []),
            "trace": (cp.trace(x) + cp.trace(y), [gamma <= self.level]),
            "max eigenvalue": (bound, [gamma <= self.level, x << bound * eye, y << bound * eye]),
        }
        self._compiled = {}

    def solve(self, objective: str, level: float | None = None) -> str:
        """Solve ``objective`` ("gamma", or "trace" / "max eigenvalue" at gamma <= ``level``) with Clarabel.

        Returns the status ("exception" if Clarabel raised).
        """
        import cvxpy as cp
        if objective not in self._compiled:
            target, extra = self._programs[objective]
            self._compiled[objective] = cp.Problem(cp.Minimize(target), self.constraints + extra)
        if level is not None:
            self.level.value = float(level)
        try:
            return solve_with_clarabel(self._compiled[objective], what="the LMI", max_iter=500)
        except SolverError:
            return "exception"

    def values(self) -> _LmiVariables:
        xv, yv = self.x.value, self.y.value
        return _LmiVariables(x=0.5 * (xv + xv.T), y=0.5 * (yv + yv.T), ah=self.ah.value, bh=self.bh.value,
                             ch=self.ch.value, dh=self.dh.value)


def _matrices(plant: GeneralizedPlant):
    return plant.a, plant.b1, plant.b2, plant.c1, plant.c2, plant.d11, plant.d12, plant.d21


def _stage2(program: _SgcProgram, gamma_min: float, backoff: float, notes: list) -> _Stage2 | None:
    """Conditioning solve (module docstring, step 3); None if every back-off failed."""
    for attempt in range(_BACKOFF_RETRIES + 1):
        level = backoff * _BACKOFF_GROWTH ** attempt
        status = program.solve("trace", gamma_min * (1 + level))
        if is_accepted(status):
            if attempt:
                notes.append(f"the back-off LMI failed at back-off {backoff:g}; solved at {level:g}")
            return _Stage2(values=program.values(), gamma=float(program.gamma.value), status=status)
    notes.append(f"the back-off LMI failed up to back-off {level:g}; using the gamma-minimising variables")
    return None


def solve_sgc(plant: GeneralizedPlant, backoff: float, notes: list,
              variable_bound: float | None = None, judge=None) -> SgcSolution:
    """Solve the SGC LMI for a generalized plant with D22 = 0 (loop-shift a biproper one first).

    ``judge``, if given, maps a candidate controller to its certified gamma (inf if it does
    not stabilise) and drives the level bisection of step 4 (module docstring).

    Raises
    ------
    InvalidArgumentError
        If the plant has D22 != 0.
    InfeasibleDesignError
        If Clarabel proves the first stage-1 LMI infeasible.
    SolverError
        If the first stage-1 solve fails otherwise (with Clarabel's status).
    """
    if plant.biproper:
        raise InvalidArgumentError("plant.d22", plant.d22.tolist(), "zero (use GeneralizedPlant.loop_shifted)")
    tv = system_balancing(plant.a, np.hstack([plant.b1, plant.b2]), np.vstack([plant.c1, plant.c2]))
    plant = _transform(plant, np.diag(tv))
    sigma = max(float(np.max(np.abs(plant.d11))), float(np.max(np.abs(plant.c1))), 1e-300)
    plant = replace(plant, c1=plant.c1 / sigma, d11=plant.d11 / sigma, d12=plant.d12 / sigma)
    candidates, gamma_min = {}, np.inf
    solver_gamma, last_status, cond = np.inf, "", np.inf
    for rebalance in range(_REBALANCE_PASSES + 1):
        program = _SgcProgram(plant, variable_bound)
        status = program.solve("gamma")
        if not is_accepted(status):
            if rebalance == 0:
                _raise_stage1_failure(status)
            notes.append(f"stage 1 failed after re-balancing pass {rebalance} ({status}); earlier passes kept")
            break
        gamma_min = min(gamma_min, float(program.gamma.value))
        values, gamma_value = program.values(), float(program.gamma.value)
        suffix = "" if rebalance == 0 else f" (re-balanced {rebalance})"
        if backoff > 0:
            fine = _stage2(program, gamma_value, backoff * _FINE_BACKOFF_RATIO, [])
            if fine is not None:
                candidates["explicit, fine back-off" + suffix] = _explicit_controller(plant, fine.values, [])
            stage2 = _stage2(program, gamma_value, backoff, notes)
            if stage2 is not None:
                values, gamma_value, status = stage2.values, stage2.gamma, stage2.status
        if verdict(status) == NOTED:
            notes.append(f"CLARABEL reported {status} for the LMI (pass {rebalance}); every controller is "
                         "certified independently")
        xv, yv = values.x, values.y
        n = xv.shape[0]
        cond = float(np.linalg.cond(np.block([[xv, np.eye(n)], [np.eye(n), yv]])))
        candidates["explicit" + suffix] = _explicit_controller(plant, values, notes)
        try:
            candidates["fixed-lyapunov" + suffix] = _fixed_lyapunov_controller(plant, xv, yv)
        except SolverError as exc:
            notes.append(f"the fixed-Lyapunov reconstruction failed{suffix} ({exc.status})")
        solver_gamma, last_status = gamma_value * sigma, status
        if rebalance < _REBALANCE_PASSES:
            try:
                t = lyapunov_balancing(xv, yv)
            except np.linalg.LinAlgError:
                notes.append("X is not positive definite; no re-balancing")
                break
            plant = _transform(plant, t)
    if judge is not None and np.isfinite(gamma_min):
        candidates.update(_bisect_levels(program, plant, gamma_min, sigma, candidates, judge))
    # the controller's input y and output u are untouched by the state transformations
    return SgcSolution(candidates=candidates, solver_gamma=solver_gamma, gamma_min=gamma_min * sigma,
                       status=last_status, coupling_condition=cond)


def _bisect_levels(program: _SgcProgram, plant: GeneralizedPlant, gamma_min: float, sigma: float,
                   candidates: dict, judge) -> dict:
    """Step 4: bisection on the level gamma between the LMI's minimum and the best certified gamma.

    At each level two conditioning solves (gamma <= level; minimise trace(X + Y),
    and minimise the largest eigenvalue of X and Y) give one controller each
    (explicit formulas), certified by ``judge``; neither objective is better on
    every problem (DC-motor S/KS/T: 1.4e-3 and 8.7e-4 above the reference; a
    strictly proper RHP zero and pole: 3.2e-4 and 1.3e-3). A level the solver
    accepts moves the upper end down, one it fails on moves the lower end up;
    the certified gammas only ever keep the best candidate, so a solver
    inaccuracy can cost accuracy but never a false claim.
    """
    best = min((judge(k, name) for name, k in candidates.items()), default=np.inf) / sigma
    lo, hi = gamma_min, best if np.isfinite(best) else gamma_min * (1 + _BACKOFF_GROWTH * _FINE_BACKOFF_RATIO)
    found = {}
    for step in range(_BISECTION_STEPS):
        if hi <= lo * (1 + _BISECTION_RTOL):
            break
        level = 0.5 * (lo + hi)
        solved, certified = False, np.inf
        for what in ("trace", "max eigenvalue"):
            if not is_accepted(program.solve(what, level)):
                continue
            solved = True
            name = f"explicit, level {level * sigma:.8g} ({what})"
            found[name] = _explicit_controller(plant, program.values(), [])
            certified = min(certified, judge(found[name], name) / sigma)
        if not solved:
            lo = level
        else:
            hi = min(level, certified)
    return found


def _raise_stage1_failure(status: str):
    import cvxpy as cp
    if status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
        raise InfeasibleDesignError(f"the Gahinet-Apkarian LMI is infeasible (CLARABEL status {status}): no "
                                    "controller of the epsilon-shifted plant reaches a finite level; check that "
                                    "the plant is stabilisable and detectable")
    raise SolverError("the Gahinet-Apkarian LMI was not solved; change epsilon or the problem's omega0",
                      solver="CLARABEL", status=status)


def _explicit_controller(plant: GeneralizedPlant, v: _LmiVariables, notes) -> StateSpaceMatrices:
    """SGC 1997 inverse change of variables with M N' = I - X Y split by an SVD (balanced factors)."""
    a, b1, b2, c1, c2, d11, d12, d21 = _matrices(plant)
    xv, yv, ahv, bhv, chv, dhv = v.x, v.y, v.ah, v.bh, v.ch, v.dh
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
    return StateSpaceMatrices(a=ak, b=bk, c=ck, d=dk)


def _fixed_lyapunov_controller(plant: GeneralizedPlant, xv, yv) -> StateSpaceMatrices:
    r"""Controller from the bounded-real LMI with the closed-loop Lyapunov matrix fixed (Gahinet-Apkarian 1994, Sec. 4).

    X_cl = [[Y, Y - X^-1], [Y - X^-1, Y - X^-1]] has (X_cl^-1)_11 = X and is
    positive definite iff [[X, I], [I, Y]] is. With X_cl fixed the closed-loop
    bounded-real LMI is linear in Theta = [[A_K, B_K], [C_K, D_K]], solved
    without inverting the ill-conditioned M, N of the explicit formulas.
    """
    import cvxpy as cp
    a, b1, b2, c1, c2, d11, d12, d21 = _matrices(plant)
    n, nz, nw = a.shape[0], c1.shape[0], b1.shape[1]
    nu, ny = b2.shape[1], c2.shape[0]
    x_inv = np.linalg.inv(xv)
    e = yv - x_inv
    e = 0.5 * (e + e.T)
    p = np.block([[yv, e], [e, e]])
    theta = cp.Variable((n + nu, n + ny))
    gamma = cp.Variable()
    zero = np.zeros((n, n))
    a0 = np.block([[a, zero], [zero, zero]])
    bt = np.block([[zero, b2], [np.eye(n), np.zeros((n, nu))]])
    ct = np.block([[zero, np.eye(n)], [c2, np.zeros((ny, n))]])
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
    solve_with_clarabel(prob, what="the fixed-Lyapunov LMI", max_iter=500)
    if not is_accepted(prob.status):
        raise SolverError("the fixed-Lyapunov LMI was not solved", solver="CLARABEL", status=str(prob.status))
    t = theta.value
    return StateSpaceMatrices(a=t[:n, :n], b=t[:n, n:], c=t[n:, :n], d=t[n:, n:])
