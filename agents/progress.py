"""Whether an agent shows progress bars while it is built (history collection, kernel
fitting, ensemble or SB3 training).

A registered agent is built by ``factory(env, config)``, which has no place for a display
choice; the harness (:func:`clue_gym.harness.evaluate`) sets it here around the build instead,
on when its own bar is (a terminal), and the factories read it. Off by default, so a library
call, a test or a leaderboard worker prints nothing.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from contextvars import ContextVar

_SHOWN: ContextVar[bool] = ContextVar("clue_gym_build_progress", default=False)


def build_progress() -> bool:
    """True inside :func:`showing_build_progress` (True)."""
    return _SHOWN.get()


@contextlib.contextmanager
def showing_build_progress(shown: bool) -> Iterator[None]:
    """Agents built inside the block show their build steps' bars when ``shown``."""
    token = _SHOWN.set(shown)
    try:
        yield
    finally:
        _SHOWN.reset(token)
