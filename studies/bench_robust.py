"""Robust design methods over an inertia range: time of each, and the exact worst case it reaches.

``jointdesign bench robust`` times, in one run with interleaved repetitions
(:func:`studies.timing.time_side_by_side`), the convex Youla robust design
(:mod:`hinfdesign.robust_youla`), the structured lead and PID tunings
(:mod:`hinfdesign.structured`), and the exact worst-case analysis
(:mod:`hinfdesign.robustness`) of the paper's lead, the reference the
designs are compared with; each design is reported with its exact worst case.
"""

from __future__ import annotations

from .cli import positive_float, positive_int

__all__ = ["add_arguments", "run"]


def add_arguments(parser) -> None:
    parser.add_argument("--inertia-range", default="0.2:1.5", metavar="A:B", help="true inertias (default 0.2:1.5)")
    parser.add_argument("--omega-a", type=positive_float, default=15.0, metavar="RAD_S")
    parser.add_argument("--repeats", type=positive_int, default=3)
    parser.add_argument("--starts", type=positive_int, default=4, help="starts of the structured searches")


def run(args) -> dict:
    from hinfdesign.controllers import paper_controller
    from hinfdesign.errors import InvalidArgumentError
    from hinfdesign.robust_youla import robust_youla_design
    from hinfdesign.robustness import InertiaRange, worst_case_weighted_sensitivity
    from hinfdesign.structured import structured_design
    from hinfdesign.weights import sensitivity_weight

    from .timing import time_side_by_side

    try:
        rng = InertiaRange.parse(args.inertia_range)
    except InvalidArgumentError:
        raise InvalidArgumentError("--inertia-range", args.inertia_range, "'A:B' with 0 < A <= B") from None
    weight = sensitivity_weight(args.omega_a)
    lead = paper_controller("hinf", inertia_est=rng.geometric_mean, omega_a=args.omega_a)
    results: dict = {}

    def keep(name, fn):
        def call():
            results[name] = fn()
        return call
    reference = "worst case of the paper's lead (analysis)"
    candidates = {
        reference: keep(reference, lambda: worst_case_weighted_sensitivity(lead, rng, weight=weight).value),
        "youla robust design": keep("youla robust design", lambda: robust_youla_design(
            rng, omega_a=args.omega_a).worst_case.value),
        "structured lead": keep("structured lead", lambda: structured_design(
            rng, structure="lead", omega_a=args.omega_a, starts=args.starts).worst_case.value),
        "structured pid": keep("structured pid", lambda: structured_design(
            rng, structure="pid", omega_a=args.omega_a, starts=args.starts).worst_case.value),
    }
    timings = time_side_by_side(candidates, repeats=args.repeats)
    ref = timings[reference].median_s
    rows = [{"method": name, "median_s": t.median_s, "min_s": t.min_s, "max_s": t.max_s,
             "ratio_to_reference": t.median_s / ref if ref > 0 else None, "worst_case_gamma": results[name]}
            for name, t in timings.items()]
    return {"inertia_range": [rng.minimum, rng.maximum], "reference": reference, "repeats": args.repeats,
            "rows": rows}
