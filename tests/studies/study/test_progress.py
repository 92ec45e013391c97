"""The study's progress bar: sections counted without a remaining-time guess, drawn on a terminal of no size."""

import os
import sys

from studies.montecarlo import executors


def test_the_study_bar_counts_sections_and_guesses_no_remaining_time():
    # tqdm's estimate is the mean step so far; sections differ by 100x, so the bar shows the elapsed time only.
    bar = executors.progress_bar(8, description="study", enabled=True, unit="sections", eta=False)
    bar.update(3)
    text = str(bar)
    bar.close()
    assert text.startswith("study: 3/8 sections [") and "<" not in text


def test_a_terminal_that_reports_no_size_still_gets_a_bar(monkeypatch):
    # A pseudo-terminal opened without a size (script -c) reports 0 x 0; tqdm draws nothing on 0 rows.
    monkeypatch.setattr(os, "get_terminal_size", lambda fd=None: os.terminal_size((0, 0)))
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    bar = executors.progress_bar(4, description="x", enabled=True)
    assert (bar.ncols, bar.nrows) == (80, 24)
    bar.close()
