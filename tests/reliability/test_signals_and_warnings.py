"""A terminated run leaves no worker behind; library warnings reach stderr as one note line.

SIGTERM is what a scheduler or ``kill`` sends; a process pool's workers are
the CLI's own children, read from /proc (Linux).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest

from tests.reliability.harness import run

ROOT = Path(__file__).resolve().parents[2]


def _children(pid: int) -> set[int]:
    out = set()
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid and fields[0] != "Z":
            out.add(int(stat.parent.name))
    return out


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads the process tree from /proc")
def test_sigterm_during_a_process_pool_run_stops_its_workers():
    argv = [sys.executable, "-m", "studies", "montecarlo", "--samples", "8", "--chunk-size", "1", "--executor",
            "process", "--workers", "2", "--duration", "60", "--controllers", "pd", "--no-progress"]
    cli = subprocess.Popen(argv, cwd=ROOT, env=dict(os.environ, PYTHONPATH=str(ROOT)),
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 60
        while len(_children(cli.pid)) < 2 and time.monotonic() < deadline:
            time.sleep(0.2)
        workers = _children(cli.pid)
        assert len(workers) >= 2, "the pool never started"
        time.sleep(1.0)  # the workers are in their (minute-long) tasks
        cli.send_signal(signal.SIGTERM)
        status = cli.wait(timeout=20)
        time.sleep(0.5)
        alive = [p for p in workers if Path(f"/proc/{p}").exists() and _state(p) != "Z"]
        assert status != 0 and alive == []
        assert b"Traceback" not in cli.stderr.read()
    finally:
        if cli.poll() is None:
            cli.kill()


def _state(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return "Z"


def test_library_warnings_become_notes_and_one_stderr_line(monkeypatch, capsys):
    from studies.cli.commands import design

    real = design._run

    def noisy(args):
        warnings.warn("first thing", RuntimeWarning)
        warnings.warn("second thing", RuntimeWarning)
        warnings.warn("first thing", RuntimeWarning)
        return real(args)

    monkeypatch.setattr(design, "_run", noisy)
    answer = run(["design", "--json"], capsys)
    assert answer.status == 0
    # One line per kind of note (studies.cli.main.note_kind); an identical repeat is the same note.
    assert answer.err_lines == ["jointdesign: note: first thing", "jointdesign: note: second thing"]
    assert answer.json()["notes"][-2:] == ["first thing", "second thing"]


def test_warnings_inside_monte_carlo_tasks_are_returned_and_raised_once(monkeypatch):
    # A task's warnings travel back with its result (a worker process prints nothing itself) and are raised
    # once each in the caller, where the command line turns them into notes.
    from studies.montecarlo.campaign import monte_carlo
    from studies.simulation import joint
    from studies.simulation.trajectories import experiment_trajectory

    real = joint.simulate

    def noisy(*args, **kwargs):
        warnings.warn("overflow in a task", RuntimeWarning)
        return real(*args, **kwargs)

    monkeypatch.setattr(joint, "simulate", noisy)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = monte_carlo(("pd",), samples=4, chunk_size=1, duration=0.01, trajectory=experiment_trajectory())
    assert [str(w.message) for w in caught] == ["overflow in a task"]  # 4 tasks, one message
    assert "warnings" not in result.metrics["pd"]
