"""``jointdesign bench TARGET``: side-by-side benchmarks, reported as ratios.

Each target is a module exposing ``add_arguments(parser)`` and
``run(args) -> dict``; the payload holds the timings of every implementation
measured in the same run and their ratios to the reference.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from .cli import import_listed_module
from .jsonio import to_jsonable

__all__ = ["register", "BENCHMARKS", "BenchReport"]

# target name -> module implementing it
BENCHMARKS: dict[str, str] = {
    "allocation": "studies.bench_allocation",
    "sim": "studies.bench_sim",
    "synth": "studies.bench_synth",
    "robust": "studies.bench_robust",
}


def register(subparsers) -> None:
    parser = subparsers.add_parser("bench", help="benchmarks, side by side with a reference")
    targets = parser.add_subparsers(dest="target", metavar="TARGET", parser_class=type(parser))
    targets.required = True
    for target, module_name in BENCHMARKS.items():
        module = import_listed_module(module_name)
        if module is None:
            continue
        sub = targets.add_parser(target, help=(module.__doc__ or "").strip().splitlines()[0])
        sub.add_argument("--json", action="store_true", help="print one strict JSON object on stdout")
        module.add_arguments(sub)
        sub.set_defaults(handler=_reporting(module.run))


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


def _reporting(run: Callable) -> Callable:
    def handler(args):
        payload = run(args)
        return BenchReport(payload) if isinstance(payload, dict) else payload
    return handler
