"""``clue-gym leaderboard`` and ``clue-gym report``: options and what they run.

``clue_gym.cli`` registers both commands and imports this module only when it builds the
parser, and this module imports the runner and the plots only when a command runs, so
``clue-gym --help`` stays light.
"""

from __future__ import annotations

import argparse
import importlib.util
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

from clue_gym.config_args import add_dataclass_arguments, dataclass_from_args

__all__ = [
    "LeaderboardArgs",
    "ReportArgs",
    "add_leaderboard",
    "add_report",
    "run_leaderboard",
    "run_report",
]


def _cores() -> int:
    from leaderboard.runner import available_cores

    return available_cores()


@dataclass(frozen=True)
class LeaderboardArgs:
    """Options of ``clue-gym leaderboard``."""

    suite: str = "quick"
    """A shipped suite (quick, paper) or the path of a suite YAML file."""
    jobs: int = field(default_factory=_cores)
    """Local worker processes, or Ray tasks in flight (default: the CPU cores here)."""
    backend: Literal["local", "ray"] = "local"
    """local: a process pool on this machine; ray: one Ray task per job."""
    resume: bool = True
    """Skip jobs whose result file says ok (failed jobs run again)."""
    out: str = "leaderboard/results"
    """Results root; the suite's files go to OUT/<suite name>/."""
    ray_address: str | None = None
    """Ray cluster address (default: $RAY_ADDRESS, else a local Ray)."""
    progress: bool | None = None
    """Show a progress bar over jobs (default: only when stderr is a terminal)."""
    only: tuple[str, ...] = ()
    """Run only the jobs matching every FIELD=V1,V2 given (fields: label, agent, kind, city,
    period, seed, sweep: a swept field or none), e.g. --only seed=0 period=jan; same files as
    the whole suite, which later skips them."""
    estimate: bool = False
    """Only print the predicted work of the jobs still to run (per label and in all, from
    finished job files) and exit; runs and writes nothing."""


@dataclass(frozen=True)
class ReportArgs:
    """Options of ``clue-gym report``."""

    suite: str = "quick"
    """A shipped suite (quick, paper) or the path of a suite YAML file."""
    out: str = "leaderboard/results"
    """Results root holding OUT/<suite name>/ (figures go to its figures/)."""


def add_leaderboard(parser: argparse.ArgumentParser) -> None:
    """The ``leaderboard`` options."""
    add_dataclass_arguments(parser, LeaderboardArgs)


def add_report(parser: argparse.ArgumentParser) -> None:
    """The ``report`` options."""
    add_dataclass_arguments(parser, ReportArgs)


def run_leaderboard(ns: argparse.Namespace) -> int:
    """Run the suite, write the tables, print the summary and the tables.

    Returns:
        1 if every job of the suite failed, else 0 (see :mod:`leaderboard.runner`).
    """
    from clue_gym.cli import UsageError
    from leaderboard.aggregate import write_tables
    from leaderboard.runner import left_out_text, run_suite, suite_records
    from leaderboard.suite import SuiteError, load_suite, select_jobs

    args = dataclass_from_args(LeaderboardArgs, ns)
    if args.jobs < 1:
        raise UsageError(f"--jobs must be >= 1, got {args.jobs}")
    try:
        suite = load_suite(args.suite)
        part = select_jobs(suite, args.only) if args.only else suite
    except SuiteError as error:
        raise UsageError(str(error)) from None
    if args.backend == "ray" and importlib.util.find_spec("ray") is None:
        raise UsageError(
            "--backend ray needs Ray, which is not installed: pip install 'clue-gym[ray]' "
            "(or run with --backend local)"
        )
    selected = f" ({len(part.jobs)} selected by --only)" if args.only else ""
    if args.estimate:
        from leaderboard.runner import estimate_suite

        print(f"suite {suite.name}: {len(suite.jobs)} jobs{selected} ({suite.path})")
        print(estimate_suite(part, out=args.out, jobs=args.jobs, resume=args.resume))
        return 0
    print(
        f"suite {suite.name}: {len(suite.jobs)} jobs{selected}, backend {args.backend}, "
        f"{args.jobs} at a time ({suite.path})",
        flush=True,
    )
    t0 = time.perf_counter()
    summary = run_suite(
        part,
        out=args.out,
        jobs=args.jobs,
        backend=args.backend,
        resume=args.resume,
        ray_address=args.ray_address,
        progress=args.progress,
    )
    left_out: list[str] = []
    records = suite_records(suite, summary.directory, left_out)
    if left_out:
        print(left_out_text(left_out, suite.name))
    _, text, paths = write_tables(
        records,
        summary.directory,
        f"Leaderboard: suite {suite.name}",
    )
    print(text)
    print(summary.text())
    print(f"wall time {time.perf_counter() - t0:.0f} s; wrote {paths['csv']} and {paths['md']}")
    return summary.exit_code


def run_report(ns: argparse.Namespace) -> int:
    """Regenerate the tables and figures of a suite's results folder."""
    from clue_gym.cli import UsageError
    from leaderboard.report import write_report
    from leaderboard.suite import SuiteError, load_suite

    args = dataclass_from_args(ReportArgs, ns)
    try:
        suite = load_suite(args.suite)
    except SuiteError as error:
        raise UsageError(str(error)) from None
    directory = Path(args.out) / suite.name
    if not directory.is_dir():
        raise UsageError(
            f"no results in {directory}/; run `clue-gym leaderboard --suite "
            f"{args.suite} --out {args.out}` first"
        )
    files = write_report(suite, directory)
    for path in files:  # the tables it wrote, as the leaderboard run prints them
        if path.suffix == ".md":
            print(path.read_text().rstrip() + "\n")
    for path in files:
        print(f"wrote {path}")
    return 0
