"""One way to call Clarabel for every convex program of ``hinfdesign``: through cvxpy, or directly for a min-max of norms.

Tight tolerances (the designs are certified independently afterwards, but a
loose interior point wastes the cutting planes), cvxpy's "Solution may be
inaccurate" warning silenced (the status is returned and recorded instead),
and a cvxpy solver exception turned into :class:`~hinfdesign.errors.SolverError`
with status ``"exception"``. The status returned is judged by the callers through
:mod:`hinfdesign.solver_status`.
"""

from __future__ import annotations

import functools
import warnings
from dataclasses import dataclass

import numpy as np

from hinfdesign.errors import SolverError

__all__ = ["CLARABEL_TOLERANCE", "solve_with_clarabel", "minimize_max_norm", "small_matrix_threads",
           "single_threaded_blas", "MaxNormSolution"]

#: Gap and feasibility tolerance used for every synthesis program.
CLARABEL_TOLERANCE = 1e-9


def small_matrix_threads():
    """A context in which BLAS runs on one thread (threadpoolctl).

    The synthesis loops factor many small dense matrices (tens of columns); the
    thread start-up of a multi-threaded BLAS costs more than the work there, by
    a factor of about 30 for the Youla SOCP's SVD on a loaded 2-core machine.
    Entering it costs about 2 ms, so it wraps whole routines, not single products.
    """
    from threadpoolctl import threadpool_limits
    return threadpool_limits(limits=1, user_api="blas")


def single_threaded_blas(function):
    """Decorator: run ``function`` inside :func:`small_matrix_threads`, so that it is as fast called directly
    as through :func:`hinfdesign.synthesize`.

    For the public routines whose work is small dense algebra (each synthesis, the certificate), not for
    the solves inside their loops: every entry costs the ~2 ms of threadpoolctl's library scan.
    """
    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        with small_matrix_threads():
            return function(*args, **kwargs)
    return wrapper


def solve_with_clarabel(problem, *, what: str, max_iter: int = 400) -> str:
    """Solve the cvxpy ``problem`` with Clarabel at :data:`CLARABEL_TOLERANCE` and return its status.

    Parameters
    ----------
    problem : cvxpy.Problem
        The program (solved in place: its variables hold the solution).
    what : str
        Names the program in the error message.
    max_iter : int, optional
        Clarabel's iteration limit.

    Returns
    -------
    str
        cvxpy's status string, to be judged by :mod:`hinfdesign.solver_status`.

    Raises
    ------
    SolverError
        If Clarabel raises (status ``"exception"``).
    """
    import cvxpy as cp

    settings = {"tol_gap_abs": CLARABEL_TOLERANCE, "tol_gap_rel": CLARABEL_TOLERANCE,
                "tol_feas": CLARABEL_TOLERANCE, "max_iter": max_iter}
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="Solution may be inaccurate")
            problem.solve(solver=cp.CLARABEL, **settings)
    except cp.error.SolverError as exc:
        raise SolverError(f"Clarabel failed on {what}: {exc}", solver="CLARABEL", status="exception") from None
    return str(problem.status)


@dataclass(frozen=True)
class MaxNormSolution:
    """Minimiser ``x`` of a min-max of norms, the optimal value ``t`` and the status in cvxpy's words."""

    x: np.ndarray
    t: float
    status: str


def minimize_max_norm(p0, blocks, *, what: str, max_iter: int = 400,
                      tolerance: float = CLARABEL_TOLERANCE) -> MaxNormSolution:
    """min over z of max_k ||p0[k] + blocks[k] @ z||_2, straight to Clarabel's second-order cones.

    Clarabel (Goulart and Chen 2024) solves min q^T x s.t. b - A x in K; with x = (t, z)
    and one cone (t, p0[k] + blocks[k] z) in SOC(1 + rows) per k the program is built in
    one sparse matrix, without cvxpy's per-call canonicalisation (the cost that dominates
    a cutting-plane loop of small programs). ``p0`` has shape (K, R), ``blocks`` (K, R, m);
    ``tolerance`` is Clarabel's gap and feasibility tolerance.

    Returns
    -------
    MaxNormSolution
        ``status`` in cvxpy's words ("optimal", "optimal_inaccurate", or Clarabel's own).

    Raises
    ------
    SolverError
        If Clarabel raises.
    """
    import clarabel
    import scipy.sparse

    p0, blocks = np.asarray(p0, dtype=float), np.asarray(blocks, dtype=float)
    k, r, m = blocks.shape
    # A = -[e_t, blocks] per cone, built column by column in CSC form (the blocks are dense)
    rows_z = (np.arange(k)[:, None] * (1 + r) + 1 + np.arange(r)[None, :]).ravel()
    indices = np.concatenate([np.arange(k) * (1 + r), np.tile(rows_z, m)])
    data = np.concatenate([-np.ones(k), -blocks.reshape(k * r, m).T.ravel()])
    indptr = np.concatenate([[0], k + k * r * np.arange(m + 1)])
    a = scipy.sparse.csc_matrix((data, indices, indptr), shape=(k * (1 + r), 1 + m))
    b = np.zeros((k, 1 + r))
    b[:, 1:] = p0
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.max_iter = max_iter
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = tolerance
    q = np.zeros(1 + m)
    q[0] = 1.0
    try:
        solver = clarabel.DefaultSolver(scipy.sparse.csc_matrix((1 + m, 1 + m)), q,
                                        a, b.ravel(),
                                        [clarabel.SecondOrderConeT(1 + r)] * k, settings)
        solution = solver.solve()
    except Exception as exc:  # Clarabel raises plain exceptions (PanicException) on bad data
        raise SolverError(f"Clarabel failed on {what}: {exc}", solver="CLARABEL", status="exception") from None
    name = str(solution.status)
    status = {"Solved": "optimal", "AlmostSolved": "optimal_inaccurate"}.get(name, name)
    x = np.asarray(solution.x, dtype=float)
    return MaxNormSolution(x=x[1:], t=float(x[0]), status=status)
