r"""H-infinity synthesis over the Youla parameter: exact problem, finite Laguerre basis, convex program.

References: Boyd and Barratt, *Linear Controller Design: Limits of
Performance* (1991), Ch. 7 and 15 (Q-parameterisation, Ritz approximation);
Zhou, Doyle and Glover (1996), Sec. 5.4 and Thm 21.1 (bounded-real lemma).

With the coprime factors of :mod:`hinfdesign.coprime`, every stabilising
controller is C = (Y + M Q)/(X - N Q) and the weighted maps are affine in Q:

    W1 S   = (W1 M)(X - N Q),
    W2 C S = (W2 M)(Y + M Q),
    W3 T   = (W3 N)(Y + M Q),

where W1 M and W2 M are computed with the weights' imaginary-axis poles
cancelled exactly against M (the plant's poles), so nothing is regularised.
Q = c_0 + sum_k c_{k+1} L_k(s) in the orthonormal Laguerre basis
(:mod:`hinfdesign.laguerre`). Two convex programs give c (cvxpy + Clarabel):

- ``formulation="socp"``: minimise t subject to ||z(j w_k; c)||_2 <= t on a
  frequency grid (w = 0 and w = inf included), then add the peaks of the
  exact norm of the resulting design to the grid (cutting planes) until the
  peak stops improving;
- ``formulation="kyp"``: the bounded-real lemma for the realisation
  (A, B fixed; C(c), D(c) affine),
  [[A'P + PA, PB, C'], [B'P, -gamma I, D'], [C, D, -gamma I]] <= 0, P = P'.
  When D does not depend on c and |D| is the optimum (the paper's problem:
  D = W1(inf) S(inf) = gamma*), the LMI is singular at the optimum: it needs
  P B ~ -C' D, and in the raw coordinates (controllable canonical factors with
  repeated poles, a Laguerre chain) that P is huge, so Clarabel stalls 3e-3
  above gamma*. In input-normal coordinates (controllability Gramian = I) P
  is O(1) and the LMI reaches the optimum to ~1e-8; P is also bounded
  (P <= 1e4 I) so the program stays well posed, and an optional relative
  back-off on gamma followed by min trace(P) trades optimality for conditioning.

Everything is solved in scaled frequency x = s/omega0, objective normalised by
its value at c = 0 and coefficients by their column norms. The achieved gamma
is always the certified norm of the reconstructed controller
(:func:`hinfdesign.synthesis_result.certify`), never the solver's t.

Paper's problem (G = 1/(I s^2), W of Eq. 20): for b = 3 omega_a the optimum
gamma* = 3/omega_a^2 is attained (Eq. 22). For b > 3 omega_a it is also
attained: with k = b/omega_a^3, S0 = k s^2 (s/b+1)/(s/omega_a+1)^3 (Eq. 21)
and c = b - 3 omega_a > 0, S = S0 (s+beta)/(s+beta+c) is admissible
(S = 1 + O(s^-2)) for every beta > 0 and |S W| = k |(jw+beta)/(jw+beta+c)| <= k,
so gamma = k = |W(inf)| exactly, with a second-order controller. For
b < 3 omega_a the same construction needs beta + c > 0 with |S W| peaking at
k beta/(beta+c) > k, so k is approached only as beta -> inf (a controller
pole escaping to infinity): an infimum that no finite-order controller attains.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg
import scipy.optimize

from .coprime import CoprimeFactorization, rational_response, realize_common_denominator
from .errors import InvalidArgumentError, SolverError
from .laguerre import LaguerreBasis, laguerre_basis
from .mixed_sensitivity import OBJECTIVES, MixedSensitivityProblem
from .validation import require_choice, require_positive
from .synthesis_result import SynthesisResult, finish_result

__all__ = ["YoulaAffineMaps", "youla_affine_maps", "youla_controller", "youla_synthesis", "FORMULATIONS"]

FORMULATIONS = ("socp", "kyp")
DEFAULT_BASIS_SIZE = 16
# Stop the cutting planes when the exact peak improves by less than this (relative).
_CUT_RTOL = 1e-10
_MAX_CUTS = 12
# Cutting-plane rounds without improvement of the exact peak before stopping.
_STALE_ROUNDS = 2
_DENSE_POINTS = 3000
_DENSE_DECADES = 4.0
_PEAKS_PER_CUT = 8
# Clarabel tolerances: tighter than its defaults, since the optimum is certified to 1e-9.
_CLARABEL = {"tol_gap_abs": 1e-9, "tol_gap_rel": 1e-9, "tol_feas": 1e-9, "max_iter": 400}
_KYP_MARGIN = 1e-9
# Bound on P (balanced, normalised coordinates): makes the LMI well posed when it is singular at the optimum.
_KYP_P_BOUND = 1e4
# An inaccurate solve is only warned about when the exact peak and the solver's value differ by more than this.
_INACCURATE_GAP = 1e-6


@dataclass(frozen=True)
class YoulaAffineMaps:
    """Closed-loop maps on a frequency grid, affine in the basis coefficients c.

    For each map ``F`` in ("S", "T", "CS") and each weighted objective in
    ``weighted``, ``F(j omega_k) = a[k] + b[k] @ c`` exactly. Physical units:
    ``omega`` in rad/s, CS in (controller output)/(error). This is the
    building block for robust-performance constraints such as
    |W S0| + gamma r |T0| <= gamma (S0 = S, T0 = T here).

    Attributes
    ----------
    omega : ndarray
        Frequencies (rad/s); inf allowed.
    maps : dict
        "S", "T", "CS" -> (a, b) with a of shape (K,), b of shape (K, dimension).
    weighted : dict
        Objective name ("w1_s", "w2_cs", "w3_t") -> (a, b) for the weights present.
    basis : LaguerreBasis
        In scaled frequency (pole / omega0).
    factorization : CoprimeFactorization
    """

    omega: np.ndarray
    maps: dict
    weighted: dict
    basis: LaguerreBasis
    factorization: CoprimeFactorization

    def controller(self, coefficients) -> control.StateSpace:
        """The controller C = (Y + M Q)/(X - N Q) for these coefficients (physical units)."""
        return youla_controller(self.factorization, self.basis, coefficients)


def _weighted_factors(problem: MixedSensitivityProblem, fact: CoprimeFactorization) -> dict:
    """Objective -> ((num_a, den_a), (num_b, den_b)) with objective = a + b Q (scaled)."""
    out = {}
    for name, (wn, wd) in problem.scaled_weights(fact).items():
        if name == "w3_t":
            num, den = fact.weight_times_n(wn, wd, name="w3")
        else:
            num, den = fact.weight_times_m(wn, wd, name=name[:2])
        if name == "w1_s":  # (W1 M)(X - N Q)
            part_a = (np.polymul(num, fact.x), np.polymul(den, fact.h))
            part_b = (-np.polymul(num, fact.n), np.polymul(den, fact.f))
        else:  # (W M)(Y + M Q) or (W3 N)(Y + M Q)
            part_a = (np.polymul(num, fact.y), np.polymul(den, fact.h))
            part_b = (np.polymul(num, fact.d), np.polymul(den, fact.f))
        out[name] = (part_a, part_b)
    return out


class _Evaluator:
    """Stacked weighted objectives a(x) + b(x) c at scaled frequencies x, factors computed once."""

    def __init__(self, problem, fact, basis):
        self.parts = _weighted_factors(problem, fact)
        self.names = [n for n in OBJECTIVES if n in self.parts]
        self.basis = basis

    def __call__(self, x) -> tuple[np.ndarray, np.ndarray]:
        x = np.asarray(x, dtype=float).ravel()
        phi = self.basis.evaluate(x)
        a = np.stack([rational_response(*self.parts[n][0], x) for n in self.names], axis=1)
        b = np.stack([rational_response(*self.parts[n][1], x)[:, None] * phi for n in self.names], axis=1)
        return a, b

    def norm_at(self, x: float, coefficients) -> float:
        a, b = self(np.array([x]))
        return float(np.linalg.norm(a[0] + b[0] @ coefficients))


def _scaled_basis(problem: MixedSensitivityProblem, size: int, pole: float | None) -> LaguerreBasis:
    pole = problem.omega0 if pole is None else pole
    basis = laguerre_basis(size, pole)  # validates size and pole in physical units
    return LaguerreBasis(pole=basis.pole / problem.omega0, size=basis.size, constant=True)


def youla_affine_maps(problem: MixedSensitivityProblem, omega, *, basis_size: int = DEFAULT_BASIS_SIZE,
                      basis_pole: float | None = None, coprime_pole: float | None = None) -> YoulaAffineMaps:
    """Return S, T, C S and the weighted objectives on ``omega`` (rad/s) as affine maps of c.

    Parameters
    ----------
    problem : MixedSensitivityProblem
    omega : array_like
        Frequencies in rad/s (>= 0; inf allowed).
    basis_size, basis_pole : int, float
        Laguerre functions (plus a constant) and their pole (rad/s, default omega0).
    coprime_pole : float, optional
        Pole of the coprime factors and the base controller (rad/s, default omega0).

    Raises
    ------
    InvalidArgumentError
        For a basis pole <= 0, an improper weight, or a weight with imaginary-axis
        poles that the plant does not share.
    """
    omega = np.asarray(omega, dtype=float).ravel()
    if np.any(omega < 0) or np.any(np.isnan(omega)):
        raise InvalidArgumentError("omega", omega.tolist()[:4], "frequencies >= 0 (inf allowed)")
    fact = problem.factorization(coprime_pole=coprime_pole)
    basis = _scaled_basis(problem, basis_size, basis_pole)
    x = omega / problem.omega0
    phi = basis.evaluate(x)
    r = fact.responses(x)
    g0 = fact.gain0
    maps = {"S": (r["M"] * r["X"], -(r["M"] * r["N"])[:, None] * phi),
            "T": (r["N"] * r["Y"], (r["N"] * r["M"])[:, None] * phi),
            "CS": (r["M"] * r["Y"] / g0, (r["M"] ** 2 / g0)[:, None] * phi)}
    weighted = {}
    for name, ((na, da), (nb, db)) in _weighted_factors(problem, fact).items():
        weighted[name] = (rational_response(na, da, x), rational_response(nb, db, x)[:, None] * phi)
    return YoulaAffineMaps(omega=omega, maps=maps, weighted=weighted, basis=basis, factorization=fact)


def youla_controller(factorization: CoprimeFactorization, basis: LaguerreBasis, coefficients) -> control.StateSpace:
    """C = (Y + M Q)/(X - N Q) in state space, physical units (``basis`` in scaled frequency).

    Realisation: [U; V] = [Y; X] + [M; -N] Q, then C = U V^-1 (V(inf) = X(inf) - N(inf) Q(inf) != 0).
    Order: (n - 1) + n + basis.size for a plant of order n.
    """
    fact = factorization
    aq, bq, cq, dq = basis.parameter(coefficients)
    ah, bh, ch, dh = realize_common_denominator([fact.y, fact.x], fact.h)
    af, bf, cf, df = realize_common_denominator([fact.d, -fact.n], fact.f)
    nh, nq, nf = ah.shape[0], aq.shape[0], af.shape[0]
    a = scipy.linalg.block_diag(ah, aq, af)
    a[nh + nq:, nh:nh + nq] = bf @ cq
    b = np.vstack([bh, bq, bf @ dq])
    c = np.hstack([ch, df @ cq, cf])
    d = dh + df @ dq
    d_v = float(d[1, 0])
    if abs(d_v) <= 1e-12 * max(1.0, float(np.max(np.abs(d)))):
        raise SolverError("the Youla controller is not well posed: X(inf) - N(inf) Q(inf) = 0; "
                          "change the basis or the coprime pole", solver="youla", status="ill-posed")
    a_c = a - b @ c[1:2] / d_v
    b_c = b / d_v
    c_c = c[0:1] - d[0:1] @ c[1:2] / d_v
    d_c = d[0:1] / d_v
    w0, g0 = fact.omega0, fact.gain0
    return control.ss(a_c * w0, b_c * w0, c_c / g0, d_c / g0)


def _stack(weighted: dict) -> tuple[np.ndarray, np.ndarray]:
    names = [n for n in OBJECTIVES if n in weighted]
    a = np.stack([weighted[n][0] for n in names], axis=1)
    b = np.stack([weighted[n][1] for n in names], axis=1)
    return a, b


def _status_check(problem_status: str, solver: str, notes: list) -> None:
    """Raise on failure; record an inaccurate solve (the caller warns if it matters for the certified gamma)."""
    import cvxpy as cp
    if problem_status == cp.OPTIMAL:
        return
    if problem_status == cp.OPTIMAL_INACCURATE:
        note = (f"{solver} reported an inaccurate solution (reduced accuracy reached); the design is certified "
                "independently; if the certified gamma is far from the solver's, try a smaller basis or a "
                "basis pole nearer the closed-loop bandwidth")
        if note not in notes:
            notes.append(note)
        return
    raise SolverError("the convex program was not solved; try a smaller basis, a basis pole nearer the "
                      "closed-loop bandwidth, or the other formulation", solver=solver, status=str(problem_status))


def _solve_socp(a: np.ndarray, b: np.ndarray, notes: list) -> tuple[np.ndarray, float, str]:
    """min_c max_k ||a_k + b_k c||_2 over grid points k; a (K, J), b (K, J, m) complex."""
    import cvxpy as cp
    sigma = max(float(np.max(np.linalg.norm(a, axis=1))), 1e-300)
    col = np.max(np.abs(b), axis=(0, 1))
    col = np.where(col > 0, col, 1.0)
    a_n = a / sigma
    b_n = b / (sigma * col[None, None, :])
    k, j, m = b_n.shape
    p0 = np.concatenate([a_n.real, a_n.imag], axis=1)  # (K, 2J)
    p1 = np.concatenate([b_n.real, b_n.imag], axis=1).reshape(k * 2 * j, m)
    c = cp.Variable(m)
    t = cp.Variable()
    residual = p0 + cp.reshape(p1 @ c, (k, 2 * j), order="C")
    prob = cp.Problem(cp.Minimize(t), [cp.norm(residual, 2, axis=1) <= t])
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="Solution may be inaccurate")
            prob.solve(solver=cp.CLARABEL, **_CLARABEL)
    except cp.error.SolverError as exc:
        raise SolverError(f"Clarabel failed on the SOCP: {exc}", solver="CLARABEL", status="exception") from None
    _status_check(prob.status, "CLARABEL", notes)
    return np.asarray(c.value) / col, float(t.value) * sigma, str(prob.status)


def _realize_affine(problem, fact, basis):
    """(A, B, C0, D0, C1, D1) with z(c) = (C0 + c C1) x + (D0 + c D1) w per objective (scaled)."""
    parts = _weighted_factors(problem, fact)
    aq, bq = basis.state_space()
    blocks_a, blocks_b, rows = [], [], []
    for name in OBJECTIVES:
        if name not in parts:
            continue
        (na, da), (nb, db) = parts[name]
        a1, b1, c1, d1 = realize_common_denominator([na], da)
        a2, b2, c2, d2 = realize_common_denominator([nb], db)
        n1, n2, nq = a1.shape[0], a2.shape[0], aq.shape[0]
        a_blk = scipy.linalg.block_diag(a1, a2, aq)
        a_blk[n1 + n2:, n1:n1 + n2] = bq @ c2
        b_blk = np.vstack([b1, b2, bq * d2[0, 0]])
        n_blk = n1 + n2 + nq
        c0 = np.concatenate([c1[0], np.zeros(n2 + nq)])
        c_phi = np.zeros((basis.dimension, n_blk))
        c_phi[0, n1:n1 + n2] = c2[0]
        c_phi[1:, n1 + n2:] = np.eye(nq)
        d_phi = np.zeros(basis.dimension)
        d_phi[0] = d2[0, 0]
        blocks_a.append(a_blk)
        blocks_b.append(b_blk)
        rows.append((c0, float(d1[0, 0]), c_phi, d_phi))
    a = scipy.linalg.block_diag(*blocks_a)
    b = np.vstack(blocks_b)
    n = a.shape[0]
    offsets = np.cumsum([0] + [blk.shape[0] for blk in blocks_a])
    c0 = np.zeros((len(rows), n))
    c1 = np.zeros((len(rows), basis.dimension, n))
    d0 = np.zeros(len(rows))
    d1 = np.zeros((len(rows), basis.dimension))
    for i, (c0_i, d0_i, cphi, dphi) in enumerate(rows):
        c0[i, offsets[i]:offsets[i + 1]] = c0_i
        c1[i, :, offsets[i]:offsets[i + 1]] = cphi
        d0[i], d1[i] = d0_i, dphi
    return a, b, c0, d0, c1, d1


def _solve_kyp(problem, fact, basis, backoff: float, notes: list) -> tuple[np.ndarray, float, str]:
    import cvxpy as cp
    a, b, c0, d0, c1, d1 = _realize_affine(problem, fact, basis)
    # input-normal coordinates (controllability Gramian = I), so that P is O(1) away from the optimum
    gram = scipy.linalg.solve_continuous_lyapunov(a, -b @ b.T)
    w, v = np.linalg.eigh(0.5 * (gram + gram.T))
    w = np.maximum(w, w.max() * 1e-14)
    t = v * np.sqrt(w)[None, :]
    t_inv = (v / np.sqrt(w)[None, :]).T
    a, b = t_inv @ a @ t, t_inv @ b
    c0 = c0 @ t
    c1 = c1 @ t
    sigma = max(float(np.linalg.norm(d0)), float(np.max(np.abs(c0))), 1e-300)
    col = np.maximum(np.max(np.abs(c1), axis=(0, 2)), np.max(np.abs(d1), axis=0))
    col = np.where(col > 0, col, 1.0)
    c0, d0 = c0 / sigma, d0 / sigma
    c1, d1 = c1 / (sigma * col[None, :, None]), d1 / (sigma * col[None, :])
    n, j, m = a.shape[0], c0.shape[0], basis.dimension
    coef = cp.Variable(m)
    gamma = cp.Variable()
    p = cp.Variable((n, n), symmetric=True)
    c_expr = cp.vstack([c0[i] + coef @ c1[i] for i in range(j)])
    d_expr = cp.reshape(cp.hstack([d0[i] + d1[i] @ coef for i in range(j)]), (j, 1), order="C")
    lmi = cp.bmat([[a.T @ p + p @ a, p @ b, c_expr.T],
                   [b.T @ p, -gamma * np.eye(1), d_expr.T],
                   [c_expr, d_expr, -gamma * np.eye(j)]])
    size = n + 1 + j
    lmi = 0.5 * (lmi + lmi.T)
    constraints = [lmi << -_KYP_MARGIN * np.eye(size), p >> 0, p << _KYP_P_BOUND * np.eye(n)]
    stage1 = cp.Problem(cp.Minimize(gamma), constraints)
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="Solution may be inaccurate")
            stage1.solve(solver=cp.CLARABEL, **_CLARABEL)
            _status_check(stage1.status, "CLARABEL", notes)
            gamma_opt = float(gamma.value)
            status = str(stage1.status)
            if backoff > 0:
                stage2 = cp.Problem(cp.Minimize(cp.trace(p)), constraints + [gamma <= gamma_opt * (1 + backoff)])
                stage2.solve(solver=cp.CLARABEL, **_CLARABEL)
                _status_check(stage2.status, "CLARABEL", notes)
                status = str(stage2.status)
    except cp.error.SolverError as exc:
        raise SolverError(f"Clarabel failed on the bounded-real LMI: {exc}", solver="CLARABEL",
                          status="exception") from None
    return np.asarray(coef.value) / col, float(gamma.value) * sigma, status


def _peaks(a_dense, b_dense, coefficients, x_dense, evaluate) -> tuple[float, np.ndarray]:
    """Exact-norm peak of the design: dense grid, local maxima refined by a bounded scalar search."""
    values = np.linalg.norm(a_dense + b_dense @ coefficients, axis=1)
    finite = values[1:-1]
    interior = np.flatnonzero((finite[1:-1] >= finite[:-2]) & (finite[1:-1] >= finite[2:])) + 2
    best = float(np.max(values))
    found = []
    log_x = np.log(x_dense[1:-1])
    for i in interior[np.argsort(-values[interior])][:_PEAKS_PER_CUT]:
        lo, hi = log_x[max(i - 2, 0)], log_x[min(i, log_x.size - 1)]
        res = scipy.optimize.minimize_scalar(lambda v: -evaluate(math.exp(v)), bounds=(lo, hi), method="bounded",
                                             options={"xatol": 1e-10})
        found.append(math.exp(res.x))
        best = max(best, -float(res.fun))
    return best, np.asarray(found)


def youla_synthesis(problem: MixedSensitivityProblem, *, formulation: str = "socp",
                    basis_size: int = DEFAULT_BASIS_SIZE, basis_pole: float | None = None,
                    coprime_pole: float | None = None, grid_points: int = 200, max_cuts: int = _MAX_CUTS,
                    backoff: float = 0.0, reduction_rtol: float = 1e-4) -> SynthesisResult:
    """Minimise ||[W1 S; W2 C S; W3 T]||_inf over Q in a Laguerre basis (module docstring).

    Parameters
    ----------
    problem : MixedSensitivityProblem
    formulation : {"socp", "kyp"}
        Frequency-grid SOCP with cutting planes, or the bounded-real LMI.
    basis_size : int
        Number of Laguerre functions (a constant is always added).
    basis_pole : float, optional
        Laguerre pole (rad/s, > 0); default the problem's omega0.
    coprime_pole : float, optional
        Pole of the coprime factors / base controller (rad/s); default omega0.
    grid_points : int
        Initial log grid (plus 0 and inf) for the SOCP.
    max_cuts : int
        Maximum cutting-plane rounds.
    backoff : float
        Relative gamma back-off of the KYP formulation before minimising trace(P).
    reduction_rtol : float
        Balanced-truncation tolerance of the reduced controller.

    Returns
    -------
    SynthesisResult
        With the certified gamma of the reconstructed controller.

    Raises
    ------
    InvalidArgumentError
        Bad options or weights (see :func:`youla_affine_maps`).
    SolverError
        If Clarabel fails.
    """
    started = time.perf_counter()
    formulation = require_choice("formulation", formulation, FORMULATIONS)
    if isinstance(grid_points, bool) or not isinstance(grid_points, int) or grid_points < 10:
        raise InvalidArgumentError("grid_points", grid_points, "an integer >= 10")
    backoff = float(backoff)
    if not 0 <= backoff < 1:
        raise InvalidArgumentError("backoff", backoff, "a number in [0, 1)")
    omega0 = problem.omega0
    x_grid = np.concatenate([[0.0], np.geomspace(1e-3, 1e3, grid_points), [math.inf]])
    maps = youla_affine_maps(problem, x_grid * omega0, basis_size=basis_size, basis_pole=basis_pole,
                             coprime_pole=coprime_pole)
    fact, basis = maps.factorization, maps.basis
    notes: list[str] = []
    history = []
    x_dense = np.concatenate([[0.0], np.geomspace(10 ** -_DENSE_DECADES, 10 ** _DENSE_DECADES, _DENSE_POINTS),
                              [math.inf]])

    evaluator = _Evaluator(problem, fact, basis)

    def make_evaluate(coefficients):
        return lambda x: evaluator.norm_at(x, coefficients)

    a_dense, b_dense = evaluator(x_dense)
    solve_seconds = 0.0
    if formulation == "socp":
        a_grid, b_grid = _stack(maps.weighted)
        best = None
        stale = 0
        for round_index in range(max(1, max_cuts)):
            t0 = time.perf_counter()
            coefficients, t_value, status = _solve_socp(a_grid, b_grid, notes)
            solve_seconds += time.perf_counter() - t0
            peak, new_x = _peaks(a_dense, b_dense, coefficients, x_dense, make_evaluate(coefficients))
            history.append({"round": round_index, "grid_points": int(a_grid.shape[0]), "solver_t": t_value,
                            "exact_peak": peak})
            improved = best is None or peak < best[0] * (1 - _CUT_RTOL)
            if best is None or peak < best[0]:
                best = (peak, coefficients, t_value, status)
            stale = 0 if improved else stale + 1
            # the grid certifies the design (peak = t), or the peak has stopped improving, or no new cut exists
            if peak <= t_value * (1 + _CUT_RTOL) or stale >= _STALE_ROUNDS or new_x.size == 0:
                break
            a_new, b_new = evaluator(new_x)
            a_grid, b_grid = np.concatenate([a_grid, a_new]), np.concatenate([b_grid, b_new])
        _, coefficients, solver_gamma, status = best
    else:
        t0 = time.perf_counter()
        coefficients, solver_gamma, status = _solve_kyp(problem, fact, basis, backoff, notes)
        solve_seconds = time.perf_counter() - t0
        peak, _ = _peaks(a_dense, b_dense, coefficients, x_dense, make_evaluate(coefficients))
        history.append({"round": 0, "solver_gamma": solver_gamma, "exact_peak": peak})
    controller = youla_controller(fact, basis, coefficients)
    if notes and solver_gamma > 0 and abs(history[-1]["exact_peak"] / solver_gamma - 1) > _INACCURATE_GAP:
        warnings.warn(notes[0] + f" (solver gamma {solver_gamma:.8g}, exact peak {history[-1]['exact_peak']:.8g})",
                      RuntimeWarning, stacklevel=2)
    options = {"formulation": formulation, "basis_size": basis.size, "basis_pole": basis.pole * omega0,
               "coprime_pole": fact.coprime_pole * omega0, "omega0": omega0, "grid_points": grid_points,
               "backoff": backoff if formulation == "kyp" else None, "coefficients": coefficients}
    return finish_result(method=f"youla-{formulation}", problem=problem, controller=controller, solver="CLARABEL",
                         solver_status=status, solver_gamma=solver_gamma, solve_seconds=solve_seconds,
                         started=started, options=options, history=history, notes=notes,
                         reduction_rtol=reduction_rtol)
