"""``jointdesign compare``: the designs of a study side by side (:mod:`studies.compare`)."""

from __future__ import annotations

from studies.cli.arguments import add_json_flag, flags
from studies.cli.help import examples

__all__ = ["register"]


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "compare", help="put the designs of a study side by side (margins, tracking, forces)",
        description="For each controller of a study file (default: the paper study): exact margins and stable "
                    "inertia ratios at the nominal inertia, and the simulated tracking and actuator forces in each "
                    "Section 5 scenario.",
        epilog=examples("jointdesign compare", "jointdesign compare my_study.toml --controllers hinf,pid",
                        "jointdesign compare --controllers hinf,pid --controller-file design.json"))
    parser.add_argument("study", nargs="?", default=None, metavar="STUDY.toml",
                        help="study file (default: the paper study)")
    parser.add_argument("--controllers", default=None, metavar="A,B,...",
                        help="comma-separated names of the study's controllers (default: all)")
    parser.add_argument("--scenarios", default=None, metavar="A,B,...",
                        help="comma-separated scenario names (default: the study's)")
    parser.add_argument("--controller-file", default=None, metavar="DESIGN.json",
                        help="add a design saved by 'jointdesign synth --save' (named after the file)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    add_json_flag(parser)
    parser.set_defaults(handler=_run)


def _run(args):
    from studies.compare import compare_designs
    from studies.study.config import PAPER_STUDY_PATH, load_study

    config = load_study(args.study or PAPER_STUDY_PATH)
    names = None if args.controllers is None else [n.strip() for n in args.controllers.split(",") if n.strip()]
    if getattr(args, "controller_file", None) is not None:
        import dataclasses
        from pathlib import Path

        from studies.study.config import ControllerConfig

        from studies.cli.text import warn_if_other_plant
        from studies.design_file import load_design

        warn_if_other_plant(load_design(args.controller_file), "compared here on the joint 1/(I s^2) of the study")
        spec = ControllerConfig(name=Path(args.controller_file).stem, kind="file", file=args.controller_file)
        config = dataclasses.replace(config, controllers=(*config.controllers, spec))
        names = None if names is None else [*names, spec.name]
    scenarios = None if args.scenarios is None else [n.strip() for n in args.scenarios.split(",") if n.strip()]
    with flags(names="--controllers", controllers="--controllers", scenarios="--scenarios"):
        return compare_designs(config, names=names, scenarios=scenarios, progress=False if args.no_progress else None)
