"""Force allocation: every solver of the ladder on the same random batch, with the Clarabel reference.

DAQP is timed on the paper's joint (``"daqp m=2"``) and on random problems
for every (m, n) of ``GRID`` (least 2-norm), and for m = 8, n = 3 with the
infinity- and 1-norm. Two cvxpy timings: ``"cvxpy re-solve m=2"``,
one compiled DPP problem (least 2-norm forces with ``J^T f = tau`` and the box, the Parameters ``J``, ``tau``)
re-solved by Clarabel per sample, as a user would call cvxpy, is the
reference of ``speedup_vs_cvxpy``; ``"cvxpy reference m=2"`` is the package's
full staged reference (:mod:`allocation.solvers.reference`), whose answers give
the disagreement column.
"""

from __future__ import annotations

__all__ = ["run", "cvxpy_resolve", "GRID"]

# (m, n) of the DAQP timings on random problems, beside the paper's joint (m = 2, n = 1).
GRID = ((2, 1), (4, 1), (4, 2), (4, 3), (8, 1), (8, 2), (8, 3))




def run(*, batch: int = 1_000_000, small: int = 200, repeats: int = 3, seed: int = 0) -> dict:
    """Time every allocation solver on the same batches (module docstring) and compare with the Clarabel reference.

    Parameters
    ----------
    batch : int
        Samples of the paper's joint for the vectorised solvers.
    small : int
        Samples for the per-sample solvers (DAQP, cvxpy).
    repeats : int
        Interleaved repetitions (medians reported).
    seed : int
        Seeds the random angles, torques and problems.

    Returns
    -------
    dict
        JSON-ready timings, speedups and the largest disagreement with the reference.

    Raises
    ------
    InvalidArgumentError
        If a count is not positive.
    """
    import numpy as np

    from allocation import ACTUATOR_FORCE_LIMIT_N as FMAX, DEFAULT_GEOMETRY, allocate, build_problem
    from allocation.solvers.reference import solve_reference
    from allocation.solvers.dense import solve_dense
    from allocation.solvers.nullspace import solve_nullspace
    from hinfdesign.validation import require_positive
    from studies.bench.timing import time_side_by_side

    for name, value in (("batch", batch), ("small", small), ("repeats", repeats)):
        require_positive(name, value)
    rng = np.random.default_rng(seed)
    low, high = DEFAULT_GEOMETRY.angle_range
    gamma = rng.uniform(low, high, size=batch)
    J = DEFAULT_GEOMETRY.jacobian(gamma)
    tau = rng.uniform(-45.0, 45.0, size=batch)   # some beyond the 25..41 N m capacity: saturated
    box = {"fmin": -FMAX, "fmax": FMAX}
    big = build_problem(J, tau, batch=True, **box)
    small_n = min(small, batch)
    small = build_problem(J[:small_n], tau[:small_n], batch=True, **box)
    grid = {}  # random J ~ N(0, 1), tau ~ N(0, 1), box [-1, 1]: some samples saturated
    for m, n in GRID:
        rng_mn = np.random.default_rng(seed + 1 + 10 * m + n)
        grid[f"daqp m={m} n={n}"] = build_problem(rng_mn.normal(size=(small_n, m, n)),
                                                  rng_mn.normal(size=(small_n, n)), fmin=-1.0, fmax=1.0)
    p8 = grid["daqp m=8 n=3"]
    for norm in ("inf", "1"):  # the LP norms on the largest problem (their tie-break stage included)
        grid[f"daqp m=8 n=3 {norm}-norm"] = build_problem(p8.J, p8.tau, norm=norm, fmin=-1.0, fmax=1.0)
    ref_n = min(small_n, 50)
    resolve = cvxpy_resolve(2, 1, FMAX)
    timings = time_side_by_side({
        "nullspace m=2 (solver)": lambda: solve_nullspace(big),
        "allocate m=2 (validation+solver)": lambda: allocate(J, tau, batch=True, **box),
        "daqp m=2": lambda: solve_dense(small),
        **{name: (lambda q=q: solve_dense(q)) for name, q in grid.items()},
        "cvxpy re-solve m=2": lambda: resolve(J[:ref_n], tau[:ref_n]),
        "cvxpy reference m=2": lambda: solve_reference(small.subset(np.arange(small_n) < ref_n)),
    }, repeats=int(repeats), items_per_call={"nullspace m=2 (solver)": batch,
                                                  "allocate m=2 (validation+solver)": batch,
                                                  "daqp m=2": small_n, **dict.fromkeys(grid, small_n),
                                                  "cvxpy re-solve m=2": ref_n, "cvxpy reference m=2": ref_n})
    ref_sub = small.subset(np.arange(small_n) < ref_n)
    ref = solve_reference(ref_sub).forces
    ref8 = solve_reference(p8.subset(np.arange(small_n) < ref_n)).forces
    scale = 1.0 + np.max(np.abs(ref))
    disagreement = {
        "nullspace m=2": float(np.max(np.abs(solve_nullspace(ref_sub).forces - ref)) / scale),
        "daqp m=2": float(np.max(np.abs(solve_dense(ref_sub) - ref)) / scale),
        "cvxpy re-solve m=2 (unsaturated)": float(np.nanmax(np.abs(resolve(J[:ref_n], tau[:ref_n]) - ref))
                                                   / scale),
        "daqp m=8 n=3": float(np.max(np.abs(solve_dense(p8.subset(np.arange(small_n) < ref_n)) - ref8))
                              / (1.0 + np.max(np.abs(ref8)))),
    }
    per_s = {name: t.items_per_s for name, t in timings.items()}
    ref_rate = per_s["cvxpy re-solve m=2"]
    return {"timings": timings,
            "allocations_per_s": per_s,
            # the public allocate (validation + solver + verdicts) over the solver alone, timed side by side
            "public_over_solver_m2": per_s["nullspace m=2 (solver)"] / per_s["allocate m=2 (validation+solver)"],
            "speedup_vs_cvxpy": {name: rate / ref_rate for name, rate in per_s.items()},
            "us_per_allocation": {name: 1e6 / rate for name, rate in per_s.items()},
            "worst_relative_disagreement_with_clarabel": disagreement,
            "saturated_fraction": float(np.mean(allocate(J[:10000], tau[:10000], batch=True, **box).saturated))}


def cvxpy_resolve(m: int, n: int, fmax: float):
    """A function ``(J (N, m[, n]), tau (N[, n])) -> forces (N, m)``: one compiled DPP problem re-solved per sample.

    ``min ||f||_2^2 s.t. J^T f = tau, |f| <= fmax`` with ``J`` and ``tau`` as
    Parameters, solved by Clarabel at its defaults. Saturated samples (no
    feasible force) are left NaN: this is a timing reference, not an allocator.

    Parameters
    ----------
    m, n : int
        Forces and joint axes.
    fmax : float
        The force bound.

    Returns
    -------
    callable
        Compiled once (outside any timing) before it is returned.
    """
    import cvxpy as cp
    import numpy as np

    from hinfdesign.solver_status import is_accepted

    f = cp.Variable(m)
    Jp, taup = cp.Parameter((m, n)), cp.Parameter(n)
    prob = cp.Problem(cp.Minimize(cp.sum_squares(f)), [Jp.T @ f == taup, cp.abs(f) <= fmax])

    def solve(J, tau):
        J, tau = np.reshape(J, (len(J), m, n)), np.reshape(tau, (len(J), n))
        out = np.full((len(J), m), np.nan)
        for k in range(len(J)):
            Jp.value, taup.value = J[k], tau[k]
            prob.solve(solver=cp.CLARABEL)
            if is_accepted(prob.status, strict=True):
                out[k] = f.value
        return out

    solve(np.eye(m, n)[None], np.zeros((1, n)))  # compile once, outside any timing
    return solve
