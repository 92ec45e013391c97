"""Figures and CSV files of simulations and sweeps (matplotlib, Agg backend, units on every axis).

:func:`plot_time_series` draws a figure in the spirit of Figures 5 and 6 of the
paper (desired and actual joint angle, tracking error, actuator forces);
:func:`plot_sweep` draws robustness sweeps over I / I_hat.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

__all__ = ["write_time_series_csv", "plot_time_series", "write_sweep_csv", "unstable_bands", "sweep_figure", "plot_sweep"]


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def write_time_series_csv(result, path, *, run: int = 0) -> Path:
    """Write run ``run`` of a recorded :class:`~studies.simulation.joint.SimulationResult` as CSV.

    Parameters
    ----------
    result : SimulationResult
        A recorded simulation.
    path : str or Path
        The file to write.
    run : int, optional
        The batch member.

    Returns
    -------
    Path
    """
    path = Path(path)
    columns = {"time_s": result.time, "reference_rad": result.reference.position, "angle_rad": result.angle[run],
               "error_rad": result.error[run], "torque_cmd_Nm": result.torque[run],
               "force1_N": result.forces[run, :, 0], "force2_N": result.forces[run, :, 1],
               "saturated": result.saturated[run].astype(int)}
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(columns)
        writer.writerows(zip(*(np.asarray(c).tolist() for c in columns.values())))
    return path


def plot_time_series(result, path, *, run: int = 0, title: str = "", force_limit: float | None = 510.0) -> Path:
    """Desired and actual angle, error and forces of run ``run`` (cf. Figures 5 and 6).

    Parameters
    ----------
    result : SimulationResult
        A recorded simulation.
    path : str or Path
        The image file to write.
    run : int, optional
        The batch member.
    title : str, optional
        Figure title.
    force_limit : float or None, optional
        Draws the saturation lines (N).

    Returns
    -------
    Path
    """
    plt = _pyplot()
    path = Path(path)
    t = result.time
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    axes[0].plot(t, result.reference.position, "--", label="desired")
    axes[0].plot(t, result.angle[run], label="actual")
    axes[0].set_ylabel("joint angle (rad)")
    axes[0].legend(loc="best")
    axes[1].plot(t, 1e3 * result.error[run])
    axes[1].set_ylabel("tracking error (mrad)")
    axes[2].plot(t, result.forces[run, :, 0], label="actuator 1")
    axes[2].plot(t, result.forces[run, :, 1], label="actuator 2")
    if force_limit is not None:
        for sign in (1, -1):
            axes[2].axhline(sign * force_limit, color="grey", lw=0.8, ls=":")
    axes[2].set_ylabel("force (N)")
    axes[2].set_xlabel("time (s)")
    axes[2].legend(loc="best")
    fig.suptitle(title or result.description, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def write_sweep_csv(sweeps: dict, path) -> Path:
    """One row per (controller, ratio) with the linear (and simulated) metrics.

    Parameters
    ----------
    sweeps : dict
        Controller name to :class:`~studies.sweeps.linear.LinearSweep`.
    path : str or Path
        The file to write.

    Returns
    -------
    Path
    """
    path = Path(path)
    fields = ["controller", "inertia_ratio", "stable", "gain_margin_lower", "gain_margin_upper", "phase_margin_deg",
              "peak_sensitivity", "bandwidth_rad_s", "overshoot_pct", "settling_time_s"]
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(fields)
        for name, sweep in sweeps.items():
            for i, ratio in enumerate(sweep.ratios):
                writer.writerow([name, ratio, bool(sweep.stable[i]), sweep.gain_margin_lower[i],
                                 sweep.gain_margin_upper[i], sweep.phase_margin_deg[i], sweep.peak_sensitivity[i],
                                 sweep.bandwidth_rad_s[i], sweep.overshoot_pct[i], sweep.settling_time_s[i]])
    return path


def unstable_bands(stable_intervals, low: float, high: float) -> list[tuple[float, float]]:
    """The parts of [low, high] outside the stable intervals: the bands a sweep figure shades as unstable.

    Parameters
    ----------
    stable_intervals : sequence of (float, float)
        Disjoint open intervals of stable ratios, sorted (:func:`hinfdesign.analysis.stable_inertia_ratios`).
    low, high : float
        The swept range.

    Returns
    -------
    list of (float, float)
        Sorted, disjoint, non-empty bands within [low, high].
    """
    bands, start = [], low
    for lo, hi in stable_intervals:
        if lo > start:
            bands.append((start, min(lo, high)))
        start = max(start, hi)
        if start >= high:
            break
    if start < high:
        bands.append((start, high))
    return [(a, b) for a, b in bands if b > a]


def sweep_figure(sweeps: dict, *, simulated: dict | None = None):
    """The figure of :func:`plot_sweep` (matplotlib Figure, not saved).

    Unstable ratios carry no value to draw: they are shaded bands over the exact unstable set of each
    controller (the complement of its ``stable_inertia_ratios`` within the swept range), with a legend entry
    "unstable (name)", and the curves have gaps there; a simulated run that went unstable is a tick on the
    ratio axis, not a point at some RMS value.
    """
    plt = _pyplot()
    import matplotlib.transforms

    rows = 3 if simulated else 2
    fig, axes = plt.subplots(rows, 1, figsize=(8, 3 * rows), sharex=True)
    for index, (name, sweep) in enumerate(sweeps.items()):
        stable = sweep.stable
        pm = np.where(stable, sweep.phase_margin_deg, np.nan)
        (line,) = axes[0].semilogx(sweep.ratios, pm, label=name)
        color = line.get_color()
        axes[1].loglog(sweep.ratios, np.where(stable, sweep.peak_sensitivity, np.nan), color=color, label=name)
        bands = unstable_bands(sweep.stable_inertia_ratios, float(np.min(sweep.ratios)), float(np.max(sweep.ratios)))
        for ax in axes[:2]:
            for k, (a, b) in enumerate(bands):
                ax.axvspan(a, b, color=color, alpha=0.15, lw=0, label=f"unstable ({name})" if k == 0 else None)
        if simulated and name in simulated:
            sim = simulated[name]
            ratios = np.asarray(sim["ratios"], dtype=float)
            rms = np.asarray(sim["rms_error_rad"], dtype=float)
            ok = np.isfinite(rms) & np.asarray(sim["stable"], dtype=bool)
            axes[2].loglog(ratios[ok], rms[ok], "o-", ms=3, color=color, label=name)
            if np.any(~ok):
                on_axis = matplotlib.transforms.blended_transform_factory(axes[2].transData, axes[2].transAxes)
                # one row of ticks per controller, so that runs failing at the same ratio stay apart
                axes[2].plot(ratios[~ok], np.full(np.sum(~ok), 0.03 + 0.05 * index), "|", ms=8, mew=2, color=color,
                             transform=on_axis, clip_on=False, label=f"unstable run ({name})")
    axes[0].set_ylabel("phase margin (deg)")
    axes[1].set_ylabel("peak |S| (-)")
    for ax in axes[:2]:
        ax.legend(loc="best", fontsize=8)
    if simulated:
        axes[2].set_ylabel("simulated RMS error (rad)")
        axes[2].legend(loc="best", fontsize=8)
    axes[-1].set_xlabel("inertia ratio I / I_hat (-)")
    fig.tight_layout()
    return fig


def plot_sweep(sweeps: dict, path, *, simulated: dict | None = None) -> Path:
    """Phase margin, peak |S| (and simulated RMS error) versus I / I_hat, unstable ratios shaded.

    Parameters
    ----------
    sweeps : dict
        Controller name to :class:`~studies.sweeps.linear.LinearSweep`.
    path : str or Path
        The image file to write.
    simulated : dict, optional
        Controller name to a nonlinear sweep, adding the RMS error panel.

    Returns
    -------
    Path
    """
    plt = _pyplot()
    path = Path(path)
    fig = sweep_figure(sweeps, simulated=simulated)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
