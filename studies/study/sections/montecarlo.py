"""Section: Monte Carlo over inertia, actuator bandwidth, friction and sensor noise (seeded)."""

from __future__ import annotations

import numpy as np
from matplotlib.ticker import MaxNLocator

from studies.montecarlo.executors import make_executor
from studies.study.figures import new_figure, save_figure
from studies.montecarlo.campaign import Uncertainty, monte_carlo
from studies.study.report_model import Paragraph, SectionResult, Table
from studies.study.config import study_trajectory
from studies.study.sections.kinematics import geometry_from_config

__all__ = ["run", "TITLE"]

TITLE = "Monte Carlo"


def run(config, context) -> SectionResult:
    """Run this section: the Monte Carlo campaign over random joints (module docstring).

    The section protocol (arguments and result) is stated in :mod:`studies.study.sections`.
    """
    settings = config.montecarlo
    trajectory = study_trajectory(config)
    uncertainty = Uncertainty(ratio_min=settings.ratio_min, ratio_max=settings.ratio_max)
    executor = make_executor(settings.executor)
    names = settings.controllers or tuple(c.name for c in config.controllers)
    result = monte_carlo({n: context.controller(n, config.inertia.estimate) for n in names},
                         samples=settings.samples, trajectory=trajectory, duration=trajectory.default_duration,
                         uncertainty=uncertainty, inertia_est=config.inertia.estimate, seed=context.seed,
                         executor=executor, progress=context.progress, rate_hz=config.simulation.rate_hz,
                         geometry=geometry_from_config(config))
    summary = result.summary()
    fig, axes = new_figure(1, 2, width=12.0, height=4.2)
    columns = {"inertia": result.parameters["inertia"]}
    for name, metrics in result.metrics.items():
        stable = np.asarray(metrics["stable"], dtype=bool)
        rms = np.asarray(metrics["rms_error_rad"], dtype=float)
        axes[0, 0].hist(np.log10(rms[stable]), bins=30, alpha=0.6, label=name)
        axes[0, 1].semilogy(result.parameters["inertia"][stable] / config.inertia.estimate, rms[stable], ".",
                            alpha=0.6, label=name)
        columns[f"rms_error_rad_{name}"] = rms
        columns[f"stable_{name}"] = stable
    axes[0, 0].set_xlabel("log10 RMS tracking error (rad)")
    axes[0, 0].set_ylabel("runs")
    axes[0, 0].yaxis.set_major_locator(MaxNLocator(integer=True))
    axes[0, 0].set_title(f"{result.samples} random joints (seed {result.seed})")
    axes[0, 0].legend()
    axes[0, 1].set_xlabel("inertia ratio I / I_hat")
    axes[0, 1].set_ylabel("RMS tracking error (rad)")
    axes[0, 1].legend()
    figure = save_figure(fig, context.out_dir, "montecarlo", "Monte Carlo distributions of the tracking error",
                         columns)
    table = Table(headers=("controller", "stable fraction", "RMS error 5 / 50 / 95 % (rad)",
                           "peak force 5 / 50 / 95 % (N)", "mean saturated fraction"),
                  rows=tuple((n, s["stable_fraction"], s["rms_error_rad_quantiles"], s["peak_force_N_quantiles"],
                              s["saturated_fraction_mean"]) for n, s in summary.items()),
                  caption=f"I/I_hat log-uniform in [{settings.ratio_min:g}, {settings.ratio_max:g}], actuator "
                          f"bandwidth +-{100 * uncertainty.bandwidth_spread:g} %, Coulomb friction up to "
                          f"{uncertainty.coulomb_max:g} N m, viscous up to {uncertainty.viscous_max:g} N m s/rad, "
                          f"length noise up to {1e6 * uncertainty.noise_max:g} um")
    text = Paragraph(f"Controllers {', '.join(names)} on {result.samples} random joints, the study's motion "
                     f"({trajectory.default_duration:g} s) at {config.simulation.rate_hz:g} Hz. Executor: "
                     f"{result.executor}. The same seed gives the same samples and metrics.")
    return SectionResult(name="montecarlo", title=TITLE, blocks=(text, table, figure),
                         data={"summary": summary, "samples": result.samples, "seed": result.seed})
