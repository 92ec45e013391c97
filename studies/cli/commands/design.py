"""``jointdesign design``: one of the paper's controllers, or a saved design, and its loop analysis on the joint."""

from __future__ import annotations

from studies.cli.arguments import add_json_flag, flags, output_file, positive_float
from studies.cli.help import examples

__all__ = ["register", "run", "text"]


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "design", help="the paper's H-infinity lead, servo PID or PD (or a saved design) and its loop analysis",
        description="Design one of the paper's controllers for the inertia estimate I_hat (or read a saved "
                    "design) and analyse its loop on the joint G = 1/(I s^2): exact margins, certified peaks of "
                    "|S| and |T|, closed-loop poles and the exact set of stable inertia ratios I/I_hat.",
        epilog=examples("jointdesign design", "jointdesign design --controller pid --inertia 0.36",
                        "jointdesign design --controller-file design.json --inertia 1.2 --json",
                        "jointdesign design --controller hinf --inertia-est 0.5 --save lead.json"))
    parser.add_argument("--controller", choices=("hinf", "pid", "pd"), default="hinf",
                        help="hinf: lead controller of Eq. 22; pid: Eqs. 12-17; pd: baseline of Figure 4")
    parser.add_argument("--controller-file", default=None, metavar="DESIGN.json",
                        help="a design saved by 'jointdesign synth --save' instead of --controller")
    parser.add_argument("--inertia-est", type=positive_float, default=0.71, metavar="I_HAT",
                        help="inertia estimate the design uses (Section 5)")
    parser.add_argument("--inertia", type=positive_float, default=None, metavar="I",
                        help="true inertia the loop is analysed on (default: the estimate)")
    parser.add_argument("--omega-a", type=positive_float, default=15.0, metavar="RAD_S",
                        help="weight corner omega_a of Eq. 20 for --controller hinf")
    parser.add_argument("--save", default=None, metavar="DESIGN.json",
                        help="write the designed controller (--controller hinf: the ideal PID and PD are improper) "
                             "to a design file, certified on the paper's problem at I_hat")
    add_json_flag(parser)
    parser.set_defaults(handler=run, text=text)


def run(args) -> dict:
    from hinfdesign.errors import InvalidArgumentError

    if args.save is not None:
        output_file("--save", args.save, inputs={"--controller-file": args.controller_file})
        if args.controller_file is not None:
            raise InvalidArgumentError("--save", args.save, "used with --controller (a --controller-file design "
                                       "is saved already)")
        if args.controller != "hinf":
            raise InvalidArgumentError("--save", args.save, f"used with --controller hinf (the {args.controller} of "
                                       "Eqs. 12-17 is improper, with no state space to save; 'robust --method "
                                       "structured --structure pid --save' designs a proper PID)")
    with flags(inertia_est="--inertia-est", inertia="--inertia", omega_a="--omega-a"):
        return _run(args)


def _run(args) -> dict:
    from hinfdesign.analysis import analyze_loop
    from hinfdesign.paper.controllers import paper_controller
    from hinfdesign.numerics.polynomials import tf_coefficients

    joint_estimate = True
    if getattr(args, "controller_file", None) is not None:
        from studies.cli.text import transfer_function
        from studies.design_file import load_design

        design = load_design(args.controller_file)
        controller = design.joint_controller()
        plant = transfer_function(*tf_coefficients(design.plant))
        method = design.record.get("method") or "method not recorded"
        description = (f"order {design.controller.nstates} from {args.controller_file}, certified gamma "
                       f"{design.gamma:.6g} ({method}) on G = {plant}")
        joint_estimate = design.inertia_est is not None
        from studies.cli.text import warn_if_other_plant

        warn_if_other_plant(design, f"analysed here on the joint 1/(I s^2) with I = "
                                    f"{args.inertia or controller.inertia_est:g}")
    else:
        controller = paper_controller(args.controller, inertia_est=args.inertia_est, omega_a=args.omega_a)
        description = str(controller.design)
    analysis = analyze_loop(controller, inertia=args.inertia)
    num, den = tf_coefficients(controller.feedback)
    payload = {"controller": controller.name, "description": description,
               "num": num, "den": den}
    payload.update(analysis.to_dict())
    payload["controller"] = controller.name
    if not joint_estimate:
        # A design for another plant has no I_hat of its own: ratios to one would be to a value nobody chose,
        # so its stable set is given in kg m^2.
        payload["stable_inertias"] = [[lo * controller.inertia_est, hi * controller.inertia_est]
                                      for lo, hi in analysis.stable_inertia_ratios]
        payload["inertia_est"] = None
        payload["stable_inertia_ratios"] = None
    if args.save is not None:
        from hinfdesign.synthesis.problem import paper_problem
        from studies.design_file import save_controller

        problem = paper_problem(omega_a=args.omega_a, inertia_est=args.inertia_est)
        payload["saved"] = str(save_controller(args.save, problem, controller.feedback, method="analytic"))
    return payload


def text(payload: dict, args) -> str:
    from studies.cli import text as fmt

    estimate = payload["inertia_est"]
    rows = [("controller", f"{payload['controller']}: {payload['description']}"),
            ("C(s)", fmt.transfer_function(payload["num"], payload["den"])),
            ("loop", f"G = 1/(I s^2) with I = {fmt.number(payload['inertia'])}, "
                     + (f"I_hat = {fmt.number(estimate)}" if estimate is not None
                        else "no I_hat (a design for another plant)")),
            *fmt.loop_rows(payload),
            ("stable I/I_hat", fmt.intervals(payload["stable_inertia_ratios"]) if estimate is not None else None),
            ("stable I (kg m^2)", fmt.intervals(payload["stable_inertias"]) if estimate is None else None),
            ("saved", payload.get("saved"))]
    return "\n".join(fmt.fields(rows))
