"""Executors for batches of independent tasks: serial, local processes, Dask distributed.

Every executor maps a picklable function over a list of tasks and returns the
results in task order, updating an optional progress callback as tasks finish.
Results never depend on the executor: tasks carry their own seeds
(:mod:`studies.montecarlo`).

- :class:`SerialExecutor`: in this process.
- :class:`ProcessExecutor`: :class:`concurrent.futures.ProcessPoolExecutor` on this machine
  (the default for many runs).
- :class:`DaskExecutor`: a ``distributed.Client`` on ``scheduler`` (an address such as
  ``tcp://10.0.0.5:8786``), or on a new ``LocalCluster`` bound to 127.0.0.1 when no address
  is given. Needs the optional extra ``jointdesign[dask]``.

:func:`progress_bar` returns a tqdm bar on stderr (disabled when stderr is not a terminal,
unless forced); :func:`ticking` keeps its elapsed time moving through a long step.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
from dataclasses import dataclass
from typing import Callable, Protocol, Sequence

from hinfdesign.errors import InvalidArgumentError
from hinfdesign.validation import require_choice

__all__ = ["EXECUTOR_NAMES", "Executor", "SerialExecutor", "ProcessExecutor", "DaskExecutor", "make_executor",
           "progress_bar", "ticking", "dask_available", "max_workers", "usable_cpus"]

EXECUTOR_NAMES = ("serial", "process", "dask")
#: Seconds a Dask scheduler has to answer before the run is refused.
DASK_CONNECT_SECONDS = 5.0


@contextlib.contextmanager
def _signals_interrupt():
    """While a pool runs, SIGTERM interrupts the main thread as Ctrl-C does, so the pool is shut down."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(signum, frame):
        raise KeyboardInterrupt(f"signal {signum}")

    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def dask_available() -> bool:
    """Whether ``dask.distributed`` can be imported (the optional extra ``dask``).

    Returns
    -------
    bool
    """
    from importlib.util import find_spec

    return find_spec("distributed") is not None


def progress_bar(total: int, *, description: str = "", enabled: bool | None = None, unit: str = "",
                 eta: bool = True):
    """A tqdm progress bar on stderr.

    Parameters
    ----------
    total : int
        Number of steps.
    description : str
        The bar's label.
    enabled : bool or None
        None shows it only when stderr is a terminal.
    unit : str
        What a step is ("sections"), shown after the count.
    eta : bool
        Show the remaining time; off for steps of very different lengths, where tqdm's estimate (the mean
        step so far) says nothing.

    Returns
    -------
    tqdm.tqdm
    """
    from tqdm import tqdm

    disable = (not sys.stderr.isatty()) if enabled is None else not enabled
    # A terminal that reports no size (a pseudo-terminal such as `script -c` opens without one) would get a
    # bar of zero columns on zero rows, which tqdm does not draw: draw it 80 x 24 instead.
    size = {} if _terminal_columns() > 0 else {"ncols": _FALLBACK_SIZE[0], "nrows": _FALLBACK_SIZE[1]}
    if not eta:
        bar_format = "{desc}: {n_fmt}/{total_fmt}" + (f" {unit}" if unit else "") + " [{elapsed}]{postfix}"
        return tqdm(total=total, desc=description, file=sys.stderr, disable=disable, leave=False,
                    bar_format=bar_format, **size)
    return tqdm(total=total, desc=description, file=sys.stderr, disable=disable, leave=False, **size)


_FALLBACK_SIZE = (80, 24)


def _terminal_columns() -> int:
    """The width of the terminal on stderr (0 when it reports none or is no terminal)."""
    try:
        return os.get_terminal_size(sys.stderr.fileno()).columns
    except (OSError, ValueError, AttributeError):
        return 0


@contextlib.contextmanager
def ticking(bar, *, interval: float = 1.0):
    """Redraw ``bar`` every ``interval`` seconds while the block runs (a shown bar only), so that its elapsed
    time moves during a step that takes long."""
    if getattr(bar, "disable", True):
        yield bar
        return
    stop = threading.Event()

    def redraw():
        while not stop.wait(interval):
            bar.refresh()

    thread = threading.Thread(target=redraw, name="progress-ticker", daemon=True)
    thread.start()
    try:
        yield bar
    finally:
        stop.set()
        thread.join()


def usable_cpus() -> int:
    """The CPUs this process may run on (its affinity on Linux, else the machine's count), at least 1."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def max_workers() -> int:
    """Most local worker processes: four per CPU this process may use (more only share the same CPUs)."""
    return 4 * usable_cpus()


def _check_workers(workers) -> None:
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or not 1 <= workers <= max_workers()):
        raise InvalidArgumentError("workers", workers, f"an integer in [1, {max_workers()}] (4 per CPU)")


class Executor(Protocol):
    """What every executor of this module is: a name and an ordered map over tasks."""

    name: str

    def map(self, fn: Callable, tasks: Sequence, *, progress: Callable[[int], None] | None = None) -> list:
        """``[fn(t) for t in tasks]``, in task order whatever order the tasks finish in.

        Parameters
        ----------
        fn : callable
            A module-level (picklable) function of one task.
        tasks : sequence
            The tasks.
        progress : callable, optional
            Called with 1 after each task.

        Returns
        -------
        list
            The results, in the order of ``tasks``.
        """


@dataclass(frozen=True)
class SerialExecutor:
    """Run the tasks one after the other in this process."""

    name = "serial"

    def map(self, fn: Callable, tasks: Sequence, *, progress: Callable[[int], None] | None = None) -> list:
        """``[fn(t) for t in tasks]``, one after the other.

        As :meth:`Executor.map` (``fn`` need not be picklable here).
        """
        out = []
        for task in tasks:
            out.append(fn(task))
            if progress:
                progress(1)
        return out

    def __str__(self) -> str:
        return "serial executor"


@dataclass(frozen=True)
class ProcessExecutor:
    """A pool of ``workers`` local processes (default: the CPUs this process may use)."""

    workers: int | None = None
    name = "process"

    def __post_init__(self):
        _check_workers(self.workers)

    @property
    def worker_count(self) -> int:
        return usable_cpus() if self.workers is None else self.workers

    def map(self, fn: Callable, tasks: Sequence, *, progress: Callable[[int], None] | None = None) -> list:
        """``[fn(t) for t in tasks]`` in a pool of worker processes (``fn`` must be picklable).

        As :meth:`Executor.map`.
        """
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor, as_completed

        context = multiprocessing.get_context("spawn")  # no fork of a threaded parent
        results: list = [None] * len(tasks)
        with _signals_interrupt():
            pool = ProcessPoolExecutor(max_workers=self.worker_count, mp_context=context)
            try:
                futures = {pool.submit(fn, task): i for i, task in enumerate(tasks)}
                for future in as_completed(futures):
                    results[futures[future]] = future.result()
                    if progress:
                        progress(1)
            except BaseException:  # an error, Ctrl-C or SIGTERM: stop the workers now, not after their tasks
                workers = list((getattr(pool, "_processes", None) or {}).values())
                pool.shutdown(wait=False, cancel_futures=True)
                for worker in workers:
                    worker.terminate()
                for worker in workers:
                    worker.join(timeout=5)
                raise
            pool.shutdown()
        return results

    def __str__(self) -> str:
        return f"process pool of {self.worker_count} workers"


@dataclass(frozen=True)
class DaskExecutor:
    """Dask distributed: a scheduler at ``scheduler``, or a local cluster on 127.0.0.1 of ``workers`` processes."""

    scheduler: str | None = None
    workers: int | None = None
    name = "dask"

    def __post_init__(self):
        _check_workers(self.workers)
        if not dask_available():
            raise InvalidArgumentError("executor", "dask", "an installed executor: pip install 'jointdesign[dask]'")

    def map(self, fn: Callable, tasks: Sequence, *, progress: Callable[[int], None] | None = None) -> list:
        """``[fn(t) for t in tasks]`` on a Dask cluster (the scheduler given, or a local one).

        As :meth:`Executor.map`.
        """
        from distributed import Client, LocalCluster

        cluster = None
        with _signals_interrupt():
            if self.scheduler is None:
                cluster = LocalCluster(n_workers=self.workers or 1, threads_per_worker=1, host="127.0.0.1",
                                       dashboard_address=None, processes=True)
            try:
                client = Client(cluster if cluster is not None else self.scheduler, timeout=DASK_CONNECT_SECONDS)
            except (OSError, TimeoutError, ValueError) as exc:
                if cluster is not None:
                    cluster.close()
                raise InvalidArgumentError("scheduler", self.scheduler, f"the address of a Dask scheduler that "
                                           f"answers within {DASK_CONNECT_SECONDS:g} s ({type(exc).__name__})") \
                    from None
            return self._run(client, cluster, fn, tasks, progress)

    def _run(self, client, cluster, fn, tasks, progress) -> list:
        from distributed import as_completed

        try:
            with client:
                futures = client.map(fn, list(tasks), pure=False)
                index = {f.key: i for i, f in enumerate(futures)}
                results: list = [None] * len(futures)
                for future in as_completed(futures):
                    results[index[future.key]] = future.result()
                    if progress:
                        progress(1)
                return results
        finally:
            if cluster is not None:
                cluster.close()

    def __str__(self) -> str:
        return f"dask distributed at {self.scheduler}" if self.scheduler else "dask local cluster on 127.0.0.1"


def make_executor(name: str, *, workers: int | None = None, scheduler: str | None = None):
    """The executor ``name`` (one of :data:`EXECUTOR_NAMES`).

    Parameters
    ----------
    name : {"serial", "process", "dask"}
        The executor.
    workers : int, optional
        Worker processes (process, dask).
    scheduler : str, optional
        A Dask scheduler address (dask only).

    Returns
    -------
    SerialExecutor or ProcessExecutor or DaskExecutor

    Raises
    ------
    InvalidArgumentError
        For an unknown name, or a scheduler with another executor.
    """
    require_choice("executor", name, EXECUTOR_NAMES)
    if scheduler is not None and name != "dask":
        raise InvalidArgumentError("scheduler", scheduler, "used only with --executor dask")
    if workers is not None and name == "serial":
        raise InvalidArgumentError("workers", workers, "used only with --executor process or dask")
    if name == "serial":
        return SerialExecutor()
    if name == "process":
        return ProcessExecutor(workers=workers)
    return DaskExecutor(scheduler=scheduler, workers=workers)
