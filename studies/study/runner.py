"""Run a study: build its controllers, run its sections, write the report.

``run_study`` is what ``jointdesign paper`` and ``jointdesign run`` call. Each
section module (``studies.study.sections.<name>``) exposes
``run(config, context) -> SectionResult``; a section that fails is reported
as failed (with its error) rather than aborting the whole study.
"""

from __future__ import annotations

import contextlib
import dataclasses
import importlib
import time
from dataclasses import dataclass, field
from pathlib import Path

from hinfdesign.errors import InvalidArgumentError, JointDesignError
from hinfdesign.paper.controllers import JointController

from studies.montecarlo.executors import progress_bar, ticking
from studies.jsonio import dumps, to_jsonable
from studies.versions import package_versions
from studies.study.report_model import Paragraph, SectionResult
from studies.study.report_writer import write_report
from studies.study.config import ControllerConfig, StudyConfig, StudyFileError, config_to_dict, line_of
from studies.study.controllers import build_controller, build_controllers

__all__ = ["StudyContext", "StudyRun", "StudyFailedError", "run_study", "split_timings", "claims_headline",
           "TIMING_KEYS"]


class StudyFailedError(JointDesignError):
    """Some sections of a study failed; the report of the others is written (the message says where)."""



@dataclass
class StudyContext:
    """What sections share: the study, output folder, flags, the controllers and a cache of designs, the bar."""

    out_dir: Path
    quick: bool
    seed: int
    controllers: dict[str, JointController]
    config: StudyConfig | None = None
    cache: dict = field(default_factory=dict)
    #: Whether sections may show their own bars (None: only on a terminal).
    progress: bool | None = False
    bar: object = field(default=None, repr=False)

    def note(self, step: str) -> None:
        """Show the step a section is at beside the study's bar."""
        if self.bar is not None:
            self.bar.set_postfix_str(step, refresh=True)

    def controller(self, name: str, inertia_est: float) -> JointController:
        """The study's controller ``name`` designed for ``inertia_est`` (built once per estimate).

        Parameters
        ----------
        name : str
            A ``[[controllers]]`` name.
        inertia_est : float
            I_hat.

        Returns
        -------
        JointController
        """
        if inertia_est == self.config.inertia.estimate and name in self.controllers:
            return self.controllers[name]
        key = ("controller", name, float(inertia_est))
        if key not in self.cache:
            spec = next(c for c in self.config.controllers if c.name == name)
            self.cache[key] = build_controller(spec, inertia_est, plant=self.config.plant.expression,
                                               rate_hz=self.config.simulation.rate_hz)
        return self.cache[key]

    @property
    def roles(self) -> dict[str, str]:
        """Role -> the name of the controller holding it (:mod:`studies.study.claims`)."""
        from studies.study.claims import role_names
        return role_names(self.config)


@dataclass(frozen=True)
class StudyRun:
    """A study that ran: its folder, sections (failed ones with their ``error``), plain results and time."""

    out_dir: Path
    sections: tuple[SectionResult, ...]
    results: dict
    seconds: float

    @property
    def claims(self):
        return [c for s in self.sections for c in s.claims]

    @property
    def failed(self) -> tuple[SectionResult, ...]:
        """The sections that failed."""
        return tuple(s for s in self.sections if s.error)

    def __str__(self) -> str:
        return f"study written to {self.out_dir} in {self.seconds:.1f} s: {claims_headline(self.claims)}"


def claims_headline(claims) -> str:
    """"H of N claims hold" with the ids that do not hold and those not evaluated."""
    held = [c for c in claims if c.holds is True]
    failed = [c.id for c in claims if c.holds is False]
    skipped = [c.id for c in claims if c.holds is None]
    parts = [f"{len(held)} of {len(claims)} claims hold"]
    if failed:
        parts.append(f"not holding: {', '.join(failed)}")
    if skipped:
        parts.append(f"not evaluated: {', '.join(skipped)}")
    return "; ".join(parts)


def _versions() -> dict[str, str]:
    return package_versions()


# Library argument names -> the study key (table.key) that sets them.
_STUDY_KEYS = {
    "psi": "geometry.psi_deg", "crank": "geometry.crank_m", "min_length": "geometry.min_length_m",
    "inertia_est": "inertia.estimate", "inertia": "inertia.nominal", "omega_a": "synthesis.omega_a",
    "b": "synthesis.b_ratio", "basis_size": "synthesis.basis_sizes", "basis_pole": "synthesis.laguerre_pole",
    "epsilon": "synthesis.epsilons", "weight": "allocation.blend", "preload": "allocation.preload_N",
    "ratios": "sweep.points", "omega": "sweep.frequencies", "rate_hz": "simulation.rate_hz",
    "rate": "simulation.rate_hz", "amplitude": "simulation.amplitude_rad", "move_time": "simulation.move_time_s",
    "samples": "montecarlo.samples", "simulate_points": "robust.simulate_points",
    "inertia_range": "robust.inertia_min",
}


@contextlib.contextmanager
def _study_keys(config: StudyConfig, section: str):
    """Re-raise a library's InvalidArgumentError as a StudyFileError naming the file, the key and its line."""
    try:
        yield
    except StudyFileError:
        raise
    except InvalidArgumentError as exc:
        where = f"{config.source or '<study>'}, section {section}"
        key = _STUDY_KEYS.get(getattr(exc, "name", ""))
        if key is None:
            raise StudyFileError(f"{where}: {exc}") from None
        table, field_name = key.split(".")
        line = line_of(config.source_text, field_name, table)
        raise StudyFileError(f"{config.source or '<study>'}, line {line}: {key} cannot be used in section "
                             f"{section}: {exc}") from None


def run_study(config: StudyConfig, out_dir: str | Path, *, quick: bool = False,
              progress: bool | None = None) -> StudyRun:
    """Check the study whole, run every section it names and write report.md, report.html and results.json.

    Everything the sections will need (controllers at every estimate, sample rates against every controller,
    sizes, motions against the geometry) is checked first (:mod:`studies.study.preflight`), so a study
    that cannot finish is refused before the first section runs. A section that fails anyway is marked
    failed in the report, its claims listed as not evaluated, and the other sections are reported; the
    folder is written whole (:class:`studies.study.output.ReportFolder`).

    Parameters
    ----------
    config : StudyConfig
        The study.
    out_dir : str or Path
        The report directory (replaced whole at the end; another run writing it is refused).
    quick : bool
        Recorded in the report (the ``[quick]`` overrides are applied when loading).
    progress : bool or None
        Show a progress bar (None: only on a terminal).

    Returns
    -------
    StudyRun
        The sections, their claims and the written paths.

    Raises
    ------
    StudyFileError
        When the study cannot run (before any section runs).
    StudyFailedError
        When a section failed (after the report of the others is written).
    """
    from studies.study.output import ReportFolder
    from studies.study.preflight import check_study

    out_dir = Path(out_dir)
    start = time.perf_counter()
    with ReportFolder(out_dir) as folder:
        bar = progress_bar(len(config.study.sections), description="study", enabled=progress, unit="sections",
                           eta=False)
        sections: list[SectionResult] = []
        try:
            bar.set_postfix_str("designing the controllers", refresh=True)
            with _study_keys(config, "controllers"):
                controllers = build_controllers(config)
            context = StudyContext(out_dir=folder.partial, quick=quick, seed=config.study.seed,
                                   controllers=controllers, config=config, progress=progress, bar=bar)
            bar.set_postfix_str("checking the study", refresh=True)
            with _study_keys(config, "check"):
                check_study(config, context)
            with ticking(bar):
                for name in config.study.sections:
                    bar.set_description(name)
                    sections.append(_run_section(name, config, context))
                    bar.update(1)
        finally:
            bar.close()
        seconds = time.perf_counter() - start
        results = _results(config, quick, sections)
        results, timings = split_timings(to_jsonable(results))
        timings["section_seconds"] = {s.name: s.seconds for s in sections}
        timings["total_seconds"] = seconds
        write_report(folder.partial, title=config.study.title, preamble=_preamble(config, context, quick),
                     sections=_with_unevaluated(config, sections), results=results)
        (folder.partial / "timings.json").write_text(dumps(timings) + "\n", encoding="utf-8")
        folder.commit()
    run = StudyRun(out_dir=out_dir, sections=tuple(_with_unevaluated(config, sections)), results=results,
                   seconds=seconds)
    if run.failed:
        raise StudyFailedError("; ".join(f"section {s.name} failed: {s.error}" for s in run.failed)
                               + f"; the report of the other sections is written to {out_dir}")
    return run


def _run_section(name: str, config: StudyConfig, context: StudyContext) -> SectionResult:
    """Run one section; a failure becomes a section marked failed whose claims are not evaluated."""
    from studies.study.claims import claims_for_section

    started = time.perf_counter()
    module = importlib.import_module(f"studies.study.sections.{name}")
    try:
        with _study_keys(config, name):
            result = module.run(config, context)
    except (JointDesignError, ArithmeticError, ValueError, RuntimeError, MemoryError, OSError,
            LookupError, TypeError) as exc:
        # Any failure of one section, internal ones included, is reported in the report and the CLI's
        # one line; the other sections still run.
        message = " ".join(str(exc).split()) or type(exc).__name__
        claims = tuple(c.not_evaluated(f"section {name} failed: {message}") for c in claims_for_section(name))
        return SectionResult(name=name, title=f"{getattr(module, 'TITLE', name)} (FAILED)",
                             blocks=(Paragraph(f"**This section failed**: {message}"),), claims=claims,
                             seconds=time.perf_counter() - started, error=message)
    return dataclasses.replace(result, seconds=time.perf_counter() - started)


def _with_unevaluated(config: StudyConfig, sections: list[SectionResult]) -> list[SectionResult]:
    """The sections, and one more listing the paper's claims of sections the study does not run."""
    from studies.study.claims import PAPER_CLAIMS

    present = {c.id for s in sections for c in s.claims}
    missing = tuple(spec.not_evaluated(f"section {spec.section} is not in study.sections")
                    for spec in PAPER_CLAIMS.values() if spec.id not in present)
    if not missing:
        return list(sections)
    note = SectionResult(name="not-run", title="Claims of sections this study does not run",
                         blocks=(Paragraph("The study's `study.sections` leaves out "
                                           + ", ".join(sorted({PAPER_CLAIMS[c.id].section for c in missing}))
                                           + ": their claims are listed as not evaluated."),), claims=missing)
    return [*sections, note]


def _results(config: StudyConfig, quick: bool, sections: list[SectionResult]) -> dict:
    full = _with_unevaluated(config, sections)
    return {
        "title": config.study.title,
        "study_file": config.source,
        "study_text": config.source_text,
        "config": config_to_dict(config),
        "quick": quick,
        "seed": config.study.seed,
        "versions": _versions(),
        "solver": "Clarabel (via cvxpy) for convex programs",
        "claims": [c.to_dict() for s in full for c in s.claims],
        "failed_sections": {s.name: s.error for s in sections if s.error},
        "sections": {s.name: s.data for s in sections},
    }


def _preamble(config: StudyConfig, context: StudyContext, quick: bool) -> list[Paragraph]:
    return [Paragraph(
        f"Study file `{config.source}`{' (quick settings)' if quick else ''}; seed {config.study.seed}; "
        + "; ".join(f"{k} {v}" for k, v in _versions().items()) + ". "
        "Every claim below is evaluated from numbers computed in this run; none is asserted."),
        _readings(config, context)]


#: Keys holding wall-clock times: kept out of results.json (which must be reproducible) and
#: written to timings.json instead.
TIMING_KEYS = frozenset({"seconds", "solve_seconds", "total_seconds"})


def split_timings(data, path: str = "") -> tuple:
    """Separate timing keys from plain JSON data (results.json must not depend on the machine's speed).

    Parameters
    ----------
    data : object
        Plain JSON data.
    path : str
        The dotted path of ``data`` (for the keys of the timings).

    Returns
    -------
    data : object
        The data without the keys of ``TIMING_KEYS``.
    timings : dict
        Dotted path to the removed value.
    """
    timings: dict = {}
    if isinstance(data, dict):
        kept = {}
        for key, value in data.items():
            where = f"{path}.{key}" if path else key
            if key in TIMING_KEYS:
                timings[where] = value
            else:
                kept[key], inner = split_timings(value, where)
                timings.update(inner)
        return kept, timings
    if isinstance(data, list):
        items = []
        for i, value in enumerate(data):
            item, inner = split_timings(value, f"{path}[{i}]")
            items.append(item)
            timings.update(inner)
        return items, timings
    return data, timings


def _readings(config: StudyConfig, context: StudyContext) -> Paragraph:
    """The readings of the paper this study rests on, with the study's own values."""
    from studies.simulation.scenarios import get_scenario, study_scenario

    g = config.geometry
    text = ["Readings and defaults the paper does not give."]
    scenarios = {n: study_scenario(n, config.inertia.estimate) for n in config.simulation.scenarios}
    if "simulation" in config.study.sections:
        over, swapped = scenarios.get("overestimated"), scenarios.get("overestimated-swapped")
        if over is not None or swapped is not None:
            text.append("Section 5's OCR lost the hats on I: its 'overestimated inertia' experiment is read "
                        + " and ".join(phrase for s, phrase in (
                            (over, f"as I = {over.inertia:.4g} with I_hat = {over.inertia_est:.4g} (as written)"
                             if over else ""),
                            (swapped, f"as I_hat = {swapped.inertia_est:.4g} with I = {swapped.inertia:.4g} (as the "
                                      "order of the numbers suggests)" if swapped else "")) if s is not None)
                        + ("." if all(s == get_scenario(n) for n, s in scenarios.items())
                           else ", scaled to this study's estimate (the paper's I/I_hat kept)."))
        if "underestimated" in scenarios:
            under = scenarios["underestimated"]
            text.append(f"The underestimated one is I_hat = {under.inertia_est:.4g} with I = {under.inertia:.4g}.")
    text.append("Eqs. 13 and 16-17 are reconstructed in hinfdesign/paper/servo.py and Eq. 10 in "
                "allocation/closed_forms.py.")
    default = type(config.geometry)()
    origin = "this toolkit's default" if g == default else "set by the study"
    text.append(f"The joint geometry (psi = {g.psi_deg:g} deg, r = {g.crank_m:g} m, k = {g.min_length_m:g} m) "
                f"is {origin}.")
    servo = next((c for c in config.controllers if c.role == "servo"), None)
    if servo is not None and servo.kind == "pid":
        paper_poles = (servo.zeta, servo.pole_scale_rad_s) == (ControllerConfig().zeta,
                                                                ControllerConfig().pole_scale_rad_s)
        text.append(f"The servo PID {servo.name} places a pair with zeta = {servo.zeta:g} and a real pole, all of "
                    f"modulus {servo.pole_scale_rad_s:g} rad/s"
                    + (" (this toolkit's default, chosen to give the paper's margins)." if paper_poles else "."))
    if config.simulation.actuator == "hydraulic":
        text.append("The hydraulic actuator model (studies/simulation/actuators.py: a force loop whose bandwidth "
                    "falls with the force, and a saturation) is this toolkit's, not set by a study.")
    return Paragraph(" ".join(text))
