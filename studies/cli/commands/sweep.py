"""``jointdesign sweep``: robustness over the inertia ratio I / I_hat, linear and (``--simulate``) nonlinear."""

from __future__ import annotations

import argparse

from studies.cli.arguments import add_json_flag, flags, output_directory, positive_float, positive_int
from studies.cli.simulation_options import SIMULATION_FLAGS, add_simulation_arguments, simulation_options
from studies.cli.help import examples

__all__ = ["register", "run", "text"]


def _controller_list(text: str) -> list[str]:
    names = [n.strip() for n in text.split(",") if n.strip()]
    bad = [n for n in names if n not in ("hinf", "pid", "pd")]
    if not names or bad:
        raise argparse.ArgumentTypeError(f"{text!r} is invalid: must be a comma-separated list of hinf, pid, pd")
    return names


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "sweep", help="stability, margins and tracking over I / I_hat",
        description="Sweep the true inertia over a log-spaced range of ratios I/I_hat: exact stability, margins, "
                    "peak |S|, bandwidth and step response per ratio (and, with --simulate, the nonlinear joint's "
                    "tracking). The terminal gets a summary per controller; --out DIR writes the series "
                    "(sweep.csv, simulated.csv) and sweep.png.",
        epilog=examples("jointdesign sweep --controllers hinf,pid,pd --out sweep/",
                        "jointdesign sweep --controllers hinf,pid --simulate --sim-points 9 --out sweep/",
                        "jointdesign sweep --controller-file design.json --points 500"))
    parser.add_argument("--controllers", type=_controller_list, default=["hinf", "pid", "pd"],
                        help="comma-separated paper controllers: hinf,pid,pd")
    parser.add_argument("--controller-file", default=None, metavar="DESIGN.json",
                        help="also sweep a design saved by 'jointdesign synth --save'")
    parser.add_argument("--inertia-est", type=positive_float, default=0.71, metavar="I_HAT",
                        help="inertia estimate the paper controllers are designed for")
    parser.add_argument("--ratio-min", type=positive_float, default=0.01, metavar="RATIO", help="least I / I_hat")
    parser.add_argument("--ratio-max", type=positive_float, default=100.0, metavar="RATIO", help="largest I / I_hat")
    parser.add_argument("--points", type=positive_int, default=2001, help="ratios of the linear sweep")
    parser.add_argument("--frequencies", type=positive_int, default=1000, help="frequency grid points")
    parser.add_argument("--simulate", action="store_true", help="also simulate the nonlinear joint")
    parser.add_argument("--sim-points", type=positive_int, default=25, help="ratios of the simulated sweep")
    add_simulation_arguments(parser, single=False)
    parser.add_argument("--out", default=None, metavar="DIR", help="write sweep.csv, sweep.png (and simulated.csv)")
    add_json_flag(parser)
    parser.set_defaults(handler=run, text=text)


def run(args) -> dict:
    from hinfdesign.errors import InvalidArgumentError

    if not args.ratio_min < args.ratio_max:
        raise InvalidArgumentError("--ratio-max", args.ratio_max, f"a ratio above --ratio-min={args.ratio_min:g}")
    if args.points < 2:
        raise InvalidArgumentError("--points", args.points, "at least 2 ratios")
    from studies.sweeps.linear import require_sweep_fits
    from studies.sweeps.nonlinear import require_simulated_sweep_fits

    if args.out is not None:
        output_directory("--out", args.out, inputs={"--controller-file": args.controller_file, "--csv": args.csv},
                         writes=("sweep.csv", "sweep.png", "simulated.csv"))
    with flags(**SIMULATION_FLAGS, points="--points", frequencies="--frequencies", sim_points="--sim-points"):
        require_sweep_fits(args.points, args.frequencies, names=("points", "frequencies"))
        if args.simulate:
            duration = simulation_options(args)["duration"]
            require_simulated_sweep_fits(args.sim_points, len(args.controllers), duration=duration,
                                         rate_hz=args.rate)
    with flags(**SIMULATION_FLAGS, inertia_est="--inertia-est", ratios="--points", omega="--frequencies",
               sim_points="--sim-points"):
        return _run(args)


def _run(args) -> dict:
    from pathlib import Path

    import numpy as np

    from hinfdesign.paper.controllers import paper_controller

    from studies.sweeps.linear import default_frequencies, default_ratios, linear_sweep

    ratios = default_ratios(args.points, args.ratio_min, args.ratio_max)
    omega = default_frequencies(args.frequencies)
    payload: dict = {"inertia_est": args.inertia_est, "controllers": {}}
    sweeps, simulated = {}, {}
    controllers = {name: paper_controller(name, inertia_est=args.inertia_est) for name in args.controllers}
    if getattr(args, "controller_file", None) is not None:
        from studies.design_file import load_design

        from studies.cli.text import warn_if_other_plant

        design = load_design(args.controller_file)
        warn_if_other_plant(design, f"swept here on the joint 1/(I s^2) over I_hat / I in "
                                    f"[{args.ratio_min:g}, {args.ratio_max:g}]")
        saved = design.joint_controller()
        controllers[saved.name] = saved
    for name, controller in controllers.items():
        sweep = linear_sweep(controller, ratios, omega=omega)
        sweeps[name] = sweep
        payload["controllers"][name] = sweep.to_dict()
    if args.simulate:
        from studies.sweeps.nonlinear import simulated_sweep

        options = simulation_options(args)
        sim_ratios = default_ratios(args.sim_points, args.ratio_min, args.ratio_max)
        for name, controller in controllers.items():
            sim = simulated_sweep(controller, sim_ratios, seed=args.seed, **options)
            simulated[name] = sim.to_dict()
            entry = payload["controllers"][name]
            entry["simulated_ratios"] = sim_ratios
            entry["rms_error_rad"] = sim.metrics.rms_error_rad
            entry["simulated_stable"] = sim.metrics.stable
            entry["simulated_verdict"] = [str(v) for v in sim.metrics.verdict]
        payload["simulation"] = {"duration_s": options["duration"], "rate_hz": args.rate,
                                 "actuator": args.actuator, "trajectory": str(options["trajectory"])}
    if args.out is not None:
        from studies.simulation.plots import plot_sweep, write_sweep_csv

        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        files = [str(write_sweep_csv(sweeps, out / "sweep.csv")),
                 str(plot_sweep(sweeps, out / "sweep.png", simulated=simulated or None))]
        if simulated:
            import csv

            path = out / "simulated.csv"
            with path.open("w", newline="") as handle:
                writer = csv.writer(handle)
                writer.writerow(["controller", "inertia_ratio", "rms_error_rad", "max_error_rad", "stable", "verdict",
                                 "saturated_fraction"])
                for name, sim in simulated.items():
                    for i, ratio in enumerate(np.asarray(sim["ratios"])):
                        writer.writerow([name, ratio, sim["rms_error_rad"][i], sim["max_error_rad"][i],
                                         bool(sim["stable"][i]), sim["verdict"][i], sim["saturated_fraction"][i]])
            files.append(str(path))
        payload["files"] = files
    return payload


def text(payload: dict, args) -> str:
    """Per controller: the exact stable ratios and the range of each series; the series go to --out."""
    from studies.cli import text as fmt

    rows = []
    for name, entry in payload["controllers"].items():
        stable = [bool(v) for v in entry["stable"]]
        pm = [v for v, ok in zip(entry["phase_margin_deg"], stable) if ok and not isinstance(v, str)]
        peak = [v for v, ok in zip(entry["peak_sensitivity"], stable) if ok and not isinstance(v, str)]
        row = [name, fmt.intervals(entry["stable_inertia_ratios"]), f"{sum(stable)} of {len(stable)}",
               f"{fmt.number(min(pm, default=None))} .. {fmt.number(max(pm, default=None))}",
               fmt.number(max(peak, default=None))]
        if "simulated_ratios" in entry:
            ok = entry["simulated_stable"]
            finite = [v for v, s in zip(entry["rms_error_rad"], ok) if s and not isinstance(v, str) and v is not None]
            row += [f"{sum(bool(v) for v in ok)} of {len(ok)}", fmt.number(min(finite, default=None), scale=1e3)]
        rows.append(row)
    headers = ["controller", "stable I/I_hat (exact)", "stable on grid", "phase margin (deg)", "max peak |S|"]
    if any(len(r) > 5 for r in rows):
        headers += ["simulated stable", "best RMS (mrad)"]
    ratios = next(iter(payload["controllers"].values()))["ratios"]
    lines = [f"I/I_hat from {fmt.number(min(ratios))} to {fmt.number(max(ratios))} ({len(ratios)} ratios), "
             f"I_hat = {fmt.number(payload['inertia_est'])}", *fmt.table(rows, headers)]
    if payload.get("files"):
        lines.append("files: " + ", ".join(payload["files"]))
    else:
        lines.append("the series per ratio: --out DIR writes sweep.csv and sweep.png (or --json)")
    return "\n".join(fmt.clip(line) for line in lines)
