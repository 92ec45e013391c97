"""Random allocation instances shared by the solver tests."""

import numpy as np

# Issue 3: every fast solver agrees with the Clarabel reference to 1e-6
# relative (to 1 + max|f|). The reference runs at tolerances ~1e-12 on scaled
# data (allocation.solvers.reference); over ~17000 random samples the worst
# disagreement seen was ~4e-7 (the reference's LP tie-break, whose slack lets forces move).
REFERENCE_TOL = 1e-6
# Torque errors equal to round-off (relative to 1 + max|f|): both solvers meet J^T f = tau to ~1e-12.
ERROR_ROUNDOFF = 1e-10
# Limits are never violated by more than 1e-9 relative (issue 3).
LIMIT_TOL = 1e-9


def random_instance(seed, m, n, *, size=6, limits=True, demand=1.0):
    """J (size, m, n) ~ N(0, 1); tau scaled by ``demand`` so that some samples saturate a [-1, 1] box."""
    rng = np.random.default_rng(seed)
    J = rng.normal(size=(size, m, n))
    tau = rng.normal(size=(size, n)) * demand
    kw = {"fmin": -rng.uniform(0.5, 1.5, size=m), "fmax": rng.uniform(0.5, 1.5, size=m)} if limits else {}
    return J, tau, kw


def norm_of(forces, norm, weights=None):
    """The objective of ``norm`` (allocation.problem, item 4) of each row of ``forces``."""
    f = np.atleast_2d(forces)
    w = np.ones(f.shape[1]) if weights is None else np.asarray(weights)
    if norm == "2":
        return np.einsum("ki,ki->k", f * w, f) if w.ndim == 1 else np.einsum("ki,ij,kj->k", f, w, f)
    return np.max(w * np.abs(f), axis=1) if norm == "inf" else np.sum(w * np.abs(f), axis=1)


def assert_agree(result, reference, *, weights=None):
    """Same forces as the reference, or, where not, a provably better optimum than the reference's.

    The one escape: the fast answer has no more torque error (to round-off)
    and a strictly smaller norm. Then the reference is not optimal: its
    interior point stops ~1e-10 short of an LP optimum and its tie-break
    moves along the optimal face by (that shortfall) / (the slope of the norm
    along it), which reaches 1e-6 only on nearly flat faces. Measured: 1
    sample in ~17000 random ones (m = 7..8, n = 1..3, all norms, limits and
    preloads as in ``random_instance``): an inf-norm one with an exact
    preload, forces 8.6e-6 apart, the reference's norm 1.1e-10 higher.
    """
    f, g = np.atleast_2d(result.forces), np.atleast_2d(reference.forces)
    scale = 1.0 + np.max(np.abs(g))
    off = np.max(np.abs(f - g), axis=1) > REFERENCE_TOL * scale
    if np.any(off):
        err_f = np.linalg.norm(np.reshape(result.torque_error, (len(f), -1)), axis=1)[off]
        err_g = np.linalg.norm(np.reshape(reference.torque_error, (len(f), -1)), axis=1)[off]
        norm_f, norm_g = norm_of(f[off], result.norm, weights), norm_of(g[off], reference.norm, weights)
        better = (err_f <= err_g + ERROR_ROUNDOFF * scale) & (norm_f < norm_g)
        assert np.all(better), (f[off], g[off], err_f, err_g, norm_f, norm_g)
    np.testing.assert_array_equal(result.saturated, reference.saturated)


def assert_within_limits(result, fmin, fmax):
    f = np.asarray(result.forces)
    assert np.all(f >= fmin - LIMIT_TOL * (1 + np.abs(fmin)))
    assert np.all(f <= fmax + LIMIT_TOL * (1 + np.abs(fmax)))
