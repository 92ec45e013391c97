"""``jointdesign bench TARGET``: side-by-side benchmarks, reported as ratios.

Each target is a module of :mod:`studies.bench` exposing ``run(**options) -> dict``;
its options are declared here. The payload holds the timings of every
implementation measured in the same run and their ratios to the reference.
"""

from __future__ import annotations

import argparse
import importlib
from dataclasses import dataclass

from studies.cli.arguments import inertia_range, positive_float, positive_int
from studies.jsonio import to_jsonable

__all__ = ["register", "BENCHMARKS", "BenchReport"]


def _allocation_arguments(parser) -> None:
    parser.add_argument("--batch", type=positive_int, default=1_000_000, help="samples for the vectorised solvers")
    parser.add_argument("--small", type=positive_int, default=200, help="samples for the per-sample solvers")
    parser.add_argument("--repeats", type=positive_int, default=3)
    parser.add_argument("--seed", type=int, default=0)


def _sim_arguments(parser) -> None:
    parser.add_argument("--repeats", type=positive_int, default=3, help="timed repetitions of the fast cases")
    parser.add_argument("--batch", type=positive_int, default=1000, help="simulations in the batch case")
    parser.add_argument("--reference-runs", type=positive_int, default=3, help="solve_ivp runs timed for the batch")
    parser.add_argument("--ratios", type=positive_int, default=10_000, help="ratios of the sweep case")
    parser.add_argument("--reference-ratios", type=positive_int, default=20, help="python-control ratios timed")
    parser.add_argument("--cases", default="single,batch,sweep", help="comma-separated subset")


def _synth_arguments(parser) -> None:
    parser.add_argument("--omega-a", type=positive_float, default=15.0, metavar="RAD_S")
    parser.add_argument("--inertia-est", type=positive_float, default=0.71, metavar="I_HAT")
    parser.add_argument("--repeats", type=positive_int, default=3)
    parser.add_argument("--table", action="store_true", help="also compute the convergence table")
    parser.add_argument("--suite", action="store_true",
                        help="run the reference suite (studies/bench/synthesis_suite.py) with the peers instead")


def _robust_arguments(parser) -> None:
    parser.add_argument("--inertia-range", type=inertia_range, default=None, metavar="A:B", help="true inertias (default 0.2:1.5)")
    parser.add_argument("--omega-a", type=positive_float, default=15.0, metavar="RAD_S")
    parser.add_argument("--repeats", type=positive_int, default=3)
    parser.add_argument("--starts", type=positive_int, default=4, help="starts of the structured searches")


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
    parser = subparsers.add_parser("bench", help="benchmarks, side by side with a reference")
    targets = parser.add_subparsers(dest="target", metavar="TARGET", parser_class=type(parser))
    targets.required = True
    for target, (module_name, add_arguments, summary) in BENCHMARKS.items():
        sub = targets.add_parser(target, help=summary)
        sub.add_argument("--json", action="store_true", help="print one strict JSON object on stdout")
        add_arguments(sub)
        sub.set_defaults(handler=_handler(module_name, add_arguments))


@dataclass(frozen=True)
class BenchReport:
    """A benchmark's payload: JSON as it is, text with every list of records as a side-by-side table."""

    payload: dict

    def to_dict(self) -> dict:
        return self.payload

    def __str__(self) -> str:
        lines = []
        for key, value in to_jsonable(self.payload).items():
            if isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
                lines.append(f"{key}:")
                lines.extend(_table(value))
            else:
                lines.append(f"{key}: {value}")
        return "\n".join(lines)


def _cell(value) -> str:
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def _table(records: list[dict]) -> list[str]:
    columns = list(dict.fromkeys(k for r in records for k in r if not isinstance(r[k], (dict, list))))
    cells = [[_cell(r.get(c, "")) for c in columns] for r in records]
    widths = [max(len(c), *(len(row[i]) for row in cells)) for i, c in enumerate(columns)]
    out = ["  " + "  ".join(c.ljust(w) for c, w in zip(columns, widths))]
    out += ["  " + "  ".join(v.ljust(w) for v, w in zip(row, widths)) for row in cells]
    return out


def _handler(module_name: str, add_arguments):
    """The handler of one target: its options read from the parsed arguments and passed to ``run`` by keyword."""
    probe = argparse.ArgumentParser(add_help=False)
    add_arguments(probe)
    names = [action.dest for action in probe._actions]

    def handler(args):
        module = importlib.import_module(module_name)
        return BenchReport(module.run(**{name: getattr(args, name) for name in names}))
    return handler
