"""``jointdesign simulate``: one closed-loop simulation of the nonlinear joint (Sections 2-5).

Example: ``jointdesign simulate --controller pid --scenario underestimated --out run/ --json``.
A ``--scenario`` sets I and I_hat (Section 5; its ``reading`` is reported);
explicit ``--inertia`` / ``--inertia-est`` override it.
"""

from __future__ import annotations

from studies.cli.arguments import add_json_flag, flags, output_directory, positive_float
from studies.cli.simulation_options import SIMULATION_FLAGS, add_simulation_arguments, simulation_options
from studies.cli.help import examples

__all__ = ["register", "run", "text"]

_DEFAULT_INERTIA = 0.71


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "simulate", help="simulate the nonlinear joint under one controller",
        description="One closed-loop simulation of the nonlinear joint (two hydraulic actuators with force loops, "
                    "allocation, sampled controller, sensors, friction): tracking error, forces, verdict. "
                    "--out DIR writes the time series (CSV) and a Figure 5/6-style plot.",
        epilog=examples("jointdesign simulate --controller pid --scenario overestimated",
                        "jointdesign simulate --controller hinf --trajectory sine --amplitude 0.2 --out run/",
                        "jointdesign simulate --controller-file design.json --inertia 0.36"))
    parser.add_argument("--controller", choices=("hinf", "pid", "pd"), default="hinf",
                        help="hinf: lead of Eq. 22; pid: Eqs. 12-17; pd: baseline of Figure 4")
    parser.add_argument("--controller-file", default=None, metavar="DESIGN.json",
                        help="a design saved by 'jointdesign synth --save' instead of --controller")
    parser.add_argument("--inertia", type=positive_float, default=None, metavar="I",
                        help="true inertia in kg m^2 (default: the scenario's, else 0.71)")
    parser.add_argument("--inertia-est", type=positive_float, default=None, metavar="I_HAT",
                        help="inertia estimate the controller is designed for (default: the scenario's, else 0.71)")
    parser.add_argument("--scenario", default=None, metavar="NAME",
                        help="a Section 5 scenario: nominal, overestimated, overestimated-swapped, underestimated")
    add_simulation_arguments(parser)
    parser.add_argument("--out", default=None, metavar="DIR", help="write timeseries.csv and timeseries.png here")
    add_json_flag(parser)
    parser.set_defaults(handler=run, text=text)


def run(args) -> dict:
    if args.out is not None:
        output_directory("--out", args.out, inputs={"--controller-file": args.controller_file, "--csv": args.csv},
                         writes=("timeseries.csv", "timeseries.png"))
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
    if getattr(args, "controller_file", None) is not None:
        from studies.design_file import load_design

        controller = load_design(args.controller_file).joint_controller(inertia_est)
    else:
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




def text(payload: dict, args) -> str:
    from studies.cli import text as fmt

    scenario = payload.get("scenario")
    rows = [("controller", payload["controller"]),
            ("joint", f"I = {fmt.number(payload['inertia'])}, I_hat = {fmt.number(payload['inertia_est'])} "
                      f"(I/I_hat = {fmt.number(payload['inertia_ratio'])})"),
            ("scenario", scenario["reading"] if scenario else None),
            ("run", f"{fmt.number(payload['duration_s'])} s at {fmt.number(payload['rate_hz'])} Hz, "
                    f"{payload['samples']} samples"),
            ("verdict", f"{payload['verdict']} (linear loop {'stable' if payload['linear_stable'] else 'unstable'})"),
            ("RMS error", fmt.number(payload["rms_error_rad"], unit="mrad", scale=1e3)),
            ("max error", fmt.number(payload["max_error_rad"], unit="mrad", scale=1e3)),
            ("peak forces", ", ".join(fmt.number(f) for f in payload["peak_forces_N"]) + " N"),
            ("saturated", f"{fmt.number(100 * payload['saturated_fraction'], 3)} % of the time"),
            ("diverged at", None if payload.get("divergence_time_s") is None
             else f"{fmt.number(payload['divergence_time_s'])} s"),
            ("model", payload["description"]),
            ("files", ", ".join(payload["files"]) if payload.get("files") else None)]
    return "\n".join(fmt.fields(rows))

