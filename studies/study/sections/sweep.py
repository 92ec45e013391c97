"""Section: robustness over the inertia ratio I/I_hat (linear sweep and simulated tracking)."""

from __future__ import annotations

import numpy as np

from studies.simulation.actuators import HydraulicActuator, IdealActuator
from studies.simulation.allocators import Allocator
from studies.study.figures import new_figure, save_figure
from studies.sweeps.linear import default_ratios, linear_sweep, require_sweep_fits
from studies.sweeps.nonlinear import simulated_sweep
from studies.study.report_model import Paragraph, SectionResult, Table
from studies.study.config import study_trajectory
from studies.study.sections.kinematics import geometry_from_config

__all__ = ["run", "TITLE"]

TITLE = "Robustness over the inertia ratio"


def run(config, context) -> SectionResult:
    """Run this section: the inertia sweep of the study's controllers (module docstring).

    The section protocol (arguments and result) is stated in :mod:`studies.study.sections`.
    """
    settings = config.sweep
    require_sweep_fits(settings.points, settings.frequencies)  # before the ratios are built
    ratios = default_ratios(settings.points, settings.ratio_min, settings.ratio_max)
    omega = np.logspace(-3, 5, settings.frequencies)
    context.note("linear sweeps")
    sweeps = {name: linear_sweep(c, ratios, omega=omega) for name, c in context.controllers.items()}
    sim_ratios = default_ratios(settings.simulate_points, max(settings.ratio_min, 0.05), min(settings.ratio_max, 20.0))
    trajectory = study_trajectory(config)
    actuator = HydraulicActuator() if config.simulation.actuator == "hydraulic" else IdealActuator()
    simulated = {}
    for name, c in context.controllers.items():
        context.note(f"simulated sweep: {name}")
        simulated[name] = simulated_sweep(c, sim_ratios, trajectory, duration=trajectory.default_duration,
                                          rate_hz=config.simulation.rate_hz, actuator=actuator,
                                          allocator=Allocator(config.simulation.allocation),
                                          geometry=geometry_from_config(config))
    agreement = {name: bool(np.array_equal(s.stable, s.stable_by_eigenvalues)) for name, s in sweeps.items()}

    fig, axes = new_figure(2, 2, width=12.0, height=8.0)
    for name, sweep in sweeps.items():
        axes[0, 0].semilogx(ratios, np.where(sweep.stable, sweep.phase_margin_deg, np.nan), label=name)
        axes[0, 1].loglog(ratios, np.where(sweep.stable, sweep.peak_sensitivity, np.nan), label=name)
        axes[1, 0].loglog(ratios, np.where(sweep.stable, sweep.bandwidth_rad_s, np.nan), label=name)
        sim = simulated[name].metrics
        axes[1, 1].loglog(sim_ratios, np.where(sim.stable, sim.rms_error_rad, np.nan), "o-", label=name)
    for ax, ylabel in ((axes[0, 0], "phase margin (deg)"), (axes[0, 1], "peak |S|"),
                       (axes[1, 0], "closed-loop bandwidth (rad/s)"), (axes[1, 1], "simulated RMS error (rad)")):
        ax.set_xlabel("inertia ratio I / I_hat")
        ax.set_ylabel(ylabel)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    axes[0, 0].set_title("Linear sweep (unstable ratios left blank)")
    axes[1, 1].set_title(f"Nonlinear joint, {config.simulation.actuator} actuators, the study's motion, "
                         f"{config.simulation.rate_hz:g} Hz", fontsize=9)
    columns = {"ratio": ratios}
    for name, sweep in sweeps.items():
        columns.update({f"stable_{name}": sweep.stable, f"phase_margin_deg_{name}": sweep.phase_margin_deg,
                        f"peak_sensitivity_{name}": sweep.peak_sensitivity,
                        f"bandwidth_rad_s_{name}": sweep.bandwidth_rad_s})
    columns["simulated_ratio"] = sim_ratios
    for name, sim in simulated.items():
        columns[f"simulated_rms_error_rad_{name}"] = sim.metrics.rms_error_rad
        columns[f"simulated_verdict_{name}"] = np.asarray(sim.metrics.verdict)
    figure = save_figure(fig, context.out_dir, "inertia_sweep",
                         "Margins, peak |S|, bandwidth and simulated tracking over I/I_hat", columns)
    table = Table(headers=("controller", "exact stable I/I_hat", "stable points (of swept)",
                           "exact verdict = eigenvalues", "stable simulated runs", "worst simulated RMS (rad)"),
                  rows=tuple((name, "; ".join(f"({a:.4g}, {b:.4g})" for a, b in s.stable_inertia_ratios),
                              f"{int(s.stable.sum())} / {ratios.size}", agreement[name],
                              f"{int(simulated[name].metrics.stable.sum())} / {sim_ratios.size}",
                              float(np.max(simulated[name].metrics.rms_error_rad)))
                             for name, s in sweeps.items()),
                  caption=f"{ratios.size} ratios from {settings.ratio_min:g} to {settings.ratio_max:g} x "
                          f"{omega.size} frequencies; {sim_ratios.size} simulated ratios")
    text = Paragraph("Stability is the exact interval of hinfdesign.analysis (checked here against the eigenvalues "
                     "of every swept characteristic polynomial); a simulated run that diverges is reported as such.")
    data = {name: {"stable_inertia_ratios": [list(iv) for iv in s.stable_inertia_ratios],
                   "exact_matches_eigenvalues": agreement[name],
                   "simulated": {**simulated[name].to_dict(), "description": simulated[name].description}}
            for name, s in sweeps.items()}
    return SectionResult(name="sweep", title=TITLE, blocks=(text, table, figure),
                         data=data)
