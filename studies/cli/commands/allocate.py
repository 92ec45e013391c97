"""``jointdesign allocate``: actuator forces for one joint angle and torque, or a whole trajectory.

One point: ``--angle RAD --torque NM``; a trajectory: ``--angles FILE.csv``
with columns ``angle``, ``torque`` (and ``--out FILE.csv`` for the forces).
"""

from __future__ import annotations

import csv

from studies.cli.arguments import add_json_flag, finite_float, flags, output_file

__all__ = ["register", "run"]

_NORM = {"two-norm": "2", "inf-norm": "inf", "one-norm": "1", "qp": "2", "lp": "inf"}


def register(subparsers) -> None:
    p = subparsers.add_parser("allocate", help="actuator forces for a joint torque (Sec. 3, issue 3)")
    p.add_argument("--angle", type=finite_float, help="joint angle gamma in rad")
    p.add_argument("--torque", type=finite_float, help="demanded joint torque in N m")
    p.add_argument("--angles", metavar="FILE.csv", help="trajectory CSV with columns angle, torque")
    p.add_argument("--out", metavar="FILE.csv", help="write the trajectory's forces here")
    p.add_argument("--method", choices=sorted(_NORM), default="two-norm",
                   help="norm (qp = 2-norm by DAQP, lp = inf-norm by DAQP)")
    p.add_argument("--preload", type=finite_float, help="minimum internal force along Eq. 10's n, in N")
    p.add_argument("--blend", type=finite_float, help="Sec. 3.3 weight of the 2-norm in [0, 1] (no limits)")
    p.add_argument("--fmin", type=finite_float, help="lower force limit in N")
    p.add_argument("--fmax", type=finite_float, help="upper force limit in N")
    p.add_argument("--psi", type=finite_float, help="separating angle in rad")
    p.add_argument("--crank", type=finite_float, help="crank arm length r in m")
    p.add_argument("--min-length", type=finite_float, help="shortest actuator length k in m")
    add_json_flag(p)
    p.set_defaults(handler=run)


def run(args) -> dict:
    from hinfdesign.errors import InvalidArgumentError

    if args.out and not args.angles:
        raise InvalidArgumentError("--out", args.out, "used with --angles FILE.csv (one point is printed)")
    if args.out:
        output_file("--out", args.out, inputs={"--angles": args.angles})
    with flags(psi="--psi", crank="--crank", min_length="--min-length", gamma="--angles" if args.angles else "--angle",
               tau="--torque", weight="--blend", preload="--preload", fmin="--fmin", fmax="--fmax"):
        return _run(args)


def _run(args) -> dict:
    import numpy as np

    from allocation import DEFAULT_GEOMETRY, JointGeometry, allocate, blended_allocation
    from hinfdesign.errors import InvalidArgumentError

    geom = JointGeometry(psi=DEFAULT_GEOMETRY.psi if args.psi is None else args.psi,
                         crank=DEFAULT_GEOMETRY.crank if args.crank is None else args.crank,
                         min_length=DEFAULT_GEOMETRY.min_length if args.min_length is None else args.min_length)
    if args.angles:
        gamma, tau = _read_csv(args.angles)
    else:
        if args.angle is None or args.torque is None:
            raise InvalidArgumentError("--angle", args.angle, "given with --torque (or use --angles FILE.csv)")
        gamma, tau = np.array(args.angle), np.array(args.torque)
    J = geom.jacobian(gamma)
    if args.blend is not None:
        if args.fmin is not None or args.fmax is not None:
            raise InvalidArgumentError("--blend", args.blend, "used without --fmin/--fmax (Sec. 3.3 has no limits)")
        res = blended_allocation(J, tau, weight=args.blend, preload=args.preload)
        payload = {"forces": res.forces, "torque": res.torque, "torque_error": res.torque_error,
                   "saturated": res.saturated, "method": f"blend {args.blend:g}", "solver": res.method}
    else:
        method = "daqp" if args.method in ("qp", "lp") else "auto"
        res = allocate(J, tau, norm=_NORM[args.method], fmin=args.fmin, fmax=args.fmax, preload=args.preload,
                       method=method)
        payload = {"forces": res.forces, "torque": res.torque, "torque_error": res.torque_error,
                   "saturated": res.saturated, "method": args.method, "solver": res.method, "active": res.active}
        if res.preload is not None:
            payload["preload"], payload["preload_met"] = res.preload, res.preload_met
    rho1, rho2 = geom.lengths(gamma)
    payload.update(lengths=np.stack([rho1, rho2], axis=-1), jacobian=J, geometry=str(geom))
    if args.angles:
        if args.out:
            _write_csv(args.out, gamma, tau, payload)
        summary = {k: payload[k] for k in ("method", "solver", "geometry")}
        summary.update(samples=int(np.size(tau)), saturated=int(np.sum(payload["saturated"])),
                       worst_torque_error=float(np.max(np.abs(payload["torque_error"]), initial=0.0)),
                       out=args.out)
        return summary
    return payload


def _read_csv(path):
    import numpy as np

    from hinfdesign.errors import InvalidArgumentError

    try:
        with open(path, newline="") as fh:
            rows = list(csv.DictReader(fh))
        gamma = np.array([float(r["angle"]) for r in rows])
        tau = np.array([float(r["torque"]) for r in rows])
    except (OSError, KeyError, ValueError, TypeError) as exc:
        raise InvalidArgumentError("--angles", path, f"a readable CSV with numeric columns angle, torque ({exc})") from None
    if gamma.size == 0 or not np.all(np.isfinite(gamma)) or not np.all(np.isfinite(tau)):
        raise InvalidArgumentError("--angles", path, "at least one row of finite angle, torque")
    return gamma, tau


def _write_csv(path, gamma, tau, payload):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["angle", "torque", "f1", "f2", "torque_achieved", "saturated"])
        for k in range(len(gamma)):
            w.writerow([repr(float(gamma[k])), repr(float(tau[k])), repr(float(payload["forces"][k][0])),
                        repr(float(payload["forces"][k][1])), repr(float(payload["torque"][k])),
                        int(bool(payload["saturated"][k]))])
