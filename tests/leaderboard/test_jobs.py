"""The compact per-step log of an episode job keeps what the metrics and figures need."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from clue_gym.metrics import compute_metrics
from envs.rules import STEP_HOURS
from leaderboard.jobs import EPISODE_METRICS, LOG_SUFFIX, compact_log
from leaderboard.report import read_log

ZONES = range(1, 6)


def planning_log(steps: int = 8) -> pd.DataFrame:
    """A planning agent's log as the harness writes it (values drawn, shapes real)."""
    rng = np.random.default_rng(0)
    realised = 21.0 + rng.normal(0.0, 1.0, (steps, 5))
    log = pd.DataFrame(
        {
            "episode": 0,
            "step": np.arange(steps),
            "timestamp": pd.date_range("1991-01-09", periods=steps, freq="15min"),
            "reward": -rng.random(steps),
            "energy_kwh": rng.random(steps),
            "decision_ms": 1.0 + rng.random(steps),
            "decision_fallback": [False, True] * (steps // 2),
            "decision_fallback_reason": ["none", "filter", "none", "sensor"] * (steps // 4),
            "decision_e_star": 0.5,
            "decision_dataset_points": 100 + np.arange(steps),
            "decision_sigma": rng.random(steps),  # not kept
            "decision_n_trajectories": 32,  # not kept
        }
    )
    for z in ZONES:
        log[f"zone_temperature_{z}"] = realised[:, z - 1]
        log[f"comfort_violation_{z}"] = rng.random(steps) * (rng.random(steps) > 0.5)
        log[f"occupied_{z}"] = rng.random(steps) > 0.3
        log[f"decision_predicted_temperature_{z}"] = realised[:, z - 1] + rng.normal(0, 0.6, steps)
        log[f"decision_predicted_sigma_{z}"] = rng.random(steps)
        log[f"decision_flagged_{z}"] = rng.random(steps) > 0.5
        log[f"decision_distrusted_{z}"] = [False] * (steps - 1) + [z == 3]
        log[f"action_heating_setpoint_{z}"] = 20.0  # not kept
    log.loc[2, "decision_predicted_temperature_4"] = np.nan  # a zone without a prediction
    return log


def test_compact_log_keeps_the_flag_and_reason_columns(tmp_path: Path) -> None:
    log = planning_log()
    (tmp_path / f"job{LOG_SUFFIX}").write_bytes(compact_log(log))
    back = read_log(tmp_path, "job")
    for prefix in (
        "decision_predicted_temperature",
        "decision_predicted_sigma",
        "decision_flagged",
        "decision_distrusted",
    ):
        assert [f"{prefix}_{z}" for z in ZONES] == [c for c in back if c.startswith(prefix)]
    for column in ("decision_fallback_reason", "decision_e_star", "decision_dataset_points"):
        assert back[column].tolist() == log[column].tolist(), column
    assert "decision_sigma" not in back and "action_heating_setpoint_1" not in back
    assert back["decision_flagged_2"].dtype == bool and back["decision_distrusted_3"].iloc[-1]
    before = compute_metrics(log, step_hours=STEP_HOURS, floor_area_m2=100.0)
    after = compute_metrics(back, step_hours=STEP_HOURS, floor_area_m2=100.0)
    assert before.flag_n == after.flag_n == 39 and before.flag_count == after.flag_count
    for name in ("flag_precision", "flag_recall", "flag_accuracy", "one_step_mae"):
        assert getattr(after, name) == pytest.approx(getattr(before, name), rel=1e-5), name
    assert after.fallback_reason_rates == before.fallback_reason_rates
    assert after.fallback_reason_rate("sensor") == pytest.approx(0.25)


# -- a record that ran with other settings than its job's today -----------------------------
def _clue_job(**options):
    from leaderboard.suite import Job

    return Job("episode", "clue", "CLUE-5Zone-Pittsburgh-v0", "01-07:1", 0, tuple(options.items()))


def _record_of(job, **changed) -> dict:
    import dataclasses

    from leaderboard.jobs import FORMAT

    config = {k: v for k, v in dataclasses.asdict(job.config()).items()}
    config.update(changed)
    return {
        "format": FORMAT,
        "key": job.key,
        "status": "ok",
        "job": job.spec(),
        "world": job.world.to_dict(),
        "config": {"agent_config": config},
        "metrics": {name: 1.0 for name in EPISODE_METRICS},
    }


def test_a_changed_default_makes_a_record_stale_and_a_new_field_does_not() -> None:
    from leaderboard.jobs import settings_mismatch

    job = _clue_job()
    assert settings_mismatch(_record_of(job), job) is None
    assert settings_mismatch(_record_of(job, seed=7), job) is None  # the key has the seed
    stale = _record_of(job, e_star=0.5)  # ran when e* defaulted to 0.5
    assert settings_mismatch(stale, job) == "e_star=0.5, not 1.0"
    older = _record_of(job)
    del older["config"]["agent_config"]["fallback"]  # ran before the field existed: as the
    assert settings_mismatch(older, job) == (  # schedule, which is no longer the default
        "no fallback (added since: it ran as 'schedule'), not 'banded'"
    )
    schedule = _clue_job(fallback="schedule")
    older_schedule = _record_of(schedule)
    del older_schedule["config"]["agent_config"]["fallback"]
    assert settings_mismatch(older_schedule, schedule) is None
    # a field with no recorded earlier value is judged against its default
    newer = _record_of(job)
    del newer["config"]["agent_config"]["min_accuracy"]
    assert settings_mismatch(newer, job) is None
    assert "no min_accuracy" in settings_mismatch(newer, _clue_job(min_accuracy=0.8))


def test_clue_static_is_not_stale_for_an_online_learning_field() -> None:
    """clue-static never learns online: a record from before D_B's bound changed still
    matches it; online CLUE's does not."""
    from leaderboard.jobs import settings_mismatch
    from leaderboard.suite import Job

    static = Job("episode", "clue-static", "CLUE-5Zone-Pittsburgh-v0", "01-07:1", 0, ())
    assert (
        settings_mismatch(_record_of(static, max_points=1344, refit_iterations=10), static) is None
    )
    online = _clue_job()
    assert settings_mismatch(_record_of(online, max_points=1344), online) == (
        "max_points=1344, not 2688"
    )


def test_a_fit_is_not_stale_for_a_planner_field() -> None:
    """Table 3's fit never plans: a record from before the band sample (or with another
    margin) still matches; an episode's does not."""
    from leaderboard.jobs import settings_mismatch
    from leaderboard.suite import Job

    fit = Job("threshold", "clue", "CLUE-5Zone-Pittsburgh-v0", "jan", 0, ())
    record = _record_of(fit, comfort_margin=0.5)
    record["config"] = record["config"]["agent_config"]  # a fit's record holds the config
    del record["config"]["band_sample"]
    assert settings_mismatch(record, fit) is None
    assert "e_star" in settings_mismatch(
        {**record, "config": {**record["config"], "e_star": 2.0}}, fit
    )
    episode = _clue_job()
    older = _record_of(episode)
    del older["config"]["agent_config"]["band_sample"]
    assert settings_mismatch(older, episode) == (
        "no band_sample (added since: it ran as False), not True"
    )


def test_resume_reruns_a_stale_record_and_says_why(tmp_path: Path) -> None:
    import json

    from leaderboard.jobs import is_finished
    from leaderboard.runner import ignored_results

    job = _clue_job()
    (tmp_path / f"{job.key}.json").write_text(json.dumps(_record_of(job, comfort_margin=0.5)))
    assert not is_finished(tmp_path, job)
    ((reason, count),) = ignored_results(tmp_path, [job])
    assert count == 1 and "ran with other settings" in reason
    (tmp_path / f"{job.key}.json").write_text(json.dumps(_record_of(job)))
    assert is_finished(tmp_path, job) and ignored_results(tmp_path, [job]) == ()


@pytest.mark.parametrize(
    ("change", "problem"),
    [
        ({"metrics": None}, "without a 'metrics' mapping"),
        ({"metrics": {}}, "metrics lack n_steps, cumulative_reward"),
        ({"metrics": {n: 1.0 for n in EPISODE_METRICS} | {"energy_kwh": "12"}}, "'energy_kwh'"),
        ({"metrics": {n: True for n in EPISODE_METRICS}}, "True, not a number"),
        ({"status": "done"}, "status 'done' is neither"),
        ({"job": "clue"}, "no 'job' mapping"),
    ],
)
def test_a_malformed_record_is_named_left_out_and_rerun(tmp_path: Path, change, problem) -> None:
    import json

    from leaderboard.jobs import is_finished, record_problem
    from leaderboard.runner import ignored_results, left_out_text, suite_records
    from leaderboard.suite import Suite

    job = _clue_job()
    good = _record_of(job)
    assert record_problem(good) is None
    bad = {**good, **change}
    assert problem in (record_problem(bad) or "")
    (tmp_path / f"{job.key}.json").write_text(json.dumps(bad))
    left_out: list[str] = []
    assert suite_records(Suite("s", "", tmp_path, (job,)), tmp_path, left_out) == []
    assert left_out == [f"{job.key} (malformed: {record_problem(bad)})"]
    assert "left out 1 result of the tables" in left_out_text(left_out, "s")
    assert not is_finished(tmp_path, job)
    if bad["status"] == "ok" and isinstance(bad["job"], dict):
        ((reason, count),) = ignored_results(tmp_path, [job])
        assert count == 1 and "malformed" in reason
