"""``jointdesign export``: a saved design as a Tustin difference equation for a real-time loop (JSON or C99)."""

from __future__ import annotations

from studies.cli.arguments import add_json_flag, positive_float
from studies.cli.help import examples

__all__ = ["register", "run", "text"]


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "export", help="a saved design as a Tustin difference equation (JSON or a C99 header)",
        description="Discretise the controller of a design file (from 'jointdesign synth --save') by Tustin's "
                    "rule at the loop's sample rate and write it as JSON coefficients or as a C99 header with a "
                    "state type, a reset and two step functions (state space, and the difference equation).",
        epilog=examples("jointdesign export design.json --rate 1000 --format c --out controller.h",
                        "jointdesign export design.json --rate 500 --format json --out controller.json",
                        "jointdesign export design.json --rate 1000 --format c > controller.h"))
    parser.add_argument("design", metavar="DESIGN.json", help="design file written by 'jointdesign synth --save'")
    parser.add_argument("--rate", type=positive_float, required=True, metavar="HZ", help="sample rate of the loop")
    parser.add_argument("--format", choices=("json", "c"), default="c",
                        help="json: coefficients and matrices; c: a C99 header")
    parser.add_argument("--name", default=None, metavar="PREFIX",
                        help="C identifier prefix (default: the design's name)")
    parser.add_argument("--out", default=None, metavar="FILE", help="write here (default: print it)")
    add_json_flag(parser)
    parser.set_defaults(handler=run, text=text)


def run(args) -> dict:
    from hinfdesign.errors import InvalidArgumentError

    from studies.design_file import load_design
    from studies.export import c_header, c_identifier, tustin
    from studies.jsonio import dumps

    design = load_design(args.design)
    discrete = tustin(design.controller, args.rate, name=c_identifier(args.name or design.name))
    content = c_header(discrete, source=str(args.design)) if args.format == "c" else dumps(discrete) + "\n"
    payload = {"design": str(args.design), "name": discrete.name, "format": args.format,
               "rate_hz": discrete.rate_hz, "order": discrete.order, "gamma": design.gamma,
               "discrete": discrete.to_dict()}
    if args.out is not None:
        try:
            with open(args.out, "w") as handle:
                handle.write(content)
        except OSError as exc:
            raise InvalidArgumentError("--out", args.out, f"a writable file ({exc.strerror})") from None
        payload["out"] = args.out
    else:
        payload["content"] = content
    return payload


def text(payload: dict, args) -> str:
    """The exported file itself without --out; else what was written where."""
    from studies.cli import text as fmt

    if "content" in payload:
        return payload["content"].rstrip("\n")
    return "\n".join(fmt.fields([
        ("wrote", f"{payload['out']} ({'C99 header' if payload['format'] == 'c' else 'JSON'})"),
        ("controller", f"{payload['name']}, order {payload['order']}, certified gamma {fmt.number(payload['gamma'])}"),
        ("discretised", f"Tustin at {fmt.number(payload['rate_hz'])} Hz")]))
