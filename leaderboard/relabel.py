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
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
from collections.abc import Sequence
from pathlib import Path

from leaderboard.jobs import LOG_SUFFIX, read_record, record_world, settings_mismatch
from leaderboard.suite import Job, load_suite

__all__ = ["main", "relabel"]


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
        if dry_run:
            continue
        moved = {
            **record,
            "key": goal.key,
            "label": goal.label,
            "job": goal.spec(),
            "relabelled": {
                "from_key": job.key,
                "from_label": source,
                "at": dt.datetime.now(dt.UTC).isoformat(timespec="seconds"),
            },
        }
        tmp = new.with_name(f".{new.name}.tmp-{os.getpid()}")
        tmp.write_text(json.dumps(moved, indent=2) + "\n")
        os.replace(tmp, new)
        log = directory / f"{job.key}{LOG_SUFFIX}"
        if log.exists():
            os.replace(log, directory / f"{goal.key}{LOG_SUFFIX}")
        path.unlink()
    return lines


def main(argv: Sequence[str] | None = None) -> None:
    from leaderboard.runner import DEFAULT_OUT

    parser = argparse.ArgumentParser(
        prog="python -m leaderboard.relabel", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--suite", default="paper", help="Suite name or YAML (default: paper).")
    parser.add_argument("--out", default=str(DEFAULT_OUT), help="Results root.")
    parser.add_argument("--from", dest="source", required=True, help="Label the records have.")
    parser.add_argument("--to", dest="target", required=True, help="Label they move to.")
    parser.add_argument("--dry-run", action="store_true", help="Only say what would move.")
    args = parser.parse_args(argv)
    suite = load_suite(args.suite)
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
