"""Two or more designs side by side (``jointdesign compare``).

For each controller of a study file (default: the paper study): exact margins
and stable inertia ratios at the nominal inertia, and the simulated tracking
and actuator forces in each Section 5 scenario (experiment-like motion, the
study's geometry, sample rate, actuator and allocation settings, the scenarios scaled to the study's
estimate, the controller redesigned for each scenario's I_hat).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["compare_designs", "DesignComparison"]


@dataclass(frozen=True)
class DesignComparison:
    """Per design: margins, stable ratios and, per scenario, simulated tracking metrics."""

    designs: dict
    scenarios: dict
    trajectory: str

    def to_dict(self) -> dict:
        """The comparison as a JSON-ready dict.

        Returns
        -------
        dict
        """
        return {"designs": self.designs, "scenarios": self.scenarios, "trajectory": self.trajectory}

    def __str__(self) -> str:
        names = list(self.designs)
        width = max(14, *(len(n) for n in names)) + 2
        rows = [("phase margin (deg)", "phase_margin_deg"), ("upper gain margin (dB)", "gain_margin_db"),
                ("lower gain margin (dB)", "gain_margin_lower_db"), ("crossover (rad/s)", "crossover_rad_s"),
                ("peak |S|", "peak_sensitivity")]
        pad = max(32, *(len(s) + 26 for s in self.scenarios))
        lines = ["".ljust(pad) + "".join(n.rjust(width) for n in names)]
        for label, key in rows:
            lines.append(label.ljust(pad) + "".join(_fmt(self.designs[n][key]).rjust(width) for n in names))
        lines.append("stable I/I_hat".ljust(pad) + "".join(
            "; ".join(f"({_fmt(a)}, {_fmt(b)})" for a, b in self.designs[n]["stable_inertia_ratios"]).rjust(width)
            for n in names))
        for scenario in self.scenarios:
            for label, key in (("RMS error (mrad)", "rms_error_rad"), ("max error (mrad)", "max_error_rad")):
                lines.append(f"{scenario}: {label}".ljust(pad) + "".join(
                    _fmt(1e3 * self.designs[n]["tracking"][scenario][key]).rjust(width) for n in names))
            lines.append(f"{scenario}: peak force (N)".ljust(pad) + "".join(
                _fmt(max(self.designs[n]["tracking"][scenario]["peak_forces_N"])).rjust(width) for n in names))
        lines.append(f"trajectory: {self.trajectory}")
        lines += [f"{k}: {v['reading']}" for k, v in self.scenarios.items()]
        return "\n".join(lines)


def _fmt(value) -> str:
    if isinstance(value, str):
        return value
    return f"{value:.4g}"


def compare_designs(config, *, names=None, scenarios=None, progress: bool | None = False) -> DesignComparison:
    """Compare the controllers ``names`` of the study ``config`` (module docstring).

    Parameters
    ----------
    config : StudyConfig
        The study whose controllers, trajectory and actuator settings are used.
    names : sequence of str, optional
        At least two controller names; default every controller of ``config``.
    scenarios : sequence of str, optional
        Section 5 scenario names; default those of ``config.simulation``.

    progress : bool or None
        A bar on stderr over the simulations (None: only on a terminal).
    Returns
    -------
    DesignComparison
        Per controller: the loop analysis and the tracking metrics in each scenario.

    Raises
    ------
    InvalidArgumentError
        For an unknown controller or scenario name, or fewer than two controllers.
    """
    import numpy as np

    from hinfdesign.analysis import analyze_loop
    from hinfdesign.errors import InvalidArgumentError

    from studies.simulation.actuators import HydraulicActuator, IdealActuator
    from studies.simulation.allocators import Allocator
    from studies.simulation.scenarios import study_scenario
    from studies.simulation.joint import JointParameters, simulate
    from studies.montecarlo.executors import progress_bar
    from studies.study.controllers import build_controller
    from studies.study.config import study_trajectory
    from studies.study.sections.kinematics import geometry_from_config

    specs = {spec.name: spec for spec in config.controllers}
    names = list(specs) if names is None else names
    unknown = [n for n in names if n not in specs]
    if unknown or len(names) < 2:
        raise InvalidArgumentError("controllers", ",".join(names),
                                   f"at least two of the study's controllers: {', '.join(specs)}")
    scenarios = list(config.simulation.scenarios) if scenarios is None else list(scenarios)
    if not scenarios:
        raise InvalidArgumentError("scenarios", scenarios, "at least one scenario name")
    scenario_objs = {name: study_scenario(name, config.inertia.estimate) for name in scenarios}
    trajectory = study_trajectory(config)
    actuator = HydraulicActuator() if config.simulation.actuator == "hydraulic" else IdealActuator()
    geometry = geometry_from_config(config)
    designs = {}
    bar = progress_bar(len(names) * len(scenario_objs), description="compare", enabled=progress)
    for name in names:
        nominal = build_controller(specs[name], config.inertia.estimate, plant=config.plant.expression,
                                   rate_hz=config.simulation.rate_hz)
        analysis = analyze_loop(nominal, inertia=config.inertia.nominal)
        record = {"phase_margin_deg": analysis.phase_margin_deg, "gain_margin_db": analysis.gain_margin_db,
                  "gain_margin_lower_db": analysis.gain_margin_lower_db,
                  "crossover_rad_s": analysis.crossover_rad_s, "peak_sensitivity": analysis.peak_sensitivity,
                  "stable_inertia_ratios": [list(iv) for iv in analysis.stable_inertia_ratios], "tracking": {}}
        for label, scenario in scenario_objs.items():
            controller = build_controller(specs[name], scenario.inertia_est, plant=config.plant.expression,
                                          rate_hz=config.simulation.rate_hz)
            result = simulate(controller, JointParameters.batch(inertia=np.array([scenario.inertia])), trajectory,
                              duration=trajectory.default_duration, rate_hz=config.simulation.rate_hz,
                              actuator=actuator, allocator=Allocator(config.simulation.allocation),
                              geometry=geometry, seed=config.study.seed, record=False)
            record["tracking"][label] = result.metrics.run(0)
            bar.update(1)
        designs[name] = record
    bar.close()
    return DesignComparison(designs=designs, scenarios={k: v.to_dict() for k, v in scenario_objs.items()},
                            trajectory=str(trajectory))
