"""What a run may ask of this machine: memory and computing time estimated before it starts.

A study function estimates the bytes it will hold and the seconds it will
compute from its sizes, with the per-unit costs below (measured on the
project's 2-core reference machine), and calls :func:`require_resources`
before allocating anything. A run over either limit is refused with an
:class:`~hinfdesign.errors.InvalidArgumentError` that names the size
responsible and both numbers, instead of being killed for memory or running
for days.
"""

from __future__ import annotations

import os

from hinfdesign.errors import InvalidArgumentError

__all__ = ["MAX_SECONDS", "MEMORY_FRACTION", "SIMULATION_STEP_SECONDS", "SIMULATION_SAMPLE_STEP_SECONDS",
           "available_memory", "require_resources", "simulation_seconds"]

#: Longest estimated computing time of one call (s).
MAX_SECONDS = 3600.0
#: Share of the available memory one call may plan to use.
MEMORY_FRACTION = 0.5
#: Cost of one simulator time step: a fixed part (s) and a part per simulated joint (s); measured 87 us and
#: 0.57 us on the reference machine (batch of 1 and of 1000, 2000 steps).
SIMULATION_STEP_SECONDS = 80e-6
SIMULATION_SAMPLE_STEP_SECONDS = 0.5e-6


def available_memory() -> int:
    """Bytes of memory available to a new allocation (Linux ``MemAvailable``; else the physical memory)."""
    try:
        with open("/proc/meminfo") as handle:
            for line in handle:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return 8 * 1024**3


def simulation_seconds(steps: float, samples: float) -> float:
    """Estimated seconds of ``steps`` time steps of a batch of ``samples`` joints."""
    return steps * (SIMULATION_STEP_SECONDS + SIMULATION_SAMPLE_STEP_SECONDS * samples)


def require_resources(name: str, value: object, *, memory_bytes: float = 0.0, seconds: float = 0.0,
                      what: str = "") -> None:
    """Raise unless ``memory_bytes`` and ``seconds`` fit this machine (module docstring).

    Parameters
    ----------
    name, value : str, object
        The argument that sets the size, and its value, for the message.
    memory_bytes, seconds : float
        The run's estimate.
    what : str
        What is being sized ("2000 x 1000 frequency responses"), for the message.
    """
    budget = MEMORY_FRACTION * available_memory()
    about = f" ({what})" if what else ""
    if memory_bytes > budget:
        raise InvalidArgumentError(name, value, f"small enough to fit in memory: the run{about} needs about "
                                                f"{memory_bytes / 1e9:.3g} GB, the limit is {budget / 1e9:.3g} GB "
                                                f"(half of the memory available)")
    if seconds > MAX_SECONDS:
        raise InvalidArgumentError(name, value, f"small enough to finish in {MAX_SECONDS / 3600:g} h: the run"
                                                f"{about} would take about {seconds / 3600:.3g} h on this machine")
