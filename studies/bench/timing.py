"""Wall-clock timing for benchmarks: side-by-side medians, never single shots.

Benchmarks run the same work through several implementations in one process,
interleaving the repetitions so that machine noise hits them alike, and report
medians and ratios (see ``jointdesign bench``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

__all__ = ["Timing", "time_side_by_side"]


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
    for fn in candidates.values():
        fn()
    samples: dict[str, list[float]] = {name: [] for name in candidates}
    for _ in range(repeats):
        for name, fn in candidates.items():
            start = time.perf_counter()
            fn()
            samples[name].append(time.perf_counter() - start)
    return {name: _timing(name, s, items_per_call.get(name, 1)) for name, s in samples.items()}


def _timing(name: str, samples: list[float], items_per_call: int) -> Timing:
    arr = np.asarray(samples)
    return Timing(name=name, median_s=float(np.median(arr)), min_s=float(arr.min()), max_s=float(arr.max()),
                  repeats=len(samples), items_per_call=items_per_call)
