"""Section: designing for a range of inertias (the paper's conclusion and its pointer to mu-synthesis).

Runs :func:`studies.robust_study.robust_study` for each configured method and
reports each design's exact worst-case weighted sensitivity over the range
beside the paper's lead and PID designed for the geometric-mean inertia.
"""

from __future__ import annotations

import numpy as np

from hinfdesign.robust.robustness import weighted_sensitivity_envelope

from studies.study.figures import new_figure, save_figure
from studies.study.report_model import Paragraph, SectionResult, Table

__all__ = ["run", "TITLE"]

TITLE = "Robust performance over a range of inertias"


def run(config, context) -> SectionResult:
    """Run this section: the robustness of the study's controllers over the inertia range (module docstring).

    The section protocol (arguments and result) is stated in :mod:`studies.study.sections`.
    """
    from hinfdesign.paper.weights import sensitivity_weight, weight_at_infinity
    from hinfdesign.robust.inertia_range import InertiaRange

    from studies.robust_study import controller_record, robust_study

    settings = config.robust
    span = InertiaRange(settings.inertia_min, settings.inertia_max)
    omega_a = config.synthesis.omega_a
    weight = sensitivity_weight(omega_a)
    studies = {}
    for method in settings.methods:
        context.note(f"robust {method}")
        studies[method] = robust_study(span, method=method, structure=settings.structure, omega_a=omega_a,
                                       simulate_points=0)
    i_hat = span.geometric_mean
    controllers = {f"{c.name} (I_hat = {i_hat:.4g}, the geometric mean)": context.controller(c.name, i_hat)
                   for c in config.controllers}
    records = {}
    for label, controller in controllers.items():
        context.note(f"robust: {controller.name}")
        records[label] = controller_record(controller, span, weight=weight)
    for method, study in studies.items():
        label = f"{method}{'/' + study.structure if study.structure else ''} robust design"
        records[label] = study.design["controller"]
        controllers[label] = study.controllers["design"]
    tracking = _tracking(config, controllers, span) if settings.simulate_points else {}
    rows = []
    for label, record in records.items():
        rows.append((label, record["gamma_nominal"], record["worst_case_gamma"], record["worst_case_inertia"],
                     record.get("robustly_stable", ""), _rms(tracking.get(label))))
    table = Table(headers=("design", "nominal gamma", "exact worst-case gamma over the range", "worst inertia",
                           "stable over the range", "RMS tracking error (rad) at sampled inertias"),
                  rows=tuple(rows),
                  caption=f"Weighted sensitivity ||W S_I|| (Eq. 20 weight at omega_a = {omega_a:g}, "
                          f"synthesis.omega_a) for I in [{settings.inertia_min:g}, {settings.inertia_max:g}]; the "
                          f"floor for any design is |W(inf)| = {weight_at_infinity(omega_a, 3 * omega_a):.6g}")
    omega = np.geomspace(0.1, 1000.0, 500)
    fig, axes = new_figure(1, 1, width=7.5, height=4.5)
    columns = {"omega_rad_s": omega}
    for i, (label, controller) in enumerate(controllers.items()):
        envelope = weighted_sensitivity_envelope(controller, span, omega, weight=weight).value
        axes[0, 0].loglog(omega, envelope, label=label)
        columns[f"envelope_{i}"] = envelope
    axes[0, 0].set_xlabel("frequency (rad/s)")
    axes[0, 0].set_ylabel("max over I of |W S_I(j omega)|")
    axes[0, 0].set_title(f"Worst case over I in [{settings.inertia_min:g}, {settings.inertia_max:g}]")
    axes[0, 0].legend(fontsize=7)
    figure = save_figure(fig, context.out_dir, "robust_envelope",
                         "Exact worst case over the inertia range of |W S_I|, per frequency "
                         f"(columns envelope_i in the order: {', '.join(controllers)})", columns)
    text = Paragraph("The paper suggests mu-synthesis for the robustness/performance trade-off over inertial "
                     "loading. Here the inertia is a real gain g = I_hat/I in an interval: the convex Youla design "
                     "minimises a sufficient condition (|W S0| + gamma r |T0| <= gamma), the structured design tunes "
                     "a lead or PID on the exact worst case; each is judged on its exact worst case, beside the "
                     "study's controllers designed for the range's geometric mean.")
    data = {method: {k: v for k, v in study.to_dict().items() if k != "baselines"} for method, study in studies.items()}
    data["controllers"] = {label: record for label, record in records.items()}
    data["tracking"] = tracking
    return SectionResult(name="robust", title=TITLE, blocks=(text, table, figure), data=data)


def _tracking(config, controllers: dict, span) -> dict:
    """RMS tracking errors of each controller at ``robust.simulate_points`` inertias across the range, on the
    study's joint and motion."""
    from studies.simulation.actuators import HydraulicActuator, IdealActuator
    from studies.simulation.allocators import Allocator
    from studies.study.config import study_trajectory
    from studies.study.sections.kinematics import geometry_from_config
    from studies.sweeps.nonlinear import simulated_sweep

    points = config.robust.simulate_points
    inertias = np.geomspace(span.minimum, span.maximum, points) if points > 1 else np.array([span.geometric_mean])
    trajectory = study_trajectory(config)
    actuator = HydraulicActuator() if config.simulation.actuator == "hydraulic" else IdealActuator()
    out = {}
    for label, controller in controllers.items():
        sweep = simulated_sweep(controller, inertias / controller.inertia_est, trajectory,
                                duration=trajectory.default_duration, rate_hz=config.simulation.rate_hz,
                                actuator=actuator, allocator=Allocator(config.simulation.allocation),
                                geometry=geometry_from_config(config))
        out[label] = {"inertias": inertias, "rms_error_rad": sweep.metrics.rms_error_rad,
                      "verdict": [str(v) for v in sweep.metrics.verdict]}
    return out


def _rms(tracking) -> str:
    if not tracking:
        return ""
    return ", ".join(f"{v:.3g} @ {i:.3g}" if verdict == "stable" else f"{verdict} @ {i:.3g}"
                     for v, i, verdict in zip(tracking["rms_error_rad"], tracking["inertias"], tracking["verdict"]))
