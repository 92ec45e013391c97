"""Bad input to allocation.allocate (issue 3, "Bad input") and visible solver failures."""

import numpy as np
import pytest

from allocation import allocate
from hinfdesign.errors import InvalidArgumentError, SolverError

J2 = np.array([0.03, -0.04])


@pytest.mark.parametrize("kwargs, name", [
    ({"J": np.ones((3, 2)), "tau": np.ones(4)}, "tau"),                     # mismatched shapes
    ({"J": [[0.0, 0.0], [0.03, 0.04]], "tau": [1.0, 2.0], "batch": True}, "J"),  # an all-zero J sample
    ({"J": [[0.01, 0.0], [0.03, 0.04]], "tau": [1.0, 2.0]}, "batch"),       # (2, 2) with (2,): ambiguous
    ({"J": np.ones((3, 2)), "tau": np.ones(3), "batch": False}, "tau"),     # a batch's shapes, batch=False
    ({"J": np.ones((3, 2)), "tau": np.ones(2), "batch": True}, "tau"),      # one problem's shapes, batch=True
    ({"batch": "yes"}, "batch"),
    ({"J": [0.03 + 0.01j, -0.04]}, "J"),                                     # complex: imaginary part dropped
    ({"J": np.array([0.03, -0.04], dtype=complex)}, "J"),
    ({"tau": 1.0 + 2.0j}, "tau"),
    ({"fmax": [510.0 + 1j, 510.0]}, "fmax"),
    ({"J": [[1.0, 2.0], [2.0, 4.0], [3.0, 6.0]], "tau": [1.0, 1.0]}, "J"),  # rank-deficient J^T, n = 2
    ({"fmin": 5.0, "fmax": 1.0}, "fmin"),
    ({"J": [np.nan, 0.04]}, "J"),
    ({"tau": np.nan}, "tau"),
    ({"fmax": [np.nan, 1.0]}, "fmax"),
    ({"weights": [1.0, -1.0]}, "weights"),
    ({"weights": [1.0, 0.0]}, "weights"),
    ({"rate_limit": 10.0}, "rate_limit"),                                   # without previous and dt
    ({"rate_limit": 10.0, "previous": [0.0, 0.0], "dt": -1e-3}, "dt"),
    ({"norm": "3"}, "norm"),
])
def test_bad_input_names_the_argument(kwargs, name):
    args = {"J": J2, "tau": 1.0, **kwargs}
    with pytest.raises(InvalidArgumentError) as err:
        allocate(args.pop("J"), args.pop("tau"), **args)
    assert err.value.name == name


def test_rate_limit_tightens_the_box():
    # box [max(fmin, prev - rate dt), min(fmax, prev + rate dt)] (allocation.problem._rate_box)
    prev, rate, dt = np.array([10.0, -10.0]), 1000.0, 1e-3
    res = allocate(J2, 5.0, fmin=-510, fmax=510, previous=prev, rate_limit=rate, dt=dt)
    ref = allocate(J2, 5.0, fmin=prev - rate * dt, fmax=prev + rate * dt, method="cvxpy")
    assert np.all(np.abs(res.forces - prev) <= rate * dt * (1 + 1e-9))
    np.testing.assert_allclose(res.forces, ref.forces, rtol=1e-6, atol=1e-6)
    assert res.saturated and ref.saturated


def test_str_is_readable():
    res = allocate(J2, 100.0, fmin=-510, fmax=510)
    text = str(res)
    assert text.startswith("AllocationResult(2-norm by nullspace") and "saturated" in text
    batch = allocate(np.tile(J2, (3, 1)), [1.0, 2.0, 100.0], fmin=-510, fmax=510)
    assert "3 allocations" in str(batch) and "1 saturated" in str(batch)


def test_daqp_failure_reported_with_its_status_and_answered_by_clarabel(monkeypatch):
    import daqp

    from allocation import build_problem
    from allocation.solvers.dense import solve_dense

    J, tau = np.array([[0.03, -0.04, 0.02]]), [1.0]
    reference = allocate(J, tau, fmin=-510, fmax=510, method="cvxpy")
    monkeypatch.setattr(daqp, "solve", lambda *a, **k: (np.zeros(2), 0.0, -4, {}))
    with pytest.raises(SolverError) as err:
        solve_dense(build_problem(J, tau, fmin=-510, fmax=510))
    assert err.value.solver == "daqp" and err.value.status == "iteration limit"
    res = allocate(J, tau, fmin=-510, fmax=510, method="daqp")    # the ladder falls back to the reference
    assert res.method == "daqp+clarabel"
    np.testing.assert_array_equal(res.forces, reference.forces)


def test_clarabel_failure_reported_with_its_status(monkeypatch):
    import cvxpy as cp

    def fail(self, *a, **k):
        self._status = "optimal_inaccurate"  # what Clarabel reports when it stops at its reduced tolerances
        return None

    monkeypatch.setattr(cp.Problem, "solve", fail)
    monkeypatch.setattr(cp.Problem, "status", property(lambda self: self._status))
    with pytest.raises(SolverError) as err:
        allocate(J2, 1.0, fmin=-510, fmax=510, method="cvxpy")
    assert err.value.solver == "clarabel" and err.value.status == "optimal_inaccurate"
