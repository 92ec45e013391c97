"""Every fast solver against the Clarabel reference (issue 3, Verification).

The reference (allocation.solvers.reference) is independent of the fast paths:
a generic conic formulation solved by an interior-point method.
"""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from allocation import allocate
from allocation.problem import Preload

from tests.allocation.cases import assert_agree, assert_within_limits, random_instance

seeds = st.integers(0, 2**32 - 1)
norms = st.sampled_from(["2", "inf", "1"])


@settings(max_examples=25, deadline=None)
@given(seed=seeds, n=st.integers(1, 3), norm=norms, demand=st.sampled_from([0.3, 3.0]),
       preload=st.sampled_from([None, 0.2, "exact"]))
def test_nullspace_solver_equals_reference(seed, n, norm, demand, preload):
    J, tau, kw = random_instance(seed, n + 1, n, demand=demand)
    pre = Preload(0.2, exact=True) if preload == "exact" else preload
    ref = allocate(J, tau, norm=norm, preload=pre, method="cvxpy", **kw)
    fast = allocate(J, tau, norm=norm, preload=pre, method="nullspace", **kw)
    assert fast.method.startswith("nullspace")
    assert_agree(fast, ref)
    assert_within_limits(fast, kw["fmin"], kw["fmax"])


@settings(max_examples=30, deadline=None)
@given(seed=seeds, m=st.integers(2, 8), n=st.integers(1, 3), norm=norms, demand=st.sampled_from([0.3, 3.0]),
       limits=st.booleans())
def test_dense_solver_equals_reference(seed, m, n, norm, demand, limits):
    if m < n + 1:
        m = n + 1
    J, tau, kw = random_instance(seed, m, n, demand=demand, limits=limits)
    ref = allocate(J, tau, norm=norm, method="cvxpy", **kw)
    fast = allocate(J, tau, norm=norm, method="daqp", **kw)
    assert fast.method == "daqp"
    assert_agree(fast, ref)
    if limits:
        assert_within_limits(fast, kw["fmin"], kw["fmax"])


@settings(max_examples=15, deadline=None)
@given(seed=seeds, m=st.integers(2, 6), n=st.integers(1, 3), norm=norms)
def test_weighted_and_prioritised_equal_reference(seed, m, n, norm):
    m = max(m, n + 1)
    J, tau, kw = random_instance(seed, m, n, demand=3.0)
    rng = np.random.default_rng(seed + 1)
    kw.update(weights=rng.uniform(0.2, 5.0, size=m), priority=rng.uniform(0.2, 5.0, size=n))
    ref = allocate(J, tau, norm=norm, method="cvxpy", **kw)
    for method in (["nullspace", "daqp"] if m == n + 1 else ["daqp"]):
        assert_agree(allocate(J, tau, norm=norm, method=method, **kw), ref, weights=kw["weights"])


@settings(max_examples=15, deadline=None)
@given(seed=seeds, m=st.integers(2, 8), n=st.integers(1, 3), norm=norms)
def test_closed_forms_equal_reference_without_limits(seed, m, n, norm):
    m = max(m, n + 1)
    if norm != "2":
        n = 1
    J, tau, _ = random_instance(seed, m, n, limits=False)
    closed = allocate(J, tau, norm=norm)
    assert closed.method == "closed_form"
    assert_agree(closed, allocate(J, tau, norm=norm, method="cvxpy"))


def test_inf_norm_capacity_of_paper_joint():
    # Sec. 3.2: the inf-norm maximises torque under limits; the largest attainable
    # torque with |f_i| <= fmax is fmax (|j1| + |j2|) (Eq. 9 at ||f||_inf = fmax).
    from allocation.kinematics import ACTUATOR_FORCE_LIMIT_N as FMAX, DEFAULT_GEOMETRY

    gamma = np.linspace(-1.4, 3.0, 7)
    J = DEFAULT_GEOMETRY.jacobian(gamma)
    capacity = FMAX * np.sum(np.abs(J), axis=1)
    for method in ("nullspace", "cvxpy"):
        res = allocate(J, 10 * capacity, norm="inf", fmin=-FMAX, fmax=FMAX, method=method)
        assert np.all(res.saturated)
        np.testing.assert_allclose(res.torque, capacity, rtol=1e-7)
        # just below capacity it is attainable, with equal magnitudes (Eq. 9)
        below = allocate(J, capacity * (1 - 1e-6), norm="inf", fmin=-FMAX, fmax=FMAX, method=method)
        assert not np.any(below.saturated)


def test_saturated_forces_minimise_error_then_norm():
    # m = 2, tau beyond the box: the answer is the box vertex maximising J^T f (nullspace_solver docstring)
    J = np.array([0.03, -0.04])
    res = allocate(J, 100.0, fmin=-510, fmax=510)
    np.testing.assert_allclose(res.forces, [510, -510])
    assert res.saturated and res.torque == pytest.approx(510 * 0.07)
    np.testing.assert_array_equal(res.active, [1, -1])


def test_zero_entry_saturated_prefers_least_norm():
    # j1 = 0 (gamma = 0 of the paper's joint): f1 does not act, so the least norm sets it to 0
    J = np.array([0.0, 0.05])
    for method in ("nullspace", "daqp", "cvxpy"):
        res = allocate(J, 100.0, fmin=-510, fmax=510, method=method)
        np.testing.assert_allclose(res.forces, [0.0, 510.0], atol=1e-5)


def test_two_actuators_saturated_with_a_zero_entry_is_finite():
    # j_i = 0 with tau beyond the box: f_i = 0 works nothing, so the other force takes its limit
    # (test_zero_entry_saturated_prefers_least_norm, batched; round-off once made this NaN)
    rng = np.random.default_rng(3)
    J = rng.normal(size=(500, 2))
    J[::2, 0] = 0.0
    J[1::2, 1] = 0.0
    res = allocate(J, 10.0 * rng.normal(size=500), fmin=-1.0, fmax=1.0, method="nullspace")
    assert np.all(np.isfinite(res.forces))
    np.testing.assert_allclose(res.forces[J == 0.0], 0.0, atol=1e-12)
    np.testing.assert_allclose(np.abs(res.forces[(J != 0.0) & res.saturated[:, None]]), 1.0)


def _nullspace_directions(J, seed):
    """Unit vectors in null(J^T), one per sample: a random combination of the last right singular vectors."""
    n = J.shape[2]
    _, _, vt = np.linalg.svd(np.transpose(J, (0, 2, 1)))
    c = np.random.default_rng(seed).normal(size=(len(J), J.shape[1] - n))
    d = np.einsum("kr,krm->km", c, vt[:, n:, :])
    return d / np.linalg.norm(d, axis=1)[:, None]


@settings(max_examples=15, deadline=None)
@given(seed=seeds, m=st.integers(3, 8), n=st.integers(1, 3), norm=norms, exact=st.booleans(),
       demand=st.sampled_from([0.3, 3.0]))
def test_dense_solver_with_a_preload_equals_reference(seed, m, n, norm, exact, demand):
    m = max(m, n + 1)
    J, tau, kw = random_instance(seed, m, n, demand=demand)
    pre = Preload(0.2, exact=exact, direction=_nullspace_directions(J, seed))
    ref = allocate(J, tau, norm=norm, preload=pre, method="cvxpy", **kw)
    fast = allocate(J, tau, norm=norm, preload=pre, method="daqp", **kw)
    assert_agree(fast, ref)
    assert_within_limits(fast, kw["fmin"], kw["fmax"])


def test_saturated_face_at_a_vertex_is_solved():
    # Found by fuzzing against the reference (m = 8, n = 2, weighted 1-norm, minimum preload, saturated):
    # the former band stage, J^T f = tau* beside the bounds implying it, was reported infeasible by DAQP.
    # The face now keeps only the independent rows (allocation.solvers.dense, step 2).
    J = np.array([[0.8580714037117617, -1.5353148112461295], [-0.36547308196786216, -0.08506939336051071],
                  [0.2141310107163609, 2.316202658261127], [-2.375816451864014, -1.0942082555631405],
                  [-0.8537335120760577, 1.639883023966327], [0.7283648593278856, -1.1873363222918252],
                  [-1.5389798093599907, 0.6115504472709088], [-0.432778008034772, -0.4447642688219699]])
    tau = np.array([5.254819354799052, 3.9505234475261393])
    kw = {"fmin": -np.array([1.3777042707259257, 1.117151683375806, 1.328940071620258, 1.4251867269903138,
                             0.6505041832964741, 0.8252509425678389, 0.7750185512410146, 0.7662653350800869]),
          "fmax": np.array([1.2842947750586653, 1.195547327638514, 0.6096540115842506, 1.355513336232093,
                            1.3771537335332757, 1.088233917597571, 1.0636860409139208, 0.5195490190409019]),
          "weights": np.array([0.9309607263269553, 2.475234865690825, 2.514887739872815, 0.2646382826930365,
                               2.7174570709731847, 0.6061130806428261, 0.27618019801402627, 1.7204532735195694]),
          "preload": Preload(0.2, direction=[-0.13470854540541913, 0.34182071648592716, 0.0817339174660067,
                                             -0.25835043635780164, -0.20032102610698235, 0.01813338562931018,
                                             0.13278755647013651, 0.8564443683141082])}
    ref = allocate(J, tau, norm="1", method="cvxpy", **kw)
    fast = allocate(J, tau, norm="1", method="daqp", **kw)
    assert fast.saturated and ref.saturated
    assert_agree(fast, ref, weights=kw["weights"])


@pytest.mark.parametrize("n", [2, 3])
def test_nullspace_leaves_saturated_samples_finite_with_zero_entries(n):
    # Saturated samples with n >= 2 are left to DAQP (allocation.solvers.nullspace docstring); their placeholder
    # forces were NaN where a zero entry or row of J made a nullspace component 0 (an empty interval times 0).
    from allocation import build_problem
    from allocation.solvers.nullspace import solve_nullspace

    rng = np.random.default_rng(5)
    J = rng.normal(size=(40, n + 1, n))
    J[::4, 0, 0] = 0.0
    J[1::4, 1, :] = 0.0
    tau = 3.0 * rng.normal(size=(40, n))
    sol = solve_nullspace(build_problem(J, tau, norm="inf", fmin=-1.0, fmax=1.0))
    assert not np.all(sol.solved)
    assert np.all(np.isfinite(sol.forces))
    ref = allocate(J[:12], tau[:12], norm="inf", fmin=-1.0, fmax=1.0, method="cvxpy")
    assert_agree(allocate(J[:12], tau[:12], norm="inf", fmin=-1.0, fmax=1.0, method="nullspace"), ref)


def test_exact_preload_saturated_with_a_zero_entry_is_finite():
    # Found by fuzzing against the reference: j1 = 0, an exact preload (f1 = -0.2 along n = [-1, 0], Eq. 10)
    # and tau beyond reach. f2 = tau* / j2 sits on its bound up to one ulp, and its zero nullspace
    # component emptied the interval: NaN forces marked solved. Expected: f1 from the preload, f2 at the
    # bound that brings j2 f2 closest to tau (allocation.solvers.nullspace docstring).
    kw = {"fmin": [-0.8451540937672488, -1.0848033038911955], "fmax": [0.7015246011193434, 1.1669547198585377],
          "preload": Preload(0.2, exact=True)}
    J, tau = [0.0, -0.42891343145818034], -1.5993148535298336
    for method in ("nullspace", "daqp", "cvxpy"):
        res = allocate(J, tau, method=method, **kw)
        assert res.saturated
        np.testing.assert_allclose(res.forces, [-0.2, 1.1669547198585377], rtol=1e-9)


@pytest.mark.parametrize("tau, saturated", [(1.0, False), (5.0, True)])
def test_locked_actuator_with_an_exact_preload(tau, saturated):
    # fmin = fmax locks f1 = 100; the exact preload d^T f = -110 along d = [j2, -j1] / ||J|| = [-0.8, -0.6]
    # then fixes f2 = (110 - 80) / 0.6 = 50, so J^T f = 3 - 2 = 1 N m is the only torque. Three equalities
    # on two forces: DAQP refused them ("overdetermined initial active set") when tau != 1.
    kw = {"fmin": [100.0, -510.0], "fmax": [100.0, 510.0], "preload": Preload(-110.0, exact=True, direction=[-0.8, -0.6])}
    # DAQP's proximal iterations on the singular least-error Hessian (saturated) stop within ~1e-10
    # relative of the point in the unit-scaled problem (allocation.scaling); measured 3e-10
    for method, rtol in (("nullspace", 1e-12), ("daqp", 1e-9)):
        res = allocate([0.03, -0.04], tau, method=method, **kw)
        np.testing.assert_allclose(res.forces, [100.0, 50.0], rtol=rtol)
        assert res.saturated == saturated and res.preload_met


def test_preload_beyond_reach_takes_the_box_vertex():
    # F = 10 exceeds max d^T f over the box [0.1, 1]^4, so it is relaxed to that maximum (allocation.problem,
    # item 2), attained only at f_i = fmax_i where d_i > 0 and fmin_i where d_i < 0. Found by a search over
    # random directions: the row d^T f = max beside the box was reported infeasible by DAQP.
    J = np.array([-1.5771991506827037, 0.3729515417619218, -1.1437400921015901, -1.7159459517583207])
    d = np.array([-0.7460611218043447, -0.1417087725780114, 0.00651994029289791, 0.6505912055085384])
    d = d - J * (J @ d) / (J @ J)  # back into null(J^T) after the 17 printed digits
    vertex = np.where(d > 0, 1.0, 0.1)
    for exact in (False, True):
        res = allocate(J, 0.28245182528524887, fmin=0.1, fmax=1.0, preload=Preload(10.0, exact=exact, direction=d),
                       method="daqp")
        np.testing.assert_allclose(res.forces, vertex, rtol=1e-12)
        assert res.saturated and not res.preload_met


def test_torque_a_hair_inside_a_vertex_is_solved():
    # Found by fuzzing (tests/allocation/fuzz_reference.py --kind hard): tau = (1 - 1e-9) x the torque of the
    # box vertex f_i = fmax_i (j_i > 0), fmin_i (j_i < 0), with j3 = 0 and f4 locked. The 1-norm LP's feasible
    # set is a sliver and DAQP's step 1 ended "unbounded"; step 2 (allocation.solvers.dense) settles it.
    # The optimum is that vertex with f3 = 0, f1 moved inwards by 3e-10 / |j1| (it lowers |f1| too).
    J = np.array([-0.741158656286172, 0.01198115883550411, 0.0, 0.6815580362182231])
    fmin = np.array([-0.789484256132823, -1.3716747845259543, -1.4214319406055247, -0.4368465539698816])
    fmax = np.array([1.2366916486797055, 1.1321611618033973, 1.4359492131491138, -0.4368465539698816])
    res = allocate(J, 0.3009614133880746, norm="1", fmin=fmin, fmax=fmax, method="daqp")
    assert not res.saturated and abs(res.torque_error) < 1e-12
    np.testing.assert_allclose(res.forces, [fmin[0], fmax[1], 0.0, fmin[3]], atol=1e-8)


def test_preload_within_reach_of_a_one_sided_box_is_not_pinned():
    # fmin_1 = -inf: the preload's reach max d^T f = 0.8 * 510 + 0.6 * 510 is finite while min d^T f is not;
    # F = 5 is well inside it, so the answer is the unconstrained one: f = J tau / ||J||^2 + a n with
    # d^T f = 5, i.e. [16, -13] (Eq. 8 plus the preload along n = d), not the vertex [510, 510].
    kw = {"fmin": [-np.inf, -510.0], "fmax": [510.0, 510.0], "preload": Preload(5.0, direction=[0.8, 0.6])}
    for method in ("daqp", "cvxpy"):
        np.testing.assert_allclose(allocate([0.03, -0.04], 1.0, method=method, **kw).forces, [16.0, -13.0],
                                   rtol=1e-9)
