"""Which modelled effects change the tracking ranking of a study's controllers (the study's Figures 5 and 6).

The effects of :mod:`studies.simulation.ranking` (same noise and friction values), applied to the
study's own motion, sample rate, geometry and allocator: ``sampling`` runs at a fifth of
``simulation.rate_hz`` (the paper run's 200 Hz against 1 kHz) and ``fast`` moves in 0.4 of
``simulation.move_time_s``. Every effect runs the study's controllers, each redesigned for the
scenario's I_hat.
"""

from __future__ import annotations

from dataclasses import dataclass

from studies.simulation.ranking import EFFECTS as PAPER_EFFECTS

__all__ = ["EffectRow", "effect_settings", "effect_rows", "effect_rates"]

_PAPER_RATE_HZ, _PAPER_MOVE_S = 1000.0, 1.0


@dataclass(frozen=True)
class EffectRow:
    """One scenario under one effect: each controller's metrics (label -> metrics dict) and the best tracker."""

    scenario: str
    effect: str
    metrics: dict

    @property
    def best(self) -> str:
        """The label of the lowest RMS error among the stable runs ("none" when no run is stable)."""
        stable = {k: m["rms_error_rad"] for k, m in self.metrics.items() if m["verdict"] == "stable"}
        return min(stable, key=stable.get) if stable else "none"

    def to_dict(self) -> dict:
        return {"scenario": self.scenario, "effect": self.effect, "best": self.best,
                "runs": {k: {"rms_error_rad": m["rms_error_rad"], "verdict": m["verdict"]}
                         for k, m in self.metrics.items()}}


def effect_settings(effect: str, simulation) -> dict:
    """Actuator, rate (Hz), move time (s), noise (m), Coulomb (N m) and viscous (N m s/rad) friction of ``effect``
    for the study's ``[simulation]`` table (module docstring)."""
    actuator, rate, move, noise, coulomb, viscous = PAPER_EFFECTS[effect]
    return {"actuator": actuator, "rate_hz": simulation.rate_hz * rate / _PAPER_RATE_HZ,
            "move_time_s": simulation.move_time_s * move / _PAPER_MOVE_S, "length_noise": noise,
            "coulomb_friction": coulomb, "viscous_friction": viscous}


def effect_rates(simulation) -> tuple[float, ...]:
    """The sample rates the study's effects run at (for the checks before the study runs)."""
    return tuple(sorted({effect_settings(e, simulation)["rate_hz"] for e in simulation.effects}))


def effect_rows(config, context, scenarios: dict, labels: tuple[str, ...], geometry) -> tuple[EffectRow, ...]:
    """Simulate the controllers ``labels`` in every scenario under every effect of the study.

    Parameters
    ----------
    config : StudyConfig
        The study.
    context : StudyContext
        Its controllers (:meth:`StudyContext.controller`) and seed.
    scenarios : dict of str to Scenario
        The scenarios, scaled to the study's estimate.
    labels : tuple of str
        Controller names.
    geometry : JointGeometry
        The study's joint.

    Returns
    -------
    tuple of EffectRow
    """
    from studies.simulation.actuators import HydraulicActuator, IdealActuator
    from studies.simulation.allocators import Allocator
    from studies.simulation.joint import JointParameters, simulate
    from studies.simulation.trajectories import experiment_trajectory

    rows = []
    for name, scenario in scenarios.items():
        for effect in config.simulation.effects:
            settings = effect_settings(effect, config.simulation)
            context.note(f"effects: {name}/{effect}")
            trajectory = experiment_trajectory(amplitude=config.simulation.amplitude_rad,
                                               move_time=settings["move_time_s"])
            params = JointParameters.batch(inertia=scenario.inertia, length_noise=settings["length_noise"],
                                           coulomb_friction=settings["coulomb_friction"],
                                           viscous_friction=settings["viscous_friction"])
            actuator = IdealActuator() if settings["actuator"] == "ideal" else HydraulicActuator()
            metrics = {}
            for label in labels:
                result = simulate(context.controller(label, scenario.inertia_est), params, trajectory,
                                  duration=trajectory.default_duration, rate_hz=settings["rate_hz"],
                                  actuator=actuator, allocator=Allocator(config.simulation.allocation),
                                  geometry=geometry, seed=context.seed, record=False)
                metrics[label] = result.metrics.run(0)
            rows.append(EffectRow(scenario=name, effect=effect, metrics=metrics))
    return tuple(rows)
