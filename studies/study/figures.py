"""Saving a study figure together with the CSV data behind it, so users can replot."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from studies.study.report_model import FigureRef

__all__ = ["new_figure", "save_figure"]


def new_figure(rows: int = 1, cols: int = 1, *, width: float = 7.0, height: float = 4.2, sharex: bool = False):
    """A matplotlib figure on the Agg backend (no display needed).

    Parameters
    ----------
    rows, cols : int
        The subplot grid.
    width, height : float
        Size in inches.
    sharex : bool
        Share the x axis.

    Returns
    -------
    fig, axes
        As :func:`matplotlib.pyplot.subplots`.
    """
    import matplotlib
    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(rows, cols, figsize=(width, height), sharex=sharex, squeeze=False)
    return fig, axes


def save_figure(fig, out_dir: Path, name: str, caption: str, columns: dict[str, np.ndarray]) -> FigureRef:
    """Write ``figures/<name>.png`` and ``data/<name>.csv`` (columns padded with blanks), close the figure.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    out_dir : Path
        The report directory.
    name : str
        The files' stem.
    caption : str
        The figure's caption in the report.
    columns : dict of str to numpy.ndarray
        The plotted data, one CSV column each.

    Returns
    -------
    FigureRef
    """
    import matplotlib.pyplot as plt
    from matplotlib.text import Text

    # Names in labels are text, never mathtext: a controller named "$\\frobnicate$" is drawn as written.
    for text in fig.findobj(Text):
        text.set_parse_math(False)
    figures, data = out_dir / "figures", out_dir / "data"
    figures.mkdir(parents=True, exist_ok=True)
    data.mkdir(parents=True, exist_ok=True)
    png = figures / f"{name}.png"
    fig.tight_layout()
    fig.savefig(png, dpi=110, metadata={"Software": None})
    plt.close(fig)
    arrays = {key: np.atleast_1d(np.asarray(value)).ravel() for key, value in columns.items()}
    length = max((a.size for a in arrays.values()), default=0)
    csv_path = data / f"{name}.csv"
    with csv_path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(list(arrays))
        for i in range(length):
            writer.writerow([_cell(a[i]) if i < a.size else "" for a in arrays.values()])
    return FigureRef(name=name, caption=caption, png=f"figures/{name}.png", csv=f"data/{name}.csv")


def _cell(value) -> str:
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    return str(value)
