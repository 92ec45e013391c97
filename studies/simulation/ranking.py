r"""Does the H-infinity loop track better than the PID with a mis-estimated inertia? (Figures 5 and 6)

Section 5 reports that, with an overestimated inertia, "the H-infinity-optimal
controller offered more robustness and better tracking performance". Figure 4
shows the PID with the higher bandwidth (smaller |S|), and with acceleration
feedforward the linear tracking error is e = (1 - g) S_g gamma_des (g = I_hat/I,
``tests/studies/test_simulation.py``), so a linear model may predict the opposite.
:func:`tracking_comparison` measures it: the RMS tracking error of both
controllers (paper defaults, never retuned) in each Section 5 scenario
(:mod:`studies.simulation.scenarios`, both readings of the lost hats) under one modelled
effect at a time:

- ``ideal``: ideal actuators, no noise, no friction, 1 kHz (the linear closed loop, sampled);
- ``hydraulic``: the Section 2 force loops (100-50 Hz, 510 N saturation);
- ``noise``: hydraulic + length-sensor noise of 10 um standard deviation (assumed:
  1e-4 of the 0.1 m stroke, a 13-bit reading);
- ``friction``: hydraulic + Coulomb 1 N m and viscous 0.5 N m s/rad (assumed seal friction);
- ``sampling``: hydraulic at 200 Hz instead of 1 kHz;
- ``fast``: hydraulic with moves of 0.4 s instead of 1 s (6.25 times the acceleration);
- ``all``: hydraulic, noise, friction and fast moves together.

Result (these defaults, seed 0; ``print(tracking_comparison(scenarios=(*PAPER_SCENARIOS, "nominal")))``
prints the full table): in every Section 5 scenario, under either reading of the lost hats and under
every modelled effect, the PID tracks better (RMS ratio pid/hinf 0.17 to 0.64),
as the linear prediction e = (1 - g) S_g gamma_des with the PID's smaller |S|
says. No modelled effect reverses the ranking with a mis-estimated inertia;
fast moves (saturation) narrow the gap most (0.45-0.64), friction widens it
(the lead has no integrator). Only with the exact inertia, where feedforward
cancels nearly everything, do noise, friction and fast moves flip the ranking
(to the PID). The paper's Figures 5 and 6 are therefore not reproduced by
these models; what they show would need effects not modelled here (for
instance the "nonlinear instability in the hydraulic actuators" of Section 4.2
that limited omega_a, or PID gains other than the reconstructed defaults).
"""

from __future__ import annotations

from dataclasses import dataclass

from hinfdesign.paper.controllers import paper_controller

from studies.simulation.actuators import HydraulicActuator, IdealActuator
from studies.simulation.scenarios import PAPER_SCENARIOS, study_scenario
from studies.simulation.joint import JointParameters, simulate
from studies.simulation.trajectories import experiment_trajectory

__all__ = ["EFFECTS", "ComparisonRow", "TrackingComparison", "tracking_comparison"]

_NOISE_M = 1e-5
_COULOMB_NM, _VISCOUS_NMS = 1.0, 0.5
_SLOW_RATE_HZ, _FAST_MOVE_S = 200.0, 0.4

#: effect name -> (actuator, rate Hz, move time s, length noise m, Coulomb N m, viscous N m s/rad)
EFFECTS: dict[str, tuple] = {
    "ideal": ("ideal", 1000.0, 1.0, 0.0, 0.0, 0.0),
    "hydraulic": ("hydraulic", 1000.0, 1.0, 0.0, 0.0, 0.0),
    "noise": ("hydraulic", 1000.0, 1.0, _NOISE_M, 0.0, 0.0),
    "friction": ("hydraulic", 1000.0, 1.0, 0.0, _COULOMB_NM, _VISCOUS_NMS),
    "sampling": ("hydraulic", _SLOW_RATE_HZ, 1.0, 0.0, 0.0, 0.0),
    "fast": ("hydraulic", 1000.0, _FAST_MOVE_S, 0.0, 0.0, 0.0),
    "all": ("hydraulic", 1000.0, _FAST_MOVE_S, _NOISE_M, _COULOMB_NM, _VISCOUS_NMS),
}


@dataclass(frozen=True)
class ComparisonRow:
    """RMS and maximum tracking errors (rad) of both controllers in one scenario under one effect."""

    scenario: str
    reading: str
    effect: str
    rms_hinf: float
    rms_pid: float
    max_hinf: float
    max_pid: float
    verdict_hinf: str
    verdict_pid: str

    @property
    def better(self) -> str:
        """"hinf" or "pid": the lower RMS error (a run that is not stable always loses)."""
        h_ok, p_ok = self.verdict_hinf == "stable", self.verdict_pid == "stable"
        if h_ok != p_ok:
            return "hinf" if h_ok else "pid"
        return "hinf" if self.rms_hinf < self.rms_pid else "pid"

    @property
    def ratio_pid_to_hinf(self) -> float:
        return self.rms_pid / self.rms_hinf

    def to_dict(self) -> dict:
        """The row as a JSON-ready dict.

        Returns
        -------
        dict
        """
        return {"scenario": self.scenario, "reading": self.reading, "effect": self.effect,
                "rms_hinf_rad": self.rms_hinf, "rms_pid_rad": self.rms_pid, "max_hinf_rad": self.max_hinf,
                "max_pid_rad": self.max_pid, "verdict_hinf": self.verdict_hinf, "verdict_pid": self.verdict_pid,
                "better": self.better, "rms_pid_over_hinf": self.ratio_pid_to_hinf}

    def __str__(self) -> str:
        return (f"{self.scenario:22s} {self.effect:10s} RMS hinf {1e3 * self.rms_hinf:9.3f} mrad "
                f"({self.verdict_hinf}), pid {1e3 * self.rms_pid:9.3f} mrad ({self.verdict_pid}): "
                f"{self.better} better (pid/hinf = {self.ratio_pid_to_hinf:.3g})")


@dataclass(frozen=True)
class TrackingComparison:
    """All rows of :func:`tracking_comparison`, with the effects that flip the ideal-model ranking."""

    rows: tuple[ComparisonRow, ...]
    duration_s: float

    def row(self, scenario: str, effect: str) -> ComparisonRow:
        """The row of ``scenario`` under ``effect``.

        Parameters
        ----------
        scenario, effect : str
            Names as in :func:`tracking_comparison`.

        Returns
        -------
        ComparisonRow

        Raises
        ------
        StopIteration
            If there is no such row.
        """
        return next(r for r in self.rows if r.scenario == scenario and r.effect == effect)

    def ranking_changes(self) -> tuple[tuple[str, str], ...]:
        """(scenario, effect) pairs whose winner differs from the same scenario's ``ideal`` row.

        Returns
        -------
        tuple of (str, str)
        """
        base = {r.scenario: r.better for r in self.rows if r.effect == "ideal"}
        return tuple((r.scenario, r.effect) for r in self.rows
                     if r.scenario in base and r.better != base[r.scenario])

    def to_dict(self) -> dict:
        """The comparison as a JSON-ready dict.

        Returns
        -------
        dict
        """
        return {"duration_s": self.duration_s, "rows": [r.to_dict() for r in self.rows],
                "ranking_changes": [list(c) for c in self.ranking_changes()]}

    def __str__(self) -> str:
        readings = {r.scenario: r.reading for r in self.rows}
        lines = [f"Tracking comparison, experiment-like motion, {self.duration_s:g} s (Figures 5 and 6):"]
        lines += [f"  {name}: {text}" for name, text in readings.items()]
        lines += ["  " + str(r) for r in self.rows]
        changes = self.ranking_changes()
        lines.append("  effects that change the ideal-model ranking: " +
                     (", ".join(f"{s}/{e}" for s, e in changes) if changes else "none"))
        return "\n".join(lines)


def tracking_comparison(*, scenarios=PAPER_SCENARIOS, effects=tuple(EFFECTS), duration: float | None = None,
                        seed: int = 0, estimate: float = 0.71) -> TrackingComparison:
    """Simulate hinf and pid in each scenario under each effect (module docstring) and compare.

    Parameters
    ----------
    scenarios : sequence of str
        Section 5 scenario names.
    effects : sequence of str
        Keys of :data:`EFFECTS` (module docstring).
    duration : float, optional
        Simulated time (s); default the whole experiment-like motion.
    seed : int
        Seeds the sensor noise.

    estimate : float
        The study's inertia estimate, to which the scenarios are scaled (:func:`study_scenario`).
    Returns
    -------
    TrackingComparison
    """
    rows = []
    for name in scenarios:
        scenario = study_scenario(name, estimate)
        controllers = {c: paper_controller(c, inertia_est=scenario.inertia_est) for c in ("hinf", "pid")}
        for effect in effects:
            actuator, rate, move, noise, coulomb, viscous = EFFECTS[effect]
            trajectory = experiment_trajectory(move_time=move)
            length = trajectory.default_duration if duration is None else duration
            params = JointParameters.batch(inertia=scenario.inertia, length_noise=noise, coulomb_friction=coulomb,
                                           viscous_friction=viscous)
            act = IdealActuator() if actuator == "ideal" else HydraulicActuator()
            out = {}
            for cname, controller in controllers.items():
                res = simulate(controller, params, trajectory, duration=length, rate_hz=rate, actuator=act,
                               seed=seed, record=False)
                out[cname] = res.metrics.run(0)
            rows.append(ComparisonRow(scenario=name, reading=scenario.reading, effect=effect,
                                      rms_hinf=out["hinf"]["rms_error_rad"], rms_pid=out["pid"]["rms_error_rad"],
                                      max_hinf=out["hinf"]["max_error_rad"], max_pid=out["pid"]["max_error_rad"],
                                      verdict_hinf=out["hinf"]["verdict"], verdict_pid=out["pid"]["verdict"]))
    durations = {experiment_trajectory(move_time=EFFECTS[e][2]).default_duration for e in effects}
    return TrackingComparison(rows=tuple(rows), duration_s=duration if duration is not None else max(durations))
