"""One job runs once, even with two runners on one results folder: a lock file per job.

A runner claims each job it is about to run by creating ``.<key>.lock`` in the results folder
with ``O_CREAT | O_EXCL`` (atomic on a local disk and on NFS v3+), holding who claimed it:
``{"pid", "host", "claimed"}``. A second runner that finds the lock leaves the job to the first
and says so. The lock goes when the job's record is stored, or when the runner ends.

A lock is **stale**, and taken over, when its holder cannot be running it any more: on this
host, no process has its pid (the runner was killed with ``kill -9``, or the machine
restarted); from another host (a shared disk), when it is older than :data:`STALE_AFTER_S`,
since a pid there cannot be checked from here. A lock that cannot be read is stale once older
than :data:`UNREADABLE_GRACE_S` (a writer between creating and filling it is younger).
"""

from __future__ import annotations

import json
import os
import socket
import time
from pathlib import Path
from typing import Any

__all__ = ["STALE_AFTER_S", "UNREADABLE_GRACE_S", "JobLocks", "lock_path"]

STALE_AFTER_S = 24 * 3600.0
"""Age after which another host's lock is taken over (longer than any job of the suites)."""
UNREADABLE_GRACE_S = 10.0
"""Age after which a lock that cannot be read is taken over."""


def lock_path(directory: Path, key: str) -> Path:
    """The lock file of job ``key`` in ``directory`` (hidden: the tables never read it)."""
    return directory / f".{key}.lock"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's live process
        return True
    return True


class JobLocks:
    """The job locks this process holds in one results folder."""

    def __init__(self, directory: Path) -> None:
        self.directory = directory
        self.held: set[str] = set()
        self._host = socket.gethostname()

    def claim(self, key: str) -> str | None:
        """Claim job ``key``; None when claimed, else who holds it (a live holder's text)."""
        path = lock_path(self.directory, key)
        for _ in range(2):  # the second try after removing a stale lock
            try:
                fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                holder = self._live_holder(path)
                if holder is not None:
                    return holder
                path.unlink(missing_ok=True)
                continue
            with os.fdopen(fd, "w") as file:
                json.dump({"pid": os.getpid(), "host": self._host, "claimed": time.time()}, file)
            self.held.add(key)
            return None
        return f"a runner that keeps re-creating {path.name}"

    def release(self, key: str) -> None:
        """Drop this process's lock of ``key`` (a no-op if it holds none)."""
        if key in self.held:
            self.held.discard(key)
            lock_path(self.directory, key).unlink(missing_ok=True)

    def release_all(self) -> None:
        for key in list(self.held):
            self.release(key)

    def _live_holder(self, path: Path) -> str | None:
        """Who holds the lock at ``path`` if it is live, else None (stale)."""
        try:
            age = time.time() - path.stat().st_mtime
        except OSError:  # gone meanwhile
            return None
        try:
            holder: Any = json.loads(path.read_text())
            pid, host = int(holder["pid"]), str(holder["host"])
        except FileNotFoundError:
            return None
        except (OSError, ValueError, TypeError, KeyError):
            return "a runner still writing its lock" if age < UNREADABLE_GRACE_S else None
        if host == self._host:
            return f"pid {pid} on this host" if _alive(pid) else None
        return f"pid {pid} on {host}" if age < STALE_AFTER_S else None
