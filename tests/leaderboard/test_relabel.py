"""leaderboard.relabel: finished results move to the entry that describes how they ran."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

from leaderboard.jobs import EPISODE_METRICS, FORMAT, LOG_SUFFIX, is_finished
from leaderboard.relabel import relabel
from leaderboard.suite import Job

ENV = "CLUE-5Zone-Pittsburgh-v0"


def _job(label: str, seed: int = 0, **options) -> Job:
    return Job("episode", "clue", ENV, "01-07:1", seed, tuple(sorted(options.items())), label)


def _write(folder: Path, job: Job, **ran_with) -> None:
    config = {**dataclasses.asdict(job.config()), **ran_with}
    record = {
        "format": FORMAT,
        "key": job.key,
        "label": job.label,
        "status": "ok",
        "job": job.spec(),
        "world": job.world.to_dict(),
        "config": {"agent_config": config},
        "metrics": {name: 0.07 for name in EPISODE_METRICS},
    }
    (folder / f"{job.key}.json").write_text(json.dumps(record))
    (folder / f"{job.key}{LOG_SUFFIX}").write_bytes(b"log")


def test_records_that_ran_with_the_old_defaults_move_and_others_stay(tmp_path: Path) -> None:
    old = {"fallback": "schedule", "comfort_margin": 0.25}
    now, then = _job("clue"), _job("clue (old)", **old)
    other_now, other_then = _job("clue", seed=1), _job("clue (old)", seed=1, **old)
    _write(tmp_path, now, **old)  # ran before the defaults changed
    _write(tmp_path, other_now)  # ran with today's defaults: stays
    jobs = [now, then, other_now, other_then]
    lines = relabel(tmp_path, jobs, "clue", "clue (old)")
    assert lines[0] == f"{now.key} -> {then.key}"
    assert "not 'clue (old)''s settings" in lines[1]
    moved = json.loads((tmp_path / f"{then.key}.json").read_text())
    assert moved["label"] == "clue (old)" and moved["job"] == then.spec()
    assert moved["relabelled"]["from_key"] == now.key and moved["metrics"]
    assert (tmp_path / f"{then.key}{LOG_SUFFIX}").read_bytes() == b"log"
    assert not (tmp_path / f"{now.key}.json").exists()
    assert is_finished(tmp_path, then) and not is_finished(tmp_path, now)
    assert is_finished(tmp_path, other_now)


def test_dry_run_moves_nothing(tmp_path: Path) -> None:
    old = {"fallback": "schedule", "comfort_margin": 0.25}
    now, then = _job("clue"), _job("clue (old)", **old)
    _write(tmp_path, now, **old)
    assert relabel(tmp_path, [now, then], "clue", "clue (old)", dry_run=True) == [
        f"{now.key} -> {then.key}"
    ]
    assert (tmp_path / f"{now.key}.json").exists() and not (tmp_path / f"{then.key}.json").exists()
