"""``jointdesign allocate``: actuator forces for one joint angle and torque, or a whole trajectory.

One point: ``--angle RAD --torque NM``; a trajectory: ``--angles FILE.csv``
with columns ``angle``, ``torque`` (and ``--out FILE.csv`` for the forces).
"""

from __future__ import annotations

import csv

from studies.cli.arguments import add_json_flag, finite_float, flags, output_file
from studies.cli.help import examples

__all__ = ["register", "run", "text"]

_NORM = {"two-norm": "2", "inf-norm": "inf", "one-norm": "1", "qp": "2", "lp": "inf"}


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "allocate", help="actuator forces for a joint torque (Section 3)",
        description="Split a joint torque between the two actuators, tau = J^T f (Eq. 6): the minimum 2-norm, "
                    "inf-norm or 1-norm forces, with optional force limits and an internal preload (Eqs. 8-10), "
                    "or the Sec. 3.3 blend. One point with --angle/--torque; a trajectory with --angles FILE.csv "
                    "(columns angle, torque) and --out FILE.csv for the forces.",
        epilog=examples("jointdesign allocate --angle 0.3 --torque 20",
                        "jointdesign allocate --angle 0.3 --torque 40 --method inf-norm --fmin -510 --fmax 510",
                        "jointdesign allocate --angles traj.csv --out forces.csv --preload 50"))
    p.add_argument("--angle", type=finite_float, metavar="RAD", help="joint angle gamma in rad")
    p.add_argument("--torque", type=finite_float, metavar="NM", help="demanded joint torque in N m")
    p.add_argument("--angles", metavar="FILE.csv", help="trajectory CSV with columns angle, torque")
    p.add_argument("--out", metavar="FILE.csv", help="write the trajectory's forces here")
    p.add_argument("--method", choices=sorted(_NORM), default="two-norm",
                   help="norm minimised (qp = 2-norm by DAQP, lp = inf-norm by DAQP)")
    p.add_argument("--preload", type=finite_float, metavar="N",
                   help="minimum internal force along Eq. 10's n, in N (default: none)")
    p.add_argument("--blend", type=finite_float, metavar="A",
                   help="Sec. 3.3 weight of the 2-norm in [0, 1], without limits (default: no blend)")
    p.add_argument("--fmin", type=finite_float, metavar="N", help="lower force limit in N (default: none)")
    p.add_argument("--fmax", type=finite_float, metavar="N", help="upper force limit in N (default: none)")
    p.add_argument("--psi", type=finite_float, metavar="RAD",
                   help="separating angle in rad (default: pi/2, allocation.kinematics)")
    p.add_argument("--crank", type=finite_float, metavar="M", help="crank arm length r in m (default: 0.05)")
    p.add_argument("--min-length", type=finite_float, metavar="M",
                   help="shortest actuator length k in m (default: 0.2)")
    add_json_flag(p)
    p.set_defaults(handler=run, text=text)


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

    from allocation import allocate, blended_allocation
    from hinfdesign.errors import InvalidArgumentError

    geom = _geometry(args)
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
        res = allocate(J, tau, batch=bool(args.angles), norm=_NORM[args.method], fmin=args.fmin, fmax=args.fmax,
                       preload=args.preload, method=method)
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
        if args.out is None:
            summary["peak_force"] = float(np.max(np.abs(payload["forces"]), initial=0.0))
        return summary
    return payload


def _read_csv(path):
    from studies.csv_columns import read_numeric_columns

    table = read_numeric_columns(path, ("angle", "torque"), name="--angles")
    return table["angle"], table["torque"]


def _write_csv(path, gamma, tau, payload):
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["angle", "torque", "f1", "f2", "torque_achieved", "saturated"])
        for k in range(len(gamma)):
            w.writerow([repr(float(gamma[k])), repr(float(tau[k])), repr(float(payload["forces"][k][0])),
                        repr(float(payload["forces"][k][1])), repr(float(payload["torque"][k])),
                        int(bool(payload["saturated"][k]))])


def _geometry(args):
    """The joint geometry of the arguments (defaults: :data:`allocation.DEFAULT_GEOMETRY`)."""
    from allocation import DEFAULT_GEOMETRY, JointGeometry

    return JointGeometry(psi=DEFAULT_GEOMETRY.psi if args.psi is None else args.psi,
                         crank=DEFAULT_GEOMETRY.crank if args.crank is None else args.crank,
                         min_length=DEFAULT_GEOMETRY.min_length if args.min_length is None else args.min_length)


def text(payload: dict, args) -> str:
    from studies.cli import text as fmt

    if "samples" in payload:  # a trajectory
        rows = [("samples", payload["samples"]), ("method", f"{payload['method']} (solver {payload['solver']})"),
                ("saturated", f"{payload['saturated']} of {payload['samples']} samples"),
                ("worst torque error", fmt.number(payload["worst_torque_error"], unit="N m")),
                ("peak |f|", fmt.number(payload.get("peak_force"), unit="N") if "peak_force" in payload else None),
                ("geometry", _geometry(args).describe()),
                ("forces", f"written to {payload['out']}" if payload.get("out")
                 else "not written: --out FILE.csv writes them per sample")]
        return "\n".join(fmt.fields(rows))
    f1, f2 = payload["forces"]
    rows = [("forces", f"f1 = {fmt.number(f1)} N, f2 = {fmt.number(f2)} N"),
            ("torque", f"{fmt.number(payload['torque'])} N m (error {fmt.number(payload['torque_error'], 3)} N m)"),
            ("saturated", payload["saturated"]),
            ("method", f"{payload['method']} (solver {payload['solver']})"),
            ("preload", None if payload.get("preload") is None else
             f"{fmt.number(payload['preload'])} N ({'met' if payload['preload_met'] else 'NOT met'})"),
            ("lengths", f"rho1 = {fmt.number(payload['lengths'][0])} m, rho2 = {fmt.number(payload['lengths'][1])} m"),
            ("jacobian", f"J = ({fmt.number(payload['jacobian'][0])}, {fmt.number(payload['jacobian'][1])}) m"),
            ("geometry", _geometry(args).describe())]
    return "\n".join(fmt.fields(rows))
