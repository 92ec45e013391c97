"""``jointdesign simulate``: one closed-loop simulation, on the design's own plant or on the nonlinear joint.

Example: ``jointdesign simulate --controller-file design.json --out run/``. Which loop runs:

- a design file's own plant (a SISO LTI plant in a sampled loop, :mod:`studies.simulation.plant_loop`)
  unless the design is for the joint's 1/(I_hat s^2);
- ``--plant EXPR``: that plant, with the design's or the paper's controller;
- the nonlinear joint (Sections 2-5) for the paper's controllers, joint designs and ``--joint``.

A design run on a plant it was not designed for says so in one note. A ``--scenario`` sets I
and I_hat of the joint (Section 5; its ``reading`` is reported); explicit ``--inertia`` /
``--inertia-est`` override it. The verdict is the sampled linear loop's (its closed-loop
poles), never the error signal's alone.
"""

from __future__ import annotations

import math
import warnings

from studies.cli.arguments import add_json_flag, flags, output_directory, positive_float
from studies.cli.simulation_options import SIMULATION_FLAGS, add_simulation_arguments, simulation_options
from studies.cli.help import examples
from studies.cli.text import warn_if_other_plant

__all__ = ["register", "run", "text"]

_DEFAULT_INERTIA = 0.71
_DEFAULT_RATE_HZ = 1000.0
#: The default duration of a plant loop's step: this many settling times of the continuous loop ...
_SETTLING_TIMES = 3.0
#: ... within these bounds (s) and at most this many samples.
_DEFAULT_DURATION_RANGE = (1.0, 60.0)
_MAX_DEFAULT_SAMPLES = 60_000
_JOINT_ONLY = ("scenario", "inertia", "inertia_est")


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "simulate", help="simulate a design on its own plant, or the nonlinear joint under one controller",
        description="One closed-loop simulation. A design file runs on its own plant: the ZOH-sampled plant "
                    "with the Tustin controller at --rate, actuator saturation (--u-max), measurement noise and "
                    "an input disturbance; a step reference gives rise time, settling time, overshoot and peak "
                    "control. The paper's controllers, designs for the joint and --joint run the nonlinear joint "
                    "(two hydraulic actuators with force loops, allocation, sensors, friction). The verdict comes from "
                    "the sampled loop's closed-loop poles. --out DIR writes the time series (CSV) and a plot.",
        epilog=examples("jointdesign simulate --controller-file design.json --out run/",
                        'jointdesign simulate --controller-file design.json --plant "1/(s*(s+2.5))" --u-max 20',
                        "jointdesign simulate --controller pid --scenario overestimated",
                        "jointdesign simulate --controller hinf --trajectory sine --amplitude 0.2 --out run/"))
    parser.add_argument("--controller", choices=("hinf", "pid", "pd"), default="hinf",
                        help="hinf: lead of Eq. 22; pid: Eqs. 12-17; pd: baseline of Figure 4")
    parser.add_argument("--controller-file", default=None, metavar="DESIGN.json",
                        help="a saved design (synth/design/robust --save) instead of --controller")
    parser.add_argument("--plant", default=None, metavar="EXPR",
                        help="run on this SISO plant G(s), an expression in s (default: the design's own plant)")
    parser.add_argument("--joint", action="store_true", help="run on the nonlinear joint whatever the design")
    parser.add_argument("--u-max", type=positive_float, default=None, metavar="U",
                        help="plant loop: saturation |u| <= U of the control signal (default none)")
    parser.add_argument("--inertia", type=positive_float, default=None, metavar="I",
                        help="joint: true inertia in kg m^2 (default: the scenario's, else a joint design's I_hat, "
                             "else 0.71)")
    parser.add_argument("--inertia-est", type=positive_float, default=None, metavar="I_HAT",
                        help="joint: inertia estimate the controller is designed for (default: the scenario's, "
                             "else a joint design's, else 0.71)")
    parser.add_argument("--scenario", default=None, metavar="NAME",
                        help="joint: a Section 5 scenario: nominal, overestimated, overestimated-swapped, "
                             "underestimated")
    add_simulation_arguments(parser, trajectories=("step", "ramp", "quintic", "sine", "experiment", "csv"),
                             default_trajectory=None, default_rate=None)
    parser.add_argument("--out", default=None, metavar="DIR",
                        help="write timeseries.csv and timeseries.png here")
    add_json_flag(parser)
    parser.set_defaults(handler=run, text=text)


def run(args) -> dict:
    if args.out is not None:
        output_directory("--out", args.out, inputs={"--controller-file": args.controller_file, "--csv": args.csv},
                         writes=("timeseries.csv", "timeseries.png"))
    with flags(**SIMULATION_FLAGS, inertia="--inertia", inertia_est="--inertia-est", scenario="--scenario",
               plant="--plant", controller="--controller", u_max="--u-max", noise="--noise"):
        design = None
        if args.controller_file is not None:
            from studies.design_file import load_design

            design = load_design(args.controller_file)
        if args.rate is None:  # the rate the design was made for, else the simulator's 1 kHz
            args.rate = float((design.record.get("rate_hz") if design is not None else None) or _DEFAULT_RATE_HZ)
        if args.joint and args.plant is not None:
            from hinfdesign.errors import InvalidArgumentError

            raise InvalidArgumentError("--joint", True, "either --joint or --plant EXPR, not both")
        on_joint = args.joint or (args.plant is None and (design is None or design.inertia_est is not None))
        return _run_joint(args, design) if on_joint else _run_plant(args, design)


def _refuse(args, names, where: str) -> None:
    from hinfdesign.errors import InvalidArgumentError

    for name in names:
        value = getattr(args, name)
        if value not in (None, 0.0, False):
            flag = "--" + name.replace("_", "-")
            raise InvalidArgumentError(flag, value, f"used {where}")


def _plant_text(system) -> str:
    from hinfdesign.numerics.polynomials import tf_coefficients
    from studies.cli.text import transfer_function

    return transfer_function(*tf_coefficients(system))


def _joint_sampled_loop(controller, inertia: float, options: dict, rate_hz: float):
    """The linear sampled loop of the joint at rest: ZOH of 1/(I s^2) (behind the small-signal force loop of
    the hydraulic actuators), with the realised feedback discretised as the simulator runs it."""
    import control

    from studies.simulation.actuators import HydraulicActuator
    from studies.simulation.discretize import discretize_controller
    from studies.simulation.plant_loop import sampled_loop

    dc = discretize_controller(controller, rate_hz=rate_hz, velocity_filter_hz=options["velocity_filter_hz"])
    plant = control.tf([1.0], [inertia, 0.0, 0.0])
    if isinstance(options["actuator"], HydraulicActuator):
        w = 2.0 * math.pi * float(HydraulicActuator.bandwidth_hz(0.0))
        plant = plant * control.tf([w], [1.0, w])
    return sampled_loop(plant, dc.realised_feedback(), rate_hz=rate_hz)


def _run_joint(args, design) -> dict:
    from pathlib import Path

    from hinfdesign.analysis import stable_inertia_ratios
    from hinfdesign.paper.controllers import paper_controller

    from studies.simulation.scenarios import get_scenario
    from studies.simulation.joint import JointParameters, simulate

    _refuse(args, ("u_max",), "with --plant or a design's own plant (the joint's actuators saturate at 510 N)")
    if args.trajectory is None:
        args.trajectory = "experiment"
    scenario = get_scenario(args.scenario) if args.scenario is not None else None
    own = design.inertia_est if design is not None and design.inertia_est is not None else _DEFAULT_INERTIA
    inertia = args.inertia if args.inertia is not None else scenario.inertia if scenario else own
    inertia_est = args.inertia_est if args.inertia_est is not None else scenario.inertia_est if scenario else own
    warn_if_other_plant(design, f"run here on the joint 1/(I s^2) with I = {inertia:g} (--joint)")
    options = simulation_options(args)
    controller = design.joint_controller(inertia_est) if design is not None else \
        paper_controller(args.controller, inertia_est=inertia_est)
    params = JointParameters.batch(inertia=inertia, coulomb_friction=args.coulomb, viscous_friction=args.viscous,
                                   disturbance=args.disturbance, length_noise=args.noise)
    result = simulate(controller, params, seed=args.seed, **options)
    loop = _joint_sampled_loop(controller, inertia, options, args.rate)
    payload = {"controller": controller.name, "plant": "joint", "inertia": inertia, "inertia_est": inertia_est,
               "inertia_ratio": inertia / inertia_est,
               "scenario": scenario.to_dict() if scenario else None}
    payload.update(result.metrics.run(0))
    payload["error_verdict"] = payload["verdict"]
    if not loop.stable:  # the loop decides, not the error signal (a loop at rest shows no error)
        payload.update(verdict="unstable", stable=False)
    payload["linear_stable"] = any(lo < inertia / inertia_est < hi for lo, hi in stable_inertia_ratios(controller))
    payload.update({"sampled_loop_stable": loop.stable, "sampled_loop_spectral_radius": loop.spectral_radius,
                    "samples": result.samples, "rate_hz": args.rate, "duration_s": options["duration"],
                    "description": result.description})
    if args.out is not None:
        from studies.simulation.plots import plot_time_series, write_time_series_csv

        out = Path(args.out)
        title = f"{controller.name}: I = {inertia:g}, I_hat = {inertia_est:g}" + \
            (f" ({scenario.reading})" if scenario else "")
        payload["files"] = [str(write_time_series_csv(result, out / "timeseries.csv")),
                            str(plot_time_series(result, out / "timeseries.png", title=title,
                                                 force_limit=None if args.actuator == "ideal" else 510.0))]
    return payload


def _plant_trajectory(args):
    from studies.simulation.plant_loop import RampTrajectory
    from studies.simulation.trajectories import SineTrajectory, StepTrajectory, check_sampled, make_trajectory

    name = args.trajectory or "step"
    amplitude = 1.0 if args.amplitude is None else args.amplitude
    if args.csv is not None and name != "csv":
        make_trajectory(name, csv_path=args.csv)  # refuses, naming --csv
    if name == "step":
        trajectory = StepTrajectory(amplitude=amplitude, t0=0.0, center=0.0)
    elif name == "ramp":
        trajectory = RampTrajectory(slope=amplitude)
    elif name == "sine":
        trajectory = SineTrajectory(amplitude=amplitude, frequency=args.frequency, center=0.0)
    else:
        trajectory = make_trajectory(name, amplitude=args.amplitude, move_time=args.move_time, center=0.0,
                                     csv_path=args.csv)
    check_sampled(trajectory, args.rate)
    return trajectory


def _reference_text(trajectory) -> str:
    """The reference in the plant's own units (the trajectories' own texts speak of the joint's radians)."""
    if trajectory.name == "step":
        return f"step of {trajectory.amplitude:g} at t = 0"
    if trajectory.name == "sine":
        return f"sine of amplitude {trajectory.amplitude:g} at {trajectory.frequency:g} Hz"
    return str(trajectory)


def _default_duration(args, continuous) -> float:
    """A step's default window: a few continuous settling times, bounded; else the trajectory's own."""
    low, high = _DEFAULT_DURATION_RANGE
    high = min(high, _MAX_DEFAULT_SAMPLES / args.rate)
    settling = None if continuous is None else continuous.settling_time_s
    return min(high, max(low, _SETTLING_TIMES * settling)) if settling else min(high, 10.0)


def _run_plant(args, design) -> dict:
    from pathlib import Path

    from hinfdesign.errors import InvalidArgumentError
    from hinfdesign.numerics.polynomials import tf_coefficients
    from hinfdesign.paper.controllers import paper_controller
    from hinfdesign.plant_loop import analyze_plant_loop
    from hinfdesign.synthesis.sampled import fastest_pole
    from hinfdesign.synthesis.tf_expression import parse_tf

    from studies.simulation.plant_loop import sampled_loop, simulate_plant
    from studies.simulation.step_metrics import loop_step_metrics, sampled_step_metrics

    _refuse(args, _JOINT_ONLY + ("coulomb", "viscous", "preload", "rate_limit", "velocity_filter"),
            "with the joint (--joint; on a plant, saturate with --u-max)")
    for flag, value, default in (("--actuator", args.actuator, "hydraulic"), ("--allocation", args.allocation,
                                                                              "two-norm")):
        if value != default:
            raise InvalidArgumentError(flag, value, f"left at {default!r} on a SISO plant (the joint's)")
    plant = parse_tf(args.plant, name="--plant") if args.plant is not None else design.plant
    if design is not None:
        controller, name, designed_for = design.controller, f"design {design.name}", design.plant
    else:
        from hinfdesign.paper.plant import joint_plant

        joint = paper_controller(args.controller)
        controller, name, designed_for = joint.feedback, joint.name, joint_plant(joint.inertia_est)
    if not _same_plant(designed_for, plant):
        warnings.warn(f"{name if design is not None else 'the ' + name + ' controller'} was designed for G = "
                      f"{_plant_text(designed_for)}, run here on G = {args.plant} (--plant)", UserWarning,
                      stacklevel=2)
    sampled_loop(plant, controller, rate_hz=args.rate)  # refuses an improper plant or controller first
    trajectory = _plant_trajectory(args)
    analysis = analyze_plant_loop(plant, controller)
    continuous = loop_step_metrics(plant, controller) if analysis.stable else None
    duration = args.duration if args.duration is not None else \
        _default_duration(args, continuous) if trajectory.name == "step" else min(
            trajectory.default_duration, _MAX_DEFAULT_SAMPLES / args.rate)
    result = simulate_plant(plant, controller, trajectory, duration=duration, rate_hz=args.rate, u_max=args.u_max,
                            noise=args.noise, disturbance=args.disturbance, seed=args.seed)
    loop = result.loop
    num, den = tf_coefficients(plant)
    payload = {"controller": design.name if design is not None else name, "plant": {"num": num, "den": den}, "trajectory": _reference_text(trajectory),
               "verdict": str(result.verdict[0]), "stable": bool(result.verdict[0] == "stable"),
               "continuous_loop_stable": analysis.stable,
               "sampled_loop": {"rate_hz": loop.rate_hz, "stable": loop.stable,
                                "spectral_radius": loop.spectral_radius,
                                "controller_fastest_pole_rad_s": fastest_pole(controller),
                                "nyquist_rad_s": math.pi * loop.rate_hz},
               "u_max": args.u_max, "noise": args.noise, "disturbance": args.disturbance,
               "rms_error": float(result.rms_error()[0]),
               "max_error": _finite_max(result.error[0]), "peak_control": _finite_max(result.control[0]),
               "saturated_fraction": float(result.saturated_fraction[0]),
               "divergence_time_s": None if math.isinf(result.divergence_time_s[0])
               else float(result.divergence_time_s[0]),
               "samples": int(result.time.size), "rate_hz": args.rate, "duration_s": duration,
               "description": result.description, "step": None,
               "continuous_step": None if continuous is None else continuous.to_dict()}
    if trajectory.name == "step" and loop.stable and result.verdict[0] == "stable":
        final = float(loop.steady_state([trajectory.amplitude, args.disturbance, 0.0])[0])
        metrics = sampled_step_metrics(result.time, result.output[0], final_value=final,
                                       control=result.control[0])
        payload["step"] = None if metrics is None else metrics.to_dict()
    if args.out is not None:
        from studies.simulation.plant_plots import plot_plant_run, write_plant_run_csv

        out = Path(args.out)
        title = f"{name} on G = {_plant_text(plant)}, {args.rate:g} Hz"
        payload["files"] = [str(write_plant_run_csv(result, out / "timeseries.csv")),
                            str(plot_plant_run(result, out / "timeseries.png", title=title, u_max=args.u_max))]
    return payload


def _same_plant(a, b) -> bool:
    import numpy as np

    from hinfdesign.numerics.polynomials import tf_coefficients

    (na, da), (nb, db) = tf_coefficients(a), tf_coefficients(b)
    return na.size == nb.size and da.size == db.size and \
        np.allclose(na / da[0], nb / db[0], rtol=1e-9, atol=0.0) and np.allclose(da / da[0], db / db[0], rtol=1e-9)


def _finite_max(values):
    import numpy as np

    finite = np.abs(values[np.isfinite(values)])
    return float(np.max(finite)) if finite.size and finite.size == values.size else math.inf


def text(payload: dict, args) -> str:
    from studies.cli import text as fmt

    if payload.get("plant") == "joint":
        return _joint_text(payload, fmt)
    loop = payload["sampled_loop"]
    verdict = payload["verdict"]
    if not loop["stable"]:
        verdict = (f"UNSTABLE at {fmt.number(loop['rate_hz'])} Hz: closed-loop |z| = {loop['spectral_radius']:.6g} "
                   f"(controller pole {fmt.number(loop['controller_fastest_pole_rad_s'])} rad/s, Nyquist "
                   f"{fmt.number(loop['nyquist_rad_s'])} rad/s; continuous loop "
                   f"{'stable' if payload['continuous_loop_stable'] else 'unstable'})")
    else:
        verdict += f" (sampled loop: largest closed-loop |z| = {loop['spectral_radius']:.10g})"
    rows = [("controller", payload["controller"]),
            ("plant", fmt.transfer_function(payload["plant"]["num"], payload["plant"]["den"])),
            ("reference", payload["trajectory"]),
            ("run", f"{fmt.number(payload['duration_s'])} s at {fmt.number(payload['rate_hz'])} Hz, "
                    f"{payload['samples']} samples" + (f", |u| <= {fmt.number(payload['u_max'])}"
                                                       if payload["u_max"] is not None else "")),
            ("verdict", verdict),
            ("step (sampled)", _step_text(payload["step"])),
            ("step (continuous)", _step_text(payload["continuous_step"])),
            ("RMS error", fmt.number(payload["rms_error"])),
            ("peak control", fmt.number(payload["peak_control"])),
            ("saturated", f"{fmt.number(100 * payload['saturated_fraction'], 3)} % of the time"
             if payload["u_max"] is not None else None),
            ("diverged at", None if payload.get("divergence_time_s") is None
             else f"{fmt.number(payload['divergence_time_s'])} s"),
            ("files", ", ".join(payload["files"]) if payload.get("files") else None)]
    return "\n".join(fmt.fields(rows))


def _step_text(step):
    """A step-metrics record of the payload as one line (:class:`~studies.simulation.step_metrics.StepMetrics`)."""
    from studies.simulation.step_metrics import StepMetrics

    return None if step is None else str(StepMetrics(**step))


def _joint_text(payload, fmt) -> str:
    scenario = payload.get("scenario")
    verdict = payload["verdict"]
    if payload["verdict"] != payload["error_verdict"]:
        verdict += (f" (sampled linear loop at {fmt.number(payload['rate_hz'])} Hz: largest closed-loop |z| = "
                    f"{payload['sampled_loop_spectral_radius']:.6g}; the error signal alone: "
                    f"{payload['error_verdict']})")
    else:
        verdict += f" (linear loop {'stable' if payload['linear_stable'] else 'unstable'})"
    rows = [("controller", payload["controller"]),
            ("joint", f"I = {fmt.number(payload['inertia'])}, I_hat = {fmt.number(payload['inertia_est'])} "
                      f"(I/I_hat = {fmt.number(payload['inertia_ratio'])})"),
            ("scenario", scenario["reading"] if scenario else None),
            ("run", f"{fmt.number(payload['duration_s'])} s at {fmt.number(payload['rate_hz'])} Hz, "
                    f"{payload['samples']} samples"),
            ("verdict", verdict),
            ("RMS error", fmt.number(payload["rms_error_rad"], unit="mrad", scale=1e3)),
            ("max error", fmt.number(payload["max_error_rad"], unit="mrad", scale=1e3)),
            ("peak forces", ", ".join(fmt.number(f) for f in payload["peak_forces_N"]) + " N"),
            ("saturated", f"{fmt.number(100 * payload['saturated_fraction'], 3)} % of the time"),
            ("diverged at", None if payload.get("divergence_time_s") is None
             else f"{fmt.number(payload['divergence_time_s'])} s"),
            ("model", payload["description"]),
            ("files", ", ".join(payload["files"]) if payload.get("files") else None)]
    return "\n".join(fmt.fields(rows))
