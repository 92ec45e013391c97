"""``jointdesign design``: one of the paper's controllers and its loop analysis."""

from __future__ import annotations

from studies.cli.arguments import add_json_flag, flags, positive_float

__all__ = ["register", "run"]


def register(subparsers) -> None:
    parser = subparsers.add_parser("design", help="design the paper's H-infinity lead, servo PID or PD controller")
    parser.add_argument("--controller", choices=("hinf", "pid", "pd"), default="hinf",
                        help="hinf: lead controller of Eq. 22; pid: Eqs. 12-17; pd: baseline of Figure 4")
    parser.add_argument("--inertia-est", type=positive_float, default=0.71, metavar="I_HAT",
                        help="inertia estimate the design uses (default 0.71, Section 5)")
    parser.add_argument("--inertia", type=positive_float, default=None, metavar="I",
                        help="true inertia the loop is analysed on (default: the estimate)")
    parser.add_argument("--omega-a", type=positive_float, default=15.0, metavar="RAD_S",
                        help="weight corner omega_a of Eq. 20 for --controller hinf (default 15)")
    add_json_flag(parser)
    parser.set_defaults(handler=run)


def run(args) -> dict:
    with flags(inertia_est="--inertia-est", inertia="--inertia", omega_a="--omega-a"):
        return _run(args)


def _run(args) -> dict:
    from hinfdesign.analysis import analyze_loop
    from hinfdesign.paper.controllers import paper_controller
    from hinfdesign.numerics.polynomials import tf_coefficients

    controller = paper_controller(args.controller, inertia_est=args.inertia_est, omega_a=args.omega_a)
    analysis = analyze_loop(controller, inertia=args.inertia)
    num, den = tf_coefficients(controller.feedback)
    payload = {"controller": controller.name, "description": str(controller.design),
               "num": num, "den": den}
    payload.update(analysis.to_dict())
    payload["controller"] = controller.name
    return payload
