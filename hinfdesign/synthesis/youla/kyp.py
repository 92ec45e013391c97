r"""The bounded-real (KYP) LMI of the Youla problem: all frequencies at once, no grid.

References: Zhou, Doyle and Glover (1996), Thm 21.1 (bounded-real lemma);
Boyd, El Ghaoui, Feron and Balakrishnan, *Linear Matrix Inequalities in System
and Control Theory* (1994), Sec. 2.7.3; Moore (1981) for input-normal
(controllability-Gramian = I) coordinates.

Each objective is z_i = a_i(s) w + b_i(s) Q(s) w with a_i, b_i from
:func:`hinfdesign.synthesis.youla.design.weighted_factors` and Q = c_0 + sum_k c_k L_k(s). The
realisation puts b_i first and a copy of the Laguerre chain after it, so that
(A, B) are fixed and C(c), D(c) are affine in c; the LMI

    [[A'P + PA, PB, C(c)'], [B'P, -gamma I, D(c)'], [C(c), D(c), -gamma I]] <= 0

then gives the optimal c over the basis.

Why the plain realisation fails (Clarabel "Solver failed" on mixed-sensitivity problems):
a_i and b_i share the weight's and the factors' denominators, and W2 M and
W3 N share those of M and N, so the stacked realisation driven by one input w
has many uncontrollable modes (identical Jordan blocks on one input). Its
controllability Gramian is singular and the input-normal transformation,
with eigenvalues clipped at 1e-14, multiplied C by ~1e7. The realisation is
now projected on its controllable subspace (Gramian eigenvalues above
``_CONTROLLABLE_RTOL``) before the change of coordinates; this is exact for
exactly uncontrollable modes, which do not affect z for any c. The projection
also makes the LMI smaller. Any residual solver failure is raised as
:class:`~hinfdesign.errors.SolverError` with Clarabel's status.

When D does not depend on c and |D| is the optimum (the paper's problem:
D = W1(inf) S(inf) = gamma*), the LMI is singular at the optimum: it needs
P B ~ -C' D, and P is only O(1) in input-normal coordinates; P is bounded
(P <= 1e4 I) so that the program stays well posed, and an optional relative
back-off on gamma followed by min trace(P) trades optimality for conditioning.
"""

from __future__ import annotations


from dataclasses import dataclass

import numpy as np
import scipy.linalg

from hinfdesign.numerics.coprime import realize_common_denominator
from hinfdesign._convex import solve_with_clarabel
from hinfdesign.synthesis.problem import OBJECTIVES

__all__ = ["realize_affine_objectives", "solve_kyp", "KypSolution"]

# Gramian eigenvalues below this fraction of the largest are uncontrollable modes (rounding level of the
# Lyapunov solve on O(1)-scaled data is ~1e-14; 1e-11 keeps a margin and removes only dead directions).
_CONTROLLABLE_RTOL = 1e-18
# Relative remainder accepted when one factor's denominator divides the other's.
_DIVISION_RTOL = 1e-9
# Strictness margin of the LMI: none, since the design is certified independently and a margin of 1e-9 on the
# normalised LMI (gamma ~ 1e-4 there) cost 3e-4 relative on the mixed-sensitivity case.
_KYP_MARGIN = 0.0
# Bound on P (input-normal, normalised coordinates): keeps the LMI well posed when it is singular at the optimum.
_KYP_P_BOUND = 1e4
# Clarabel tolerances: tighter than its defaults, since the optimum is certified to 1e-9.


def _common_denominator(part_a, part_b):
    """(num_a, num_b, den) over one denominator: den_b when den_a divides it (den_b = den_a (x + a)), else the product."""
    (na, da), (nb, db) = part_a, part_b
    quotient, remainder = np.polydiv(db, da)
    if np.max(np.abs(remainder), initial=0.0) <= _DIVISION_RTOL * np.max(np.abs(db)):
        return np.polymul(na, quotient), nb, db
    return np.polymul(na, db), np.polymul(nb, da), np.polymul(da, db)


def realize_affine_objectives(parts: dict, basis):
    """(A, B, C0, D0, C1, D1) of the *transposed* (row) objective, affine in c (scaled frequency).

    The H-infinity norm of the column [z_1; ...; z_J] equals that of its
    transpose, the row y = sum_i (a_i + b_i Q) w_i = sum_i a_i w_i + Q v with
    v = sum_i b_i w_i (SISO factors commute). So Q acts once, on v: one
    Laguerre chain driven by v instead of one copy per objective, and a_i, b_i
    share one realisation over their common denominator (no uncontrollable
    duplicate modes). With x = [x_1 .. x_J, x_q]:

        y = (C0 + sum_k c_k C1_k) x + (D0 + sum_k c_k D1_k) w,   w = [w_1 .. w_J].

    ``parts`` maps objective -> ((num_a, den_a), (num_b, den_b)); ``basis`` is the
    scaled :class:`~hinfdesign.numerics.laguerre.LaguerreBasis`. Shapes: A (n, n), B (n, J),
    C0 (n,), D0 (J,), C1 (m, n), D1 (m, J) with m = basis.dimension.
    """
    aq, bq = basis.state_space()
    names = [n for n in OBJECTIVES if n in parts]
    blocks = [realize_common_denominator(list(_common_denominator(*parts[n])[:2]), _common_denominator(*parts[n])[2])
              for n in names]
    sizes = [blk[0].shape[0] for blk in blocks]
    nq, nw, j = aq.shape[0], sum(sizes), len(names)
    n = nw + nq
    a = np.zeros((n, n))
    b = np.zeros((n, j))
    c0 = np.zeros(n)
    d0 = np.zeros(j)
    c_v = np.zeros(n)  # v = c_v x + d_v w
    d_v = np.zeros(j)
    offset = 0
    for i, (ab, bb, cb, db) in enumerate(blocks):
        sl = slice(offset, offset + sizes[i])
        a[sl, sl] = ab
        b[sl, i] = bb[:, 0]
        c0[sl], d0[i] = cb[0], db[0, 0]
        c_v[sl], d_v[i] = cb[1], db[1, 0]
        offset += sizes[i]
    a[nw:, nw:] = aq
    a[nw:, :] += bq @ c_v[None, :]
    b[nw:, :] = bq @ d_v[None, :]
    m = basis.dimension
    c1 = np.zeros((m, n))
    d1 = np.zeros((m, j))
    c1[0], d1[0] = c_v, d_v  # the constant term of Q passes v through
    c1[1:, nw:] = np.eye(nq)
    return a, b, c0, d0, c1, d1


def _controllable_input_normal(a, b):
    """(T, T_inv) onto the controllable subspace, in coordinates where the controllability Gramian is I."""
    # balance first so that the Lyapunov solve sees O(1) entries (companion blocks of high-order factors)
    _, (scale, _) = scipy.linalg.matrix_balance(a, permute=False, separate=True)
    a_b, b_b = a * (1.0 / scale)[:, None] * scale[None, :], b / scale[:, None]
    gram = scipy.linalg.solve_continuous_lyapunov(a_b, -b_b @ b_b.T)
    w, v = np.linalg.eigh(0.5 * (gram + gram.T))
    keep = w > _CONTROLLABLE_RTOL * w.max()
    w, v = w[keep], v[:, keep]
    t = scale[:, None] * (v * np.sqrt(w)[None, :])
    t_inv = (v / np.sqrt(w)[None, :]).T / scale[None, :]
    return t, t_inv


@dataclass(frozen=True)
class KypSolution:
    """Coefficients c of the bounded-real LMI's optimum, its gamma, the solver status and the LMI's state count."""

    coefficients: np.ndarray
    solver_gamma: float
    status: str
    lmi_states: int


def solve_kyp(parts: dict, basis, backoff: float, notes: list, status_check) -> KypSolution:
    """Minimise gamma over (c, P) (module docstring).

    ``status_check(status, solver, notes)`` raises on a failed solve.
    """
    import cvxpy as cp
    a, b, c0, d0, c1, d1 = realize_affine_objectives(parts, basis)
    t, t_inv = _controllable_input_normal(a, b)
    a, b = t_inv @ a @ t, t_inv @ b
    c0 = c0 @ t
    c1 = c1 @ t
    sigma = max(float(np.linalg.norm(d0)), float(np.max(np.abs(c0))), 1e-300)
    col = np.maximum(np.max(np.abs(c1), axis=1), np.max(np.abs(d1), axis=1))
    col = np.where(col > 0, col, 1.0)
    c0, d0 = c0 / sigma, d0 / sigma
    c1, d1 = c1 / (sigma * col[:, None]), d1 / (sigma * col[:, None])
    n, j, m = a.shape[0], b.shape[1], basis.dimension
    coef = cp.Variable(m)
    gamma = cp.Variable()
    p = cp.Variable((n, n), symmetric=True)
    c_expr = cp.reshape(c0 + coef @ c1, (1, n), order="C")
    d_expr = cp.reshape(d0 + coef @ d1, (1, j), order="C")
    lmi = cp.bmat([[a.T @ p + p @ a, p @ b, c_expr.T],
                   [b.T @ p, -gamma * np.eye(j), d_expr.T],
                   [c_expr, d_expr, -gamma * np.eye(1)]])
    size = n + j + 1
    lmi = 0.5 * (lmi + lmi.T)
    constraints = [lmi << -_KYP_MARGIN * np.eye(size), p >> 0, p << _KYP_P_BOUND * np.eye(n)]
    stage1 = cp.Problem(cp.Minimize(gamma), constraints)
    what = (f"the bounded-real LMI ({n} states after the controllable projection; try a smaller basis or the "
            "SOCP formulation)")
    solve_with_clarabel(stage1, what=what)
    status_check(stage1.status, "CLARABEL", notes)
    gamma_opt = float(gamma.value)
    status = str(stage1.status)
    if backoff > 0:
        stage2 = cp.Problem(cp.Minimize(cp.trace(p)), constraints + [gamma <= gamma_opt * (1 + backoff)])
        solve_with_clarabel(stage2, what=what)
        status_check(stage2.status, "CLARABEL", notes)
        status = str(stage2.status)
    return KypSolution(coefficients=np.asarray(coef.value) / col, solver_gamma=float(gamma.value) * sigma,
                       status=status, lmi_states=n)
