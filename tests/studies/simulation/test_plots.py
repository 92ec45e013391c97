"""The sweep figure: unstable ratios are shaded bands over the exact unstable set, never drawn as values."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from hinfdesign.paper.controllers import paper_controller  # noqa: E402
from studies.simulation.plots import plot_sweep, sweep_figure, unstable_bands  # noqa: E402
from studies.sweeps.linear import default_ratios, linear_sweep  # noqa: E402


@pytest.mark.parametrize("intervals, expected", [
    (((0.0, 7.84),), [(7.84, 100.0)]),                    # the servo PID: stable below Kt_d Kt_p / Kt_i
    (((0.0, np.inf),), []),                               # stable everywhere: no band
    ((), [(0.01, 100.0)]),                                # never stable: one band over the whole range
    (((0.5, 2.0), (3.0, np.inf)), [(0.01, 0.5), (2.0, 3.0)]),
    (((0.0, 0.001), (200.0, np.inf)), [(0.01, 100.0)]),   # stable only outside the swept range
])
def test_unstable_bands_are_the_complement_within_the_range(intervals, expected):
    bands = unstable_bands(intervals, 0.01, 100.0)
    assert len(bands) == len(expected)
    for band, want in zip(bands, expected):  # pytest.approx takes no nested sequences (pytest >= 9.1)
        assert list(band) == pytest.approx(list(want))


def test_unstable_pid_ratios_are_a_labelled_band_not_values(tmp_path):
    """Routh on I s^3 + I_hat (Kt_d s^2 + Kt_p s + Kt_i): the PID is unstable for I/I_hat > Kt_d Kt_p / Kt_i."""
    pid = paper_controller("pid")
    limit = pid.design.kd * pid.design.kp / pid.design.ki
    ratios = default_ratios(201)
    sweeps = {"pid": linear_sweep(pid, ratios, step_metrics=False)}
    fig = sweep_figure(sweeps)
    try:
        for ax in fig.axes[:2]:
            (band,) = [p for p in ax.patches if p.get_label() == "unstable (pid)"]
            # axvspan's x is in data units (its y the axes' fraction): a Rectangle, or a Polygon before matplotlib 3.9
            xs = ([band.get_x(), band.get_x() + band.get_width()] if hasattr(band, "get_width")
                  else np.asarray(band.get_xy())[:, 0])
            assert min(xs) == pytest.approx(limit, rel=1e-9) and max(xs) == pytest.approx(100.0)
            assert "unstable (pid)" in [t.get_text() for t in ax.get_legend().get_texts()]
            for line in ax.get_lines():  # no curve or marker carries a value beyond the limit
                x, y = np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)
                assert not np.any(np.isfinite(y[x > limit]))
    finally:
        plt.close(fig)
    assert plot_sweep(sweeps, tmp_path / "sweep.png").stat().st_size > 0
