"""``jointdesign paper`` and ``jointdesign run``: a whole study, written as a report."""

from __future__ import annotations

import sys

from studies.cli.arguments import add_json_flag, output_directory

__all__ = ["register"]


def register(subparsers) -> None:
    paper = subparsers.add_parser("paper", help="reproduce the paper: report.html, report.md and results.json")
    paper.add_argument("--out", default="report", metavar="DIR", help="output folder (default: report)")
    paper.add_argument("--quick", action="store_true", help="smaller grids and fewer runs, for a first look")
    paper.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    add_json_flag(paper)
    paper.set_defaults(handler=_run_paper)
    run = subparsers.add_parser("run", help="run a study file (TOML), e.g. a copy of studies/paper.toml")
    run.add_argument("study", metavar="STUDY.toml")
    run.add_argument("--out", default="report", metavar="DIR", help="output folder (default: report)")
    run.add_argument("--quick", action="store_true", help="apply the file's [quick] overrides")
    run.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    add_json_flag(run)
    run.set_defaults(handler=_run_file)


def _run_paper(args) -> dict:
    from studies.study.config import PAPER_STUDY_PATH
    return _execute(PAPER_STUDY_PATH, args, source="studies/paper.toml (shipped with jointdesign)")


def _run_file(args) -> dict:
    return _execute(args.study, args)


def _execute(path, args, source: str | None = None) -> dict:
    from studies.study.config import load_study
    from studies.study.runner import run_study
    config = load_study(path, quick=args.quick, source=source)
    output_directory("--out", args.out)
    study = run_study(config, args.out, quick=args.quick, progress=not args.no_progress)
    print(str(study), file=sys.stderr)
    return {"out": str(study.out_dir), "report_html": str(study.out_dir / "report.html"),
            "report_md": str(study.out_dir / "report.md"), "results_json": str(study.out_dir / "results.json"),
            "seconds": study.seconds,
            "claims": [{"id": c.id, "holds": c.holds, "reason": c.reason} for c in study.claims]}
