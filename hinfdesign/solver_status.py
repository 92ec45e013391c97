"""The one table that judges a solver's status: accepted, accepted with a note, or failed.

Every convex or quadratic program of the project reads its solver's status
through this table: the synthesis SOCPs and LMIs and the robust designs
(Clarabel through cvxpy, whose status strings are cvxpy's ``cvxpy.settings``
constants), the allocation reference (the same), and the allocation QPs solved
by DAQP, whose integer exit flags (``daqp/include/constants.h``) are named by
:data:`DAQP_FLAGS` first.

The table says what a status means; each program states its policy on top of
it: a strict program accepts only :data:`ACCEPTED`, a lenient one also
:data:`NOTED` (and records or checks the note), and a program that can use
"no feasible point" as an answer asks :func:`is_infeasible` before failing.
This module imports nothing, so the light :mod:`allocation` package can use it.
"""

from __future__ import annotations

__all__ = ["ACCEPTED", "NOTED", "FAILED", "STATUS_TABLE", "DAQP_FLAGS", "INFEASIBLE_STATUSES",
           "SYNTHESIS_STATUSES", "verdict", "is_accepted", "is_infeasible", "daqp_status", "synthesis_status"]

#: The solver found a solution to its full accuracy.
ACCEPTED = "accepted"
#: The solver found a solution to a reduced accuracy: usable, with a note (or an independent check).
NOTED = "accepted with note"
#: No usable solution.
FAILED = "failed"

#: DAQP's exit flags by name (daqp/include/constants.h).
DAQP_FLAGS = {1: "optimal", 2: "soft optimal", 3: "no freedom", 4: "optimal inexact", -1: "infeasible",
              -2: "cycling", -3: "unbounded", -4: "iteration limit", -5: "nonconvex",
              -6: "overdetermined initial active set", -7: "time limit", -8: "unsupported"}

#: Every status the project's programs meet, with its verdict. cvxpy's statuses (``cvxpy.settings``:
#: OPTIMAL, OPTIMAL_INACCURATE, INFEASIBLE, ...), the project's own ``"exception"`` (the solver raised;
#: see :func:`hinfdesign._convex.solve_with_clarabel`) and DAQP's flags by their :data:`DAQP_FLAGS` names.
#: "soft optimal" is failed because the allocation QPs have no soft constraints to relax.
STATUS_TABLE = {
    # cvxpy (Clarabel, and any other conic solver behind cvxpy)
    "optimal": ACCEPTED,
    "optimal_inaccurate": NOTED,
    "infeasible": FAILED,
    "infeasible_inaccurate": FAILED,
    "unbounded": FAILED,
    "unbounded_inaccurate": FAILED,
    "infeasible_or_unbounded": FAILED,
    "user_limit": FAILED,
    "solver_error": FAILED,
    "exception": FAILED,
    # DAQP ("optimal", "infeasible" and "unbounded" are shared with cvxpy above)
    "optimal inexact": NOTED,
    "soft optimal": FAILED,
    "no freedom": FAILED,
    "cycling": FAILED,
    "iteration limit": FAILED,
    "nonconvex": FAILED,
    "overdetermined initial active set": FAILED,
    "time limit": FAILED,
    "unsupported": FAILED,
}

#: Statuses that certify (to the solver's accuracy) that the program has no feasible point.
INFEASIBLE_STATUSES = frozenset({"infeasible", "infeasible_inaccurate"})


#: The statuses a synthesis result reports, cvxpy's names for every method: a closed form or a Riccati
#: solution that met its own checks is "optimal" (:func:`synthesis_status`).
SYNTHESIS_STATUSES = ("optimal", "optimal_inaccurate", "infeasible", "infeasible_inaccurate", "unbounded",
                      "unbounded_inaccurate", "infeasible_or_unbounded", "user_limit", "solver_error")
_SYNTHESIS_ALIASES = {"ok": "optimal", "exact": "optimal", "exception": "solver_error"}


def synthesis_status(status) -> str:
    """``status`` in the one vocabulary of synthesis results (:data:`SYNTHESIS_STATUSES`).

    Parameters
    ----------
    status : str
        A solver's status: one of :data:`SYNTHESIS_STATUSES`, or "ok" / "exact" (a Riccati or closed-form
        solution that met its own checks, "optimal") or "exception" ("solver_error").

    Returns
    -------
    str
        A member of :data:`SYNTHESIS_STATUSES`; an unknown status is "solver_error".
    """
    status = _SYNTHESIS_ALIASES.get(str(status), str(status))
    return status if status in SYNTHESIS_STATUSES else "solver_error"


def verdict(status) -> str:
    """The verdict of :data:`STATUS_TABLE` on ``status``.

    Parameters
    ----------
    status : str
        A solver status (cvxpy's ``problem.status``, a :data:`DAQP_FLAGS` name or ``"exception"``).

    Returns
    -------
    str
        :data:`ACCEPTED`, :data:`NOTED` or :data:`FAILED`; a status the table does not know is failed.
    """
    return STATUS_TABLE.get(str(status), FAILED)


def is_accepted(status, *, strict: bool = False) -> bool:
    """Whether a program may use the solution that came with ``status``.

    Parameters
    ----------
    status : str
        A solver status (see :func:`verdict`).
    strict : bool, optional
        Accept only :data:`ACCEPTED`; by default :data:`NOTED` is accepted too.

    Returns
    -------
    bool
    """
    v = verdict(status)
    return v == ACCEPTED or (v == NOTED and not strict)


def is_infeasible(status) -> bool:
    """Whether ``status`` says the program has no feasible point (:data:`INFEASIBLE_STATUSES`).

    Parameters
    ----------
    status : str
        A solver status (see :func:`verdict`).

    Returns
    -------
    bool
    """
    return str(status) in INFEASIBLE_STATUSES


def daqp_status(flag: int) -> str:
    """The name of DAQP's exit ``flag`` (:data:`DAQP_FLAGS`), or ``"exit flag N"`` for an unknown one.

    Parameters
    ----------
    flag : int
        The exit flag returned by ``daqp.solve``.

    Returns
    -------
    str
        A key of :data:`STATUS_TABLE`, or a name :func:`verdict` judges failed.
    """
    return DAQP_FLAGS.get(flag, f"exit flag {flag}")
