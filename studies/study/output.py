"""A report folder written whole: into a temporary folder beside it, renamed into place at the end.

:class:`ReportFolder` takes a lock beside the target (``.<name>.lock``, an
exclusive ``flock``: a second run into the same folder is refused while the
first holds it, and a lock left by a killed run is free again), lets the study
write into ``.<name>.partial-XXXX`` next to the target, and on :meth:`commit`
moves the old folder aside, renames the new one into place and removes the
old one. Until then the old report stays whole; an interrupted run leaves it
untouched and removes its partial folder. A target that exists and is not a
report folder (not empty, no ``results.json``) is refused rather than replaced.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

from hinfdesign.errors import InvalidArgumentError

__all__ = ["ReportFolder", "REPORT_MARKER", "check_target"]

#: The file whose presence says a folder is a report this toolkit wrote (and may replace).
REPORT_MARKER = "results.json"


def check_target(target, *, flag: str = "--out") -> Path:
    """Refuse a target that is a file, or a folder holding files other than a report (module docstring).

    Parameters
    ----------
    target : str or Path
        The report folder.
    flag : str
        The argument that named it, for messages.

    Returns
    -------
    Path
    """
    from studies.files import checked_path

    target = checked_path(target, name=flag)
    if target.exists() and not target.is_dir():
        raise InvalidArgumentError(flag, str(target), "a directory (a file of that name exists)")
    if target.exists() and any(target.iterdir()) and not (target / REPORT_MARKER).exists():
        raise InvalidArgumentError(flag, str(target), f"a new folder or a report folder (one with "
                                                      f"{REPORT_MARKER}); this folder holds other files")
    try:  # the folder beside which the report is written and renamed
        parent = target.absolute().parent
        parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=parent):
            pass
    except OSError as exc:
        raise InvalidArgumentError(flag, str(target), f"a folder that can be created and written "
                                                      f"({exc.strerror or exc})") from None
    return target


class ReportFolder:
    """Context manager for writing the report folder ``target`` atomically (module docstring).

    Parameters
    ----------
    target : str or Path
        The report folder.
    flag : str
        The argument that named it, for messages.
    """

    def __init__(self, target, *, flag: str = "--out"):
        self.target = Path(target)
        self.flag = flag
        self.partial: Path | None = None
        self._lock = None
        self._committed = False

    def __enter__(self) -> "ReportFolder":
        import fcntl

        target, flag = check_target(self.target, flag=self.flag), self.flag
        parent = target.resolve().parent if target.exists() else target.absolute().parent
        try:
            parent.mkdir(parents=True, exist_ok=True)
            lock_path = parent / f".{target.name}.lock"
            self._lock = open(lock_path, "w")  # noqa: SIM115 - held until __exit__
        except OSError as exc:
            raise InvalidArgumentError(flag, str(target), f"a folder that can be created and written "
                                                          f"({exc.strerror or exc})") from None
        try:
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self._lock.close()
            self._lock = None
            raise InvalidArgumentError(flag, str(target), "a folder no other run is writing: another study "
                                                          f"holds {lock_path} (wait for it, or use another "
                                                          f"{flag})") from None
        self.partial = Path(tempfile.mkdtemp(prefix=f".{target.name}.partial-", dir=parent))
        return self

    def commit(self) -> None:
        """Put the written folder in place of the target (the old one, if any, is removed)."""
        old = None
        if self.target.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{self.target.name}.old-", dir=self.partial.parent))
            os.rename(self.target, old / "report")
        os.rename(self.partial, self.target)
        self._committed = True
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)

    def __exit__(self, *exc_info) -> None:
        if not self._committed and self.partial is not None:
            shutil.rmtree(self.partial, ignore_errors=True)
        if self._lock is not None:
            try:
                os.unlink(self._lock.name)
            except OSError:
                pass
            self._lock.close()
