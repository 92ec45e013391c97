"""``jointdesign bench TARGET``: side-by-side benchmarks, reported as ratios.

Each target is a module exposing ``add_arguments(parser)`` and
``run(args) -> dict``; the payload holds the timings of every implementation
measured in the same run and their ratios to the reference.
"""

from __future__ import annotations

from .cli import import_listed_module

__all__ = ["register", "BENCHMARKS"]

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
        sub.set_defaults(handler=module.run)
