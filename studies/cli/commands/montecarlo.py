"""``jointdesign montecarlo``: distributions of the tracking metrics over uncertain joints."""

from __future__ import annotations

import argparse

from studies.cli.arguments import add_json_flag, finite_float, flags, output_directory, positive_float, positive_int
from studies.cli.simulation_options import SIMULATION_FLAGS, add_simulation_arguments, simulation_options
from studies.cli.help import examples

__all__ = ["register", "run", "text"]

# Below this many samples the process pool's start-up costs more than it saves.
_PROCESS_DEFAULT_FROM = 200


def _controllers(text: str) -> list[str]:
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names or any(n not in ("hinf", "pid", "pd") for n in names):
        raise argparse.ArgumentTypeError(f"{text!r} is invalid: must be a comma-separated list of hinf, pid, pd")
    return names


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "montecarlo", help="Monte Carlo over inertia, actuator bandwidth, friction, noise",
        description="Simulate the nonlinear joint for random joints (inertia ratio log-uniform, actuator "
                    "bandwidth, Coulomb and viscous friction, sensor noise, all seeded) under each controller, "
                    "and report the distributions of the tracking error and forces. Runs serially, on local "
                    "processes or on a Dask cluster (extra jointdesign[dask]).",
        epilog=examples("jointdesign montecarlo --samples 200", "jointdesign montecarlo --samples 2000 --executor "
                        "process --out mc/",
                        "jointdesign montecarlo --samples 5000 --executor dask --scheduler tcp://HOST:8786"))
    parser.add_argument("--samples", type=positive_int, required=True, help="number of random joints")
    parser.add_argument("--controllers", type=_controllers, default=["hinf", "pid"],
                        help="comma-separated paper controllers: hinf,pid,pd")
    parser.add_argument("--inertia-est", type=positive_float, default=0.71, metavar="I_HAT",
                        help="inertia estimate the controllers are designed for")
    parser.add_argument("--ratio-min", type=positive_float, default=0.5, metavar="RATIO",
                        help="least I / I_hat (log-uniform)")
    parser.add_argument("--ratio-max", type=positive_float, default=2.0, metavar="RATIO", help="largest I / I_hat")
    parser.add_argument("--bandwidth-spread", type=finite_float, default=0.2, metavar="FRACTION",
                        help="actuator bandwidth factor uniform in 1 +- this")
    parser.add_argument("--coulomb-max", type=finite_float, default=1.0, metavar="NM",
                        help="Coulomb friction uniform in [0, this] N m")
    parser.add_argument("--viscous-max", type=finite_float, default=0.5, metavar="NMS",
                        help="viscous friction uniform in [0, this] N m s/rad")
    parser.add_argument("--noise-max", type=finite_float, default=1e-5, metavar="M",
                        help="length-sensor noise standard deviation uniform in [0, this] m")
    parser.add_argument("--executor", choices=("serial", "process", "dask"), default=None,
                        help=f"where the runs go (default: process from {_PROCESS_DEFAULT_FROM} samples, else serial)")
    parser.add_argument("--workers", type=positive_int, default=None, help="processes (process, local dask)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS", help="Dask scheduler address")
    parser.add_argument("--chunk-size", type=positive_int, default=50,
                        help="joints per task (the noise seeds, hence the results, depend on it)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    add_simulation_arguments(parser, single=False)
    parser.add_argument("--out", default=None, metavar="DIR", help="write samples.csv and montecarlo.png")
    add_json_flag(parser)
    parser.set_defaults(handler=run, text=text)


def run(args) -> dict:
    if args.out is not None:
        output_directory("--out", args.out, inputs={"--csv": args.csv}, writes=("samples.csv", "montecarlo.png"))
    with flags(**SIMULATION_FLAGS, samples="--samples", inertia_est="--inertia-est", ratio_min="--ratio-min",
               ratio_max="--ratio-max", bandwidth_spread="--bandwidth-spread", coulomb_max="--coulomb-max",
               viscous_max="--viscous-max", noise_max="--noise-max", workers="--workers", scheduler="--scheduler",
               chunk_size="--chunk-size", executor="--executor"):
        return _run(args)


def _run(args) -> dict:
    from pathlib import Path

    from studies.montecarlo.executors import make_executor
    from studies.montecarlo.campaign import Uncertainty, monte_carlo

    name = args.executor or ("process" if args.samples >= _PROCESS_DEFAULT_FROM or args.workers else "serial")
    executor = make_executor(name, workers=args.workers, scheduler=args.scheduler)
    uncertainty = Uncertainty(ratio_min=args.ratio_min, ratio_max=args.ratio_max,
                              bandwidth_spread=args.bandwidth_spread, coulomb_max=args.coulomb_max,
                              viscous_max=args.viscous_max, noise_max=args.noise_max)
    options = simulation_options(args)
    result = monte_carlo(tuple(args.controllers), samples=args.samples, uncertainty=uncertainty,
                         inertia_est=args.inertia_est, seed=args.seed, executor=executor, chunk_size=args.chunk_size,
                         progress=False if args.no_progress else None, **options)
    payload = {"samples": result.samples, "seed": result.seed, "executor": result.executor,
               "uncertainty": uncertainty, "trajectory": str(options["trajectory"]),
               "duration_s": options["duration"], "summary": result.summary()}
    if args.out is not None:
        payload["files"] = _write(result, Path(args.out))
    return payload



def text(payload: dict, args) -> str:
    """Per controller: stable fraction, verdicts and the 5/50/95 % quantiles; the samples go to --out."""
    from studies.cli import text as fmt

    summary = payload["summary"]
    quantiles = next(iter(summary.values()))["quantiles"]
    q = "/".join(f"{100 * v:g}" for v in quantiles)
    rows = []
    for name, entry in summary.items():
        verdicts = ", ".join(f"{k} {v}" for k, v in entry["verdicts"].items())
        rows.append([name, f"{fmt.number(100 * entry['stable_fraction'], 3)} %", verdicts,
                     " / ".join(fmt.number(v, 3, scale=1e3) for v in entry["rms_error_rad_quantiles"]),
                     " / ".join(fmt.number(v, 3, scale=1e3) for v in entry["max_error_rad_quantiles"]),
                     " / ".join(fmt.number(v, 3) for v in entry["peak_force_N_quantiles"])])
    lines = [f"{payload['samples']} random joints (seed {payload['seed']}, {payload['executor']}), "
             f"{fmt.number(payload['duration_s'])} s of {payload['trajectory']}",
             *fmt.table(rows, ["controller", "stable", "verdicts", f"RMS error (mrad, {q} %)",
                               f"max error (mrad, {q} %)", f"peak force (N, {q} %)"])]
    lines.append("files: " + ", ".join(payload["files"]) if payload.get("files")
                 else "the samples: --out DIR writes samples.csv and montecarlo.png")
    return "\n".join(fmt.clip(line) for line in lines)


def _write(result, out) -> list[str]:
    import csv

    import numpy as np

    from studies.simulation.plots import _pyplot

    out.mkdir(parents=True, exist_ok=True)
    path = out / "samples.csv"
    keys = list(result.parameters)
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["sample", *keys, *(f"{n}_{m}" for n in result.metrics for m in
                                             ("rms_error_rad", "max_error_rad", "verdict"))])
        for i in range(result.samples):
            row = [i, *(result.parameters[k][i] for k in keys)]
            for m in result.metrics.values():
                row += [m["rms_error_rad"][i], m["max_error_rad"][i], m["verdict"][i]]
            writer.writerow(row)
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4))
    for name, m in result.metrics.items():
        rms = np.asarray(m["rms_error_rad"], dtype=float)[np.asarray(m["stable"], dtype=bool)]
        if rms.size:
            ax.hist(rms, bins=np.logspace(np.log10(rms.min()), np.log10(rms.max()) + 1e-9, 30), alpha=0.6,
                    label=f"{name} ({rms.size} stable of {result.samples})")
    ax.set_xscale("log")
    ax.set_xlabel("RMS tracking error (rad)")
    ax.set_ylabel("runs (-)")
    from matplotlib.ticker import MaxNLocator
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    ax.legend(loc="best")
    fig.tight_layout()
    png = out / "montecarlo.png"
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return [str(path), str(png)]
