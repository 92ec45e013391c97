"""``jointdesign analyze``: exact margins and peaks of any SISO plant with any controller."""

from __future__ import annotations

from studies.cli.arguments import add_json_flag, check_expressions
from studies.cli.help import examples

__all__ = ["register", "run", "text"]


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "analyze", help="margins, peaks and closed-loop poles of any plant with any controller",
        description="Analyse the unity-feedback loop of a plant and a controller: exact gain and phase margins, "
                    "certified peaks of |S| and |T|, closed-loop poles, and the exact step response's rise time "
                    "(10-90 %%), settling time (2 %%), overshoot and peak control. The controller comes from a design file "
                    "or an expression in s; the plant from an expression, else from the design file.",
        epilog=examples("jointdesign analyze --controller-file design.json",
                        'jointdesign analyze --plant "1/(s*(s+2))" --controller "10*(s+1)/(s/20+1)"',
                        'jointdesign analyze --controller-file design.json --plant "1/(s*(s+2.5))"'))
    parser.add_argument("--plant", default=None, metavar="EXPR",
                        help="plant G(s) as an expression in s (default: the design file's plant)")
    parser.add_argument("--controller", default=None, metavar="EXPR", help="controller C(s) as an expression in s")
    parser.add_argument("--controller-file", default=None, metavar="DESIGN.json",
                        help="design file written by 'jointdesign synth --save'")
    add_json_flag(parser)
    parser.set_defaults(handler=run, text=text)


def run(args) -> dict:
    check_expressions(**{"--plant": args.plant, "--controller": args.controller})
    from hinfdesign.errors import InvalidArgumentError
    from hinfdesign.plant_loop import analyze_plant_loop
    from hinfdesign.synthesis.tf_expression import parse_tf

    from studies.simulation.step_metrics import loop_step_metrics

    if (args.controller is None) == (args.controller_file is None):
        raise InvalidArgumentError("--controller", args.controller, "exactly one of --controller EXPR and "
                                   "--controller-file DESIGN.json")
    if args.controller_file is not None:
        from studies.design_file import load_design

        design = load_design(args.controller_file)
        controller, plant = design.controller, design.plant
        source = f"{args.controller_file} ({design.name}, certified gamma {design.gamma:.6g})"
    else:
        controller, plant, source = parse_tf(args.controller, name="--controller"), None, args.controller
    if args.plant is not None:
        plant = parse_tf(args.plant, name="--plant")
    if plant is None:
        raise InvalidArgumentError("--plant", None, "an expression in s (needed with --controller)")
    from hinfdesign.numerics.polynomials import tf_coefficients

    num, den = tf_coefficients(plant)
    payload = {"plant": {"num": num, "den": den}, "controller": source}
    analysis = analyze_plant_loop(plant, controller)
    payload.update(analysis.to_dict())
    step = loop_step_metrics(plant, controller) if analysis.stable else None
    payload["step"] = None if step is None else step.to_dict()
    return payload


def text(payload: dict, args) -> str:
    from studies.cli import text as fmt

    plant = payload["plant"]
    return "\n".join(fmt.fields([
        ("plant", fmt.transfer_function(plant["num"], plant["den"])), ("controller", payload["controller"]),
        *fmt.loop_rows(payload),
        ("step response", _step_text(payload["step"])),
        ("stable gain factors", fmt.intervals(payload["stable_gain_intervals"]))]))


def _step_text(step):
    from studies.simulation.step_metrics import StepMetrics

    return None if step is None else str(StepMetrics(**step))

