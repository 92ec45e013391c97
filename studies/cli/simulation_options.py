"""Options shared by ``simulate``, ``sweep --simulate`` and ``montecarlo``: motion, actuators, allocation, timing."""

from __future__ import annotations

from studies.cli.arguments import finite_float, positive_float, seed

__all__ = ["add_simulation_arguments", "simulation_options", "SIMULATION_FLAGS"]

#: Library argument names of the simulator and its parts -> the flags above that set them.
SIMULATION_FLAGS = {
    "amplitude": "--amplitude", "frequency": "--frequency", "move_time": "--move-time", "csv": "--csv",
    "preload": "--preload", "rate_limit": "--rate-limit", "duration": "--duration", "rate": "--rate",
    "rate_hz": "--rate", "velocity_filter_hz": "--velocity-filter", "length_noise": "--noise",
    "coulomb_friction": "--coulomb", "viscous_friction": "--viscous", "disturbance": "--disturbance",
    "seed": "--seed",
}


def add_simulation_arguments(parser, *, single: bool = True,
                             trajectories: tuple[str, ...] = ("step", "quintic", "sine", "experiment", "csv"),
                             default_trajectory: str | None = "experiment", default_rate: float | None = 1000.0) -> None:
    """Options shared by simulate, sweep --simulate and montecarlo (``simulate`` adds the ramp of a plant loop)."""
    parser.add_argument("--trajectory", choices=trajectories, default=default_trajectory,
                        help="reference motion (default: the experiment-like motion on the joint, "
                             "a unit step on a plant)")
    parser.add_argument("--amplitude", type=finite_float, default=None, metavar="RAD",
                        help="step size, sine amplitude, ramp slope (per s) or move size (rad on the joint)")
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
    parser.add_argument("--rate", type=positive_float, default=default_rate, metavar="HZ",
                        help="controller sample rate" + ("" if default_rate else " (default: a design file's rate, "
                                                                              "else 1000)"))
    parser.add_argument("--velocity-filter", type=positive_float, default=None, metavar="HZ",
                        help="bandwidth of the filtered differentiator (default min(100, rate/10))")
    if single:
        parser.add_argument("--noise", type=finite_float, default=0.0, metavar="M",
                            help="standard deviation of each length sensor's noise (m; on a plant: of the "
                                 "measured output)")
        parser.add_argument("--coulomb", type=finite_float, default=0.0, metavar="NM", help="Coulomb friction")
        parser.add_argument("--viscous", type=finite_float, default=0.0, metavar="NMS", help="viscous friction")
        parser.add_argument("--disturbance", type=finite_float, default=0.0, metavar="NM",
                            help="constant disturbance torque (on a plant: added to the plant's input)")
    parser.add_argument("--seed", type=seed, default=0, help="seed of the sensor noise (and samples)")


def simulation_options(args) -> dict:
    """Build trajectory, actuator and allocator from parsed arguments; checks the duration."""
    from hinfdesign.errors import InvalidArgumentError

    from studies.simulation.actuators import make_actuator
    from studies.simulation.allocators import make_allocator
    from studies.simulation.trajectories import make_trajectory

    trajectory = make_trajectory(args.trajectory, amplitude=args.amplitude, frequency=args.frequency,
                                 move_time=args.move_time, csv_path=args.csv)
    duration = trajectory.default_duration if args.duration is None else args.duration
    if not duration > 0:
        raise InvalidArgumentError("duration", args.duration, "a finite number of seconds > 0")
    return {"trajectory": trajectory, "duration": duration, "rate_hz": args.rate,
            "actuator": make_actuator(args.actuator, rate_limit=args.rate_limit),
            "allocator": make_allocator(args.allocation, preload=args.preload),
            "velocity_filter_hz": args.velocity_filter}
