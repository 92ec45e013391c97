"""Everything a study will need, checked before its first section runs.

:func:`check_study` builds every controller at every inertia estimate a
section will use (the designs are kept in the context for the sections),
discretises each at every sample rate it will be simulated at, checks the
motion against the study's geometry and sample rate, and sizes every section
with the estimators the command line uses (:mod:`studies.resources`). A
failure is a :class:`~studies.study.config.StudyFileError` naming the key,
its line and what it was checked for, so a study whose last section cannot
run is refused before the first one starts.
"""

from __future__ import annotations

import contextlib
import math

from hinfdesign.errors import InvalidArgumentError

from studies.study.config import StudyConfig, StudyFileError, controller_line, line_of, study_trajectory

__all__ = ["check_study", "simulation_estimates", "ALLOCATION_ANGLE_BYTES", "ALLOCATION_REFERENCE_SECONDS"]

#: Bytes held per angle of the allocation section (about 30 force and capacity columns, its CSV and plot),
#: and seconds of one Clarabel reference solve (measured 25 ms on the reference machine).
ALLOCATION_ANGLE_BYTES = 4000
ALLOCATION_REFERENCE_SECONDS = 0.025
#: Bytes per time step and recorded joint of a simulation that keeps its series (angle, error, forces, ...).
_RECORDED_STEP_BYTES = 100


@contextlib.contextmanager
def _key(config: StudyConfig, table: str, key: str, purpose: str, *, controller: str = ""):
    """Re-raise a library refusal as one line naming ``table.key`` (or the controller), its line and what it
    was checked for."""
    try:
        yield
    except StudyFileError:
        raise
    except (InvalidArgumentError, ArithmeticError) as exc:
        message = " ".join(str(exc).split()) or type(exc).__name__
        source = config.source or "<study>"
        if controller:
            line = controller_line(config, controller)
            raise StudyFileError(f"{source}, line {line}: controller {controller!r} cannot be used {purpose}: "
                                 f"{message}") from None
        value = getattr(getattr(config, table), key, None)
        shown = f"={value!r}" if value is not None and not isinstance(value, tuple) else ""
        raise StudyFileError(f"{source}, line {line_of(config.source_text, key, table)}: "
                             f"{table}.{key}{shown} cannot be used {purpose}: {message}") from None


def simulation_estimates(config: StudyConfig) -> dict[str, float]:
    """Scenario name -> I_hat of the simulation section's scenarios (the study's and ``nominal``)."""
    from studies.simulation.scenarios import study_scenario

    names = tuple(dict.fromkeys((*config.simulation.scenarios, "nominal")))
    return {n: study_scenario(n, config.inertia.estimate).inertia_est for n in names}


def check_study(config: StudyConfig, context) -> None:
    """Check everything the study's sections will need (module docstring).

    Parameters
    ----------
    config : StudyConfig
        The study.
    context : StudyContext
        Its controllers at the study's estimate; the designs at other estimates are added to its cache.

    Raises
    ------
    StudyFileError
        Naming the key and its line.
    """
    from studies.study.sections.kinematics import geometry_from_config

    sections = set(config.study.sections)
    with _key(config, "geometry", "crank_m", "as the joint's geometry"):
        geometry = geometry_from_config(config)
        low, high = geometry.angle_range
        lengths = geometry.lengths([low + 0.01 * (high - low), high - 0.01 * (high - low)])
        if not all(math.isfinite(float(v)) for pair in lengths for v in pair):
            raise InvalidArgumentError("geometry", None, "finite actuator lengths over the angle range")
    if "allocation" in sections:
        _check_allocation(config)
    simulated = sections & {"sweep", "simulation", "montecarlo", "robust"}
    if simulated:
        _check_motion(config, geometry)
        _check_rates(config, context, sections)
    if "sweep" in sections:
        _check_sweep(config)
    if "simulation" in sections:
        _check_simulation(config)
    if "montecarlo" in sections:
        from studies.montecarlo.campaign import require_campaign_fits
        from studies.montecarlo.executors import make_executor

        trajectory = study_trajectory(config)
        names = config.montecarlo.controllers or tuple(c.name for c in config.controllers)
        with _key(config, "montecarlo", "samples", "in section montecarlo"):
            require_campaign_fits(config.montecarlo.samples, len(names), duration=trajectory.default_duration,
                                  rate_hz=config.simulation.rate_hz,
                                  executor=make_executor(config.montecarlo.executor))
    if "robust" in sections:
        from studies.sweeps.nonlinear import require_simulated_sweep_fits

        trajectory = study_trajectory(config)
        with _key(config, "robust", "simulate_points", "in section robust"):
            if config.robust.simulate_points:
                require_simulated_sweep_fits(config.robust.simulate_points, len(config.controllers) + 2,
                                             duration=trajectory.default_duration,
                                             rate_hz=config.simulation.rate_hz, name="simulate_points")


def _check_allocation(config: StudyConfig) -> None:
    from studies.resources import require_resources

    angles = config.allocation.angles
    references = math.ceil(angles / max(10, math.ceil(angles / 100)))
    with _key(config, "allocation", "angles", "in section allocation"):
        require_resources("angles", angles, what=f"{angles} angles, {references} reference solves",
                          memory_bytes=angles * ALLOCATION_ANGLE_BYTES,
                          seconds=references * ALLOCATION_REFERENCE_SECONDS)


def _check_motion(config: StudyConfig, geometry) -> None:
    """The motion stays inside the geometry's angle range and is represented at the sample rate."""
    import numpy as np

    from studies.simulation.trajectories import check_sampled, check_within_range

    trajectory = study_trajectory(config)
    with _key(config, "simulation", "amplitude_rad", "with the study's geometry"):
        times = np.linspace(0.0, trajectory.default_duration, 2001)
        check_within_range(trajectory.sample(times), geometry)
    with _key(config, "simulation", "rate_hz", "for the study's motion"):
        check_sampled(trajectory, config.simulation.rate_hz)
        steps = trajectory.default_duration * config.simulation.rate_hz
        if steps < 2:
            raise InvalidArgumentError("rate_hz", config.simulation.rate_hz,
                                       f"at least two samples over the motion's {trajectory.default_duration:g} s")


def _check_rates(config: StudyConfig, context, sections: set) -> None:
    """Every controller that will be simulated, at every estimate and rate it will be simulated at."""
    from studies.simulation.discretize import discretize_controller
    from studies.study.effects import effect_rates

    rate = config.simulation.rate_hz
    names = tuple(c.name for c in config.controllers)
    uses: dict[tuple[str, float], set] = {}  # (controller, estimate) -> rates

    def use(name, estimate, rates, where):
        uses.setdefault((name, estimate), set()).update((r, where) for r in rates)

    for section in sections & {"sweep", "montecarlo"}:
        chosen = config.montecarlo.controllers if section == "montecarlo" and config.montecarlo.controllers \
            else names
        for name in chosen:
            use(name, config.inertia.estimate, (rate,), f"section {section}")
    if "robust" in sections and config.robust.simulate_points:
        i_hat = math.sqrt(config.robust.inertia_min * config.robust.inertia_max)
        for name in names:
            use(name, i_hat, (rate,), "section robust")
    if "simulation" in sections:
        roles = context.roles
        compared = tuple(roles[r] for r in ("h-infinity", "servo") if r in roles)
        for scenario, estimate in simulation_estimates(config).items():
            for name in names:
                use(name, estimate, (rate,), f"section simulation, scenario {scenario}")
            for name in compared:
                use(name, estimate, effect_rates(config.simulation), f"section simulation, effects, {scenario}")
    for (name, estimate), rates in uses.items():
        with _key(config, "controllers", "name", f"designed for I_hat = {estimate:.4g}", controller=name):
            controller = context.controller(name, estimate)
        for value, where in sorted(rates, key=lambda pair: pair[0]):
            key = "effects" if "effects" in where else "rate_hz"
            with _key(config, "simulation", key, f"at {value:g} Hz in {where}"):
                discretize_controller(controller, rate_hz=value)


def _check_sweep(config: StudyConfig) -> None:
    from studies.sweeps.linear import require_sweep_fits
    from studies.sweeps.nonlinear import require_simulated_sweep_fits

    settings = config.sweep
    with _key(config, "sweep", "points", "in section sweep"):
        require_sweep_fits(settings.points, settings.frequencies, names=("points", "frequencies"))
    trajectory = study_trajectory(config)
    with _key(config, "sweep", "simulate_points", "in section sweep"):
        require_simulated_sweep_fits(settings.simulate_points, len(config.controllers),
                                     duration=trajectory.default_duration, rate_hz=config.simulation.rate_hz,
                                     name="simulate_points")


def _check_simulation(config: StudyConfig) -> None:
    from studies.resources import require_resources, simulation_seconds

    trajectory = study_trajectory(config)
    steps = trajectory.default_duration * config.simulation.rate_hz
    runs = (len(config.controllers) + 1) * len(simulation_estimates(config))
    effects = len(config.simulation.effects) * len(simulation_estimates(config)) * 2
    with _key(config, "simulation", "rate_hz", "in section simulation"):
        require_resources("rate_hz", config.simulation.rate_hz,
                          what=f"{runs} recorded runs and {effects} effect runs of {steps:.0f} steps",
                          memory_bytes=steps * _RECORDED_STEP_BYTES * runs,
                          seconds=(runs + effects) * simulation_seconds(steps, 3))
