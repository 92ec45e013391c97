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

__all__ = ["run"]


def run(config, context) -> SectionResult:
    """Run this section: the robustness of the study's controllers over the inertia range (module docstring).

    The section protocol (arguments and result) is stated in :mod:`studies.study.sections`.
    """
    from hinfdesign.robust.inertia_range import InertiaRange

    from studies.robust_study import robust_study

    settings = config.robust
    span = InertiaRange(settings.inertia_min, settings.inertia_max)
    studies = {}
    for method in settings.methods:
        context.note(f"robust {method}")
        studies[method] = robust_study(span, method=method, structure=settings.structure,
                                       simulate_points=settings.simulate_points)
    first = next(iter(studies.values()))
    records = {f"paper {name} (I_hat = geometric mean)": record for name, record in first.baselines.items()}
    controllers = {f"paper {name} (I_hat = geometric mean)": first.controllers[name] for name in first.baselines}
    for method, study in studies.items():
        label = f"{method}{'/' + study.structure if study.structure else ''} robust design"
        records[label] = study.design["controller"]
        controllers[label] = study.controllers["design"]
    rows = []
    for label, record in records.items():
        rows.append((label, record["gamma_nominal"], record["worst_case_gamma"], record["worst_case_inertia"],
                     record.get("robustly_stable", ""), _rms(record)))
    table = Table(headers=("design", "nominal gamma", "exact worst-case gamma over the range", "worst inertia",
                           "stable over the range", "RMS tracking error (rad) at sampled inertias"),
                  rows=tuple(rows),
                  caption=f"Weighted sensitivity ||W S_I|| (Eq. 20 weight) for I in [{settings.inertia_min:g}, "
                          f"{settings.inertia_max:g}]; the floor for any design is |W(inf)| = 0.013333")
    omega = np.geomspace(0.1, 1000.0, 500)
    fig, axes = new_figure(1, 1, width=7.5, height=4.5)
    columns = {"omega_rad_s": omega}
    for i, (label, controller) in enumerate(controllers.items()):
        envelope = weighted_sensitivity_envelope(controller, span, omega).value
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
                     "a lead or PID on the exact worst case; each is judged on its exact worst case.")
    data = {method: study.to_dict() for method, study in studies.items()}
    return SectionResult(name="robust", title="Robust performance over a range of inertias",
                         blocks=(text, table, figure), data=data)


def _rms(record) -> str:
    tracking = record.get("tracking") or {}
    values = tracking.get("rms_error_rad")
    inertias = tracking.get("inertias")
    if values is None or inertias is None:
        return ""
    return ", ".join(f"{v:.3g} @ {i:.3g}" for v, i in zip(values, inertias))
