"""Progress bars count what is done: the Monte Carlo bar counts runs, the benchmark bar counts timed calls."""

import studies.montecarlo.executors as executors
from studies.bench.timing import progress, time_side_by_side
from studies.montecarlo.campaign import monte_carlo
from studies.simulation.trajectories import experiment_trajectory


class _Recorder:
    """A stand-in for tqdm that records its total and its count."""

    made = []

    def __init__(self, total, **_):
        self.total, self.n = total, 0
        _Recorder.made.append(self)

    def update(self, n=1):
        self.n += n

    def set_postfix_str(self, *_, **__):
        pass

    def set_description(self, *_):
        pass

    def close(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *_):
        return False


def test_monte_carlo_bar_total_is_the_number_of_runs(monkeypatch):
    """7 joints in chunks of 5 (5 + 2) under two controllers: 14 runs, not 2 x 2 x 5 = 20."""
    monkeypatch.setattr(executors, "progress_bar", lambda total, **kw: _Recorder(total))
    _Recorder.made.clear()
    monte_carlo(("hinf", "pid"), samples=7, chunk_size=5, trajectory=experiment_trajectory(), duration=0.05,
                progress=True)
    bar, = _Recorder.made
    assert bar.total == 14 and bar.n == 14


def test_benchmark_bar_counts_every_timed_call(monkeypatch):
    """Two candidates, one warm-up and three repeats each: 8 calls."""
    monkeypatch.setattr(executors, "progress_bar", lambda total, **kw: _Recorder(total))
    _Recorder.made.clear()
    with progress("bench test", enabled=True):
        time_side_by_side({"a": lambda: None, "b": lambda: None}, repeats=3)
    bar, = _Recorder.made
    assert bar.total == 8 and bar.n == 8


def test_bars_are_off_when_stderr_is_not_a_terminal(capsys):
    bar = executors.progress_bar(3, description="x")
    assert bar.disable


def test_a_ticking_bar_is_redrawn_during_a_long_step():
    import time

    class Bar:
        disable, refreshes = False, 0

        def refresh(self):
            Bar.refreshes += 1

    with executors.ticking(Bar(), interval=0.02):
        time.sleep(0.2)
    assert Bar.refreshes >= 3
    count = Bar.refreshes
    time.sleep(0.1)
    assert Bar.refreshes == count  # the ticker stopped with the block
