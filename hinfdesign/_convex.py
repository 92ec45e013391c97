"""One way to call Clarabel through cvxpy for every convex program of ``hinfdesign``.

Tight tolerances (the designs are certified independently afterwards, but a
loose interior point wastes the cutting planes), cvxpy's "Solution may be
inaccurate" warning silenced (the status is returned and recorded instead),
and a cvxpy solver exception turned into :class:`~hinfdesign.errors.SolverError`
with status ``"exception"``. The status returned is judged by the callers through
:mod:`hinfdesign.solver_status`.
"""

from __future__ import annotations

import warnings

from hinfdesign.errors import SolverError

__all__ = ["CLARABEL_TOLERANCE", "solve_with_clarabel"]

#: Gap and feasibility tolerance used for every synthesis program.
CLARABEL_TOLERANCE = 1e-9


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
