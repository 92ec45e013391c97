"""Property: allocate agrees with the Clarabel reference over geometries, scales and batch sizes.

Independent method: :func:`allocation.solvers.reference.solve_reference` (cvxpy +
Clarabel on its own scaling, no use of the fast solvers). Data: the joint of
Eqs. 1-7 with a random separating angle, crank and shortest length, lengths in
units of 10^a (a in [-6, 6], so ``J`` from 1e-8 to 1e5) and force limits in units
of 10^b (b in [-6, 6]); or a random ``J`` ~ N(0, 1) 10^a with m = 3..5 actuators and
n = 1..2 torques; demands from 0.3 to 3 times the box's reach (saturated and not),
each norm, an optional minimum preload, batches of 1 to 5 (``batch=True``).

Agreement is judged in the units of the data (forces over 10^b, torques over
10^(a+b)), with the tolerance and the tie escape of :func:`tests.allocation.cases.assert_agree`.
"""

import math

import numpy as np
from hypothesis import given, settings, strategies as st

from allocation import JointGeometry, Preload, allocate, build_problem
from allocation.solvers.reference import solve_reference
from tests.allocation.cases import ERROR_ROUNDOFF, REFERENCE_TOL, norm_of

seeds = st.integers(0, 2**32 - 1)
exponents = st.floats(-6.0, 6.0)
norms = st.sampled_from(["2", "inf", "1"])


def _check(J, tau, kw, force_unit, torque_unit):
    """allocate against solve_reference (forces and its own saturated verdict), in the units of the data.

    The comparison is that of tests.allocation.cases.assert_agree on forces / force_unit and
    torque errors / torque_unit.
    """
    fast = allocate(J, tau, batch=True, **kw)
    problem = build_problem(J, tau, batch=True, **kw)
    reference = solve_reference(problem)
    g, short = reference.forces, reference.saturated
    f, g = fast.forces / force_unit, g / force_unit
    scale = 1.0 + np.max(np.abs(g))
    off = np.max(np.abs(f - g), axis=1) > REFERENCE_TOL * scale
    if np.any(off):
        error = lambda x: np.linalg.norm(np.einsum("kij,ki->kj", problem.J, x * force_unit) - problem.tau,  # noqa
                                         axis=1)[off] / torque_unit
        err_f, err_g = error(f), error(g)
        norm_f, norm_g = norm_of(f[off], fast.norm), norm_of(g[off], fast.norm)
        assert np.all((err_f <= err_g + ERROR_ROUNDOFF * scale) & (norm_f < norm_g)), (f[off], g[off])
    np.testing.assert_array_equal(fast.saturated, short)


def _reach(J, fmax):
    """Largest |J^T f| per torque axis over the box |f| <= fmax (sum of |j_i| fmax_i)."""
    return np.einsum("kij,ki->kj", np.abs(J), fmax)


@settings(max_examples=20, deadline=None)
@given(seed=seeds, length_exp=exponents, force_exp=exponents, size=st.integers(1, 5), norm=norms,
       demand=st.sampled_from([0.3, 0.9, 3.0]), preload=st.booleans())
def test_joint_geometries_at_every_scale(seed, length_exp, force_exp, size, norm, demand, preload):
    rng = np.random.default_rng(seed)
    unit_l, unit_f = 10.0**length_exp, 10.0**force_exp
    crank = rng.uniform(0.02, 0.1)
    geom = JointGeometry(psi=rng.uniform(0.3, math.pi - 0.3), crank=crank * unit_l,
                         min_length=rng.uniform(2.0, 6.0) * crank * unit_l)
    low, high = geom.angle_range
    J = geom.jacobian(rng.uniform(low + 0.05, high - 0.05, size))
    fmax = rng.uniform(0.5, 1.5, (size, 2)) * unit_f
    tau = demand * rng.choice([-1.0, 1.0], size) * _reach(J[:, :, None], fmax)[:, 0]
    kw = dict(norm=norm, fmin=-fmax, fmax=fmax, preload=0.2 * unit_f if preload else None)
    _check(J, tau, kw, unit_f, unit_l * unit_f)


@settings(max_examples=15, deadline=None)
@given(seed=seeds, length_exp=exponents, force_exp=exponents, size=st.integers(1, 5), norm=norms,
       m=st.integers(3, 5), n=st.integers(1, 2), demand=st.sampled_from([0.3, 1.0, 3.0]),
       preload=st.booleans())
def test_random_jacobians_at_every_scale(seed, length_exp, force_exp, size, norm, m, n, demand, preload):
    rng = np.random.default_rng(seed)
    unit_l, unit_f = 10.0**length_exp, 10.0**force_exp
    J = rng.normal(size=(size, m, n)) * unit_l
    fmax = rng.uniform(0.5, 1.5, (size, m)) * unit_f
    tau = demand * rng.uniform(-0.7, 0.7, (size, n)) * _reach(J, fmax)
    kw = dict(norm=norm, fmin=-fmax, fmax=fmax)
    if preload and m == n + 1:
        kw["preload"] = 0.1 * unit_f
    elif preload:  # a direction of null(J^T) per sample (m > n + 1 needs one)
        _, _, vt = np.linalg.svd(np.transpose(J, (0, 2, 1)))
        kw["preload"] = Preload(0.1 * unit_f, direction=vt[:, -1, :])
    _check(J, tau, kw, unit_f, unit_l * unit_f)
