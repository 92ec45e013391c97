"""``jointdesign export``: a saved design discretised by Tustin's rule for a real-time loop (JSON or C99).

Before anything is written the rate is checked: controller poles beyond the
Nyquist frequency, and a controller that does not stabilise the design's own
plant in the sampled loop (ZOH plant, Tustin controller), are refused (exit 2);
a pole or zero the bilinear map moves by more than 1 % gets a note with the numbers.
"""

from __future__ import annotations

from studies.cli.arguments import add_json_flag, flags, output_file, positive_float
from studies.cli.help import examples

__all__ = ["register", "run", "text", "SHIFT_NOTE"]

#: A pole or zero that Tustin's rule moves by more than this (relative) gets a note.
SHIFT_NOTE = 0.01


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "export", help="a saved design discretised by Tustin's rule (JSON or a C99 header)",
        description="Discretise the controller of a design file (from 'jointdesign synth --save') by Tustin's "
                    "rule at the loop's sample rate and write it as JSON or as a C99 header with a state type, "
                    "a reset and step functions: the state space, the cascade of second-order sections, and "
                    "the direct difference equation up to order 2. Refused (exit 2) when a controller pole lies "
                    "beyond the Nyquist frequency or the controller does not stabilise the design's plant in "
                    "the sampled loop (zero-order-hold plant, Tustin controller); a note names any pole or zero "
                    "the bilinear map moves by more than 1 % (--prewarp pins one frequency).",
        epilog=examples("jointdesign export design.json --rate 1000 --format c --out controller.h",
                        "jointdesign export design.json --rate 500 --format json --out controller.json",
                        "jointdesign export design.json --rate 1000 --prewarp 50 --format c > controller.h"))
    parser.add_argument("design", metavar="DESIGN.json", help="design file written by 'jointdesign synth --save'")
    parser.add_argument("--rate", type=positive_float, required=True, metavar="HZ", help="sample rate of the loop")
    parser.add_argument("--prewarp", type=positive_float, default=None, metavar="HZ",
                        help="a frequency below Nyquist that Tustin's map keeps exact (default: none)")
    parser.add_argument("--format", choices=("json", "c"), default="c",
                        help="json: coefficients and matrices; c: a C99 header")
    parser.add_argument("--name", default=None, metavar="PREFIX",
                        help="C identifier prefix (default: the design's name)")
    parser.add_argument("--out", default=None, metavar="FILE", help="write here (default: print it)")
    add_json_flag(parser)
    parser.set_defaults(handler=run, text=text)


def _shift_note(shifts, rate_hz: float) -> str | None:
    """One line naming the poles and zeros Tustin's rule moves by more than SHIFT_NOTE, worst first."""
    moved = sorted((s for s in shifts if s.relative > SHIFT_NOTE and s.s.imag >= 0.0), key=lambda s: -s.relative)
    if not moved:
        return None
    listed = "; ".join(str(s) for s in moved[:3])
    more = f" and {len(moved) - 3} more" if len(moved) > 3 else ""
    return (f"Tustin at {rate_hz:g} Hz moves {len(moved)} pole(s)/zero(s) (a complex pair counted once) by more "
            f"than {100 * SHIFT_NOTE:g} %: {listed}{more} (a higher --rate, or --prewarp HZ to pin one frequency)")


def run(args) -> dict:
    import warnings

    from hinfdesign.errors import InvalidArgumentError

    from studies.c_header import c_header, c_identifier
    from studies.design_file import load_design
    from studies.export import sampled_loop, tustin, tustin_shifts
    from studies.jsonio import dumps

    if args.out is not None:
        output_file("--out", args.out, inputs={"DESIGN.json": args.design})
    design = load_design(args.design)
    with flags(rate="--rate", prewarp="--prewarp", controller="DESIGN.json", plant="DESIGN.json"):
        discrete = tustin(design.controller, args.rate, prewarp_hz=args.prewarp,
                          name=c_identifier(args.name or design.name))
        shifts = tustin_shifts(design.controller, args.rate, prewarp_hz=args.prewarp)
        loop = sampled_loop(design.plant, discrete)
    if not loop.stable:
        raise InvalidArgumentError("--rate", args.rate, f"a rate at which the controller stabilises the design's "
                                                        f"plant in the sampled loop (ZOH plant, Tustin controller): "
                                                        f"closed-loop spectral radius {loop.spectral_radius:.6g} >= 1")
    note = _shift_note(shifts, args.rate)
    if note:
        warnings.warn(note, stacklevel=2)
    plant_text = design.record.get("plant", {}).get("expression") if isinstance(design.record.get("plant"), dict) \
        else None
    notes = [f"plant: {plant_text}" if plant_text else "plant: as stored in the design file",
             f"certified gamma {design.gamma:.7g}; sampled loop at {args.rate:g} Hz stable "
             f"(spectral radius {loop.spectral_radius:.10g})"]
    content = (c_header(discrete, source=str(args.design), notes=notes) if args.format == "c"
               else dumps(discrete) + "\n")
    payload = {"design": str(args.design), "name": discrete.name, "format": args.format,
               "rate_hz": discrete.rate_hz, "prewarp_hz": discrete.prewarp_hz, "order": discrete.order,
               "sections": len(discrete.sos), "gamma": design.gamma,
               "sampled_loop": {"stable": loop.stable, "spectral_radius": loop.spectral_radius},
               "largest_shift": max((s.relative for s in shifts), default=0.0),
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
    forms = "state space, second-order sections" + (", difference equation" if payload["order"] <= 2 else "")
    return "\n".join(fmt.fields([
        ("wrote", f"{payload['out']} ({'C99 header' if payload['format'] == 'c' else 'JSON'}: {forms})"),
        ("controller", f"{payload['name']}, order {payload['order']}, certified gamma {fmt.number(payload['gamma'])}"),
        ("discretised", f"Tustin at {fmt.number(payload['rate_hz'])} Hz"
                        + (f", prewarped at {fmt.number(payload['prewarp_hz'])} Hz" if payload["prewarp_hz"] else "")),
        ("sampled loop", f"stable with the design's plant (spectral radius "
                         f"{payload['sampled_loop']['spectral_radius']:.10g})")]))
