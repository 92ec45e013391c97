"""Fuzz the fast allocators against the Clarabel reference (not collected by pytest; minutes, not seconds).

    python tests/allocation/fuzz_reference.py --kind random --start 0 --count 2500
    python tests/allocation/fuzz_reference.py --kind hard --start 0 --count 1500
    python tests/allocation/fuzz_reference.py --kind random --scale 1000    # J and tau in milli-units

Each case is 4 samples. ``random``: m 2..8, n 1..3, every norm, limits on or
off, demands 0.3 / 1 / 3 (some saturated), no / minimum / exact preload
along a random direction in null(J^T), weights and priorities, a zero entry
of J. ``hard``: 25 % zero entries, positive-only boxes (cable robots) and
boxes with one locked force, one-sided boxes, torques at a box vertex's torque (1 - 1e-9,
1, 1 + 1e-9). Where Clarabel fails (common on ``hard``, at those vertices)
the fast solvers must still answer within the limits and agree with each
other. Comparison: :func:`cases.assert_agree`, extended by the
problem's order (allocation.problem): a fast answer with less torque error,
or the same error and norm with a smaller 2-norm, is better than the
reference, which skips the tie-break on saturated samples.
"""

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from allocation import allocate  # noqa: E402
from allocation.problem import Preload  # noqa: E402
from tests.allocation.cases import (ERROR_ROUNDOFF, REFERENCE_TOL, assert_within_limits, norm_of,  # noqa: E402
                              random_instance)
from hinfdesign.errors import InvalidArgumentError, SolverError  # noqa: E402


def agree(res, ref, weights, torque_unit=1.0):
    """``res`` as good as ``ref`` (module docstring); torque errors compared in units of ``torque_unit``."""
    f, g = np.atleast_2d(res.forces), np.atleast_2d(ref.forces)
    scale = 1.0 + np.max(np.abs(g))
    err = lambda r: np.linalg.norm(np.reshape(r.torque_error, (len(f), -1)), axis=1) / torque_unit  # noqa: E731
    ef, eg = err(res), err(ref)
    off = np.max(np.abs(f - g), axis=1) > REFERENCE_TOL * scale
    if np.any(off):
        nf, ng = norm_of(f[off], res.norm, weights), norm_of(g[off], ref.norm, weights)
        tf, tg = np.sum(f[off] ** 2, axis=1), np.sum(g[off] ** 2, axis=1)
        less_error = ef[off] < eg[off] - ERROR_ROUNDOFF * scale
        same_error = ef[off] <= eg[off] + ERROR_ROUNDOFF * scale
        better = less_error | (same_error & ((nf < ng) | ((nf <= ng + REFERENCE_TOL * scale) & (tf < tg))))
        assert np.all(better), (f[off], g[off], ef[off], eg[off], nf, ng)
    diff = np.atleast_1d(res.saturated != ref.saturated)
    assert np.all(ef[diff] < eg[diff] - ERROR_ROUNDOFF * scale), ("saturated", res.saturated, ref.saturated)


def _directions(J, rng):
    n = J.shape[2]
    _, _, vt = np.linalg.svd(np.transpose(J, (0, 2, 1)))
    d = np.einsum("kr,krm->km", rng.normal(size=(len(J), J.shape[1] - n)), vt[:, n:, :])
    return d / np.linalg.norm(d, axis=1)[:, None]


def random_case(seed):
    r = np.random.default_rng(seed + 10**6)
    n = int(r.integers(1, 4))
    m = int(r.integers(max(2, n + 1), 9))
    limits = bool(r.random() < 0.8)
    J, tau, kw = random_instance(seed, m, n, size=4, limits=limits, demand=[0.3, 1.0, 3.0][int(r.integers(3))])
    kw["norm"] = ["2", "inf", "1"][int(r.integers(3))]
    pre = [None, "min", "exact"][int(r.integers(3))] if limits else None
    kw["weights"] = r.uniform(0.2, 5, size=m) if r.random() < 0.2 else None
    kw["priority"] = r.uniform(0.2, 5, size=n) if r.random() < 0.2 else None
    if r.random() < 0.15:
        J[:, 0, 0] = 0.0
    if pre is not None:
        kw["preload"] = Preload(0.2, exact=pre == "exact", direction=_directions(J, np.random.default_rng(seed)))
    return J, tau, kw


def hard_case(seed):
    r = np.random.default_rng(seed + 7 * 10**6)
    n = int(r.integers(1, 4))
    m = int(r.integers(n + 1, 9))
    J = r.normal(size=(4, m, n))
    if r.random() < 0.5:
        J[r.random(size=J.shape) < 0.25] = 0.0
    kind = r.integers(4)
    if kind == 1:
        lo, hi = r.uniform(0.0, 0.2, size=m), r.uniform(0.8, 1.5, size=m)
    else:
        lo, hi = -r.uniform(0.5, 1.5, size=m), r.uniform(0.5, 1.5, size=m)
        if kind == 2:
            i = int(r.integers(m))
            lo[i] = hi[i] = r.uniform(-0.5, 0.5)
        if kind == 3:  # one-sided and absent bounds
            side = r.random(size=m)
            lo[side < 0.3], hi[side > 0.7] = -np.inf, np.inf
    how = r.integers(3)
    if how == 0:
        tau = r.normal(size=(4, n)) * 3
    elif how == 1:
        v = np.where(r.random(size=(4, m)) < 0.5, lo, hi)
        v[~np.isfinite(v)] = 0.0  # an absent bound: a finite force instead
        tau = np.einsum("kij,ki->kj", J, v) * (1 + r.choice([-1e-9, 0.0, 1e-9], size=(4, 1)))
    else:
        tau = r.normal(size=(4, n)) * 0.5
    kw = {"fmin": lo, "fmax": hi, "norm": ["2", "inf", "1"][int(r.integers(3))], "weights": None}
    pre = [None, "min", "exact"][int(r.integers(3))]
    if pre is not None:
        kw["preload"] = Preload(float(r.uniform(-0.5, 0.5)), exact=pre == "exact", direction=_directions(J, r))
    if r.random() < 0.2:
        kw["weights"] = r.uniform(0.2, 5, size=m)
    return J, tau, kw


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kind", choices=["random", "hard"], default="random")
    parser.add_argument("--start", type=int, default=0)
    parser.add_argument("--count", type=int, default=500)
    parser.add_argument("--scale", type=float, default=1.0, help="multiply J and tau by this (same forces)")
    args = parser.parse_args(argv)
    build = random_case if args.kind == "random" else hard_case
    failures = no_reference = invalid = 0
    for seed in range(args.start, args.start + args.count):
        try:
            J, tau, kw = build(seed)
            J, tau = J * args.scale, tau * args.scale
            ref = allocate(J, tau, method="cvxpy", **kw)
        except InvalidArgumentError:
            invalid += 1  # a rank-deficient J from the zeroed entries
            continue
        except SolverError:
            ref = None
            no_reference += 1
        methods = ["daqp", "nullspace"] if J.shape[1] == J.shape[2] + 1 else ["daqp"]
        try:
            outs = [allocate(J, tau, method=method, **kw) for method in methods]
            for res in outs:
                assert np.all(np.isfinite(res.forces))
                if "fmin" in kw:
                    with np.errstate(invalid="ignore"):  # inf * 0 in the relative tolerance of an absent bound
                        assert_within_limits(res, kw["fmin"], kw["fmax"])
                if ref is not None:
                    agree(res, ref, kw["weights"], args.scale)
            if ref is None and len(outs) == 2:
                agree(outs[1], outs[0], kw["weights"], args.scale)
        except Exception as exc:  # report every kind of failure with its seed, then go on
            failures += 1
            print(f"FAIL seed {seed} ({args.kind}): {type(exc).__name__}: {str(exc)[:300]}", flush=True)
    print(f"{args.kind} x{args.scale:g} {args.start}..{args.start + args.count}: {failures} failures, {no_reference} without a "
          f"reference (Clarabel failed), {invalid} invalid")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
