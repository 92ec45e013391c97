"""The CSV file and figure of a sampled plant loop (:mod:`studies.simulation.plant_loop`): r, y, u, e over time."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

__all__ = ["write_plant_run_csv", "plot_plant_run"]


def write_plant_run_csv(run, path, *, index: int = 0) -> Path:
    """Write run ``index`` of a :class:`~studies.simulation.plant_loop.PlantRun` as CSV.

    Columns ``time_s, reference, output, control, error`` (the plant's own units).

    Returns
    -------
    Path
    """
    path = Path(path)
    columns = {"time_s": run.time, "reference": run.reference[index], "output": run.output[index],
               "control": run.control[index], "error": run.error[index]}
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(columns)
        writer.writerows(zip(*(np.asarray(c).tolist() for c in columns.values())))
    return path


def plot_plant_run(run, path, *, index: int = 0, title: str = "", u_max: float | None = None) -> Path:
    """Reference and output above, the applied control below (with the saturation limits, if any).

    Returns
    -------
    Path
    """
    from studies.simulation.plots import _pyplot

    plt = _pyplot()
    path = Path(path)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    top.plot(run.time, run.reference[index], "k--", lw=1.0, label="reference r")
    top.plot(run.time, run.output[index], lw=1.2, label="output y")
    top.set_ylabel("y")
    top.legend(loc="best")
    top.grid(True, alpha=0.3)
    bottom.plot(run.time, run.control[index], lw=1.0, color="tab:red", label="control u")
    if u_max is not None:
        for limit in (-u_max, u_max):
            bottom.axhline(limit, color="0.5", lw=0.8, ls=":")
    bottom.set_xlabel("time (s)")
    bottom.set_ylabel("u")
    bottom.grid(True, alpha=0.3)
    if title:
        fig.suptitle(title.replace("$", r"\$"), fontsize=10)  # names are text, never mathtext
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
