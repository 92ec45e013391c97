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
the certified norm of the resulting controller is an upper bound, and the
loop adds cuts until the two meet or the certified value stops improving.

Fixes of the first version, whose full controller on a mixed-sensitivity case
certified worse than it should because the loop stopped on the wrong signal:

- the grid spans every corner frequency of the problem (plant, weights,
  basis and coprime poles and zeros) +- ``_GRID_DECADES`` decades, and the
  corners themselves are grid points;
- each round adds *all* local maxima of the exact objective on a dense grid
  plus the peak frequency of the independent certificate
  (:func:`hinfdesign.synthesis_result.certify`), so a peak outside the dense
  grid is still cut;
- the loop is driven by the certified gamma: it keeps the best certified
  design and stops when the solver's t meets it or it has not improved for
  ``_STALE_ROUNDS`` rounds; it never returns a design worse than one it saw.
"""

from __future__ import annotations

import math
import time
import warnings

import numpy as np
import scipy.optimize

from hinfdesign._convex import solve_with_clarabel

__all__ = ["corner_frequencies", "frequency_grid", "solve_socp", "cutting_plane_socp"]

# Decades added on each side of the problem's corner frequencies.
_GRID_DECADES = 3.0
# Points per decade of the dense grid used to locate the exact objective's local maxima.
_DENSE_PER_DECADE = 150
# Stop when the certified gamma meets the grid optimum t to this relative tolerance (certificate accuracy ~1e-9).
_CUT_RTOL = 1e-9
# Rounds without a certified improvement of at least _CUT_RTOL before stopping.
_STALE_ROUNDS = 2
# A new cut closer than this (relative) to an existing grid point adds no information.
_DUPLICATE_RTOL = 1e-9
# Local maxima refined per round (the largest first): bounds the cost on ripply designs.
_MAX_PEAKS = 40
# Corner frequencies closer than this (relative) are one corner (a triple root is found to ~1e-5).
_MERGE_RTOL = 1e-3
# Clarabel tolerances: tighter than its defaults, since the optimum is certified to 1e-9.


def corner_frequencies(problem, extra=()) -> np.ndarray:
    """Magnitudes (rad/s) of every nonzero finite pole and zero of the plant and weights, plus ``extra``."""
    from hinfdesign.numerics.polynomials import tf_coefficients, trim
    mags = [float(e) for e in extra]
    for system in (problem.plant, *problem.weights().values()):
        for poly in tf_coefficients(system):
            poly = np.trim_zeros(trim(poly), "b")
            if poly.size > 1:
                mags.extend(np.abs(np.roots(poly)).tolist())
    mags = np.sort([m for m in mags if m > 0 and math.isfinite(m)])
    if not mags.size:
        return np.array([problem.omega0])
    merged = [mags[0]]
    for m in mags[1:]:  # a repeated root is only found to ~eps^(1/k) relative: merge near-duplicates
        if m > merged[-1] * (1 + _MERGE_RTOL):
            merged.append(m)
    return np.asarray(merged)


def frequency_grid(corners_x: np.ndarray, points: int, *, decades: float = _GRID_DECADES) -> np.ndarray:
    """0, a log grid over [min corner, max corner] +- ``decades`` with ``points`` points, the corners, and inf."""
    low, high = float(np.min(corners_x)) * 10 ** -decades, float(np.max(corners_x)) * 10 ** decades
    inner = np.unique(np.concatenate([np.geomspace(low, high, points), corners_x]))
    return np.concatenate([[0.0], inner, [math.inf]])


def solve_socp(a: np.ndarray, b: np.ndarray, notes: list, status_check) -> tuple[np.ndarray, float, str]:
    """min_c max_k ||a_k + b_k c||_2 over grid points k; a (K, J), b (K, J, m) complex (module docstring)."""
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
    solve_with_clarabel(prob, what="the SOCP")
    status_check(prob.status, "CLARABEL", notes)
    return np.asarray(c.value) / col, float(t.value) * sigma, str(prob.status)


def _local_maxima(a_dense, b_dense, coefficients, x_dense, evaluate) -> tuple[float, np.ndarray]:
    """Peak of the exact objective on the dense grid and every local maximum, each refined by Brent's method."""
    values = np.linalg.norm(a_dense + b_dense @ coefficients, axis=1)
    finite = values[1:-1]
    interior = np.flatnonzero((finite[1:-1] >= finite[:-2]) & (finite[1:-1] >= finite[2:])) + 1
    best = float(np.max(values))
    found = []
    log_x = np.log(x_dense[1:-1])
    for i in interior[np.argsort(-finite[interior])][:_MAX_PEAKS]:
        lo, hi = log_x[i - 1], log_x[i + 1]
        res = scipy.optimize.minimize_scalar(lambda v: -evaluate(math.exp(v)), bounds=(lo, hi), method="bounded",
                                             options={"xatol": 1e-10})
        found.append(math.exp(res.x))
        best = max(best, -float(res.fun))
    return best, np.asarray(found)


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


def cutting_plane_socp(*, grid_x, evaluator, x_dense, controller_of, certify_controller, max_cuts: int,
                       notes: list, status_check):
    """Solve, certify, cut at every peak; return the best certified design (module docstring).

    Returns
    -------
    (coefficients, solver_t, status, history, solve_seconds)
        ``solver_t`` is the grid optimum of the round that produced the returned design
        (a lower bound on the basis optimum when the grid is fine enough, never the achieved level).
    """
    a_grid, b_grid = evaluator(grid_x)
    a_dense, b_dense = evaluator(x_dense)
    history, best, stale, solve_seconds = [], None, 0, 0.0
    for round_index in range(max(1, max_cuts + 1)):
        t0 = time.perf_counter()
        coefficients, t_value, status = solve_socp(a_grid, b_grid, notes, status_check)
        solve_seconds += time.perf_counter() - t0
        dense_peak, maxima = _local_maxima(a_dense, b_dense, coefficients, x_dense,
                                           lambda x, c=coefficients: evaluator.norm_at(x, c))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            cert = certify_controller(controller_of(coefficients))
        scale = evaluator.omega0
        peak_x = cert.peak_frequency / scale if math.isfinite(cert.peak_frequency) else math.nan
        history.append({"round": round_index, "grid_points": int(a_grid.shape[0]), "solver_t": t_value,
                        "dense_peak": dense_peak, "certified_gamma": cert.gamma,
                        "certified_peak_frequency": cert.peak_frequency})
        improved = best is None or cert.gamma < best[0] * (1 - _CUT_RTOL)
        if best is None or cert.gamma < best[0]:
            best = (cert.gamma, coefficients, t_value, status)
        stale = 0 if improved else stale + 1
        cuts = _new_cuts(grid_x,
                         np.concatenate([maxima, [peak_x]]))
        if cert.gamma <= t_value * (1 + _CUT_RTOL) or stale >= _STALE_ROUNDS or cuts.size == 0 \
                or round_index == max_cuts:
            break
        a_new, b_new = evaluator(cuts)
        grid_x = np.concatenate([grid_x, cuts])
        a_grid, b_grid = np.concatenate([a_grid, a_new]), np.concatenate([b_grid, b_new])
    _, coefficients, t_value, status = best
    return coefficients, t_value, status, history, solve_seconds
