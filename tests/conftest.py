"""Settings every test shares: torch computes in one thread.

Without this, the thread count of a test depended on the tests before it (the model-free
tests' session fixture and ``test_harness`` set one thread and keep it; the leaderboard's local
workers set their own), and torch's default of one thread per core made the planning and
fitting tests several times slower whenever the cores were shared with other work. NumPy's
BLAS threads are left as they are.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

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


# -- the bad inputs the tests try --------------------------------------------------------------
# Every ``with pytest.raises(...)`` that catches its exception and every usage error (exit 2)
# of ``clue_gym_main`` is a bad input the suite tries; the summary prints how many, and how many
# of their messages are not one line (the project's rule: one line naming the problem and fix).
_BAD_INPUTS: dict[str, Any] = {"tried": 0, "multi_line": []}
_real_raises = pytest.raises


def _record_bad_input(message: str, where: str) -> None:
    _BAD_INPUTS["tried"] += 1
    if "\n" in message.strip():
        _BAD_INPUTS["multi_line"].append(f"{where}: {message.strip().splitlines()[0][:70]}")


class _CountedRaises:
    def __init__(self, context: Any) -> None:
        self.context = context

    def __enter__(self) -> Any:
        return self.context.__enter__()

    def __exit__(self, kind: Any, error: Any, tb: Any) -> Any:
        caught = self.context.__exit__(kind, error, tb)
        if caught and error is not None:
            _record_bad_input(str(error), type(error).__name__)
        return caught


def _counting_raises(expected: Any, *args: Any, **kwargs: Any) -> Any:
    if args:  # the call form, pytest.raises(E, func, ...): not counted
        return _real_raises(expected, *args, **kwargs)
    return _CountedRaises(_real_raises(expected, **kwargs))


pytest.raises = _counting_raises  # type: ignore[assignment]


@pytest.hookimpl(trylast=True)
def pytest_sessionfinish(session: pytest.Session) -> None:
    workeroutput = getattr(session.config, "workeroutput", None)
    if workeroutput is not None:  # an xdist worker: hand the counts to the controller
        workeroutput["bad_inputs"] = json.dumps(_BAD_INPUTS)
    elif _BAD_INPUTS["multi_line"] and session.exitstatus == pytest.ExitCode.OK:
        # the rule is one line: a message that spans more fails the run (the summary names it)
        session.exitstatus = pytest.ExitCode.TESTS_FAILED


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node: Any, error: Any) -> None:
    counts = json.loads(getattr(node, "workeroutput", {}).get("bad_inputs", "null") or "null")
    if counts:
        _BAD_INPUTS["tried"] += counts["tried"]
        _BAD_INPUTS["multi_line"] += counts["multi_line"]


def pytest_terminal_summary(terminalreporter: Any) -> None:
    tried, multi = _BAD_INPUTS["tried"], _BAD_INPUTS["multi_line"]
    if tried:
        terminalreporter.write_line(
            f"bad inputs tried: {tried}, each refused with the error its test expects; "
            f"{len(multi)} of the messages span more than one line"
            + (" (which fails the run)" if multi else "")
            + (f" ({'; '.join(sorted(set(multi)))})" if multi else "")
        )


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
        if code == 2:  # a usage error: the last line is the message
            _record_bad_input(err.strip().splitlines()[-1] if err.strip() else "", "usage")
        return code, out, err

    return run
