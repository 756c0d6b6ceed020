"""What a run will cost: each job's seconds predicted from finished job files, and the ETA.

Every job file records the seconds its job took. A pending job is predicted from the finished
jobs most like it, in this order of preference:

1. the same kind, agent, options and simulated days: their median seconds;
2. the same kind, agent and days, any options;
3. the same kind, agent and options, other days; then any options: an episode's median
   seconds per simulated day scaled to the job's days (which counts a fixed cost, fitting,
   once per day: a month predicted from 5-day jobs comes out high); a fit of Table 2 or
   Table 3 takes their median seconds (its cost does not grow with the period);
4. nothing: the job is counted as unestimated, and the totals say how many were; the ETA
   counts each at the median of the estimated jobs (a guess, so that the time left never
   leaves them out).

Records come from the run's own folder, every suite folder under the results root and the
committed results, so a fresh checkout's first run is estimated from them. They record the
machine they ran on only by name; the ETA's correction (below) absorbs a different speed.

The wall-clock ETA of ``W`` workers is the remaining work over ``W`` (the pool keeps every
worker busy until the last jobs), corrected as jobs finish by the ratio of the seconds they
took to the seconds predicted for them: a machine twice as slow as the one that wrote the
records doubles the ETA after the first jobs.
"""

from __future__ import annotations

import json
import statistics
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from envs import parse_period
from envs.rules import STEPS_PER_DAY
from leaderboard.suite import Job

__all__ = ["CostModel", "RunEstimate", "job_days"]


def job_days(period: str) -> float:
    """Simulated days of a job's period (``"jan"``, ``"year"`` or ``"MM-DD:DAYS"``)."""
    if ":" in period:
        start, _, days = period.partition(":")
        return float(parse_period((start, int(days)))[1]) / STEPS_PER_DAY
    return float(parse_period(period)[1]) / STEPS_PER_DAY


def _options_key(options: Any) -> str:
    items = options.items() if isinstance(options, dict) else options
    return json.dumps(sorted((str(k), v) for k, v in items), default=str)


@dataclass(frozen=True)
class _Sample:
    kind: str
    agent: str
    options: str
    days: float
    seconds: float


@dataclass
class CostModel:
    """Predicted seconds per job, from finished records (see the module docstring).

    Attributes:
        samples: one per finished record: kind, agent, options, simulated days, seconds.
    """

    samples: list[_Sample]

    @classmethod
    def from_records(cls, records: Iterable[dict[str, Any]]) -> CostModel:
        """From job records (``status: ok`` with ``seconds`` and ``job``; others ignored)."""
        samples = []
        for record in records:
            job, seconds = record.get("job"), record.get("seconds")
            if record.get("status") != "ok" or not isinstance(job, dict):
                continue
            if not isinstance(seconds, int | float) or not seconds > 0:
                continue
            try:
                days = job_days(str(job["period"]))
            except (KeyError, ValueError):
                continue
            samples.append(
                _Sample(
                    str(job.get("kind", "")),
                    str(job.get("agent", "")),
                    _options_key(job.get("options", {})),
                    days,
                    float(seconds),
                )
            )
        return cls(samples)

    @classmethod
    def from_folders(cls, folders: Iterable[Path]) -> CostModel:
        """From every ``*.json`` job file in ``folders`` (unreadable files skipped)."""
        records = []
        for folder in folders:
            for path in sorted(Path(folder).glob("*.json")):
                if path.name == "suite.json":
                    continue
                try:
                    records.append(json.loads(path.read_text()))
                except (OSError, ValueError):
                    continue
        return cls.from_records(records)

    def seconds(self, job: Job) -> float | None:
        """Predicted seconds of ``job`` (None: no finished job like it).

        Preference: records of the same options first, then of any options (the options
        set most of a job's cost: a PPO that trains 200,000 steps against a pretrained one,
        a DE-MBRL on 1,250 days against 7). Within each, the same simulated days give their
        median seconds; other lengths their median seconds per day, scaled to the job's days
        (episodes only: a fit's cost does not grow with the evaluated period)."""
        days = job_days(job.period)
        options = _options_key(job.options)
        like = [s for s in self.samples if s.kind == job.kind and s.agent == job.agent]
        for group in ([s for s in like if s.options == options], like):
            if not group:
                continue
            same = [s.seconds for s in group if abs(s.days - days) < 1e-9]
            if same:
                return statistics.median(same)
            if job.kind != "episode":
                return statistics.median(s.seconds for s in group)
            return statistics.median(s.seconds / s.days for s in group) * days
        return None


@dataclass
class RunEstimate:
    """The predicted work of a run's pending jobs and its ETA as they finish.

    Args:
        model: the cost model.
        jobs: the pending jobs.
        workers: jobs run at once.
    """

    model: CostModel
    jobs: Sequence[Job]
    workers: int

    def __post_init__(self) -> None:
        self.predicted = {j.key: self.model.seconds(j) for j in self.jobs}
        known = [v for v in self.predicted.values() if v is not None]
        #: the median predicted job (None when no job is estimated)
        self._median = statistics.median(known) if known else None
        self._done_predicted = 0.0
        self._done_actual = 0.0
        #: seconds of every finished job of this run, estimated or not
        self._took: list[float] = []
        self._finished: set[str] = set()
        #: (monotonic time, remaining wall seconds then) of the last start or finished job:
        #: the countdown of :meth:`remaining_at`
        self._anchor: tuple[float, float | None] = (time.monotonic(), self.remaining_seconds())

    @property
    def guess(self) -> float | None:
        """What a job with no finished job like it counts for in the ETA, in this machine's
        seconds: the median predicted job, corrected by :attr:`speed_ratio`; with none
        estimated, the mean of this run's finished jobs; None before either exists."""
        if self._median is not None:
            return self._median * self.speed_ratio
        return statistics.fmean(self._took) if self._took else None

    @property
    def unestimated(self) -> int:
        """Pending jobs with no finished job like them."""
        return sum(v is None for v in self.predicted.values())

    @property
    def work_seconds(self) -> float:
        """Predicted worker-seconds of every estimated pending job."""
        return sum(v for v in self.predicted.values() if v is not None)

    def finished(self, key: str, seconds: float | None) -> None:
        """Record that job ``key`` took ``seconds`` (None: unknown)."""
        self._finished.add(key)
        if seconds is not None and seconds > 0:
            self._took.append(float(seconds))
        predicted = self.predicted.get(key)
        if predicted is not None and seconds is not None and seconds > 0:
            self._done_predicted += predicted
            self._done_actual += float(seconds)
        self._anchor = (time.monotonic(), self.remaining_seconds())

    @property
    def speed_ratio(self) -> float:
        """Actual over predicted seconds of the finished estimated jobs (1 before any)."""
        return self._done_actual / self._done_predicted if self._done_predicted > 0 else 1.0

    def remaining_seconds(self) -> float | None:
        """Predicted wall seconds left: the remaining work, corrected by :attr:`speed_ratio`
        (a job with nothing to go by counted at :attr:`guess`), over the workers; None while
        an unestimated job is pending and nothing has finished to guess it from."""
        pending = [v for k, v in self.predicted.items() if k not in self._finished]
        guess = self.guess
        if guess is None and any(v is None for v in pending):
            return None
        known = sum(v for v in pending if v is not None) * self.speed_ratio
        unknown = sum(guess for v in pending if v is None) if guess is not None else 0.0
        return (known + unknown) / max(1, self.workers)

    def remaining_at(self, now: float) -> float | None:
        """:meth:`remaining_seconds` counted down since the last finished job (or the start),
        at ``now`` (``time.monotonic()``): the running jobs work while nothing finishes, so the
        ETA moves from the first second. Never below 0 (a job running past its prediction
        holds it at 0 until it finishes); None as :meth:`remaining_seconds`."""
        since, left = self._anchor
        return None if left is None else max(0.0, left - (now - since))

    def running(self) -> int:
        """Jobs running now: the workers, or the jobs left when fewer."""
        return min(max(1, self.workers), len(self.jobs) - len(self._finished))

    def text(self) -> str:
        """One line: the jobs, the predicted work and wall time, and what is unestimated."""
        hours = self.work_seconds / 3600.0
        wall = self.work_seconds / max(1, self.workers) / 3600.0
        line = (
            f"{len(self.jobs)} jobs to run, about {hours:.1f} worker-hours predicted from "
            f"finished job files ({wall:.1f} h with {self.workers} at a time)"
        )
        if self.unestimated:
            at = (
                f"the median job, {format_seconds(self._median)}"
                if self._median is not None
                else "the mean of this run's first finished jobs"
            )
            line += (
                f"; {self.unestimated} jobs have no finished job like them and are not counted "
                f"(the ETA counts each at {at})"
            )
        return line


def format_seconds(seconds: float) -> str:
    """``1 h 05 min``, ``12 min`` or ``40 s``."""
    seconds = max(0.0, seconds)
    if seconds >= 3600:
        return f"{int(seconds // 3600)} h {int(seconds % 3600 // 60):02d} min"
    if seconds >= 60:
        return f"{round(seconds / 60)} min"
    return f"{round(seconds)} s"
