"""``jointdesign simulate``: one closed-loop simulation of the nonlinear joint (Sections 2-5).

Example: ``jointdesign simulate --controller pid --scenario underestimated --out run/ --json``.
A ``--scenario`` sets I and I_hat (Section 5; its ``reading`` is reported);
explicit ``--inertia`` / ``--inertia-est`` override it.
"""

from __future__ import annotations

from studies.cli.arguments import add_json_flag, flags, output_directory, positive_float
from studies.cli.simulation_options import SIMULATION_FLAGS, add_simulation_arguments, simulation_options

__all__ = ["register", "run"]

_DEFAULT_INERTIA = 0.71


def register(subparsers) -> None:
    parser = subparsers.add_parser("simulate", help="simulate the joint under one of the paper's controllers")
    parser.add_argument("--controller", choices=("hinf", "pid", "pd"), default="hinf")
    parser.add_argument("--inertia", type=positive_float, default=None, metavar="I", help="true inertia (kg m^2)")
    parser.add_argument("--inertia-est", type=positive_float, default=None, metavar="I_HAT",
                        help="inertia estimate the controller is designed for (default 0.71)")
    parser.add_argument("--scenario", default=None, metavar="NAME",
                        help="a Section 5 scenario: nominal, overestimated, overestimated-swapped, underestimated")
    add_simulation_arguments(parser)
    parser.add_argument("--out", default=None, metavar="DIR", help="write timeseries.csv and timeseries.png here")
    add_json_flag(parser)
    parser.set_defaults(handler=run)


def run(args) -> dict:
    if args.out is not None:
        output_directory("--out", args.out)
    with flags(**SIMULATION_FLAGS, inertia="--inertia", inertia_est="--inertia-est", scenario="--scenario"):
        return _run(args)


def _run(args) -> dict:
    from pathlib import Path

    from hinfdesign.analysis import stable_inertia_ratios
    from hinfdesign.paper.controllers import paper_controller

    from studies.simulation.scenarios import get_scenario
    from studies.simulation.joint import JointParameters, simulate

    scenario = get_scenario(args.scenario) if args.scenario is not None else None
    inertia = args.inertia if args.inertia is not None else scenario.inertia if scenario else _DEFAULT_INERTIA
    inertia_est = (args.inertia_est if args.inertia_est is not None else
                   scenario.inertia_est if scenario else _DEFAULT_INERTIA)
    options = simulation_options(args)
    controller = paper_controller(args.controller, inertia_est=inertia_est)
    params = JointParameters.batch(inertia=inertia, coulomb_friction=args.coulomb, viscous_friction=args.viscous,
                                   disturbance=args.disturbance, length_noise=args.noise)
    result = simulate(controller, params, seed=args.seed, **options)
    payload = {"controller": controller.name, "inertia": inertia, "inertia_est": inertia_est,
               "inertia_ratio": inertia / inertia_est,
               "scenario": scenario.to_dict() if scenario else None}
    payload.update(result.metrics.run(0))
    payload["linear_stable"] = any(lo < inertia / inertia_est < hi for lo, hi in stable_inertia_ratios(controller))
    payload.update({"samples": result.samples, "rate_hz": args.rate, "duration_s": options["duration"],
                    "description": result.description})
    if args.out is not None:
        from studies.simulation.plots import plot_time_series, write_time_series_csv

        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        title = f"{controller.name}: I = {inertia:g}, I_hat = {inertia_est:g}" + \
            (f" ({scenario.reading})" if scenario else "")
        payload["files"] = [str(write_time_series_csv(result, out / "timeseries.csv")),
                            str(plot_time_series(result, out / "timeseries.png", title=title,
                                                 force_limit=None if args.actuator == "ideal" else 510.0))]
    return payload


