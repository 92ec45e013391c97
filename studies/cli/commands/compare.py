"""``jointdesign compare``: the designs of a study side by side (:mod:`studies.compare`)."""

from __future__ import annotations

from studies.cli.arguments import add_json_flag, flags

__all__ = ["register"]


def register(subparsers) -> None:
    parser = subparsers.add_parser("compare", help="put the designs of a study side by side (margins, tracking, forces)")
    parser.add_argument("study", nargs="?", default=None, metavar="STUDY.toml",
                        help="study file (default: the paper study)")
    parser.add_argument("--controllers", default=None, metavar="A,B,...",
                        help="comma-separated names of the study's controllers (default: all)")
    parser.add_argument("--scenarios", default=None, metavar="A,B,...",
                        help="comma-separated scenario names (default: the study's)")
    add_json_flag(parser)
    parser.set_defaults(handler=_run)


def _run(args):
    from studies.compare import compare_designs
    from studies.study.config import PAPER_STUDY_PATH, load_study

    config = load_study(args.study or PAPER_STUDY_PATH)
    names = None if args.controllers is None else [n.strip() for n in args.controllers.split(",") if n.strip()]
    scenarios = None if args.scenarios is None else [n.strip() for n in args.scenarios.split(",") if n.strip()]
    with flags(names="--controllers", controllers="--controllers", scenarios="--scenarios"):
        return compare_designs(config, names=names, scenarios=scenarios)
