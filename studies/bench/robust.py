"""Robust design methods over an inertia range: time of each, and the exact worst case it reaches.

``jointdesign bench robust`` times, in one run with interleaved repetitions
(:func:`studies.bench.timing.time_side_by_side`), the convex Youla robust design
(:mod:`hinfdesign.robust.robust_youla`), the structured lead and PID tunings
(:mod:`hinfdesign.robust.structured`), and the exact worst-case analysis
(:mod:`hinfdesign.robust.robustness`) of the paper's lead, the reference the
designs are compared with; each design is reported with its exact worst case.
"""

from __future__ import annotations

from hinfdesign.robust.inertia_range import InertiaRange


__all__ = ["run"]




def run(*, inertia_range: InertiaRange | None = None, omega_a: float = 15.0, repeats: int = 3, starts: int = 4) -> dict:
    """Time the robust designs and the worst-case analysis side by side (module docstring).

    Parameters
    ----------
    inertia_range : InertiaRange, optional
        Default [0.2, 1.5] kg m^2.
    omega_a : float
        The weight's corner (rad/s).
    repeats : int
        Interleaved repetitions.
    starts : int
        Starts of the structured searches.

    Returns
    -------
    dict
        JSON-ready timings and each design's exact worst case.
    """
    from hinfdesign.paper.controllers import paper_controller
    from hinfdesign.robust.robust_youla import robust_youla_design
    from hinfdesign.robust.robustness import worst_case_weighted_sensitivity
    from hinfdesign.robust.structured import structured_design
    from hinfdesign.paper.weights import sensitivity_weight

    from studies.bench.timing import time_side_by_side

    rng = InertiaRange(0.2, 1.5) if inertia_range is None else inertia_range
    weight = sensitivity_weight(omega_a)
    lead = paper_controller("hinf", inertia_est=rng.geometric_mean, omega_a=omega_a)
    results: dict = {}

    def keep(name, fn):
        def call():
            results[name] = fn()
        return call
    reference = "worst case of the paper's lead (analysis)"
    candidates = {
        reference: keep(reference, lambda: worst_case_weighted_sensitivity(lead, rng, weight=weight).value),
        "youla robust design": keep("youla robust design", lambda: robust_youla_design(
            rng, omega_a=omega_a).worst_case.value),
        "structured lead": keep("structured lead", lambda: structured_design(
            rng, structure="lead", omega_a=omega_a, starts=starts).worst_case.value),
        "structured pid": keep("structured pid", lambda: structured_design(
            rng, structure="pid", omega_a=omega_a, starts=starts).worst_case.value),
    }
    timings = time_side_by_side(candidates, repeats=repeats)
    ref = timings[reference].median_s
    rows = [{"method": name, "median_s": t.median_s, "min_s": t.min_s, "max_s": t.max_s,
             "ratio_to_reference": t.median_s / ref if ref > 0 else None, "worst_case_gamma": results[name]}
            for name, t in timings.items()]
    return {"inertia_range": [rng.minimum, rng.maximum], "reference": reference, "repeats": repeats,
            "rows": rows}
