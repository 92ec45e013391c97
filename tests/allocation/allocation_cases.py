"""Random allocation instances shared by the solver tests."""

import numpy as np

# Issue 3: every fast solver agrees with the Clarabel reference to 1e-6
# relative (to 1 + max|f|). The reference runs at tolerances ~1e-12 on scaled
# data (allocation.cvxpy_reference); over ~2000 random instances the worst
# disagreement seen was ~7e-7 (LP tie-breaks, whose slack lets forces move).
REFERENCE_TOL = 1e-6
# Limits are never violated by more than 1e-9 relative (issue 3).
LIMIT_TOL = 1e-9


def random_instance(seed, m, n, *, size=6, limits=True, demand=1.0):
    """J (size, m, n) ~ N(0, 1); tau scaled by ``demand`` so that some samples saturate a [-1, 1] box."""
    rng = np.random.default_rng(seed)
    J = rng.normal(size=(size, m, n))
    tau = rng.normal(size=(size, n)) * demand
    kw = {"fmin": -rng.uniform(0.5, 1.5, size=m), "fmax": rng.uniform(0.5, 1.5, size=m)} if limits else {}
    return J, tau, kw


def assert_agree(result, reference):
    """Same forces as the reference, or, where not, strictly less torque error (the primary objective).

    The second case is the reference's inaccuracy, not the fast solver's: an
    interior point stops short of active bounds, and on saturated samples
    with n >= 2 its polished stage 1 can miss the active set (seen with a
    minimum preload). Lexicographically better forces are then the right ones.
    """
    f, g = np.atleast_2d(result.forces), np.atleast_2d(reference.forces)
    scale = 1.0 + np.max(np.abs(g))
    off = np.max(np.abs(f - g), axis=1) > REFERENCE_TOL * scale
    err_f = np.linalg.norm(np.reshape(result.torque_error, (len(f), -1)), axis=1)
    err_g = np.linalg.norm(np.reshape(reference.torque_error, (len(f), -1)), axis=1)
    assert np.all(err_f[off] < err_g[off]), (f[off], g[off], err_f[off], err_g[off])
    np.testing.assert_array_equal(result.saturated, reference.saturated)


def assert_within_limits(result, fmin, fmax):
    f = np.asarray(result.forces)
    assert np.all(f >= fmin - LIMIT_TOL * (1 + np.abs(fmin)))
    assert np.all(f <= fmax + LIMIT_TOL * (1 + np.abs(fmax)))
