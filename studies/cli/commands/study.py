"""``jointdesign paper`` and ``jointdesign run``: a whole study, written as a report."""

from __future__ import annotations

from studies.cli.arguments import add_json_flag, refuse_overwriting_inputs
from studies.cli.help import examples

__all__ = ["register", "text"]


def register(subparsers) -> None:
    paper = subparsers.add_parser(
        "paper", help="reproduce the paper: report.html, report.md and results.json",
        description="Run the paper study (studies/paper.toml): kinematics, allocation, loops, synthesis, sweeps, "
                    "simulated experiments, Monte Carlo and robust designs; write report.html (self-contained), "
                    "report.md with its figures and CSV data, and results.json with every claim of the paper "
                    "tested in numbers.",
        epilog=examples("jointdesign paper", "jointdesign paper --out paper-report --quick",
                        "jointdesign paper --json --no-progress"))
    paper.add_argument("--out", default="paper-report", metavar="DIR", help="output folder")
    paper.add_argument("--quick", action="store_true", help="smaller grids and fewer runs, for a first look")
    paper.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    add_json_flag(paper)
    paper.set_defaults(handler=_run_paper, text=text)
    run = subparsers.add_parser(
        "run", help="run a study file (TOML), e.g. a copy of studies/paper.toml",
        description="Run your own study file (a copy of studies/paper.toml, the commented reference of every key, "
                    "with your geometry, inertias, controllers, allocators, sweeps and Monte Carlo settings) and "
                    "write its report. The paper's claims are judged on the controllers given role = "
                    "\"h-infinity\", \"servo\" and \"baseline\"; a claim that cannot be judged is listed as not "
                    "evaluated with the reason. The whole study is checked before its first section runs: an "
                    "invalid or impossible file gets a one-line error naming the key and its line (exit 2). A "
                    "section that fails is marked in the report of the others (exit 1). The --out folder is "
                    "replaced whole at the end, and refused while another run writes it.",
        epilog=examples("jointdesign run my_study.toml", "jointdesign run my_study.toml --out my-report --quick"))
    run.add_argument("study", metavar="STUDY.toml", help="the study file")
    run.add_argument("--out", default="study-report", metavar="DIR", help="output folder")
    run.add_argument("--quick", action="store_true", help="apply the file's [quick] overrides")
    run.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    add_json_flag(run)
    run.set_defaults(handler=_run_file, text=text)


def _run_paper(args) -> dict:
    from studies.study.config import PAPER_STUDY_PATH
    return _execute(PAPER_STUDY_PATH, args, source="studies/paper.toml (shipped with jointdesign)")


def _run_file(args) -> dict:
    return _execute(args.study, args)


def _execute(path, args, source: str | None = None) -> dict:
    from studies.study.config import load_study
    from studies.study.output import check_target

    # The file and the folder first: the numerical stack is imported only for a study that can run.
    config = load_study(path, quick=args.quick, source=source)
    check_target(args.out)
    refuse_overwriting_inputs("--out", args.out, {"STUDY.toml": path},
                              writes=("report.md", "report.html", "results.json", "timings.json", "figures", "data"))
    from studies.study.runner import run_study

    study = run_study(config, args.out, quick=args.quick, progress=False if args.no_progress else None)
    return {"out": str(study.out_dir), "report_html": str(study.out_dir / "report.html"),
            "report_md": str(study.out_dir / "report.md"), "results_json": str(study.out_dir / "results.json"),
            "seconds": study.seconds,
            "claims": [{"id": c.id, "holds": c.holds, "verdict": c.verdict, "reason": c.reason}
                       for c in study.claims]}


def text(payload: dict, args) -> str:
    """Where the report went, "N of M claims hold", and a short table of the claims."""
    from studies.cli import text as fmt

    claims = payload["claims"]
    held = sum(c["holds"] is True for c in claims)
    failed = sum(c["holds"] is False for c in claims)
    skipped = len(claims) - held - failed
    counts = ", ".join(part for part in (f"{failed} do not" if failed else "",
                                         f"{skipped} not evaluated" if skipped else "") if part)
    lines = [f"{held} of {len(claims)} claims hold{f' ({counts})' if counts else ''} "
             f"({fmt.number(payload['seconds'], 3)} s)",
             *fmt.table([[c["id"], {"holds": "holds", "does not hold": "does NOT hold"}.get(c["verdict"],
                                                                                              c["verdict"]),
                          fmt.clip(c["reason"])[:100] + ("..." if len(c["reason"]) > 100 else "")] for c in claims],
                        ["claim", "verdict", "why (in numbers; full text in the report)"]),
             *fmt.fields([("report", payload["report_html"]), ("markdown", payload["report_md"]),
                          ("results", payload["results_json"])])]
    return "\n".join(lines)
