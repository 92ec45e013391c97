"""One call of DAQP (Arnstrom, Bemporad and Axehill, IEEE TAC 2022): settings, exit flags, failure.

Every stage of :mod:`allocation.dense_solver` calls DAQP through
:func:`call_daqp`, which asks the accuracy of ``DAQP_SETTINGS`` and maps
DAQP's exit flags (``daqp/include/constants.h``) to the package's errors:
only "optimal" is accepted, except the flags of ``STEP1_DEFERRED`` where
the caller allows them (step 1, which step 2 settles). Anything else raises
:class:`~hinfdesign.errors.SolverError` carrying the flag.
"""

from __future__ import annotations

import numpy as np

from hinfdesign.errors import SolverError

__all__ = ["call_daqp", "DAQP_SETTINGS", "DAQP_STATUS", "STEP1_DEFERRED", "NO_BOUND"]

NO_BOUND = 1e30  # DAQP's "no bound"
# Accuracy asked of DAQP: forces are exact solutions of the final active set
# up to primal_tol (N for forces of order 1e2 .. 1e3); eta_prox is the step
# at which its proximal iterations on singular Hessians stop (DAQP's default
# 1e-6 stopped the least-error stage early, torque errors of 1e-5 were seen).
DAQP_SETTINGS = {"primal_tol": 1e-10, "iter_limit": 2000, "eta_prox": 1e-12}

# DAQP's exit flags (daqp/include/constants.h): only 1 is accepted.
DAQP_STATUS = {1: "optimal", 2: "soft optimal", 3: "no freedom", 4: "optimal inexact", -1: "infeasible",
               -2: "cycling", -3: "unbounded", -4: "iteration limit", -5: "nonconvex",
               -6: "overdetermined initial active set", -7: "time limit", -8: "unsupported"}

# Exit flags of step 1 that hand the sample to step 2 rather than raise: infeasible (the torque is out
# of reach), overdetermined (more equalities than forces), and unbounded, cycling or the iteration limit,
# which a bounded problem can only reach through round-off on a thin feasible set (a torque within
# ~1e-9 of a box vertex's, seen 1 in 6000 samples). Step 2 solves the same problem and raises on failure.
STEP1_DEFERRED = (-1, -6, -3, -2, -4)


def call_daqp(solve, H, c, A, upper, lower, sense, *, allow_infeasible=False, stage="least norm"):
    """``(x, flag, lam)`` of ``solve = daqp.solve`` on one problem; ``lam`` is None unless optimal.

    Raises
    ------
    SolverError
        On any flag but optimal, or but those of ``STEP1_DEFERRED`` with ``allow_infeasible``.
    """
    x, _, flag, info = solve(H, c, A, upper, lower, sense, **DAQP_SETTINGS)
    if flag == 1:
        return np.asarray(x), flag, np.asarray(info["lam"])
    if flag in STEP1_DEFERRED and allow_infeasible:
        return np.asarray(x), flag, None
    raise SolverError(f"DAQP did not solve an allocation ({stage})", solver="daqp",
                      status=DAQP_STATUS.get(flag, f"exit flag {flag}"))
