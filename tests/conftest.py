"""Settings every test shares: torch computes in one thread.

Without this, the thread count of a test depended on the tests before it (the model-free
tests' session fixture and ``test_harness`` set one thread and keep it; the leaderboard's local
workers set their own), and torch's default of one thread per core made the planning and
fitting tests several times slower whenever the cores were shared with other work. NumPy's
BLAS threads are left as they are.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent
#: Test folders whose code runs torch (directly or through an agent the registry builds).
TORCH_FOLDERS = tuple(TESTS / name for name in ("agents", "clue_gym", "leaderboard"))


def _one_torch_thread() -> None:
    torch = sys.modules.get("torch")
    if torch is not None and torch.get_num_threads() != 1:
        torch.set_num_threads(1)


def pytest_collection_finish(session: pytest.Session) -> None:
    """Import torch now when a collected test will use it, so even the first fixture that
    builds a model runs in one thread."""
    if "torch" not in sys.modules and any(
        Path(item.path).is_relative_to(folder) for item in session.items for folder in TORCH_FOLDERS
    ):
        import torch  # noqa: F401

    _one_torch_thread()


def pytest_runtest_setup(item: pytest.Item) -> None:
    """Back to one thread before each test (a test or a runner's worker may have set more)."""
    _one_torch_thread()


@pytest.fixture
def clue_gym_main(capsys: pytest.CaptureFixture[str]) -> Callable[..., tuple[int, str, str]]:
    """``clue_gym_main(*args)``: ``clue-gym ARGS`` through ``main`` here, as
    ``(exit code, stdout, stderr)``; usage errors exit with code 2 as on the console."""
    from clue_gym.cli import main

    def run(*args: str) -> tuple[int, str, str]:
        try:
            code = main(list(args))
        except SystemExit as exit_:
            code = exit_.code if isinstance(exit_.code, int) else 1
        out, err = capsys.readouterr()
        return code, out, err

    return run
