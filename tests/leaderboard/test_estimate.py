"""leaderboard.estimate: job seconds predicted from finished job files, and the run's ETA."""

from __future__ import annotations

import pytest

from leaderboard.estimate import CostModel, RunEstimate, format_seconds, job_days
from leaderboard.suite import Job


def _record(agent: str, period: str, seconds: float, kind: str = "episode", **options):
    return {
        "status": "ok",
        "seconds": seconds,
        "job": {"kind": kind, "agent": agent, "period": period, "options": options},
    }


def _job(agent: str, period: str, kind: str = "episode", seed: int = 0, **options) -> Job:
    return Job(kind, agent, "CLUE-5Zone-Pittsburgh-v0", period, seed, tuple(options.items()))


def test_job_days() -> None:
    assert job_days("jan") == 31 and job_days("jul") == 31 and job_days("year") == 365
    assert job_days("02-04:5") == 5


def test_same_length_records_give_their_median_and_others_scale_per_day() -> None:
    model = CostModel.from_records(
        [
            _record("clue", "jan", 600.0),
            _record("clue", "jan", 500.0),
            _record("clue", "jan", 400.0),
            _record("clue", "02-04:5", 150.0),
        ]
    )
    assert model.seconds(_job("clue", "jul")) == 500.0
    assert model.seconds(_job("clue", "08-05:5")) == 150.0
    per_day = sorted([600 / 31, 500 / 31, 400 / 31, 150 / 5])
    expected = 10 * (per_day[1] + per_day[2]) / 2  # the median per day, over 10 days
    assert model.seconds(_job("clue", "03-01:10")) == pytest.approx(expected)


def test_options_match_first_then_the_agent_then_nothing() -> None:
    model = CostModel.from_records(
        [
            _record("de-mbrl", "jan", 300.0, days=7),
            _record("de-mbrl", "jan", 900.0, days=183),
            _record("threshold-clue", "jan", 40.0, kind="threshold"),
        ]
    )
    assert model.seconds(_job("de-mbrl", "jan", days=183)) == 900.0
    assert model.seconds(_job("de-mbrl", "jan", days=30)) == 600.0  # any options: the median
    # a fit's cost does not grow with the period
    assert model.seconds(_job("threshold-clue", "02-04:5", kind="threshold")) == 40.0
    assert model.seconds(_job("oracle-mpc", "jan")) is None


def test_failed_unfinished_or_malformed_records_are_ignored() -> None:
    bad = [
        {**_record("clue", "jan", 100.0), "status": "failed"},
        {**_record("clue", "jan", 100.0), "seconds": None},
        {**_record("clue", "jan", 100.0), "seconds": -1.0},
        {"status": "ok", "seconds": 5.0, "job": "not a job"},
        {"status": "ok", "seconds": 5.0, "job": {"kind": "episode", "agent": "clue"}},
        {"status": "ok", "seconds": 5.0, "job": {"kind": "episode", "period": "13-40:1"}},
    ]
    assert CostModel.from_records(bad).samples == []


def test_the_eta_follows_the_speed_of_the_finished_jobs() -> None:
    model = CostModel.from_records([_record("clue", "jan", 100.0)])
    jobs = [_job("clue", "jan", seed=s) for s in range(3)] + [_job("oracle-mpc", "jan")]
    estimate = RunEstimate(model, jobs, workers=2)
    assert estimate.work_seconds == 300.0 and estimate.unestimated == 1
    assert estimate.remaining_seconds() == 200.0  # the oracle guessed at the median, 100 s
    assert "1 jobs have no finished job like them" in estimate.text()
    estimate.finished(jobs[0].key, 200.0)  # this machine runs at half the recorded speed
    assert estimate.speed_ratio == 2.0
    assert estimate.remaining_seconds() == pytest.approx(2 * 300.0 / 2)


def test_with_nothing_to_go_by_the_eta_waits_for_the_first_jobs() -> None:
    jobs = [_job("oracle-mpc", "jan", seed=s) for s in range(3)]
    estimate = RunEstimate(CostModel.from_records([]), jobs, workers=2)
    assert estimate.remaining_seconds() is None  # not "0 s"
    assert "0 s" not in estimate.text() and "first finished jobs" in estimate.text()
    estimate.finished(jobs[0].key, 50.0)
    assert estimate.remaining_seconds() == pytest.approx(2 * 50.0 / 2)


def test_the_eta_counts_down_from_the_first_second() -> None:
    model = CostModel.from_records([_record("clue", "jan", 100.0)])
    jobs = [_job("clue", "jan", seed=s) for s in range(4)]
    estimate = RunEstimate(model, jobs, workers=2)
    since = estimate._anchor[0]
    assert estimate.remaining_at(since) == 200.0 and estimate.running() == 2
    assert estimate.remaining_at(since + 50.0) == 150.0  # no job finished, the clock moved
    assert estimate.remaining_at(since + 500.0) == 0.0  # past its prediction: held at 0
    for job in jobs[:3]:
        estimate.finished(job.key, 100.0)
    assert estimate.running() == 1 and estimate.remaining_at(estimate._anchor[0]) == 50.0


def test_the_job_bar_shows_the_running_jobs_and_eta_before_any_job_ends() -> None:
    from leaderboard.runner import _bar_status, _refreshing

    class Bar:
        disable = False

        def __init__(self) -> None:
            self.postfix: list[dict[str, object]] = []

        def set_postfix(self, refresh: bool = True, **fields: object) -> None:
            self.postfix.append(fields)

    model = CostModel.from_records([_record("clue", "jan", 600.0)])
    estimate = RunEstimate(model, [_job("clue", "jan", seed=s) for s in range(2)], workers=2)
    bar = Bar()
    with _refreshing(bar, lambda: _bar_status(bar, estimate, 0), every=0.01):
        pass
    assert bar.postfix[0] == {"running": 2, "failed": 0, "eta": "10 min"}


def test_format_seconds() -> None:
    assert format_seconds(40) == "40 s" and format_seconds(720) == "12 min"
    assert format_seconds(3900) == "1 h 05 min" and format_seconds(-3) == "0 s"


def test_a_rerun_predicts_its_time_from_the_first_run(two_job_run, clue_gym) -> None:
    suite, results, _ = two_job_run
    run = clue_gym(
        "leaderboard", "--suite", str(suite), "--no-resume", "--jobs", "1", "--out", str(results)
    )
    assert run.returncode == 0, run.stderr
    assert "2 jobs to run, about 0.0 worker-hours predicted from finished job files" in run.stdout
    assert "wall time predicted at the start:" in run.stdout
    assert "about" in run.stdout.split("[1/2]")[1].splitlines()[0]  # the first line has an ETA


def test_estimate_prints_the_prediction_and_writes_nothing(two_job_run, clue_gym, tmp_path) -> None:
    suite, results, _ = two_job_run
    fresh = tmp_path / "fresh"
    run = clue_gym("leaderboard", "--suite", str(suite), "--estimate", "--out", str(fresh))
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    assert lines[1].startswith("  default-schedule: 1 jobs, 0.0 worker-hours (")
    assert "2 jobs to run" in lines[-1] and not fresh.exists()
    done = clue_gym("leaderboard", "--suite", str(suite), "--estimate", "--out", str(results))
    assert "0 jobs to run" in done.stdout.splitlines()[-1]  # resume: nothing left


def test_the_same_options_come_before_the_same_length() -> None:
    # a pretrained PPO's 5-day week costs seconds; a PPO that trains in its job costs minutes
    model = CostModel.from_records(
        [
            _record("ppo", "jan", 4.0, model="pretrained:ppo-pittsburgh"),
            _record("ppo", "01-07:5", 100.0, steps=200000),
        ]
    )
    assert model.seconds(_job("ppo", "jan", steps=200000)) == pytest.approx(100.0 / 5 * 31)
    assert model.seconds(_job("ppo", "jan", steps=1000)) == 4.0  # no record like it: any
