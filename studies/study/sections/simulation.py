"""Section: the Section 5 experiments in simulation (Figures 5 and 6, the underestimated case).

Both readings of the OCR-damaged "overestimated inertia" experiment are run
(:mod:`studies.simulation.scenarios`), scaled to the study's estimate; every controller of
the study is simulated on the study's joint (geometry, motion, rate, actuator,
allocation), each redesigned for the scenario's I_hat. The claims are judged
on the simulated RMS errors of the controllers holding the roles "h-infinity"
and "servo" (:mod:`studies.study.claims`), under a third reading too: Section 5
says acceleration feedforward "was used with the H-infinity-optimal
controller", so the servo PID may have run without it. The effect-by-effect
ranking (:mod:`studies.study.effects`) says which modelled effects could change
the verdict. A claim resting on a run that diverged or gave non-finite numbers
is not evaluated.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from studies.simulation.actuators import HydraulicActuator, IdealActuator
from studies.simulation.allocators import Allocator
from studies.study.claims import PAPER_CLAIMS, missing_roles, unusable_runs
from studies.study.effects import effect_rows
from studies.study.figures import new_figure, save_figure
from studies.study.report_model import Claim, Paragraph, SectionResult, Table
from studies.simulation.scenarios import study_scenario
from studies.simulation.joint import JointParameters, simulate
from studies.study.config import study_trajectory
from studies.study.sections.kinematics import geometry_from_config

__all__ = ["run", "TITLE", "DETERIORATION_FACTOR", "NO_FEEDFORWARD_SUFFIX"]

TITLE = "Simulated experiments (Section 5, Figures 5 and 6)"

#: Suffix of the label of the servo PID run without acceleration feedforward (a reading of Section 5).
NO_FEEDFORWARD_SUFFIX = "-no-ff"

#: Reading of "deteriorated significantly" (Section 5): RMS error at least 10x that with the exact inertia.
DETERIORATION_FACTOR = 10.0

# What each scenario reads Section 5 as, without its numbers (the report gives the study's I and I_hat).
_READINGS = {"nominal": "the exact estimate",
             "overestimated": "Section 5's 'overestimated inertia' as the word says (I_hat > I)",
             "overestimated-swapped": "Section 5's 'overestimated inertia' in the order of its numbers (I_hat < I)",
             "underestimated": "Section 5's underestimated inertia (I_hat < I)"}


def run(config, context) -> SectionResult:
    """Run this section: the Section 5 experiments (Figures 5 and 6) (module docstring).

    The section protocol (arguments and result) is stated in :mod:`studies.study.sections`.
    """
    settings = config.simulation
    trajectory = study_trajectory(config)
    geometry = geometry_from_config(config)
    duration = trajectory.default_duration
    actuator = HydraulicActuator() if settings.actuator == "hydraulic" else IdealActuator()
    names = tuple(dict.fromkeys((*settings.scenarios, "nominal")))
    scenarios = {name: study_scenario(name, config.inertia.estimate) for name in names}
    roles = context.roles
    servo = roles.get("servo")
    no_ff = f"{servo}{NO_FEEDFORWARD_SUFFIX}" if servo is not None else None
    labels = [*(c.name for c in config.controllers), *((no_ff,) if no_ff else ())]
    runs, blocks, rows = {}, [], []
    # Scenarios that share I_hat share a controller: simulate them as one batch.
    by_estimate: dict[float, list[str]] = {}
    for name in names:
        by_estimate.setdefault(scenarios[name].inertia_est, []).append(name)
    for estimate, group in by_estimate.items():
        inertias = np.array([scenarios[n].inertia for n in group])
        for label in labels:
            context.note(f"{', '.join(group)}: {label}")
            if label == no_ff:
                controller = dataclasses.replace(context.controller(servo, estimate), name=no_ff, feedforward=False)
            else:
                controller = context.controller(label, estimate)
            result = simulate(controller, JointParameters.batch(inertia=inertias), trajectory, duration=duration,
                              rate_hz=settings.rate_hz, actuator=actuator, allocator=Allocator(settings.allocation),
                              geometry=geometry, seed=context.seed)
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
    compared = tuple(roles[r] for r in ("h-infinity", "servo") if r in roles)
    if len(compared) == 2:
        context.note("effects table")
        effects = effect_rows(config, context, scenarios, compared, geometry)
        effects_block = Table(
            headers=("scenario", "modelled effect", *(f"RMS {n} (rad)" for n in compared), "tracks better"),
            rows=tuple((r.scenario, r.effect, *(r.metrics[n]["rms_error_rad"] for n in compared), r.best)
                       for r in effects),
            caption=f"Which modelled effects change the ranking of {' and '.join(compared)} (studies/study/effects.py: "
                    f"the study's motion, {settings.rate_hz:g} Hz, 'sampling' at "
                    f"{settings.rate_hz / 5:g} Hz, 'fast' moves of {0.4 * settings.move_time_s:g} s)")
    else:
        effects = ()
        effects_block = Paragraph("The modelled-effects ranking needs the study's H-infinity design and servo PID "
                                  "(role = \"h-infinity\" and role = \"servo\" in [[controllers]]): not run.")
    text = "Scenario readings: " + "; ".join(
        f"{n}: {_READINGS[n]}, I = {scenarios[n].inertia:.4g}, I_hat = {scenarios[n].inertia_est:.4g} "
        f"(I/I_hat = {scenarios[n].ratio:.3g})" for n in names) + "."
    if no_ff:
        text += (f" '{no_ff}' is the study's servo PID {servo} without acceleration feedforward (Section 5 says "
                 "it 'was used with the H-infinity-optimal controller').")
    claims = _claims(settings.scenarios, runs, effects, scenarios, roles, no_ff)
    data = {"runs": {f"{n}/{c}": r.metrics for (n, c), r in runs.items()},
            "scenarios": {n: scenarios[n].to_dict() for n in names},
            "effects": [r.to_dict() for r in effects]}
    return SectionResult(name="simulation", title=TITLE, blocks=(Paragraph(text), table, *blocks, effects_block),
                         claims=claims, data=data)


class _RunView:
    """Run ``index`` of a batched :class:`~studies.simulation.joint.SimulationResult`."""

    def __init__(self, result, index: int):
        self.time, self.metrics = result.time, result.metrics.run(index)
        self.reference = result.reference
        self.angle, self.error = result.angle[index], result.error[index]
        self.forces = result.forces[index]


def _rms(runs, scenario, label) -> float:
    return runs[(scenario, label)].metrics["rms_error_rad"]


def _claims(scenarios, runs, effects, scenario_objs, roles, no_ff) -> tuple[Claim, ...]:
    """Figures 5 and 6 and the underestimated case, on the controllers holding the roles, or not evaluated."""
    specs = [PAPER_CLAIMS[i] for i in ("figure5_tracking", "figure6_tracking", "pid_underestimated_deteriorates")]
    lacking = {spec.id: missing_roles(spec, roles) for spec in specs}
    over = [s for s in scenarios if s.startswith("overestimated")]
    claims = []
    if not over:
        claims += [spec.not_evaluated("the study's simulation.scenarios has no overestimated scenario")
                   for spec in specs[:2]]
    elif lacking["figure5_tracking"]:
        claims += [spec.not_evaluated(lacking[spec.id]) for spec in specs[:2]]
    else:
        claims += _tracking_claims(specs[:2], over, runs, effects, roles, no_ff)
    spec = specs[2]
    if "underestimated" not in scenarios:
        claims.append(spec.not_evaluated("the study's simulation.scenarios has no underestimated scenario"))
    elif lacking[spec.id]:
        claims.append(spec.not_evaluated(lacking[spec.id]))
    else:
        claims.append(_underestimated_claim(spec, runs, scenario_objs["underestimated"], roles))
    return tuple(claims)


def _tracking_claims(specs, over, runs, effects, roles, no_ff) -> list[Claim]:
    hinf, pid = roles["h-infinity"], roles["servo"]
    evidence = {f"{s}/{label}": runs[(s, label)].metrics for s in over for label in (hinf, pid, no_ff)}
    bad = unusable_runs(evidence)
    if bad:
        reason = f"the runs it rests on did not give usable numbers: {bad}"
        return [spec.not_evaluated(reason, {k: m["verdict"] for k, m in evidence.items()}) for spec in specs]
    measured = {s: {"controllers": [hinf, pid, no_ff], "rms_h_infinity_rad": _rms(runs, s, hinf),
                    "rms_servo_rad": _rms(runs, s, pid), "rms_servo_no_feedforward_rad": _rms(runs, s, no_ff)}
                for s in over}
    hinf_better = all(m["rms_h_infinity_rad"] < min(m["rms_servo_rad"], m["rms_servo_no_feedforward_rad"])
                      for m in measured.values())
    over_effects = [r for r in effects if r.scenario in over]
    if not over_effects:
        effects_note = "no modelled effect was run"
    elif any(r.best == hinf for r in over_effects):
        effects_note = f"{hinf} tracks best under: " + ", ".join(f"{r.scenario}/{r.effect}" for r in over_effects
                                                                 if r.best == hinf)
    else:
        effects_note = (f"no modelled effect ({', '.join(dict.fromkeys(r.effect for r in over_effects))}) makes "
                        f"{hinf} track best in these scenarios")
    ratio_text = "; ".join(f"{s}: RMS {pid}/{hinf} = {m['rms_servo_rad'] / m['rms_h_infinity_rad']:.3g} "
                           f"({1e3 * m['rms_servo_rad']:.3g} vs {1e3 * m['rms_h_infinity_rad']:.3g} mrad; {no_ff} "
                           f"{1e3 * m['rms_servo_no_feedforward_rad']:.3g} mrad)" for s, m in measured.items())
    return [
        specs[0].judged(measured=measured, holds=hinf_better,
                        reason=f"{pid} stable in every reading, with and without feedforward; {ratio_text}; "
                               f"{effects_note}"),
        specs[1].judged(measured=measured, holds=hinf_better,
                        reason=f"{hinf} stable in every reading; {ratio_text}"
                               + ("" if hinf_better else f": {pid} tracks better")
                               + f"; {effects_note}"),
    ]


def _underestimated_claim(spec, runs, scenario, roles) -> Claim:
    pid, hinf = roles["servo"], roles.get("h-infinity")
    evidence = {f"{s}/{label}": runs[(s, label)].metrics for s in ("underestimated", "nominal") for label in (pid,)}
    bad = unusable_runs(evidence)
    if bad:
        return spec.not_evaluated(f"the runs it rests on did not give usable numbers: {bad}",
                                  {k: m["verdict"] for k, m in evidence.items()})
    under, nominal = _rms(runs, "underestimated", pid), _rms(runs, "nominal", pid)
    factor = under / nominal
    measured = {"controller": pid, "rms_underestimated_rad": under, "rms_nominal_rad": nominal,
                "deterioration_factor": factor, "threshold_factor": DETERIORATION_FACTOR}
    reason = (f"{pid} RMS error {1e3 * under:.3g} mrad against {1e3 * nominal:.3g} mrad with the exact inertia "
              f"({factor:.3g}x; 'significantly' read as >= {DETERIORATION_FACTOR:g}x)")
    if hinf is not None:
        measured["h_infinity"] = {"controller": hinf, "rms_underestimated_rad": _rms(runs, "underestimated", hinf),
                                  "rms_nominal_rad": _rms(runs, "nominal", hinf)}
        reason += (f"; {hinf} goes from {1e3 * _rms(runs, 'nominal', hinf):.3g} to "
                   f"{1e3 * _rms(runs, 'underestimated', hinf):.3g} mrad in the same experiment")
    return spec.judged(measured=measured, holds=factor >= DETERIORATION_FACTOR, reason=reason,
                       statement=f"With an underestimated inertia (I_hat = {scenario.inertia_est:.3g}, "
                                 f"I = {scenario.inertia:.3g}) the PID's tracking deteriorated significantly, as "
                                 "expected from its negative gain margin.")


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
                       f"Joint angle response, {scenario.name} ({_READINGS[scenario.name]}: I = {scenario.inertia:.4g}, "
                       f"I_hat = {scenario.inertia_est:.4g}); Figures 5 and 6 in one plot "
                       f"(the simulation runs to {t[-1]:.3g} s; the CSV holds all of it)", columns)
