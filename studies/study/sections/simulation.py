"""Section: the Section 5 experiments in simulation (Figures 5 and 6, the underestimated case).

Both readings of the OCR-damaged "overestimated inertia" experiment are run
(:mod:`studies.simulation.scenarios`), scaled to the study's estimate; every controller of
the study is simulated, each redesigned for the scenario's I_hat. The claims
are judged on the simulated RMS errors of the study's "hinf" and "pid"
controllers, under a third reading too: Section 5 says acceleration
feedforward "was used with the H-infinity-optimal controller", so the PID may
have run without it. The effect-by-effect ranking of
:func:`studies.simulation.ranking.tracking_comparison` says which modelled effects could
change the verdict.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from studies.simulation.actuators import HydraulicActuator, IdealActuator
from studies.simulation.allocators import Allocator
from studies.study.figures import new_figure, save_figure
from studies.simulation.ranking import tracking_comparison
from studies.study.report_model import Claim, Paragraph, SectionResult, Table
from studies.simulation.scenarios import study_scenario
from studies.simulation.joint import JointParameters, simulate
from studies.study.config import study_trajectory
from studies.study.runner import build_controller

__all__ = ["run", "DETERIORATION_FACTOR", "NO_FEEDFORWARD"]

#: Label of the study's PID run without acceleration feedforward (a reading of Section 5).
NO_FEEDFORWARD = "pid-no-ff"

#: Reading of "deteriorated significantly" (Section 5): RMS error at least 10x that with the exact inertia.
DETERIORATION_FACTOR = 10.0


def run(config, context) -> SectionResult:
    """Run this section: the Section 5 experiments (Figures 5 and 6) (module docstring).

    The section protocol (arguments and result) is stated in :mod:`studies.study.sections`.
    """
    settings = config.simulation
    trajectory = study_trajectory(config)
    duration = trajectory.default_duration
    actuator = HydraulicActuator() if settings.actuator == "hydraulic" else IdealActuator()
    names = tuple(dict.fromkeys((*settings.scenarios, "nominal")))
    scenarios = {name: study_scenario(name, config.inertia.estimate) for name in names}
    specs = {spec.name: spec for spec in config.controllers}
    labels = [*specs, *((NO_FEEDFORWARD,) if "pid" in specs else ())]
    runs, blocks, rows = {}, [], []
    # Scenarios that share I_hat share a controller: simulate them as one batch.
    by_estimate: dict[float, list[str]] = {}
    for name in names:
        by_estimate.setdefault(scenarios[name].inertia_est, []).append(name)
    for estimate, group in by_estimate.items():
        inertias = np.array([scenarios[n].inertia for n in group])
        for label in labels:
            context.note(f"{', '.join(group)}: {label}")
            if label == NO_FEEDFORWARD:
                pid = build_controller(specs["pid"], estimate, plant=config.plant.expression)
                controller = dataclasses.replace(pid, feedforward=False)
            else:
                controller = build_controller(specs[label], estimate, plant=config.plant.expression)
            result = simulate(controller, JointParameters.batch(inertia=inertias), trajectory, duration=duration,
                              rate_hz=settings.rate_hz, actuator=actuator, allocator=Allocator(settings.allocation),
                              seed=context.seed)
            for i, name in enumerate(group):
                runs[(name, label)] = _RunView(result, i)
    for name in names:
        scenario = scenarios[name]
        for label in labels:
            m = runs[(name, label)].metrics
            rows.append((name, label, scenario.inertia, scenario.inertia_est, m["verdict"], m["rms_error_rad"],
                         m["max_error_rad"], max(m["peak_forces_N"]), m["saturated_fraction"]))
        if name != "nominal":
            blocks.append(_figure(context, scenario, {label: runs[(name, label)] for label in labels}))
    table = Table(headers=("scenario", "controller", "I", "I_hat", "verdict", "RMS error (rad)", "max error (rad)",
                           "peak force (N)", "saturated fraction"), rows=tuple(rows),
                  caption=f"Experiment-like motion ({trajectory}), {settings.actuator} actuators, "
                          f"{settings.allocation} allocation, {settings.rate_hz:g} Hz")
    context.note("effects table")
    comparison = tracking_comparison(scenarios=names, effects=settings.effects, seed=context.seed,
                                     estimate=config.inertia.estimate)
    effect_rows = tuple((r.scenario, r.effect, r.rms_hinf, r.rms_pid, r.better) for r in comparison.rows)
    effects = Table(headers=("scenario", "modelled effect", "RMS hinf (rad)", "RMS pid (rad)", "tracks better"),
                    rows=effect_rows, caption="Which modelled effects change the ranking (studies/ranking.py)")
    readings = Paragraph("Scenario readings: " + "; ".join(str(scenarios[n]) for n in names) + ". "
                         f"'{NO_FEEDFORWARD}' is the study's PID without acceleration feedforward (Section 5 says "
                         "it 'was used with the H-infinity-optimal controller').")
    claims = _claims(settings.scenarios, runs, comparison, scenarios) if {"hinf", "pid"} <= specs.keys() else ()
    data = {"runs": {f"{n}/{c}": r.metrics for (n, c), r in runs.items()},
            "scenarios": {n: scenarios[n].to_dict() for n in names}, "effects": comparison.to_dict()}
    return SectionResult(name="simulation", title="Simulated experiments (Section 5, Figures 5 and 6)",
                         blocks=(readings, table, *blocks, effects), claims=claims, data=data)


class _RunView:
    """Run ``index`` of a batched :class:`~studies.simulation.joint.SimulationResult`."""

    def __init__(self, result, index: int):
        self.time, self.metrics = result.time, result.metrics.run(index)
        self.reference = result.reference
        self.angle, self.error = result.angle[index], result.error[index]
        self.forces = result.forces[index]


def _rms(runs, scenario, label) -> float:
    return runs[(scenario, label)].metrics["rms_error_rad"]


def _claims(scenarios, runs, comparison, scenario_objs) -> tuple[Claim, ...]:
    over = [s for s in scenarios if s.startswith("overestimated")]
    measured = {s: {"rms_hinf_rad": _rms(runs, s, "hinf"), "rms_pid_rad": _rms(runs, s, "pid"),
                    "rms_pid_no_feedforward_rad": _rms(runs, s, NO_FEEDFORWARD),
                    "reading": scenario_objs[s].reading} for s in over}
    hinf_better = {s: m["rms_hinf_rad"] < min(m["rms_pid_rad"], m["rms_pid_no_feedforward_rad"])
                   for s, m in measured.items()}
    pid_stable = all(runs[(s, label)].metrics["stable"] for s in over for label in ("pid", NO_FEEDFORWARD))
    hinf_stable = all(runs[(s, "hinf")].metrics["stable"] for s in over)
    changes = comparison.ranking_changes()
    effects_note = (f"no modelled effect ({', '.join(sorted({r.effect for r in comparison.rows}))}) makes the "
                    "H-infinity loop track better in these scenarios" if not any(
                        comparison.row(s, e).better == "hinf" for s in over for e in {r.effect for r in comparison.rows})
                    else f"the H-infinity loop tracks better under: {', '.join(f'{s}/{e}' for s, e in changes)}")
    ratio_text = "; ".join(f"{s}: RMS pid/hinf = {m['rms_pid_rad'] / m['rms_hinf_rad']:.3g} "
                           f"({1e3 * m['rms_pid_rad']:.3g} vs {1e3 * m['rms_hinf_rad']:.3g} mrad; PID without "
                           f"feedforward {1e3 * m['rms_pid_no_feedforward_rad']:.3g} mrad)"
                           for s, m in measured.items())
    claims = [
        Claim(id="figure5_tracking", source="Section 5, Figure 5",
              statement="With the overestimated inertia the PID loop is stable but tracks worse than the "
                        "H-infinity loop (Figure 5 against Figure 6).",
              measured=measured, holds=pid_stable and all(hinf_better.values()),
              reason=f"PID {'stable' if pid_stable else 'NOT stable'} in both readings, with and without "
                     f"feedforward; {ratio_text}; {effects_note}"),
        Claim(id="figure6_tracking", source="Section 5, Figure 6; Section 6",
              statement="With the overestimated inertia the H-infinity loop satisfactorily tracks the desired "
                        "trajectory and offers better tracking than the PID.",
              measured=measured, holds=hinf_stable and all(hinf_better.values()),
              reason=f"H-infinity {'stable' if hinf_stable else 'NOT stable'} in both readings, but {ratio_text}: "
                     "the PID's higher bandwidth (Figure 4) wins, as the linear error (1 - g) S_g gamma_des "
                     f"predicts; {effects_note}"),
    ]
    if "underestimated" in scenarios:
        under_scenario = scenario_objs["underestimated"]
        under, nominal = _rms(runs, "underestimated", "pid"), _rms(runs, "nominal", "pid")
        under_h, nominal_h = _rms(runs, "underestimated", "hinf"), _rms(runs, "nominal", "hinf")
        factor = under / nominal
        claims.append(Claim(
            id="pid_underestimated_deteriorates", source="Section 5",
            statement=f"With an underestimated inertia (I_hat = {under_scenario.inertia_est:.3g}, "
                      f"I = {under_scenario.inertia:.3g}) the PID's tracking deteriorated significantly, as expected "
                      "from its negative gain margin.",
            measured={"rms_pid_underestimated_rad": under, "rms_pid_nominal_rad": nominal,
                      "deterioration_factor": factor, "rms_hinf_underestimated_rad": under_h,
                      "rms_hinf_nominal_rad": nominal_h, "threshold_factor": DETERIORATION_FACTOR},
            holds=factor >= DETERIORATION_FACTOR,
            reason=f"PID RMS error {1e3 * under:.3g} mrad against {1e3 * nominal:.3g} mrad with the exact inertia "
                   f"({factor:.3g}x; 'significantly' read as >= {DETERIORATION_FACTOR:g}x); the H-infinity loop "
                   f"goes from {1e3 * nominal_h:.3g} to {1e3 * under_h:.3g} mrad in the same experiment"))
    return tuple(claims)


# Time shown after the last move of the reference: the settling, not the whole simulated rest.
_PLOT_AFTER_MOTION_S = 1.0


def _figure(context, scenario, runs: dict):
    """Angle, error and forces of every controller in one scenario (Figures 5 and 6 in one plot)."""
    first = next(iter(runs.values()))
    t, desired = first.time, first.reference.position
    moving = np.flatnonzero(np.abs(np.diff(desired)) > 0)
    t_end = min(float(t[-1]), float(t[moving[-1] + 1]) + _PLOT_AFTER_MOTION_S) if moving.size else float(t[-1])
    fig, axes = new_figure(3, 1, width=8.0, height=7.5, sharex=True)
    axes[0, 0].plot(t, desired, "k--", lw=1, label="desired")
    columns = {"time_s": t, "desired_rad": desired}
    styles = ("-", ":", "-.", "--")
    for j, (label, run) in enumerate(runs.items()):
        axes[0, 0].plot(t, run.angle, color=f"C{j}", label=label)
        axes[1, 0].plot(t, 1e3 * run.error, color=f"C{j}", label=label)
        for k in range(2):
            axes[2, 0].plot(t, run.forces[:, k], color=f"C{j}", ls=styles[k % 2], lw=1,
                            label=f"f{k + 1} {label}")
        columns.update({f"angle_{label}_rad": run.angle, f"error_{label}_rad": run.error,
                        f"f1_{label}_N": run.forces[:, 0], f"f2_{label}_N": run.forces[:, 1]})
    axes[0, 0].set_ylabel("joint angle (rad)")
    axes[0, 0].legend(fontsize=8)
    axes[0, 0].set_title(f"{scenario.name}: I = {scenario.inertia:.4g}, I_hat = {scenario.inertia_est:.4g}")
    axes[1, 0].set_ylabel("tracking error (mrad)")
    axes[1, 0].legend(fontsize=8)
    axes[2, 0].set_ylabel("actuator force (N)")
    axes[2, 0].set_xlabel("time (s)")
    axes[2, 0].legend(fontsize=7, ncol=2)
    axes[2, 0].set_xlim(0.0, t_end)
    return save_figure(fig, context.out_dir, f"experiment_{scenario.name}",
                       f"Joint angle response, {scenario.name} ({scenario.reading}); Figures 5 and 6 in one plot "
                       f"(the simulation runs to {t[-1]:.3g} s; the CSV holds all of it)", columns)
