"""Move finished results to the suite entry that now describes how they ran.

``python -m leaderboard.relabel --suite paper --from clue --to "clue (schedule fallback)"``

When an agent's default changes, its earlier results ran with settings that are now a
different entry of the suite (the old values stated as options). Rather than rerun hours of
jobs, this moves each finished record of label ``--from`` to the job of label ``--to`` with the
same city, period and seed, after checking that the record ran with exactly that job's
settings (:func:`leaderboard.jobs.settings_mismatch`) in its world: the record's ``key``,
``label`` and ``job`` are rewritten, its metrics, config and provenance are kept as they are,
and a ``relabelled`` entry says from which key and when. A record that does not match is left
where it is, and the command says why. ``--dry-run`` only reports.

``python -m leaderboard.relabel --suite band_sample --rekey``

When a suite entry pins an option it ran with at its old default (so that it keeps its meaning
after the default changed), its job key changes with it: the key hashes the options the entry
states. ``--rekey`` moves each record of a job whose file is missing to that job's key, when the
record has the job's label, city, period and seed, ran in the job's world with exactly its
settings, and is not itself the file of another job of the suite.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from leaderboard.jobs import LOG_SUFFIX, read_record, record_world, settings_mismatch
from leaderboard.suite import Job, load_suite

__all__ = ["main", "rekey", "relabel"]


def _slot(job: Job) -> tuple[str, str, int]:
    return (job.env_id, job.period, job.seed)


def relabel(
    directory: Path, jobs: Sequence[Job], source: str, target: str, dry_run: bool = False
) -> list[str]:
    """Move the records of label ``source`` to the jobs of label ``target``; returns one line
    per record (moved, or why not)."""
    targets = {_slot(j): j for j in jobs if j.label == target and not j.sweep}
    lines = []
    for job in (j for j in jobs if j.label == source and not j.sweep):
        path = directory / f"{job.key}.json"
        record = read_record(path)
        if record is None or record.get("status") != "ok":
            continue
        goal = targets.get(_slot(job))
        if goal is None:
            lines.append(f"{job.key}: no {target!r} job for {_slot(job)}; left")
            continue
        if record_world(record) != goal.world.digest:
            lines.append(f"{job.key}: another world; left")
            continue
        mismatch = settings_mismatch(record, goal)
        if mismatch is not None:
            lines.append(f"{job.key}: not {target!r}'s settings ({mismatch}); left")
            continue
        new = directory / f"{goal.key}.json"
        if new.exists():
            lines.append(f"{job.key}: {goal.key}.json exists; left")
            continue
        lines.append(f"{job.key} -> {goal.key}")
        if not dry_run:
            _move(directory, path, record, goal)
    return lines


def _move(directory: Path, path: Path, record: dict[str, Any], goal: Job) -> None:
    """Rewrite ``record`` (read from ``path``) as ``goal``'s, with its log, and drop ``path``."""
    new = directory / f"{goal.key}.json"
    moved = {
        **record,
        "key": goal.key,
        "label": goal.label,
        "job": goal.spec(),
        "relabelled": {
            "from_key": record.get("key", path.stem),
            "from_label": record.get("label"),
            "at": dt.datetime.now(dt.UTC).isoformat(timespec="seconds"),
        },
    }
    tmp = new.with_name(f".{new.name}.tmp-{os.getpid()}")
    tmp.write_text(json.dumps(moved, indent=2) + "\n")
    os.replace(tmp, new)
    log = path.with_name(f"{path.stem}{LOG_SUFFIX}")
    if log.exists():
        os.replace(log, directory / f"{goal.key}{LOG_SUFFIX}")
    path.unlink()


def _identity(spec: dict[str, Any]) -> tuple[Any, ...]:
    """What a record must share with a job to be its result, options aside."""
    return tuple(spec.get(k) for k in ("kind", "agent", "env_id", "period", "seed", "episodes"))


def rekey(directory: Path, jobs: Sequence[Job], dry_run: bool = False) -> list[str]:
    """Move records to the keys their jobs have now (see the module docstring); returns one
    line per record moved.

    A record is in place when its file is the key of a job it belongs to (label, identity,
    world and settings). Any other record is loose: a default that changed can give a new
    job the key an old record still has, so a move may go to an occupied key, which is
    emptied first (every move is staged under a temporary name before any is written)."""
    by_key = {j.key: j for j in jobs}

    def belongs(record: dict[str, Any], job: Job) -> bool:
        spec = record.get("job") or {}
        return (
            record.get("label") == job.label
            and _identity(spec) == _identity(job.spec())
            and spec.get("faults") == job.spec().get("faults")
            and record_world(record) == job.world.digest
            and settings_mismatch(record, job) is None
        )

    loose, placed = [], set()
    for path in sorted(directory.glob("*.json")):
        record = read_record(path)
        if record is None or record.get("status") != "ok":
            continue
        job = by_key.get(path.stem)
        if job is not None and belongs(record, job):
            placed.add(path.stem)
        else:
            loose.append((path, record))
    moves = []
    for job in jobs:
        if job.key in placed:
            continue
        for item in loose:
            if belongs(item[1], job):
                moves.append((*item, job))
                placed.add(job.key)
                loose.remove(item)
                break
    lines = [f"{path.stem} -> {job.key}" for path, _, job in moves]
    if dry_run:
        return lines
    staged = []
    for path, record, job in moves:
        stage = path.with_name(f".rekey-{path.stem}.json")
        os.replace(path, stage)
        log = path.with_name(f"{path.stem}{LOG_SUFFIX}")
        if log.exists():
            os.replace(log, stage.with_name(f"{stage.stem}{LOG_SUFFIX}"))
        staged.append((stage, record, job))
    for stage, record, job in staged:
        _move(directory, stage, record, job)
    return lines


def main(argv: Sequence[str] | None = None) -> None:
    from leaderboard.runner import DEFAULT_OUT

    parser = argparse.ArgumentParser(
        prog="python -m leaderboard.relabel", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--suite", default="paper", help="Suite name or YAML (default: paper).")
    parser.add_argument("--out", default=str(DEFAULT_OUT), help="Results root.")
    parser.add_argument("--from", dest="source", help="Label the records have.")
    parser.add_argument("--to", dest="target", help="Label they move to.")
    parser.add_argument(
        "--rekey", action="store_true", help="Move records to their jobs' current keys."
    )
    parser.add_argument("--dry-run", action="store_true", help="Only say what would move.")
    args = parser.parse_args(argv)
    suite = load_suite(args.suite)
    if args.rekey:
        if args.source or args.target:
            parser.error("--rekey takes no --from/--to")
        lines = rekey(Path(args.out) / suite.name, suite.jobs, args.dry_run)
        print("\n".join(lines) or "nothing to move")
        print(f"{len(lines)} record(s) {'would move' if args.dry_run else 'moved'}")
        return
    if not (args.source and args.target):
        parser.error("give --from and --to (or --rekey)")
    labels = {j.label for j in suite.jobs}
    for label in (args.source, args.target):
        if label not in labels:
            parser.error(f"no label {label!r} in suite {suite.name}; labels: {sorted(labels)}")
    lines = relabel(Path(args.out) / suite.name, suite.jobs, args.source, args.target, args.dry_run)
    print("\n".join(lines) or "nothing to move")
    moved = sum("->" in line for line in lines)
    print(f"{moved} record(s) {'would move' if args.dry_run else 'moved'}")


if __name__ == "__main__":
    main()
