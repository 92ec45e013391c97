"""``jointdesign robust``: design for a range of inertias, beside the paper's baselines (:mod:`studies.robust_study`)."""

from __future__ import annotations

from studies.cli.arguments import add_json_flag, flags, inertia_range, output_file, positive_float, positive_int
from studies.cli.help import examples

__all__ = ["register", "run"]

METHODS = ("youla", "structured")


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "robust", help="design for a range of inertias (convex Youla or fixed structure)",
        description="Design one controller for every true inertia in [A, B] (the weighted-sensitivity level of "
                    "Eq. 20 at its worst over the range): a convex robust-performance bound over the Youla "
                    "parameter, or a nonsmooth fixed-structure PID/lead tuning. The paper's lead and PID designed "
                    "for the geometric mean of the range are the baselines.",
        epilog=examples("jointdesign robust --inertia-range 0.2:1.5",
                        "jointdesign robust --inertia-range 0.2:1.5 --method structured --structure pid",
                        "jointdesign robust --inertia-range 0.3:3 --simulate-points 0 --json",
                        "jointdesign robust --inertia-range 0.2:1.5 --save robust.json"))
    parser.add_argument("--inertia-range", type=inertia_range, required=True, metavar="A:B",
                        help="true inertias I in [A, B] (kg m^2), e.g. 0.2:1.5")
    parser.add_argument("--method", choices=METHODS, default="youla",
                        help="youla: convex robust-performance bound; structured: nonsmooth PID/lead tuning")
    parser.add_argument("--structure", choices=("pid", "lead"), default="lead",
                        help="controller structure for --method structured")
    parser.add_argument("--omega-a", type=positive_float, default=15.0, metavar="RAD_S",
                        help="weight corner omega_a of Eq. 20, b = 3 omega_a")
    parser.add_argument("--max-control-sensitivity", type=positive_float, default=None, metavar="C_MAX",
                        help="gain budget on ||C S_I0||_inf (default: the paper's lead designed for I_max)")
    parser.add_argument("--starts", type=positive_int, default=4, help="starts of the structured search")
    parser.add_argument("--basis-size", type=positive_int, default=16, help="Laguerre functions of the Youla Q")
    parser.add_argument("--simulate-points", type=int, default=5, metavar="N",
                        help="inertias simulated across the range for RMS tracking (0 to skip)")
    parser.add_argument("--save", default=None, metavar="DESIGN.json",
                        help="write the design to a design file (for --controller-file, export)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    add_json_flag(parser)
    parser.set_defaults(handler=run)


def run(args):
    from hinfdesign.errors import InvalidArgumentError

    from studies.robust_study import robust_study, save_robust_design

    if args.simulate_points < 0:
        raise InvalidArgumentError("--simulate-points", args.simulate_points, "an integer >= 0")
    if args.save is not None:
        output_file("--save", args.save)
    with flags(inertia_range="--inertia-range", method="--method", structure="--structure", omega_a="--omega-a",
               max_control_sensitivity="--max-control-sensitivity", starts="--starts", basis_size="--basis-size",
               simulate_points="--simulate-points"):
        study = robust_study(args.inertia_range, method=args.method, structure=args.structure, omega_a=args.omega_a,
                             max_control_sensitivity=args.max_control_sensitivity, starts=args.starts,
                             basis_size=args.basis_size, simulate_points=args.simulate_points,
                             progress=False if args.no_progress else None)
    return study if args.save is None else save_robust_design(study, args.save, omega_a=args.omega_a)
