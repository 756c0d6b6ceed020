"""Job locks: claimed once, released, and taken over only when their holder cannot hold them."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

from leaderboard.locks import STALE_AFTER_S, UNREADABLE_GRACE_S, JobLocks, lock_path


def _dead_pid() -> int:
    process = subprocess.Popen([sys.executable, "-c", "pass"])
    process.wait()
    return process.pid


def _age(path: Path, seconds: float) -> None:
    then = time.time() - seconds
    os.utime(path, (then, then))


def test_a_claim_holds_until_released(tmp_path: Path) -> None:
    mine, theirs = JobLocks(tmp_path), JobLocks(tmp_path)
    assert mine.claim("job") is None and lock_path(tmp_path, "job").is_file()
    assert theirs.claim("job") == f"pid {os.getpid()} on this host"  # a live holder
    theirs.release("job")  # not its lock: nothing happens
    assert lock_path(tmp_path, "job").is_file()
    mine.release_all()
    assert not lock_path(tmp_path, "job").exists() and theirs.claim("job") is None


def test_stale_locks_are_taken_over(tmp_path: Path) -> None:
    locks, path = JobLocks(tmp_path), lock_path(tmp_path, "job")
    host = os.uname().nodename
    path.write_text(json.dumps({"pid": _dead_pid(), "host": host, "claimed": 0}))
    assert locks.claim("job") is None  # its runner was killed
    locks.release("job")
    path.write_text(json.dumps({"pid": 1, "host": "elsewhere", "claimed": 0}))
    assert locks.claim("job") == "pid 1 on elsewhere"  # another host's: cannot be checked
    _age(path, STALE_AFTER_S + 1)
    assert locks.claim("job") is None
    locks.release("job")
    path.write_text("{")
    assert locks.claim("job") == "a runner still writing its lock"
    _age(path, UNREADABLE_GRACE_S + 1)
    assert locks.claim("job") is None
