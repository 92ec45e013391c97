"""Run a study: build its controllers, run its sections, write the report.

``run_study`` is what ``jointdesign paper`` and ``jointdesign run`` call. Each
section module (``studies.study.sections.<name>``) exposes
``run(config, context) -> SectionResult``; a section that fails is reported
as failed (with its error) rather than aborting the whole study.
"""

from __future__ import annotations

import contextlib
import importlib
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.paper.controllers import JointController, paper_controller
from hinfdesign.paper.servo import pd_design, servo_pid_design

from studies.montecarlo.executors import progress_bar, ticking
from studies.jsonio import dumps, to_jsonable
from studies.versions import package_versions
from studies.study.report_model import Paragraph, SectionResult
from studies.study.report_writer import write_report
from studies.study.config import ControllerConfig, StudyConfig, StudyFileError, config_to_dict, line_of

__all__ = ["StudyContext", "StudyRun", "run_study", "build_controller", "build_controllers", "split_timings",
           "TIMING_KEYS"]



@dataclass
class StudyContext:
    """What sections share: output folder, flags, a cache of computed objects, and the study's progress bar."""

    out_dir: Path
    quick: bool
    seed: int
    controllers: dict[str, JointController]
    cache: dict = field(default_factory=dict)
    #: Whether sections may show their own bars (None: only on a terminal).
    progress: bool | None = False
    bar: object = field(default=None, repr=False)

    def note(self, step: str) -> None:
        """Show the step a section is at beside the study's bar."""
        if self.bar is not None:
            self.bar.set_postfix_str(step, refresh=True)


@dataclass(frozen=True)
class StudyRun:
    out_dir: Path
    sections: tuple[SectionResult, ...]
    results: dict
    seconds: float

    @property
    def claims(self):
        return [c for s in self.sections for c in s.claims]

    def __str__(self) -> str:
        claims = self.claims
        held = sum(c.holds for c in claims)
        return (f"study written to {self.out_dir} in {self.seconds:.1f} s: {held} of {len(claims)} claims hold "
                f"({', '.join(c.id for c in claims if not c.holds) or 'all'}"
                f"{' do not' if held < len(claims) else ''})")


def _pid_poles(scale: float, zeta: float, *, with_integrator: bool):
    pair = [scale * complex(-zeta, math.sqrt(max(1 - zeta**2, 0.0))),
            scale * complex(-zeta, -math.sqrt(max(1 - zeta**2, 0.0)))]
    return (*pair, complex(-scale)) if with_integrator else tuple(pair)


def build_controller(spec: ControllerConfig, inertia_est: float, *, plant: str = "") -> JointController:
    """A :class:`JointController` from one ``[[controllers]]`` table of a study file.

    Parameters
    ----------
    spec : ControllerConfig
        The table (kind analytic, pid, pd or a synthesis method).
    inertia_est : float
        I_hat.

    plant : str
        The study's ``[plant]`` expression, the plant "synthesis" controllers are designed for.
    Returns
    -------
    JointController
        Named as the table names it.
    """
    if spec.kind == "analytic":
        controller = paper_controller("hinf", inertia_est=inertia_est, omega_a=spec.omega_a)
    elif spec.kind == "pid":
        design = servo_pid_design(poles=_pid_poles(spec.pole_scale_rad_s, spec.zeta, with_integrator=True),
                                  inertia_est=inertia_est)
        controller = JointController("pid", design.controller, inertia_est, design=design)
    elif spec.kind == "pd":
        design = pd_design(poles=_pid_poles(spec.pole_scale_rad_s, spec.zeta, with_integrator=False),
                           inertia_est=inertia_est)
        controller = JointController("pd", design.controller, inertia_est, design=design)
    elif spec.kind == "file":
        from studies.design_file import load_design
        controller = load_design(spec.file).joint_controller(inertia_est)
    else:
        from studies.study.synthesis import synthesised_controller
        controller = synthesised_controller(spec, inertia_est, plant=plant)
    return JointController(spec.name, controller.feedback, inertia_est, controller.feedforward, controller.design)


def build_controllers(config: StudyConfig) -> dict[str, JointController]:
    """Every controller of the study, by name.

    Parameters
    ----------
    config : StudyConfig
        The study.

    Returns
    -------
    dict of str to JointController
    """
    return {spec.name: build_controller(spec, config.inertia.estimate, plant=config.plant.expression)
            for spec in config.controllers}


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
    """Run every section the study names and write report.md, report.html and results.json.

    Parameters
    ----------
    config : StudyConfig
        The study.
    out_dir : str or Path
        The report directory (created).
    quick : bool
        Recorded in the report (the ``[quick]`` overrides are applied when loading).
    progress : bool or None
        Show a progress bar (None: only on a terminal).

    Returns
    -------
    StudyRun
        The sections, their claims and the written paths.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    bar = progress_bar(len(config.study.sections), description="study", enabled=progress)
    bar.set_postfix_str("designing the controllers", refresh=True)
    with _study_keys(config, "controllers"):
        controllers = build_controllers(config)
    context = StudyContext(out_dir=out_dir, quick=quick, seed=config.study.seed,
                           controllers=controllers, progress=progress, bar=bar)
    sections: list[SectionResult] = []
    with ticking(bar):
        for name in config.study.sections:
            bar.set_description(name)
            section_start = time.perf_counter()
            module = importlib.import_module(f"studies.study.sections.{name}")
            with _study_keys(config, name):
                result = module.run(config, context)
            sections.append(SectionResult(name=result.name, title=result.title, blocks=result.blocks,
                                          claims=result.claims, data=result.data,
                                          seconds=time.perf_counter() - section_start))
            bar.update(1)
    bar.close()
    seconds = time.perf_counter() - start
    results = {
        "title": config.study.title,
        "study_file": config.source,
        "study_text": config.source_text,
        "config": config_to_dict(config),
        "quick": quick,
        "seed": config.study.seed,
        "versions": _versions(),
        "solver": "Clarabel (via cvxpy) for convex programs",
        "claims": [c.to_dict() for s in sections for c in s.claims],
        "sections": {s.name: s.data for s in sections},
    }
    results, timings = split_timings(to_jsonable(results))
    timings["section_seconds"] = {s.name: s.seconds for s in sections}
    timings["total_seconds"] = seconds
    preamble = [Paragraph(
        f"Study file `{config.source}`{' (quick settings)' if quick else ''}; seed {config.study.seed}; "
        + "; ".join(f"{k} {v}" for k, v in _versions().items()) + ". "
        "Every claim below is evaluated from numbers computed in this run; none is asserted.")]
    preamble += _readings()
    write_report(out_dir, title=config.study.title, preamble=preamble, sections=sections, results=results)
    (out_dir / "timings.json").write_text(dumps(timings) + "\n", encoding="utf-8")
    return StudyRun(out_dir=out_dir, sections=tuple(sections), results=results, seconds=seconds)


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


def _readings() -> list[Paragraph]:
    return [Paragraph(
        "Readings and defaults the paper does not give. Section 5's OCR lost the hats on I: the "
        "'overestimated inertia' experiment is read both as I = 0.36 with I_hat = 0.71 (as written) and as "
        "I_hat = 0.36 with I = 0.71 (as the order of the numbers suggests); the underestimated one is "
        "I_hat = 0.2 with I = 0.71. Eqs. 13 and 16-17 are reconstructed in hinfdesign/paper/servo.py and Eq. 10 in "
        "allocation/closed_forms.py. The joint geometry (psi = 90 deg, r = 0.05 m, k = 0.20 m), the PID poles "
        "(a pair with zeta = 0.9 and a real pole, all of modulus 10 rad/s, chosen to give the paper's margins) "
        "and the actuator model (force loop from 100 Hz at 20 N to 50 Hz at 510 N) are this toolkit's defaults.")]
