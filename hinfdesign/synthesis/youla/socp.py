r"""The frequency-grid SOCP of the Youla problem, with cutting planes at the certified design's peaks.

References: Boyd and Barratt, *Linear Controller Design* (1991), Ch. 14-15
(sampling the frequency axis; upper and lower bounds); Kelley (1960) and
Boyd and Vandenberghe, *Convex Optimization* (2004), Sec. 6.5 (cutting planes
for a semi-infinite max).

For coefficients c the stacked objective at a grid point x_k is the column
z(x_k) = a_k + B_k c (one row per weight: W1 S, W2 C S, W3 T), and

    minimise t  subject to  ||[Re z(x_k); Im z(x_k)]||_2 <= t  for every k

is one second-order cone per frequency over the whole stacked vector, so the
rows are combined exactly as in the H-infinity norm of the column. The
optimal t on a finite grid is a *lower bound* on the optimum over the basis;
the norm of the resulting design is an upper bound, and the loop adds cuts
until the two meet:

- the grid spans every corner frequency of the problem (plant, weights,
  basis and coprime poles and zeros) +- ``_GRID_DECADES`` decades, and the
  corners themselves are grid points; so are, for each lightly damped root
  r = -sigma + j w_d (plant, weights, basis), the points w_d + k sigma,
  |k| <= 4 (:func:`resonance_frequencies`): a mode of damping 0.002 has a
  half-power band of 2 sigma = 0.004 w_d, which a log grid of a few hundred
  points steps over;
- each round evaluates the exact objective of the design on a dense grid,
  refines its local maxima by zooming and adds them as cuts, each with a
  point halfway (in log frequency) to its nearest grid point on either side:
  the grid optimum puts its peaks midway between grid points, so a cut at the
  peak alone only halves the interval the next peak sits in (the gap t to
  peak shrinks 4x per round), the two extra points quarter it (16x);
  it keeps the best design and stops when t meets its peak or it has not
  improved for ``_STALE_ROUNDS`` rounds;
- the design kept is then certified independently
  (:func:`hinfdesign.synthesis.result.certify`); if the certificate finds a
  higher peak, that frequency is cut too and the loop goes on.

The data matrix of the cones is orthonormalised first (thin SVD, c = V
diag(1/s) z): on a grid where |W1| spans eight decades its condition number
reaches 1e8, and an interior point method then stops "optimal" percent above
the optimum; in z the same program is solved to its tolerances
(:func:`hinfdesign._convex.minimize_max_norm`). The objective is scaled by the
previous round's optimum (the first round's by a loose solve on a quarter of
the grid), so the solver's tolerances are relative to it, and they are
tighter than Clarabel's usual ones (``_SOCP_TOLERANCE``; the usual ones
when it does not reach them): the stop test compares t with the peak to 1e-8 (``_STOP_RTOL``).
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass

import numpy as np

from hinfdesign.errors import SolverError
from hinfdesign.solver_status import ACCEPTED, verdict
from hinfdesign._convex import CLARABEL_TOLERANCE, MaxNormSolution, minimize_max_norm

__all__ = ["corner_frequencies", "resonance_frequencies", "problem_roots", "frequency_grid", "solve_socp",
           "cutting_plane_socp", "CuttingPlaneSolution"]

# Decades added on each side of the problem's corner frequencies.
_GRID_DECADES = 3.0
# Points per decade of the dense grid used to locate the exact objective's local maxima.
_DENSE_PER_DECADE = 150
# A design improves on the best when its peak is lower by this much (relative; certificate accuracy ~1e-9).
_CUT_RTOL = 1e-9
# Stop when the design's peak meets the grid optimum t to this relative tolerance: Clarabel's t itself
# moves by up to ~5e-8 between rounds at _SOCP_TOLERANCE, so closer agreement is chance.
_STOP_RTOL = 1e-8
# Rounds without a certified improvement of at least _CUT_RTOL before stopping.
_STALE_ROUNDS = 2
# A new cut closer than this (relative) to an existing grid point adds no information.
_DUPLICATE_RTOL = 1e-9
# Cuts placed on either side of each peak, evenly (in log frequency) towards its nearest grid points.
_NEIGHBOURS = 1
# Local maxima refined per round (the largest first): bounds the cost on ripply designs.
_MAX_PEAKS = 24
# Zoom rounds and samples per bracket of the local-maximum refinement (bracket / 4 per round).
_ZOOM_ROUNDS = 8
_ZOOM_POINTS = 9
# The certificate may exceed the dense-grid peak by this much (relative) before its peak is cut.
_CERTIFIED_RTOL = 1e-8
# The stop test "peak meets t" needs a solve scaled by at most this multiple of its t.
_SCALE_RATIO = 2.0
# Clarabel's gap and feasibility tolerance for the SOCP: at 1e-9 its optimum was measured up to 3e-7 above
# the grid optimum on 800-900 cones (at 1e-10: 5e-8, 1e-11: 2e-9), which stalls the cuts at that level.
_SOCP_TOLERANCE = 1e-10
# The first round's objective scale: a loose solve on every _SCALE_STRIDE-th grid point.
_SCALE_STRIDE = 4
_SCALE_TOLERANCE = 1e-7
# Corner frequencies closer than this (relative) are one corner (a triple root is found to ~1e-5).
_MERGE_RTOL = 1e-3
# Roots with damping -Re r/|r| below this get their resonance sampled (module docstring).
_RESONANCE_DAMPING = 0.2
# Offsets, in units of sigma = -Re r, of the samples across a resonance at w_d = |Im r|.
_RESONANCE_OFFSETS = (-4.0, -2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0, 4.0)
# Singular values of the SOCP's data matrix below this (relative) are directions the grid does not see.
_SVD_RTOL = 1e-13


def corner_frequencies(problem, extra=()) -> np.ndarray:
    """Magnitudes (rad/s) of every nonzero finite pole and zero of the plant and weights, plus ``extra``."""
    mags = [float(e) for e in extra] + np.abs(problem_roots(problem)).tolist()
    mags = np.sort([m for m in mags if m > 0 and math.isfinite(m)])
    if not mags.size:
        return np.array([problem.omega0])
    merged = [mags[0]]
    for m in mags[1:]:  # a repeated root is only found to ~eps^(1/k) relative: merge near-duplicates
        if m > merged[-1] * (1 + _MERGE_RTOL):
            merged.append(m)
    return np.asarray(merged)


def problem_roots(problem) -> np.ndarray:
    """Every finite nonzero pole and zero (rad/s) of the plant and the weights."""
    from hinfdesign.numerics.polynomials import tf_coefficients, trim
    roots = []
    for system in (problem.plant, *problem.weights().values()):
        for poly in tf_coefficients(system):
            poly = np.trim_zeros(trim(poly), "b")
            if poly.size > 1:
                roots.extend(np.roots(poly).tolist())
    return np.asarray([r for r in roots if r != 0], dtype=complex)


def resonance_frequencies(roots) -> np.ndarray:
    """Points w_d + k sigma across the resonance of each root -sigma +- j w_d of damping below 0.2.

    Parameters
    ----------
    roots : array_like
        Complex roots, in the grid's frequency units (either member of a pair).

    Returns
    -------
    numpy.ndarray
        Positive frequencies, sorted (empty when no root is lightly damped).
    """
    roots = np.asarray(roots, dtype=complex).ravel()
    roots = roots[(roots.imag != 0) & (np.abs(roots.real) < _RESONANCE_DAMPING * np.abs(roots))]
    if not roots.size:
        return np.zeros(0)
    points = np.abs(roots.imag)[:, None] + np.abs(roots.real)[:, None] * np.asarray(_RESONANCE_OFFSETS)[None, :]
    return np.unique(points[points > 0])


def frequency_grid(corners_x: np.ndarray, points: int, *, decades: float = _GRID_DECADES) -> np.ndarray:
    """0, a log grid over [min corner, max corner] +- ``decades`` with ``points`` points, the corners, and inf."""
    low, high = float(np.min(corners_x)) * 10 ** -decades, float(np.max(corners_x)) * 10 ** decades
    inner = np.unique(np.concatenate([np.geomspace(low, high, points), corners_x]))
    return np.concatenate([[0.0], inner, [math.inf]])


def solve_socp(a: np.ndarray, b: np.ndarray, notes: list, status_check, *,
               scale: float | None = None, tolerance: float = CLARABEL_TOLERANCE) -> MaxNormSolution:
    """min_c max_k ||a_k + b_k c||_2 over grid points k; a (K, J), b (K, J, m) complex (module docstring).

    The objective is divided by ``scale`` (default: its value at c = 0); the interior-point
    tolerances are relative to it, so a scale near the optimum (the previous round's) keeps
    them meaningful when the value at c = 0 is orders of magnitude larger.
    """
    sigma = max(float(np.max(np.linalg.norm(a, axis=1))) if scale is None else float(scale), 1e-300)
    col = np.max(np.abs(b), axis=(0, 1))
    col = np.where(col > 0, col, 1.0)
    a_n = a / sigma
    b_n = b / (sigma * col[None, None, :])
    k, j, m = b_n.shape
    p0 = np.concatenate([a_n.real, a_n.imag], axis=1)  # (K, 2J)
    p1 = np.concatenate([b_n.real, b_n.imag], axis=1).reshape(k * 2 * j, m)
    # orthonormal columns: p1 = U diag(s) V^T, variables z = diag(s) V^T c (the interior point
    # otherwise stops "optimal" percent above the optimum on ill-conditioned grids)
    u, singular, vt = np.linalg.svd(p1, full_matrices=False)
    keep = singular > _SVD_RTOL * singular[0]
    u, singular, vt = u[:, keep], singular[keep], vt[keep]
    found = minimize_max_norm(p0, u.reshape(k, 2 * j, u.shape[1]), what="the SOCP", tolerance=tolerance)
    status_check(found.status, "CLARABEL", notes)
    c = vt.T @ (found.x / singular)
    return MaxNormSolution(x=c / col, t=found.t * sigma, status=found.status)


def _local_maxima(a_dense, b_dense, coefficients, x_dense, evaluator) -> tuple[float, np.ndarray]:
    """Peak of the exact objective on the dense grid and every local maximum, refined by zooming.

    Each of the largest ``_MAX_PEAKS`` local maxima is bracketed by its grid neighbours;
    ``_ZOOM_ROUNDS`` times, the bracket is sampled at ``_ZOOM_POINTS`` log-spaced points (all
    peaks in one evaluation) and shrunk to the best sample's neighbours.
    """
    values = np.linalg.norm(a_dense + b_dense @ coefficients, axis=1)
    finite = values[1:-1]
    interior = np.flatnonzero((finite[1:-1] >= finite[:-2]) & (finite[1:-1] >= finite[2:])) + 1
    best = float(np.max(values))
    interior = interior[np.argsort(-finite[interior])][:_MAX_PEAKS]
    if not interior.size:
        return best, np.zeros(0)
    log_x = np.log(x_dense[1:-1])
    lo, hi = log_x[interior - 1], log_x[interior + 1]
    steps = np.linspace(0.0, 1.0, _ZOOM_POINTS)
    for _ in range(_ZOOM_ROUNDS):
        points = lo[:, None] + (hi - lo)[:, None] * steps[None, :]
        a, b = evaluator(np.exp(points.ravel()))
        sampled = np.linalg.norm(a + b @ coefficients, axis=1).reshape(points.shape)
        index = np.argmax(sampled, axis=1)
        best = max(best, float(np.max(sampled)))
        rows = np.arange(points.shape[0])
        lo = points[rows, np.maximum(index - 1, 0)]
        hi = points[rows, np.minimum(index + 1, _ZOOM_POINTS - 1)]
    return best, np.exp(0.5 * (lo + hi))


def _new_cuts(grid_x: np.ndarray, candidates) -> np.ndarray:
    finite = np.sort(grid_x[np.isfinite(grid_x) & (grid_x > 0)])
    out = []
    for x in candidates:
        if not (math.isfinite(x) and x > 0):
            continue
        i = np.searchsorted(finite, x)
        near = [finite[j] for j in (i - 1, i) if 0 <= j < finite.size]
        if all(abs(x / f - 1) > _DUPLICATE_RTOL for f in near) and all(abs(x / o - 1) > _DUPLICATE_RTOL for o in out):
            out.append(x)
    return np.asarray(out)


def _strict_status(status: str, solver: str, notes: list) -> None:
    if verdict(status) != ACCEPTED:
        raise SolverError(f"{solver} did not reach its tolerance", solver=solver, status=str(status))


def _solve_round(a, b, notes: list, status_check, scale: float) -> MaxNormSolution:
    """:func:`solve_socp` at ``_SOCP_TOLERANCE``; if Clarabel does not reach it, again at its usual tolerance."""
    try:
        return solve_socp(a, b, notes, _strict_status, scale=scale, tolerance=_SOCP_TOLERANCE)
    except SolverError:
        return solve_socp(a, b, notes, status_check, scale=scale)


def _objective_scale(a_grid: np.ndarray, b_grid: np.ndarray) -> float:
    """An estimate of the grid optimum: the SOCP on every ``_SCALE_STRIDE``-th grid point at a loose tolerance.

    Only the scale of the first full solve (its tolerances are relative to it); any failure
    falls back to the objective's value at c = 0, :func:`solve_socp`'s own default.
    """
    at_zero = max(float(np.max(np.linalg.norm(a_grid, axis=1))), 1e-300)
    try:
        t = solve_socp(a_grid[::_SCALE_STRIDE], b_grid[::_SCALE_STRIDE], [], lambda *_: None,
                       tolerance=_SCALE_TOLERANCE).t
    except SolverError:
        return at_zero
    return t if math.isfinite(t) and 0 < t <= at_zero else at_zero


def _with_neighbours(grid_x: np.ndarray, maxima: np.ndarray) -> np.ndarray:
    """Each local maximum and ``_NEIGHBOURS`` points on either side, log-spaced towards its nearest grid points."""
    finite = np.sort(grid_x[np.isfinite(grid_x) & (grid_x > 0)])
    if not maxima.size or not finite.size:
        return maxima
    i = np.searchsorted(finite, maxima)
    left = finite[np.clip(i - 1, 0, finite.size - 1)]
    right = finite[np.clip(i, 0, finite.size - 1)]
    fractions = np.arange(1, _NEIGHBOURS + 1) / (_NEIGHBOURS + 1)
    out = [maxima]
    for near in (left, right):
        out.append((maxima[:, None] * (near / maxima)[:, None] ** fractions[None, :]).ravel())
    return np.concatenate(out)


@dataclass(frozen=True)
class CuttingPlaneSolution:
    """The best certified design of the cutting-plane loop.

    Attributes
    ----------
    coefficients : ndarray
        Basis coefficients of the returned design.
    certified_gamma : float
        Its certified norm (:func:`hinfdesign.synthesis.result.certify`).
    solver_t : float
        The grid optimum of the round that produced it (a lower bound on the basis
        optimum when the grid is fine enough, never the achieved level).
    status : str
        The solver's status of that round.
    history : tuple of dict
        One entry per round.
    solve_seconds : float
        Time spent in the SOCP solver.
    grid_x : ndarray
        The final grid with every cut (scaled frequency): a warm start for a larger basis.
    """

    coefficients: np.ndarray
    certified_gamma: float
    solver_t: float
    status: str
    history: tuple
    solve_seconds: float
    grid_x: np.ndarray


def cutting_plane_socp(*, grid_x, evaluator, x_dense, controller_of, certify_controller, max_cuts: int,
                       notes: list, status_check) -> CuttingPlaneSolution:
    """Solve, cut at every peak of the exact objective, certify; return the best design (module docstring).

    Rounds are driven by the exact objective of the basis parameterisation on the dense
    grid (refined at its local maxima); the best design is then certified independently,
    and if the certificate finds a higher peak elsewhere, that frequency is cut too and
    the loop goes on.
    """
    a_grid, b_grid = evaluator(grid_x)
    a_dense, b_dense = evaluator(x_dense)
    history, best, stale, solve_seconds, cert = [], None, 0, 0.0, None
    objective_scale = _objective_scale(a_grid, b_grid)
    peak_cuts = grid_x  # the grid without the neighbour points: the warm start returned for a larger basis
    for round_index in range(max(1, max_cuts + 1)):
        t0 = time.perf_counter()
        found = _solve_round(a_grid, b_grid, notes, status_check, objective_scale)
        coefficients, t_value, status = found.x, found.t, found.status
        solve_seconds += time.perf_counter() - t0
        objective_scale_used, objective_scale = objective_scale, t_value
        dense_peak, maxima = _local_maxima(a_dense, b_dense, coefficients, x_dense, evaluator)
        # t meets the peak only if t itself is accurate: the solve was scaled by about t
        accurate = objective_scale_used <= _SCALE_RATIO * t_value
        history.append({"round": round_index, "grid_points": int(a_grid.shape[0]), "solver_t": t_value,
                        "dense_peak": dense_peak})
        improved = best is None or dense_peak < best[0] * (1 - _CUT_RTOL)
        if best is None or dense_peak < best[0]:
            best, cert = (dense_peak, coefficients, t_value, status), None
        stale = 0 if improved else stale + 1
        peaks = _new_cuts(grid_x, maxima)
        cuts = _new_cuts(grid_x, _with_neighbours(grid_x, peaks))
        met = accurate and dense_peak <= t_value * (1 + _STOP_RTOL)
        # a solve scaled far from its t is repeated at its own scale, with or without new cuts
        done = met or stale >= _STALE_ROUNDS or (cuts.size == 0 and accurate)
        if done and cert is None:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", RuntimeWarning)
                cert = certify_controller(controller_of(best[1]))
            history[-1].update(certified_gamma=cert.gamma, certified_peak_frequency=cert.peak_frequency)
            if cert.gamma > best[0] * (1 + _CERTIFIED_RTOL) and math.isfinite(cert.peak_frequency):
                peaks = cuts = _new_cuts(grid_x, [cert.peak_frequency / evaluator.omega0])
                done = cuts.size == 0
        if done or round_index == max_cuts:
            break
        a_new, b_new = evaluator(cuts)
        grid_x = np.concatenate([grid_x, cuts])
        peak_cuts = np.concatenate([peak_cuts, peaks])
        a_grid, b_grid = np.concatenate([a_grid, a_new]), np.concatenate([b_grid, b_new])
    if cert is None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            cert = certify_controller(controller_of(best[1]))
    _, coefficients, t_value, status = best
    return CuttingPlaneSolution(coefficients=coefficients, certified_gamma=cert.gamma, solver_t=t_value,
                                status=status, history=tuple(history), solve_seconds=solve_seconds, grid_x=peak_cuts)
