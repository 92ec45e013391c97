"""``jointdesign bench TARGET``: side-by-side benchmarks, reported as ratios.

Each target is a module of :mod:`studies.bench` exposing ``run(**options) -> dict``;
its options are declared here. The payload holds the timings of every
implementation measured in the same run and their ratios to the reference.
"""

from __future__ import annotations

import argparse
import importlib
from dataclasses import dataclass

from studies.cli.arguments import count, flags, inertia_range, positive_float, seed
from studies.cli.help import examples

__all__ = ["register", "BENCHMARKS", "BenchReport"]

# Largest sizes of a benchmark: about ten times the defaults, which already take minutes on 2 cores.
_MAX_REPEATS = 100
_MAX_BATCH = 10_000_000
_MAX_SMALL = 10_000
_MAX_SIM_BATCH = 10_000
_MAX_REFERENCE = 100
_MAX_RATIOS = 1_000_000
_MAX_STARTS = 100


def _allocation_arguments(parser) -> None:
    parser.add_argument("--batch", type=count(_MAX_BATCH), default=1_000_000, help="samples for the vectorised solvers")
    parser.add_argument("--small", type=count(_MAX_SMALL), default=200, help="samples for the per-sample solvers")
    parser.add_argument("--repeats", type=count(_MAX_REPEATS), default=3, help="timed repetitions of each solver")
    parser.add_argument("--seed", type=seed, default=0, help="seed of the random angles and torques")


def _sim_arguments(parser) -> None:
    parser.add_argument("--repeats", type=count(_MAX_REPEATS), default=3, help="timed repetitions of the fast cases")
    parser.add_argument("--batch", type=count(_MAX_SIM_BATCH), default=1000, help="simulations in the batch case")
    parser.add_argument("--reference-runs", type=count(_MAX_REFERENCE), default=3, help="solve_ivp runs timed for the batch")
    parser.add_argument("--ratios", type=count(_MAX_RATIOS), default=10_000, help="ratios of the sweep case")
    parser.add_argument("--reference-ratios", type=count(_MAX_REFERENCE), default=20, help="python-control ratios timed")
    parser.add_argument("--cases", default="single,batch,sweep", help="comma-separated subset")


def _synth_arguments(parser) -> None:
    parser.add_argument("--omega-a", type=positive_float, default=15.0, metavar="RAD_S", help="weight corner of Eq. 20")
    parser.add_argument("--inertia-est", type=positive_float, default=0.71, metavar="I_HAT",
                        help="inertia estimate of the plant")
    parser.add_argument("--repeats", type=count(_MAX_REPEATS), default=3, help="timed repetitions of each method")
    parser.add_argument("--table", action="store_true", help="also compute the convergence table")
    parser.add_argument("--suite", action="store_true",
                        help="run the reference suite (studies/bench/synthesis_suite.py) with the peers instead")
    parser.add_argument("--family", choices=("reference", "flexible", "all"), default="reference",
                        help="with --suite: the suite's problems, its flexible-structure family, or both")
    parser.add_argument("--baseline", default=None, metavar="DIR",
                        help="with --suite: another checkout of this toolkit (e.g. a git worktree of an earlier "
                             "commit) whose default synthesize is timed on the same problems in the same run")


def _robust_arguments(parser) -> None:
    parser.add_argument("--inertia-range", type=inertia_range, default=None, metavar="A:B",
                        help="true inertias (default 0.2:1.5)")
    parser.add_argument("--omega-a", type=positive_float, default=15.0, metavar="RAD_S", help="weight corner of Eq. 20")
    parser.add_argument("--repeats", type=count(_MAX_REPEATS), default=3, help="timed repetitions of each method")
    parser.add_argument("--starts", type=count(_MAX_STARTS), default=4, help="starts of the structured searches")


# target -> (module of studies.bench, the function adding its options, one-line summary)
BENCHMARKS = {
    "allocation": ("studies.bench.allocation", _allocation_arguments,
                   "allocation solvers against a compiled cvxpy re-solve"),
    "sim": ("studies.bench.sim", _sim_arguments, "the batched simulator against solve_ivp and python-control"),
    "synth": ("studies.bench.synth", _synth_arguments,
              "synthesis methods on the paper's problem: time and certified gamma"),
    "robust": ("studies.bench.robust", _robust_arguments,
               "robust design methods over an inertia range: time and exact worst case"),
}


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "bench", help="benchmarks, side by side with a reference",
        description="Time this package's implementations side by side with a reference in the same run "
                    "(interleaved repetitions, medians) and report ratios. A bar on stderr counts the timed calls.",
        epilog=examples("jointdesign bench allocation --batch 100000", "jointdesign bench synth --json",
                        "jointdesign bench sim --cases single --repeats 1"))
    targets = parser.add_subparsers(dest="target", metavar="TARGET", parser_class=type(parser))
    targets.required = True
    for target, (module_name, add_arguments, summary) in BENCHMARKS.items():
        sub = targets.add_parser(target, help=summary, description=f"Benchmark: {summary}.",
                                 epilog=examples(f"jointdesign bench {target}", f"jointdesign bench {target} --json"))
        sub.add_argument("--json", action="store_true", help="print one strict JSON object on stdout")
        sub.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
        add_arguments(sub)
        sub.set_defaults(handler=_handler(target, module_name, add_arguments))


@dataclass(frozen=True)
class BenchReport:
    """A benchmark's payload: JSON as it is, text with every list of records as a side-by-side table."""

    payload: dict

    def to_dict(self) -> dict:
        return self.payload

    def __str__(self) -> str:
        from studies.cli.text import render
        from studies.jsonio import to_jsonable

        return "\n".join(render(to_jsonable(self.payload)))


def _handler(target: str, module_name: str, add_arguments):
    """The handler of one target: its options read from the parsed arguments and passed to ``run`` by keyword."""
    probe = argparse.ArgumentParser(add_help=False)
    add_arguments(probe)
    names = [action.dest for action in probe._actions]

    def handler(args):
        from studies.bench.timing import progress

        module = importlib.import_module(module_name)
        from studies.montecarlo.executors import ticking

        with flags(**{name: "--" + name.replace("_", "-") for name in names}), \
                progress(f"bench {target}", enabled=False if args.no_progress else None) as bar, ticking(bar):
            return BenchReport(module.run(**{name: getattr(args, name) for name in names}))
    return handler
