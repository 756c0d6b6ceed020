"""leaderboard.relabel: finished results move to the entry that describes how they ran."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

from leaderboard.jobs import EPISODE_METRICS, FORMAT, LOG_SUFFIX, is_finished
from leaderboard.relabel import rekey, relabel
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


def test_rekey_moves_records_to_the_keys_pinned_options_give_even_into_an_occupied_key(
    tmp_path: Path,
) -> None:
    # Ran when η 0.05 was the default: the 0.05 job stated nothing, the 0.02 job stated it.
    old_05, old_02 = _job("clue t=0.05"), _job("clue t=0.02", temperature=0.02)
    _write(tmp_path, old_05, temperature=0.05)
    _write(tmp_path, old_02, temperature=0.02)
    # Now 0.02 is the default: the 0.05 job pins its value, the 0.02 job states nothing and
    # so has the key the 0.05 record still sits at.
    new_05, new_02 = _job("clue t=0.05", temperature=0.05), _job("clue t=0.02")
    assert new_02.key == old_05.key
    lines = rekey(tmp_path, [new_05, new_02], dry_run=False)
    assert sorted(lines) == sorted(
        [f"{old_05.key} -> {new_05.key}", f"{old_02.key} -> {new_02.key}"]
    )
    for job, eta in ((new_05, 0.05), (new_02, 0.02)):
        record = json.loads((tmp_path / f"{job.key}.json").read_text())
        assert record["label"] == job.label and record["job"] == job.spec()
        assert record["config"]["agent_config"]["temperature"] == eta
        assert (tmp_path / f"{job.key}{LOG_SUFFIX}").read_bytes() == b"log"
    assert not (tmp_path / f"{old_02.key}.json").exists()
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".")) == []
    assert rekey(tmp_path, [new_05, new_02]) == []  # in place now


def test_rekey_leaves_a_record_that_ran_with_other_settings(tmp_path: Path) -> None:
    old = _job("clue")
    _write(tmp_path, old, temperature=0.1)
    pinned = _job("clue", temperature=0.05)
    assert rekey(tmp_path, [pinned]) == []
    assert (tmp_path / f"{old.key}.json").exists()
