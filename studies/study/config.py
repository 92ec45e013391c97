"""Study files: TOML mapped one to one onto frozen dataclasses.

A study file has one table per part of the study; every key is a field of
the dataclass of that table, with its default when absent. ``[quick]`` holds
overrides (same layout) applied by ``--quick``. Unknown keys, wrong types and
out-of-range values raise :class:`StudyFileError` naming the key and its line.

The paper study is shipped as ``studies/paper.toml``.
"""

from __future__ import annotations

import dataclasses
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, get_args, get_origin, get_type_hints

from hinfdesign.errors import InvalidArgumentError

from studies.magnitudes import MAX_MAGNITUDE, MIN_MAGNITUDE

__all__ = [
    "StudyFileError", "StudyConfig", "StudyMeta", "GeometryConfig", "InertiaConfig", "PlantConfig", "ControllerConfig",
    "AllocationConfig", "SynthesisConfig", "SweepConfig", "SimulationConfig", "MonteCarloConfig",
    "RobustConfig", "SECTION_NAMES", "load_study", "parse_study", "config_to_dict", "study_trajectory", "line_of",
    "controller_line",
    "PAPER_STUDY_PATH",
]

PAPER_STUDY_PATH = Path(__file__).resolve().parents[1] / "paper.toml"
#: Largest study file, and most entries of a list or of [[controllers]] (each entry is a design or a run).
MAX_STUDY_BYTES = 1_000_000
MAX_ENTRIES = 32
#: Seeds are integers in [0, 2**63), as the command line's --seed.
_SEED_LIMIT = 2**63
SECTION_NAMES = ("kinematics", "allocation", "loops", "synthesis", "sweep", "simulation", "montecarlo", "robust")


class StudyFileError(InvalidArgumentError):
    """A study file that cannot be used; the message names the key and line."""

    def __init__(self, message: str):
        ValueError.__init__(self, message)
        self.name, self.value, self.allowed = "study", None, message


@dataclass(frozen=True)
class StudyMeta:
    title: str = "Design study"
    seed: int = 1
    sections: tuple[str, ...] = SECTION_NAMES


@dataclass(frozen=True)
class GeometryConfig:
    """Joint geometry (Section 3, Figure 2); the paper gives none, defaults in allocation.kinematics."""
    psi_deg: float = 90.0
    crank_m: float = 0.05
    min_length_m: float = 0.20


@dataclass(frozen=True)
class PlantConfig:
    """The plant G(s) the study's "synthesis" controllers are designed for, as an expression in s
    (:func:`hinfdesign.synthesis.tf_expression.parse_tf`); the loops section also gives every controller's
    margins on it. Empty: the joint's 1/(I_hat s^2) (Eq. 11). The simulated joint is always the joint."""
    expression: str = ""


@dataclass(frozen=True)
class InertiaConfig:
    estimate: float = 0.71
    nominal: float = 0.71


@dataclass(frozen=True)
class ControllerConfig:
    """One design: kind "analytic" (Eq. 22), "pid", "pd", "synthesis" (numerical: method, weights w1, w2, w3
    and an optional plant of its own), or "file" (a design saved by ``jointdesign synth --save``, read from
    ``file``; its feedback is fixed).

    ``role`` says which of the paper's designs this one stands for in the paper's claims: "h-infinity" (the
    H-infinity design of Section 4.2), "servo" (the servo PID of Section 4.1) or "baseline" (the PD of
    Figure 4); each role is held by at most one controller, and a claim whose roles no controller holds is
    reported as not evaluated. ``weight`` is the older name of ``w1``.
    """
    name: str = ""
    kind: str = "analytic"
    role: str = ""
    omega_a: float = 15.0
    pole_scale_rad_s: float = 10.0
    zeta: float = 0.9
    method: str = "youla"
    weight: str = ""
    w1: str = ""
    w2: str = ""
    w3: str = ""
    plant: str = ""
    basis: int = 32
    file: str = ""

    @property
    def w1_expression(self) -> str:
        """W1 as written (``w1``, else ``weight``; empty: Eq. 20 at ``omega_a``)."""
        return self.w1 or self.weight


@dataclass(frozen=True)
class AllocationConfig:
    torque_Nm: float = 20.0
    force_limit_N: float = 510.0
    preload_N: float = 50.0
    blend: float = 0.5
    angles: int = 181


@dataclass(frozen=True)
class SynthesisConfig:
    omega_a: float = 15.0
    b_ratio: float = 3.0
    basis_sizes: tuple[int, ...] = (2, 4, 8, 16, 32)
    laguerre_pole: float = 0.0
    epsilons: tuple[float, ...] = (1e-1, 1e-2, 1e-3)
    riccati: bool = True


@dataclass(frozen=True)
class SweepConfig:
    ratio_min: float = 0.01
    ratio_max: float = 100.0
    points: int = 2000
    frequencies: int = 1000
    simulate_points: int = 25


@dataclass(frozen=True)
class SimulationConfig:
    """The Section 5 experiments and the effects tried on them.

    The reference is the experiment-like motion of :func:`studies.simulation.trajectories.experiment_trajectory`
    (centre, +amplitude, -amplitude, centre; quintic moves of ``move_time_s``); it is also the motion
    of the sweep's and the Monte Carlo's simulations. The effects table uses that function's defaults.
    """
    amplitude_rad: float = 0.5
    move_time_s: float = 1.0
    rate_hz: float = 1000.0
    actuator: str = "hydraulic"
    allocation: str = "two-norm"
    scenarios: tuple[str, ...] = ("overestimated", "overestimated-swapped", "underestimated")
    effects: tuple[str, ...] = ("ideal", "hydraulic", "noise", "friction", "sampling", "fast", "all")


@dataclass(frozen=True)
class MonteCarloConfig:
    """The Monte Carlo campaign; ``controllers`` names the study's controllers it runs (empty: all of them)."""
    samples: int = 200
    controllers: tuple[str, ...] = ()
    executor: str = "process"
    ratio_min: float = 0.5
    ratio_max: float = 2.0


@dataclass(frozen=True)
class RobustConfig:
    inertia_min: float = 0.2
    inertia_max: float = 1.5
    methods: tuple[str, ...] = ("youla", "structured")
    structure: str = "lead"
    simulate_points: int = 5


@dataclass(frozen=True)
class StudyConfig:
    study: StudyMeta = StudyMeta()
    geometry: GeometryConfig = GeometryConfig()
    inertia: InertiaConfig = InertiaConfig()
    plant: PlantConfig = PlantConfig()
    controllers: tuple[ControllerConfig, ...] = (
        ControllerConfig(name="hinf", kind="analytic", role="h-infinity"),
        ControllerConfig(name="pid", kind="pid", role="servo"), ControllerConfig(name="pd", kind="pd", role="baseline"))
    allocation: AllocationConfig = AllocationConfig()
    synthesis: SynthesisConfig = SynthesisConfig()
    sweep: SweepConfig = SweepConfig()
    simulation: SimulationConfig = SimulationConfig()
    montecarlo: MonteCarloConfig = MonteCarloConfig()
    robust: RobustConfig = RobustConfig()
    source: str = field(default="", compare=False)
    source_text: str = field(default="", compare=False, repr=False)


_CHOICES = {
    ("controllers", "kind"): ("analytic", "pid", "pd", "synthesis", "file"),
    ("controllers", "method"): ("youla", "lmi"),
    ("controllers", "role"): ("", "h-infinity", "servo", "baseline"),
    ("simulation", "actuator"): ("hydraulic", "ideal"),
    ("simulation", "allocation"): ("two-norm", "inf-norm", "qp", "preload"),
    ("simulation", "scenarios"): ("nominal", "overestimated", "overestimated-swapped", "underestimated"),
    ("simulation", "effects"): ("ideal", "hydraulic", "noise", "friction", "sampling", "fast", "all"),
    ("montecarlo", "executor"): ("serial", "process", "dask"),
    ("study", "sections"): SECTION_NAMES,
    ("robust", "methods"): ("youla", "structured"),
    ("robust", "structure"): ("lead", "pid"),
}
_POSITIVE = {"psi_deg", "crank_m", "min_length_m", "estimate", "nominal", "omega_a", "pole_scale_rad_s", "zeta",
             "basis", "force_limit_N", "angles", "b_ratio", "basis_sizes", "epsilons", "ratio_min", "ratio_max",
             "points", "frequencies", "simulate_points", "rate_hz", "samples", "inertia_min",
             "inertia_max", "torque_Nm", "ratio_min", "ratio_max", "amplitude_rad", "move_time_s"}


def load_study(path: str | Path, *, quick: bool = False, source: str | None = None) -> StudyConfig:
    """Read and validate a study file (see module docstring).

    Parameters
    ----------
    path : str or Path
        The TOML file.
    quick : bool
        Apply its ``[quick]`` overrides.
    source : str, optional
        Names the file in messages and reports; default ``path``.

    Returns
    -------
    StudyConfig

    Raises
    ------
    StudyFileError
        If the file cannot be read or is not a valid study.
    """
    from studies.files import read_bounded_text

    try:
        text = read_bounded_text(path, cap_bytes=MAX_STUDY_BYTES, what="a study file (TOML)", name="study")
    except InvalidArgumentError as exc:
        raise StudyFileError(f"study file {str(path)!r} cannot be read: {exc}") from None
    return parse_study(text, source=str(path) if source is None else source, quick=quick)


def parse_study(text: str, *, source: str = "<study>", quick: bool = False) -> StudyConfig:
    """Parse study-file text into a :class:`StudyConfig`, applying ``[quick]`` overrides if asked.

    Parameters
    ----------
    text : str
        TOML text.
    source : str
        Names the text in messages.
    quick : bool
        Apply the ``[quick]`` overrides.

    Returns
    -------
    StudyConfig

    Raises
    ------
    StudyFileError
        Naming the line of the first invalid entry.
    """
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise StudyFileError(f"{source}: invalid TOML: {exc}") from None
    overrides = raw.pop("quick", {})
    if not isinstance(overrides, dict):
        raise StudyFileError(f"{source}, line {line_of(text, 'quick')}: [quick] must be a table")
    if quick:
        raw = _merge(raw, overrides)
    hints = get_type_hints(StudyConfig)
    values: dict[str, Any] = {}
    for key, value in raw.items():
        if key not in hints or key in ("source", "source_text"):
            raise StudyFileError(f"{source}, line {line_of(text, key)}: unknown table [{key}] "
                                 f"(allowed: {', '.join(k for k in hints if k not in ('source', 'source_text'))})")
        if key == "controllers":
            if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
                raise StudyFileError(f"{source}, line {line_of(text, key)}: controllers must be [[controllers]] tables")
            if len(value) > MAX_ENTRIES:
                raise StudyFileError(f"{source}, line {line_of(text, key)}: {len(value)} [[controllers]] tables: "
                                     f"at most {MAX_ENTRIES}")
            values[key] = tuple(_build(ControllerConfig, v, "controllers", source, text) for v in value)
            names = [c.name for c in values[key]]
            if len(set(names)) != len(names) or "" in names:
                raise StudyFileError(f"{source}, line {line_of(text, 'controllers')}: every [[controllers]] "
                                     f"needs a distinct non-empty name, got {names}")
            roles = [c.role for c in values[key] if c.role]
            if len(set(roles)) != len(roles):
                repeated = next(r for i, r in enumerate(roles) if r in roles[:i])
                raise StudyFileError(f"{source}, line {line_of(text, 'role', 'controllers')}: controllers.role="
                                     f"{repeated!r} is held by two controllers: each role at most once")
        else:
            if not isinstance(value, dict):
                raise StudyFileError(f"{source}, line {line_of(text, key)}: [{key}] must be a table")
            values[key] = _build(hints[key], value, key, source, text)
    if "plant" in values and values["plant"].expression:
        from hinfdesign.synthesis.tf_expression import parse_tf

        try:
            parse_tf(values["plant"].expression)
        except InvalidArgumentError as exc:
            raise StudyFileError(f"{source}, line {line_of(text, 'expression', 'plant')}: plant.expression: "
                                 f"{exc}") from None
    config = StudyConfig(**values, source=source, source_text=text)
    unknown = [n for n in config.montecarlo.controllers if n not in {c.name for c in config.controllers}]
    if unknown:
        raise StudyFileError(f"{source}, line {line_of(text, 'controllers', 'montecarlo')}: montecarlo.controllers="
                             f"{unknown[0]!r} is invalid: must name one of the study's controllers "
                             f"({', '.join(c.name for c in config.controllers)})")
    return config


def _build(cls, table: dict, table_name: str, source: str, text: str):
    hints = get_type_hints(cls)
    kwargs = {}
    for key, value in table.items():
        where = f"{source}, line {line_of(text, key, table_name)}"
        if key not in hints:
            raise StudyFileError(f"{where}: unknown key {table_name}.{key} (allowed: {', '.join(hints)})")
        kwargs[key] = _coerce(value, hints[key], f"{where}: {table_name}.{key}")
        _check_range(table_name, key, kwargs[key], where)
    built = cls(**kwargs)
    _check_together(table_name, built, source, text)
    return built


# (table, key, low, high, closed): a value in [low, high] if closed, else in (low, high);
# (table, low key, high key): low <= high.
_RANGES = (("geometry", "psi_deg", 0.0, 180.0, False), ("allocation", "blend", 0.0, 1.0, True),
           ("controllers", "zeta", 0.0, 1.0, "low-open"), ("study", "seed", 0, _SEED_LIMIT, "high-open"))
_ORDERED = (("sweep", "ratio_min", "ratio_max"), ("montecarlo", "ratio_min", "ratio_max"),
            ("robust", "inertia_min", "inertia_max"))


def _check_together(table: str, built, source: str, text: str) -> None:
    """Ranges beyond positivity, pairs that must be ordered, and weight expressions, named by key and line."""
    ranges = list(_RANGES)
    # The basis sizes bound a Youla design only; the bound lives with the synthesis (a numerical import).
    if table == "synthesis" or (table == "controllers" and built.kind == "synthesis" and built.method == "youla"):
        from hinfdesign.synthesis.youla.design import MAX_BASIS_SIZE

        ranges += [("controllers", "basis", 1, MAX_BASIS_SIZE, True), ("synthesis", "basis_sizes", 1, MAX_BASIS_SIZE,
                                                                       True)]
    for name, key, low, high, closed in ranges:
        if name != table:
            continue
        value = getattr(built, key)
        for item in value if isinstance(value, tuple) else (value,):
            low_ok = low < item if closed in (False, "low-open") else low <= item
            high_ok = item < high if closed in (False, "high-open") else item <= high
            if not (low_ok and high_ok):
                top = "2**63" if high == _SEED_LIMIT else f"{high:g}"
                interval = (f"{'(' if closed in (False, 'low-open') else '['}{low:g}, "
                            f"{top}{')' if closed in (False, 'high-open') else ']'}")
                raise StudyFileError(f"{source}, line {line_of(text, key, table)}: {table}.{key}={item!r} is "
                                     f"invalid: must lie in {interval}")
    for name, low_key, high_key in _ORDERED:
        if name == table and getattr(built, low_key) > getattr(built, high_key):
            raise StudyFileError(f"{source}, line {line_of(text, high_key, table)}: {table}.{high_key}="
                                 f"{getattr(built, high_key)!r} is invalid: must be >= {table}.{low_key}="
                                 f"{getattr(built, low_key)!r}")
    if table == "controllers":
        _check_controller(built, source, text)


def _check_controller(spec, source: str, text: str) -> None:
    """A [[controllers]] table's keys agree with its kind, and its expressions parse (named by key and line)."""
    def where(key: str) -> str:
        return f"{source}, line {line_of(text, key, 'controllers')}"

    if spec.weight and spec.w1:
        raise StudyFileError(f"{where('weight')}: controllers.weight and controllers.w1 both set for {spec.name!r}: "
                             "weight is the older name of w1, give one")
    expressions = {k: getattr(spec, k) for k in ("weight", "w1", "w2", "w3", "plant") if getattr(spec, k)}
    if expressions and spec.kind != "synthesis":
        key = next(iter(expressions))
        raise StudyFileError(f"{where(key)}: controllers.{key} is invalid for kind {spec.kind!r} "
                             f"(controller {spec.name!r}): weights and a plant belong to kind 'synthesis'")
    if spec.kind == "file" and not spec.file:
        raise StudyFileError(f"{where('kind')}: controllers.file missing: controller {spec.name!r} of kind 'file' needs file = "
                             "\"DESIGN.json\" (a design saved by 'jointdesign synth --save')")
    if spec.file and spec.kind != "file":
        raise StudyFileError(f"{where('file')}: controllers.file is invalid for kind {spec.kind!r} "
                             f"(controller {spec.name!r}): it belongs to kind 'file'")
    if expressions:
        from hinfdesign.synthesis.tf_expression import parse_tf

        for key, expression in expressions.items():
            try:
                parse_tf(expression, name=key)
            except InvalidArgumentError as exc:
                raise StudyFileError(f"{where(key)}: controllers.{exc}") from None


def _coerce(value, hint, label: str):
    if get_origin(hint) is tuple:
        (item_type, _ellipsis) = get_args(hint)
        if not isinstance(value, list):
            raise StudyFileError(f"{label} must be a list of {item_type.__name__}, got {value!r}")
        return tuple(_coerce(v, item_type, label) for v in value)
    if hint is float and isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    if hint is int and isinstance(value, int) and not isinstance(value, bool):
        return value
    if hint in (str, bool) and isinstance(value, hint):
        return value
    raise StudyFileError(f"{label} must be {hint.__name__}, got {value!r}")


def _check_range(table: str, key: str, value, where: str) -> None:
    choices = _CHOICES.get(("controllers" if table == "controllers" else table, key))
    items = value if isinstance(value, tuple) else (value,)
    if isinstance(value, tuple):
        if len(value) > MAX_ENTRIES:
            raise StudyFileError(f"{where}: {table}.{key} has {len(value)} entries: at most {MAX_ENTRIES}")
        repeated = [v for i, v in enumerate(value) if v in value[:i]]
        if repeated:
            raise StudyFileError(f"{where}: {table}.{key} lists {repeated[0]!r} twice: each entry at most once")
    if choices is not None:
        bad = [v for v in items if v not in choices]
        if bad:
            raise StudyFileError(f"{where}: {table}.{key}={bad[0]!r} is invalid: must be one of {', '.join(choices)}")
    if key in _POSITIVE:
        bad = [v for v in items if not (v > 0 and v == v and v != float("inf"))]
        if bad:
            raise StudyFileError(f"{where}: {table}.{key}={bad[0]!r} is invalid: must be a finite number > 0")
        bad = [v for v in items if not MIN_MAGNITUDE <= v <= MAX_MAGNITUDE]
        if bad:
            raise StudyFileError(f"{where}: {table}.{key}={bad[0]!r} is invalid: must lie in "
                                 f"[{MIN_MAGNITUDE:g}, {MAX_MAGNITUDE:g}] (as the command line's numbers)")


def _merge(base: dict, overrides: dict) -> dict:
    out = dict(base)
    for key, value in overrides.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = {**out[key], **value}
        else:
            out[key] = value
    return out


def line_of(text: str, key: str, table: str | None = None) -> int:
    """Line (1-based) where ``key`` is set, searching inside ``[table]`` first; 1 if not found."""
    lines = text.splitlines()
    start = 0
    if table is not None:
        header = re.compile(rf"^\s*\[\[?\s*{re.escape(table)}\s*\]\]?\s*(#.*)?$")
        for i, line in enumerate(lines):
            if header.match(line):
                start = i
                break
    pattern = re.compile(rf"^\s*(\[\[?\s*)?{re.escape(key)}\b")
    for i in range(start, len(lines)):
        if pattern.match(lines[i]):
            return i + 1
    return 1


def controller_line(config: StudyConfig, name: str) -> int:
    """Line (1-based) of ``name = "<name>"`` in the study's text; 1 if not found."""
    match = re.search(rf"^\s*name\s*=\s*[\"']{re.escape(name)}[\"']", config.source_text, re.M)
    return config.source_text.count("\n", 0, match.start()) + 1 if match else 1


def study_trajectory(config: StudyConfig):
    """The study's reference motion (see :class:`SimulationConfig`).

    Parameters
    ----------
    config : StudyConfig
        The study.

    Returns
    -------
    PiecewiseQuinticTrajectory
    """
    from studies.simulation.trajectories import experiment_trajectory
    return experiment_trajectory(amplitude=config.simulation.amplitude_rad, move_time=config.simulation.move_time_s)


def config_to_dict(config: StudyConfig) -> dict:
    """The study as plain data (for results.json).

    Parameters
    ----------
    config : StudyConfig
        The study.

    Returns
    -------
    dict
    """
    data = dataclasses.asdict(config)
    data.pop("source_text", None)
    return data
