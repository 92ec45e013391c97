"""One call of DAQP (Arnstrom, Bemporad and Axehill, IEEE TAC 2022): settings, exit flags, failure.

Every stage of :mod:`allocation.solvers.dense` calls DAQP through
:func:`call_daqp`, which asks the accuracy of ``DAQP_SETTINGS`` and judges
DAQP's exit flags by :mod:`hinfdesign.solver_status` strictly: only an
accepted flag (optimal) passes, except the flags of ``STEP1_DEFERRED`` where
the caller allows them (step 1, which step 2 settles). Anything else raises
:class:`~hinfdesign.errors.SolverError` carrying the flag's name.
"""

from __future__ import annotations

import numpy as np

from hinfdesign.errors import SolverError
from hinfdesign.solver_status import daqp_status, is_accepted

__all__ = ["call_daqp", "DAQP_SETTINGS", "STEP1_DEFERRED", "NO_BOUND"]

NO_BOUND = 1e30  # DAQP's "no bound"
# Accuracy asked of DAQP: forces are exact solutions of the final active set
# up to primal_tol (N for forces of order 1e2 .. 1e3); eta_prox is the step
# at which its proximal iterations on singular Hessians stop (DAQP's default
# 1e-6 stopped the least-error stage early, torque errors of 1e-5 were seen).
DAQP_SETTINGS = {"primal_tol": 1e-10, "iter_limit": 2000, "eta_prox": 1e-12}

# Exit flags of step 1 that hand the sample to step 2 rather than raise: infeasible (the torque is out
# of reach), overdetermined (more equalities than forces), and unbounded, cycling or the iteration limit,
# which a bounded problem can only reach through round-off on a thin feasible set (a torque within
# ~1e-9 of a box vertex's, seen 1 in 6000 samples). Step 2 solves the same problem and raises on failure.
STEP1_DEFERRED = (-1, -6, -3, -2, -4)


def call_daqp(solve, H, c, A, upper, lower, sense, *, allow_infeasible=False, stage="least norm"):
    """Solve one QP with DAQP and judge its exit flag.

    Parameters
    ----------
    solve : callable
        ``daqp.solve``.
    H, c, A, upper, lower, sense
        The QP ``min 1/2 x^T H x + c^T x`` s.t. ``lower <= A x <= upper`` in DAQP's dense form
        (the first rows of ``upper``/``lower`` bound ``x`` itself).
    allow_infeasible : bool, optional
        Return instead of raising on a flag of ``STEP1_DEFERRED``.
    stage : str, optional
        The allocation stage, named in the error message.

    Returns
    -------
    x : numpy.ndarray
        The solution (meaningless unless ``flag`` is 1).
    flag : int
        DAQP's exit flag.
    lam : numpy.ndarray or None
        The constraints' multipliers if the flag is accepted, else None.

    Raises
    ------
    SolverError
        On any flag but an accepted one, or but those of ``STEP1_DEFERRED`` with ``allow_infeasible``.
    """
    x, _, flag, info = solve(H, c, A, upper, lower, sense, **DAQP_SETTINGS)
    if is_accepted(daqp_status(flag), strict=True):
        return np.asarray(x), flag, np.asarray(info["lam"])
    if flag in STEP1_DEFERRED and allow_infeasible:
        return np.asarray(x), flag, None
    raise SolverError(f"DAQP did not solve an allocation ({stage})", solver="daqp", status=daqp_status(flag))
