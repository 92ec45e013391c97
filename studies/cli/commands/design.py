"""``jointdesign design``: one of the paper's controllers, or a saved design, and its loop analysis on the joint."""

from __future__ import annotations

from studies.cli.arguments import add_json_flag, flags, positive_float
from studies.cli.help import examples

__all__ = ["register", "run", "text"]


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "design", help="the paper's H-infinity lead, servo PID or PD (or a saved design) and its loop analysis",
        description="Design one of the paper's controllers for the inertia estimate I_hat (or read a saved "
                    "design) and analyse its loop on the joint G = 1/(I s^2): exact margins, certified peaks of "
                    "|S| and |T|, closed-loop poles and the exact set of stable inertia ratios I/I_hat.",
        epilog=examples("jointdesign design", "jointdesign design --controller pid --inertia 0.36",
                        "jointdesign design --controller-file design.json --inertia 1.2 --json"))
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
    add_json_flag(parser)
    parser.set_defaults(handler=run, text=text)


def run(args) -> dict:
    with flags(inertia_est="--inertia-est", inertia="--inertia", omega_a="--omega-a"):
        return _run(args)


def _run(args) -> dict:
    from hinfdesign.analysis import analyze_loop
    from hinfdesign.paper.controllers import paper_controller
    from hinfdesign.numerics.polynomials import tf_coefficients

    if getattr(args, "controller_file", None) is not None:
        from studies.design_file import load_design

        design = load_design(args.controller_file)
        controller = design.joint_controller()
        description = str(design)
    else:
        controller = paper_controller(args.controller, inertia_est=args.inertia_est, omega_a=args.omega_a)
        description = str(controller.design)
    analysis = analyze_loop(controller, inertia=args.inertia)
    num, den = tf_coefficients(controller.feedback)
    payload = {"controller": controller.name, "description": description,
               "num": num, "den": den}
    payload.update(analysis.to_dict())
    payload["controller"] = controller.name
    return payload


def text(payload: dict, args) -> str:
    from studies.cli import text as fmt

    rows = [("controller", f"{payload['controller']}: {payload['description']}"),
            ("C(s)", fmt.transfer_function(payload["num"], payload["den"])),
            ("loop", f"G = 1/(I s^2) with I = {fmt.number(payload['inertia'])}, "
                     f"I_hat = {fmt.number(payload['inertia_est'])}"),
            *fmt.loop_rows(payload),
            ("stable I/I_hat", fmt.intervals(payload["stable_inertia_ratios"]))]
    return "\n".join(fmt.fields(rows))
