r"""Controller-independent lower bounds on the optimal level of a mixed-sensitivity problem.

References: Zames and Francis, "Feedback, minimax sensitivity, and optimal
robustness", IEEE TAC 28 (1983) 585-601; Doyle, Francis and Tannenbaum,
*Feedback Control Theory* (1992), Ch. 6 (interpolation constraints) and Ch. 9
(Nevanlinna-Pick); Skogestad and Postlethwaite, *Multivariable Feedback
Control* (2005), Sec. 5.6-5.9 (RHP zeros and poles, e.g. ||w_P S|| >=
|w_P(z)| prod_i |z + p_i|/|z - p_i| for one RHP zero z).

Interpolation constraints. For an internally stabilising controller of the
SISO plant G, S = 1/(1 + G C) and T = 1 - S are stable and

    S(z_i) = 1, T(z_i) = 0 at the RHP zeros z_i of G,
    S(p_j) = 0, T(p_j) = 1 at the RHP poles p_j of G,
    S(inf) = 1, T(inf) = 0 if G is strictly proper,
    S(j w) = 1 at imaginary-axis zeros, T(j w) = 1 at imaginary-axis poles.

Nevanlinna-Pick (DFT 1992, Sec. 9.2; Pick 1916): for distinct points lambda_k
in the open RHP and values v_k, a function F in RH-inf with F(lambda_k) =
v_k and ||F||_inf <= gamma exists iff the Pick matrix

    P(gamma)_kl = (gamma^2 - v_k conj(v_l)) / (lambda_k + conj(lambda_l))

is positive semidefinite. With A_kl = 1/(lambda_k + conj(lambda_l)) (a
Cauchy matrix, positive definite for distinct points) and B = D A D^H, D =
diag(v), P = gamma^2 A - B, so the smallest feasible gamma is

    gamma_NP^2 = lambda_max(L^-1 B L^-H),   A = L L^H.

For one point gamma_NP = |v|. For the zero z (v = w) and the pole p (v = 0),
det P = 0 gives gamma^2 (z - p)^2 = |w|^2 (z + p)^2 (real z, p), i.e.
gamma_NP = |w| |z + p|/|z - p|, the Skogestad-Postlethwaite form above.

One-block problem min ||W1 S||. With F = W1 S: F(z_i) = W1(z_i), F(p_j) =
0, and F(inf) = W1(inf) for a strictly proper G. Any F in RH-inf meeting
these gives an admissible S = F/W1 if W1 is stable, minimum phase and
biproper: S is then stable and proper and meets the constraints, so C =
(1 - S)/(G S) stabilises (Zames and Francis 1983; DFT 1992, Ch. 6), and C is
proper if G has relative degree r <= 1 (1 - S = O(1/s) follows from
S(inf) = 1; r >= 2 adds derivative constraints at infinity, not imposed
here). The point at infinity is a boundary point and costs exactly
|W1(inf)|, as an infimum. Proof that every gamma > max(gamma_NP, |W1(inf)|)
is reachable: phi_R(s) = R s/(s + R) maps the closed RHP into itself (Re
phi(j w) = R w^2/(w^2 + R^2) >= 0) with phi_R(inf) = R, and mu_k =
phi_R(lambda_k) -> lambda_k as R -> inf. The Pick matrix of the data
(mu_k, v_k) plus (R, W1(inf)) is [[P_R, c], [c^H, d]] with P_R -> P(gamma)
>= (gamma^2 - gamma_NP^2) A > 0, c = O(1/R) and d = (gamma^2 -
|W1(inf)|^2)/(2 R) > 0, so its Schur complement d - c^H P_R^-1 c = d (1 -
O(1/R)) is positive for R large and an interpolant H with ||H|| <= gamma
exists; F = H(phi_R(s)) has F(lambda_k) = H(mu_k) = v_k, F(inf) = H(R) =
W1(inf) and ||F|| <= ||H|| <= gamma (real-rational after averaging F(s)
and conj F(conj s)). Hence

    inf ||W1 S||_inf = max(gamma_NP, |W1(inf)| [strictly proper G]),

attained for a biproper G (S = F_NP/W1 with the Pick solution F_NP; for
one zero, F_NP = W1(z) is constant). The same holds for T alone (F = W3 T,
F(p_j) = W3(p_j), F(z_i) = 0, F(inf) = 0). Such bounds are reported with
``exact=True``: only one weight, stable, minimum phase and biproper; a
plant of relative degree <= 1 whose RHP zeros and poles are simple; no
imaginary-axis zeros or poles of the plant.

Otherwise the bound is valid but not exact: dropping rows of the stack
cannot increase its norm, so ||[W1 S; W2 C S; W3 T]|| >= ||W1 S|| >=
gamma_NP of the W1 S data (at the points where W1 is analytic; nothing
requires F/W1 to be stable for a lower bound), and likewise for W3 T;
plus |W1(inf)|, |W1(j w)| at imaginary-axis zeros and |W3(j w)| at
imaginary-axis poles of the plant.

Control block W2 C S (simple RHP poles p_j; Glover 1986, and Skogestad and
Postlethwaite 2005, Sec. 5.9: ||K S|| >= 1/|G_s(p)| for one pole). With the
all-pass B_p = prod_j (s - p_j)/(s + conj p_j) and G_s = G B_p (the plant
with its RHP poles mirrored), C S = T/G is stable with zeros at the p_j
(T(p_j) = 1, G(p_j) = inf), so H = W2 C S / B_p is in RH-inf (W2 stable),
||H|| = ||W2 C S|| on the axis (|B_p| = 1), and

    H(p_j) = W2(p_j) T(p_j) / G_s(p_j) = W2(p_j) / G_s(p_j),

a Pick problem at the poles. For G = 1/(s - 1), W2 = 1: G_s = 1/(s + 1),
||C S|| >= 2, reached by C = 2 (C S = 2 (s - 1)/(s + 1)). Repeated RHP roots contribute once (the
derivative constraints are dropped). The largest of these is returned.

Precision. Nearly coincident points (an RHP zero and pole 1e-6 apart) make
the Cauchy matrix ill-conditioned (condition ~1e13), and float64 then loses
~3 digits of gamma_NP, enough to flag as exact a value above the optimum.
Such a Pick matrix is evaluated in extended precision (mpmath,
:func:`pick_solution`); if it is singular even there, each point alone is
still a valid bound and the largest |v_k| is returned, never flagged exact
(``LowerBound.precision`` says which).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hinfdesign.numerics.coprime import IMAGINARY_AXIS_TOL, rational_response
from hinfdesign.numerics.polynomials import tf_coefficients, trim

__all__ = ["LowerBound", "PickSolution", "lower_bound", "pick_bound", "pick_solution"]

# Roots closer than this (relative to 1 + |root|, in units of omega0) are one root.
_ROOT_MERGE_RTOL = 1e-7
# The float64 Pick evaluation is kept while eps times the Cauchy matrix's condition number is below this
# (its relative error); an exact bound must stay below the optimum to well within the certificates' 1e-6.
_PICK_FLOAT_RTOL = 1e-10


@dataclass(frozen=True)
class LowerBound:
    """A lower bound on min ||[W1 S; W2 C S; W3 T]||_inf over stabilising controllers.

    Attributes
    ----------
    value : float
        The bound.
    source : str
        Which constraints give it.
    exact : bool
        True when the bound equals the optimum (infimum) of the problem (one-block problems).
    precision : str
        How the bound was evaluated: "float64", "extended" (an ill-conditioned Pick matrix in mpmath,
        :func:`pick_solution`) or "single-point" (coincident points: the weaker largest one-point bound,
        never exact).
    """

    value: float
    source: str
    exact: bool
    precision: str = "float64"

    def __str__(self) -> str:
        return f"gamma >= {self.value:.10g} ({self.source}{'; exact' if self.exact else ''})"


def pick_bound(points, values) -> float:
    """Smallest gamma with a Pick matrix PSD (module docstring): inf ||F|| over F(lambda_k) = v_k.

    Parameters
    ----------
    points : array_like of complex
        Distinct points of the open right half-plane.
    values : array_like of complex
        The interpolation values.

    Returns
    -------
    float
        gamma_NP, in float64 where the Cauchy matrix is well conditioned, else in extended precision
        (:func:`pick_solution`).
    """
    return pick_solution(points, values).value


@dataclass(frozen=True)
class PickSolution:
    """gamma_NP of a Pick problem and how it was evaluated.

    Attributes
    ----------
    value : float
    precision : str
        "float64", or "extended" (mpmath at ``EXTENDED_DIGITS`` plus the Cauchy matrix's condition digits)
        when float64 would lose more than ``_PICK_FLOAT_RTOL`` relative.
    """

    value: float
    precision: str


def pick_solution(points, values, *, scale: float = 1.0) -> PickSolution:
    """gamma_NP^2 = lambda_max(L^-1 B L^-H), A = L L^H (module docstring), evaluated to full accuracy.

    The relative error of the float64 evaluation is about eps times the condition number of the Cauchy
    matrix A (nearly coincident points, e.g. an RHP pole and zero 1e-6 apart, give 1e13); above
    ``_PICK_FLOAT_RTOL`` the same formula is evaluated with mpmath at ``EXTENDED_DIGITS`` + log10(cond)
    digits, so the result keeps ``EXTENDED_DIGITS`` digits on the float64 data. ``scale`` divides the points
    in the float64 evaluation (gamma_NP does not depend on it; the extended one uses the points as given).

    Raises
    ------
    numpy.linalg.LinAlgError
        When A is not positive definite even in extended precision (coincident points).
    """
    lam = np.asarray(points, dtype=complex).ravel()
    v = np.asarray(values, dtype=complex).ravel()
    if lam.size == 0:
        return PickSolution(value=0.0, precision="float64")
    a = 1.0 / (lam[:, None] + np.conj(lam)[None, :]) * scale
    cond = float(np.linalg.cond(a))
    if math.isfinite(cond) and cond * np.finfo(float).eps <= _PICK_FLOAT_RTOL:
        b = (v[:, None] * np.conj(v)[None, :]) * a
        chol = np.linalg.cholesky(0.5 * (a + a.conj().T))
        m = np.linalg.solve(chol, np.linalg.solve(chol, b).conj().T).conj().T
        value = float(math.sqrt(max(float(np.max(np.linalg.eigvalsh(0.5 * (m + m.conj().T)))), 0.0)))
        return PickSolution(value=value, precision="float64")
    return PickSolution(value=_pick_extended(lam, v, cond), precision="extended")


def _pick_extended(lam: np.ndarray, v: np.ndarray, cond: float) -> float:
    """:func:`pick_solution`'s formula in mpmath (Cholesky, triangular solves, Hermitian eigenvalues)."""
    import mpmath

    from hinfdesign.numerics.norms import EXTENDED_DIGITS

    extra = int(math.ceil(math.log10(cond))) if math.isfinite(cond) and cond > 1 else 2 * EXTENDED_DIGITS
    with mpmath.workdps(EXTENDED_DIGITS + extra):
        pts = [mpmath.mpc(complex(x)) for x in lam]
        vals = [mpmath.mpc(complex(x)) for x in v]
        n = len(pts)
        a = mpmath.matrix(n, n)
        b = mpmath.matrix(n, n)
        for k in range(n):
            for j in range(n):
                a[k, j] = 1 / (pts[k] + mpmath.conj(pts[j]))
                b[k, j] = vals[k] * mpmath.conj(vals[j]) * a[k, j]
        try:
            chol = mpmath.cholesky(a)
        except ValueError:
            raise np.linalg.LinAlgError("Cauchy matrix not positive definite in extended precision") from None
        inv = mpmath.inverse(chol)
        m = inv * b * inv.transpose_conj()
        m = (m + m.transpose_conj()) / 2
        eigenvalues = mpmath.eighe(m, eigvals_only=True)
        return float(mpmath.sqrt(max(max(mpmath.re(x) for x in eigenvalues), 0)))


def _roots(poly) -> np.ndarray:
    poly = trim(poly)
    return np.roots(poly) if poly.size > 1 else np.zeros(0, dtype=complex)


def _side(roots: np.ndarray, omega0: float) -> np.ndarray:
    """+1 (open RHP), 0 (imaginary axis, to the toolkit's tolerance in units of omega0) or -1 per root."""
    tol = IMAGINARY_AXIS_TOL * (omega0 + np.abs(roots))
    return np.where(roots.real > tol, 1, np.where(roots.real < -tol, -1, 0))


def _distinct(roots: np.ndarray) -> tuple[np.ndarray, bool]:
    """Distinct roots (one per cluster) and whether any was repeated."""
    kept: list[complex] = []
    for r in roots:
        if all(abs(r - k) > _ROOT_MERGE_RTOL * (1.0 + abs(r)) for k in kept):
            kept.append(complex(r))
    return np.array(kept, dtype=complex), len(kept) < roots.size


def _weight_at(weight, points) -> np.ndarray:
    """W(s) at complex points s (scaled back to rad/s by the caller)."""
    num, den = tf_coefficients(weight)
    return np.polyval(num, points) / np.polyval(den, points)


def _classic(weight) -> bool:
    """Stable, minimum phase (zeros in the open LHP) and biproper."""
    num, den = (trim(p) for p in tf_coefficients(weight))
    return num.size == den.size and all(np.all(_roots(p).real < 0) for p in (num, den))


def _analytic_at(weight, points, omega0: float) -> np.ndarray:
    """Mask of the points (rad/s) where the weight has no pole."""
    poles = _roots(tf_coefficients(weight)[1])
    return np.array([np.all(np.abs(poles - p) > _ROOT_MERGE_RTOL * (omega0 + abs(p))) for p in points], dtype=bool)


def _block_bound(weight, ones, zeros, omega0: float) -> tuple[float, str]:
    """gamma_NP of F = W X with X = 1 at ``ones`` and X = 0 at ``zeros`` (rad/s), at points where W is analytic.

    Returns the bound and how it was evaluated (:class:`PickSolution`'s precision, or "single-point" when
    even the extended evaluation finds the points coincident: then each point alone is a valid bound).
    """
    points = np.concatenate([ones, zeros])
    if points.size == 0:
        return 0.0, "float64"
    keep = _analytic_at(weight, points, omega0)
    values = np.concatenate([_weight_at(weight, ones), np.zeros(zeros.size)])[keep]
    return _pick_or_single(points[keep], values, omega0)


def _pick_or_single(points, values, omega0: float) -> tuple[float, str]:
    try:
        solution = pick_solution(points, values, scale=omega0)
    except np.linalg.LinAlgError:
        return float(np.max(np.abs(values), initial=0.0)), "single-point"
    return solution.value, solution.precision


def _control_block_bound(weight, num, den, poles, p_rhp, omega0: float) -> tuple[float, str]:
    """gamma_NP of H = W2 C S / B_p with H(p_j) = W2(p_j)/G_s(p_j) (module docstring), simple RHP poles."""
    keep = _analytic_at(weight, p_rhp, omega0)
    p_rhp = p_rhp[keep]
    if p_rhp.size == 0:
        return 0.0, "float64"
    others = poles[_side(poles, omega0) <= 0]
    g_s = np.array([np.polyval(num, p) / (den[0] * np.prod(p - others) * np.prod(p + np.conj(p_rhp)))
                    for p in p_rhp])
    values = _weight_at(weight, p_rhp) / g_s
    return _pick_or_single(p_rhp, values, omega0)


def lower_bound(problem) -> LowerBound:
    """The interpolation lower bound of the module docstring, exact for one-block problems.

    Parameters
    ----------
    problem : MixedSensitivityProblem

    Returns
    -------
    LowerBound
    """
    num, den = tf_coefficients(problem.plant)
    num, den = trim(num), trim(den)
    w0 = problem.omega0
    zeros, poles = _roots(num), _roots(den)
    z_rhp, z_repeated = _distinct(zeros[_side(zeros, w0) > 0])
    p_rhp, p_repeated = _distinct(poles[_side(poles, w0) > 0])
    axis_zeros, axis_poles = zeros[_side(zeros, w0) == 0], poles[_side(poles, w0) == 0]
    strictly_proper = num.size < den.size
    candidates = [(0.0, "none", "float64")]
    if problem.w1 is not None:
        value, precision = _block_bound(problem.w1, z_rhp, p_rhp, w0)
        if value > 0:
            candidates.append((value, _points_text("W1 S", z_rhp, p_rhp, "S"), precision))
        if strictly_proper:
            value = abs(complex(rational_response(*tf_coefficients(problem.w1), [math.inf])[0]))
            candidates.append((value, "|W1(inf)| (S(inf) = 1 for a strictly proper plant)", "float64"))
        for w_z in sorted(set(np.round(np.abs(axis_zeros.imag), 12))):
            value = abs(complex(rational_response(*tf_coefficients(problem.w1), [w_z])[0]))
            candidates.append((value, f"|W1(j{w_z:g})| (S = 1 at the plant's imaginary-axis zero)", "float64"))
    if problem.w2 is not None and p_rhp.size and not p_repeated:
        value, precision = _control_block_bound(problem.w2, num, den, poles, p_rhp, w0)
        if value > 0:
            candidates.append((value, "Nevanlinna-Pick bound on W2 C S (C S / B_p = 1/G_s at the RHP poles "
                                      f"{', '.join(f'{p:.4g}' for p in p_rhp)} rad/s)", precision))
    if problem.w3 is not None:
        value, precision = _block_bound(problem.w3, p_rhp, z_rhp, w0)
        if value > 0:
            candidates.append((value, _points_text("W3 T", p_rhp, z_rhp, "T"), precision))
        for w_p in sorted(set(np.round(np.abs(axis_poles.imag), 12))):
            value = abs(complex(rational_response(*tf_coefficients(problem.w3), [w_p])[0]))
            candidates.append((value, f"|W3(j{w_p:g})| (T = 1 at the plant's imaginary-axis pole)", "float64"))
    value, source, precision = max(candidates, key=lambda item: item[0])
    weights = [w for w in (problem.w1, problem.w2, problem.w3) if w is not None]
    exact = (len(weights) == 1 and problem.w2 is None and _classic(weights[0]) and den.size - num.size <= 1
             and not (z_repeated or p_repeated) and axis_zeros.size == 0 and axis_poles.size == 0
             and precision != "single-point")
    if exact:
        source += "; one-block problem, so this is the optimum"
    if precision != "float64":
        source += (" [extended-precision Pick matrix]" if precision == "extended" else
                   " [points nearly coincident: the largest single-point bound]")
    return LowerBound(value=float(value), source=source, exact=bool(exact), precision=precision)


def _points_text(block: str, ones, zeros, name: str) -> str:
    def fmt(points):
        return ", ".join(f"{p.real:.4g}" if abs(p.imag) < 1e-12 else f"{p.real:.4g}{p.imag:+.4g}j" for p in points)
    parts = []
    if ones.size:
        parts.append(f"{name} = 1 at {fmt(ones)}")
    if zeros.size:
        parts.append(f"{name} = 0 at {fmt(zeros)}")
    return f"Nevanlinna-Pick bound on {block} ({'; '.join(parts)} rad/s)"
