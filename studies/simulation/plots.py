"""Figures and CSV files of simulations and sweeps (matplotlib, Agg backend, units on every axis).

:func:`plot_time_series` draws a figure in the spirit of Figures 5 and 6 of the
paper (desired and actual joint angle, tracking error, actuator forces);
:func:`plot_sweep` draws robustness sweeps over I / I_hat.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

__all__ = ["write_time_series_csv", "plot_time_series", "write_sweep_csv", "plot_sweep"]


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


def plot_sweep(sweeps: dict, path, *, simulated: dict | None = None) -> Path:
    """Phase margin, peak |S| (and simulated RMS error) versus I / I_hat, unstable ratios marked.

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
    rows = 3 if simulated else 2
    fig, axes = plt.subplots(rows, 1, figsize=(8, 3 * rows), sharex=True)
    for name, sweep in sweeps.items():
        stable = sweep.stable
        pm = np.where(stable, sweep.phase_margin_deg, np.nan)
        (line,) = axes[0].semilogx(sweep.ratios, pm, label=name)
        axes[1].loglog(sweep.ratios, np.where(stable, sweep.peak_sensitivity, np.nan), color=line.get_color())
        if np.any(~stable):
            axes[1].plot(sweep.ratios[~stable], np.ones(np.sum(~stable)), "x", color=line.get_color(), ms=3)
        if simulated and name in simulated:
            sim = simulated[name]
            rms = np.asarray(sim["rms_error_rad"], dtype=float)
            ok = np.isfinite(rms) & np.asarray(sim["stable"])
            axes[2].loglog(np.asarray(sim["ratios"])[ok], rms[ok], "o-", ms=3, color=line.get_color())
            axes[2].plot(np.asarray(sim["ratios"])[~ok], np.full(np.sum(~ok), np.nanmax(rms[ok], initial=1e-3)),
                         "x", color=line.get_color())
    axes[0].set_ylabel("phase margin (deg)")
    axes[0].legend(loc="best")
    axes[1].set_ylabel("peak |S| (-); x: unstable")
    if simulated:
        axes[2].set_ylabel("simulated RMS error (rad); x: unstable")
    axes[-1].set_xlabel("inertia ratio I / I_hat (-)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
