"""Wall-clock timing for benchmarks: side-by-side medians, never single shots.

Benchmarks run the same work through several implementations in one process,
interleaving the repetitions so that machine noise hits them alike, and report
medians and ratios (see ``jointdesign bench``). Inside :func:`progress`, each
timed call advances a bar on stderr (shown only on a terminal unless enabled).
"""

from __future__ import annotations

import contextlib
import time
from contextvars import ContextVar
from dataclasses import dataclass
from typing import Callable

import numpy as np

__all__ = ["Timing", "time_side_by_side", "progress"]

# The bar of the benchmark being run (None outside ``progress``).
_BAR: ContextVar = ContextVar("bench_progress_bar", default=None)


@contextlib.contextmanager
def progress(description: str, *, enabled: bool | None = None):
    """Within this block, every timed call advances one bar (``enabled=None``: only on a terminal)."""
    from studies.montecarlo.executors import progress_bar

    bar = progress_bar(0, description=description, enabled=enabled)
    token = _BAR.set(bar)
    try:
        yield bar
    finally:
        _BAR.reset(token)
        bar.close()


def _announce(calls: int, names) -> None:
    bar = _BAR.get()
    if bar is not None:
        bar.total = (bar.total or 0) + calls
        text = ", ".join(names)
        bar.set_postfix_str(text if len(text) <= 40 else text[:37] + "...", refresh=True)


def _tick() -> None:
    bar = _BAR.get()
    if bar is not None:
        bar.update(1)


@dataclass(frozen=True)
class Timing:
    """Median and spread of the time of one call, in seconds."""

    name: str
    median_s: float
    min_s: float
    max_s: float
    repeats: int
    items_per_call: int = 1

    @property
    def per_item_s(self) -> float:
        return self.median_s / self.items_per_call

    @property
    def items_per_s(self) -> float:
        return self.items_per_call / self.median_s if self.median_s > 0 else float("inf")

    def to_dict(self) -> dict:
        """The timing as a JSON-ready dict.

        Returns
        -------
        dict
        """
        return {"name": self.name, "median_s": self.median_s, "min_s": self.min_s, "max_s": self.max_s,
                "repeats": self.repeats, "items_per_call": self.items_per_call,
                "per_item_s": self.per_item_s, "items_per_s": self.items_per_s}

    def __str__(self) -> str:
        return (f"{self.name}: median {self.median_s:.3g} s per call ({self.per_item_s:.3g} s per item, "
                f"{self.items_per_s:.3g} items/s) over {self.repeats} repeats")


def time_side_by_side(candidates: dict[str, Callable[[], object]], *, repeats: int = 5,
                      items_per_call: dict[str, int] | None = None) -> dict[str, Timing]:
    """Time several callables doing the same work, interleaving their repetitions.

    Interleaving spreads the machine's load changes over every candidate alike.

    Parameters
    ----------
    candidates : dict of str to callable
        Labels and callables of no arguments.
    repeats : int
        Timed rounds (each calls every candidate once, after one warm-up round).
    items_per_call : dict of str to int, optional
        Work items per call, by label (default 1).

    Returns
    -------
    dict of str to Timing
    """
    items_per_call = items_per_call or {}
    _announce((repeats + 1) * len(candidates), candidates)
    for fn in candidates.values():
        fn()
        _tick()
    samples: dict[str, list[float]] = {name: [] for name in candidates}
    for _ in range(repeats):
        for name, fn in candidates.items():
            start = time.perf_counter()
            fn()
            samples[name].append(time.perf_counter() - start)
            _tick()
    return {name: _timing(name, s, items_per_call.get(name, 1)) for name, s in samples.items()}


def _timing(name: str, samples: list[float], items_per_call: int) -> Timing:
    arr = np.asarray(samples)
    return Timing(name=name, median_s=float(np.median(arr)), min_s=float(arr.min()), max_s=float(arr.max()),
                  repeats=len(samples), items_per_call=items_per_call)
