"""``jointdesign simulate``: one closed-loop simulation of the nonlinear joint (Sections 2-5).

Example: ``jointdesign simulate --controller pid --scenario underestimated --out run/ --json``.
A ``--scenario`` sets I and I_hat (Section 5; its ``reading`` is reported);
explicit ``--inertia`` / ``--inertia-est`` override it.
"""

from __future__ import annotations

from .cli import add_json_flag, finite_float, positive_float

__all__ = ["register", "run", "add_simulation_arguments", "simulation_options"]

_DEFAULT_INERTIA = 0.71


def add_simulation_arguments(parser, *, single: bool = True) -> None:
    """Options shared by simulate, sweep --simulate and montecarlo."""
    parser.add_argument("--trajectory", choices=("step", "quintic", "sine", "experiment", "csv"),
                        default="experiment", help="reference motion (default: the experiment-like motion)")
    parser.add_argument("--amplitude", type=finite_float, default=None, metavar="RAD",
                        help="step size, sine amplitude or move size in rad")
    parser.add_argument("--frequency", type=positive_float, default=0.5, metavar="HZ", help="sine frequency")
    parser.add_argument("--move-time", type=positive_float, default=1.0, metavar="S",
                        help="duration of each quintic move (quintic, experiment)")
    parser.add_argument("--csv", default=None, metavar="PATH", help="CSV with columns time,angle (--trajectory csv)")
    parser.add_argument("--allocation", choices=("two-norm", "inf-norm", "preload", "qp"), default="two-norm",
                        help="torque-to-force allocation (default two-norm, as in Section 5)")
    parser.add_argument("--preload", type=finite_float, default=0.0, metavar="N", help="internal preload force")
    parser.add_argument("--actuator", choices=("hydraulic", "ideal"), default="hydraulic",
                        help="hydraulic: 100-50 Hz force loops with 510 N saturation; ideal: forces as commanded")
    parser.add_argument("--rate-limit", type=positive_float, default=None, metavar="N_PER_S",
                        help="actuator force rate limit")
    parser.add_argument("--duration", type=finite_float, default=None, metavar="S",
                        help="simulated time (default: the trajectory's)")
    parser.add_argument("--rate", type=positive_float, default=1000.0, metavar="HZ", help="controller sample rate")
    parser.add_argument("--velocity-filter", type=positive_float, default=None, metavar="HZ",
                        help="bandwidth of the filtered differentiator (default min(100, rate/10))")
    if single:
        parser.add_argument("--noise", type=finite_float, default=0.0, metavar="M",
                            help="standard deviation of each length sensor's noise")
        parser.add_argument("--coulomb", type=finite_float, default=0.0, metavar="NM", help="Coulomb friction")
        parser.add_argument("--viscous", type=finite_float, default=0.0, metavar="NMS", help="viscous friction")
        parser.add_argument("--disturbance", type=finite_float, default=0.0, metavar="NM",
                            help="constant disturbance torque")
    parser.add_argument("--seed", type=int, default=0, help="seed of the sensor noise (and samples)")


def simulation_options(args) -> dict:
    """Build trajectory, actuator and allocator from parsed arguments; checks the duration."""
    from hinfdesign.errors import InvalidArgumentError

    from .actuators import make_actuator
    from .allocators import make_allocator
    from .trajectories import make_trajectory

    trajectory = make_trajectory(args.trajectory, amplitude=args.amplitude, frequency=args.frequency,
                                 move_time=args.move_time, csv_path=args.csv)
    duration = trajectory.default_duration if args.duration is None else args.duration
    if not duration > 0:
        raise InvalidArgumentError("duration", args.duration, "a finite number of seconds > 0")
    return {"trajectory": trajectory, "duration": duration, "rate_hz": args.rate,
            "actuator": make_actuator(args.actuator, rate_limit=args.rate_limit),
            "allocator": make_allocator(args.allocation, preload=args.preload),
            "velocity_filter_hz": args.velocity_filter}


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
    from pathlib import Path

    from hinfdesign.analysis import stable_inertia_ratios
    from hinfdesign.controllers import paper_controller

    from .scenarios import get_scenario
    from .simulation import JointParameters, simulate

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
        from .sim_plots import plot_time_series, write_time_series_csv

        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        title = f"{controller.name}: I = {inertia:g}, I_hat = {inertia_est:g}" + \
            (f" ({scenario.reading})" if scenario else "")
        payload["files"] = [str(write_time_series_csv(result, out / "timeseries.csv")),
                            str(plot_time_series(result, out / "timeseries.png", title=title,
                                                 force_limit=None if args.actuator == "ideal" else 510.0))]
    return payload


