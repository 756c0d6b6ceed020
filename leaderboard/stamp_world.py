"""Stamp job files written before World v1 with their world, once git shows it is today's.

Usage::

    python -m leaderboard.stamp_world leaderboard/results/paper [--allow-dirty]
        [--replay AGENT,...] [--dry-run]

A job file written before World v1 records its git revision but no world. For each such file
(``status: "ok"``) this command checks, and refuses the whole folder if any check fails:

1. **World files.** ``git show REV:PATH`` of every world-defining file (the building data file
   with its ``[calibration]``, the site sizing table, the city's shipped weather) hashes to
   what the file hashes to today, i.e. :func:`envs.world_fingerprint` of the job's city equals
   the fingerprint of those files at ``REV``.
2. **Kernel.** The ``envs`` package's Python code at ``REV`` is the code that recorded the
   golden trajectories (the commit recorded in ``tests/envs/data/golden_trajectories.npz``) up to
   formatting, comments and docstrings (their syntax trees are compared); the golden test
   (``tests/envs/test_golden.py``) holds today's kernel to those trajectories bit for bit, so
   :data:`envs.fingerprint.KERNEL_VERSION` applies.
3. **Uncommitted changes.** A revision recorded as ``REV+dirty`` ran with changes git does not
   hold. It is refused unless ``--allow-dirty``; then every world file must also be unchanged
   in every commit since ``REV`` (an uncommitted world edit would have had to be thrown away
   unrecorded), and ``--replay AGENT,...`` reruns those agents' dirty jobs on today's world
   (deterministic agents, such as ``default-schedule``) and requires the same metrics
   (decision times aside).

Then each file gets ``world`` (today's fingerprint) and ``world_stamp`` (what was verified,
at which revision), is renamed to its World v1 key (the key covers the world; a log beside it
is renamed too), ``suite.json`` gets the new keys and the worlds, and ``leaderboard.csv`` and
``leaderboard.md`` are regenerated. Exit code 1 and nothing written when a check fails.
"""

from __future__ import annotations

import argparse
import ast
import hashlib
import io
import json
import os
import subprocess
import sys
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

from envs.building import DEFAULT_BUILDING
from envs.fingerprint import city_weather_file, world_fingerprint, world_from_hashes
from envs.sizing import SITE_SIZING
from leaderboard.jobs import LOG_SUFFIX, read_record, record_world
from leaderboard.suite import job_key

__all__ = ["StampError", "main", "stamp_folder", "world_at"]

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = "tests/envs/data/golden_trajectories.npz"
GOLDEN_RECORDED_AT = "meta/recorded_at"  # the key tests/envs/golden.py writes
_IGNORED_METRICS = ("decision_ms_mean", "decision_ms_median", "decision_ms_p95")
"""Metrics a replay may change: wall-clock times."""


class StampError(ValueError):
    """A job file whose world cannot be verified; the message names the file and the check."""


@dataclass(frozen=True)
class Stamp:
    """A verified job file: its path, record, new key and the lines saying what was checked."""

    path: Path
    record: dict[str, Any]
    new_key: str
    notes: tuple[str, ...]


def _git(*args: str) -> bytes:
    run = subprocess.run(["git", *args], cwd=ROOT, capture_output=True, timeout=60, check=False)
    if run.returncode != 0:
        raise StampError(f"git {' '.join(args)} failed: {run.stderr.decode().strip()}")
    return run.stdout


def _relative(path: Path) -> str:
    return path.resolve().relative_to(ROOT).as_posix()


def world_files(city: str) -> dict[str, str]:
    """``{part: repository path}`` of the files that define the world of a shipped city."""
    return {
        "building": _relative(DEFAULT_BUILDING),
        "sizing": _relative(SITE_SIZING),
        "weather": _relative(city_weather_file(city)),
    }


@cache
def _blob_sha256(rev: str, path: str) -> str:
    """sha256 of ``path`` as committed at ``rev``; ``"absent"`` where it did not exist."""
    listed = _git("ls-tree", "--name-only", rev, "--", path).decode().split()
    if path not in listed:
        return "absent"
    return hashlib.sha256(_git("show", f"{rev}:{path}")).hexdigest()


def world_at(rev: str, city: str) -> str:
    """The world digest of ``city`` from the world files as committed at ``rev`` (today's
    versions: the kernel is checked apart, see the module docstring)."""
    files = world_files(city)
    return world_from_hashes(
        *(_blob_sha256(rev, files[p]) for p in ("building", "sizing", "weather"))
    ).digest


@cache
def _code(rev: str) -> dict[str, str]:
    """``{path: syntax tree without docstrings}`` of the ``envs`` package's Python at ``rev``."""
    names = _git("ls-tree", "-r", "--name-only", rev, "--", "envs").decode().split()
    return {
        name: _tree(_git("show", f"{rev}:{name}").decode())
        for name in names
        if name.endswith(".py")
    }


def _tree(source: str) -> str:
    tree = ast.parse(source)
    for node in ast.walk(tree):
        body = getattr(node, "body", None)
        if (
            isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef)
            and body
            and isinstance(body[0], ast.Expr)
            and isinstance(body[0].value, ast.Constant)
            and isinstance(body[0].value.value, str)
        ):
            node.body = body[1:] or [ast.Pass()]
    return ast.dump(tree, include_attributes=False)


@cache
def golden_revision() -> str:
    """The commit whose code recorded the golden trajectories (the file's ``meta/recorded_at``:
    the file may be committed later than the code that wrote it)."""
    import numpy as np

    blob = _git("show", f"HEAD:{GOLDEN}")
    with np.load(io.BytesIO(blob), allow_pickle=False) as data:
        if GOLDEN_RECORDED_AT not in data.files:
            raise StampError(
                f"{GOLDEN} records no {GOLDEN_RECORDED_AT}; the kernel cannot be checked"
            )
        rev = str(data[GOLDEN_RECORDED_AT])
    _git("cat-file", "-e", f"{rev}^{{commit}}")
    return rev


def _check(path: Path, record: dict[str, Any], allow_dirty: bool) -> Stamp:
    from clue_gym.registration import CITY_OF_ID

    name = path.name
    recorded = str(record.get("git_revision") or "unknown")
    rev, dirty = recorded.removesuffix("+dirty"), recorded.endswith("+dirty")
    if rev == "unknown":
        raise StampError(f"{name}: records no git revision; rerun the job")
    if dirty and not allow_dirty:
        raise StampError(
            f"{name}: ran at {recorded} (uncommitted changes git does not hold); rerun the job, "
            "or pass --allow-dirty (and --replay for deterministic agents) to accept it"
        )
    try:
        _git("cat-file", "-e", f"{rev}^{{commit}}")
    except StampError:
        raise StampError(
            f"{name}: revision {rev} is not in this repository; rerun the job"
        ) from None
    spec = record["job"]
    city = CITY_OF_ID.get(spec.get("env_id", ""))
    if city is None:
        raise StampError(f"{name}: env id {spec.get('env_id')!r} is not registered")
    today = world_fingerprint(city)
    files = world_files(city)
    if world_at(rev, city) != today.digest:
        changed = [
            path
            for part, path in files.items()
            if _blob_sha256(rev, path) != getattr(today, f"{part}_sha256")
        ]
        raise StampError(
            f"{name}: at {rev[:10]} {', '.join(changed)} differ from today's: it is of another "
            "world; rerun the job (or move the file away)"
        )
    golden = golden_revision()
    old, new = _code(rev), _code(golden)
    differ = sorted(p for p in set(old) | set(new) if old.get(p) != new.get(p))
    if differ:
        raise StampError(
            f"{name}: the envs code at {rev[:10]} is not the code of the golden trajectories "
            f"({golden[:10]}): {', '.join(differ[:4])} differ; rerun the job"
        )
    notes = [
        f"world files at {rev[:10]} = today's ({', '.join(files.values())})",
        f"envs code at {rev[:10]} = golden trajectories' ({golden[:10]}) but for formatting "
        "and docstrings",
    ]
    if dirty:
        changed = _git("log", "--format=%h", f"{rev}..HEAD", "--", *files.values()).decode().split()
        if changed:
            raise StampError(
                f"{name}: ran at {recorded}, and the world files changed since "
                f"({', '.join(changed)}); rerun the job"
            )
        notes.append(
            "dirty run accepted (--allow-dirty): world files unchanged in every commit since "
            f"{rev[:10]}"
        )
    if record_world(record) is not None and record_world(record) != today.digest:
        raise StampError(f"{name}: already records another world {record['world'].get('label')}")
    return Stamp(path, record, job_key(spec, today.digest), tuple(notes))


def _replay(stamp: Stamp) -> str:
    """Rerun an episode job and compare its metrics with the file's."""
    from leaderboard.jobs import execute
    from leaderboard.suite import Job

    spec = stamp.record["job"]
    job = Job(
        spec["kind"],
        spec["agent"],
        spec["env_id"],
        spec["period"],
        int(spec["seed"]),
        tuple(sorted(spec["options"].items())),
        episodes=int(spec["episodes"]),
        baseline=bool(spec["baseline"]),
        tolerance=float(spec["tolerance"]),
    )
    if job.key != stamp.new_key:
        raise StampError(f"{stamp.path.name}: cannot rebuild its job from the file's spec")
    fresh = execute(job).record
    if fresh["status"] != "ok":
        raise StampError(f"{stamp.path.name}: the replay failed: {fresh['error']}")
    for part in ("metrics", "baseline", "comparison"):
        old, new = stamp.record.get(part) or {}, fresh.get(part) or {}
        bad = sorted(
            k for k in set(old) | set(new) if k not in _IGNORED_METRICS and old.get(k) != new.get(k)
        )
        if bad:
            raise StampError(
                f"{stamp.path.name}: the replay on today's world gives other {part} "
                f"({', '.join(bad[:4])}); rerun the job"
            )
    return "replayed on today's world: the same metrics (decision times aside)"


def stamp_folder(
    folder: str | os.PathLike[str],
    *,
    allow_dirty: bool = False,
    replay: tuple[str, ...] = (),
    dry_run: bool = False,
) -> list[str]:
    """Verify and stamp every unstamped job file of ``folder`` (see the module docstring).

    Returns:
        The report lines.

    Raises:
        StampError: a file whose world cannot be verified (nothing is written then).
        FileNotFoundError: ``folder`` is not a folder.
    """
    directory = Path(folder)
    if not directory.is_dir():
        raise FileNotFoundError(f"no results folder {directory}")
    stamps, refused, head = [], [], _git("rev-parse", "HEAD").decode().strip()
    for path in sorted(directory.glob("*.json")):
        record = read_record(path)
        if record is None or record.get("status") != "ok" or record_world(record) is not None:
            continue
        try:
            stamp = _check(path, record, allow_dirty)
            dirty = str(record.get("git_revision")).endswith("+dirty")
            if dirty and record.get("job", {}).get("agent") in replay:
                notes = (*stamp.notes, _replay(stamp))
                stamp = Stamp(stamp.path, stamp.record, stamp.new_key, notes)
        except StampError as error:
            refused.append(str(error))
            continue
        stamps.append(stamp)
    if refused:
        more = f"; and {len(refused) - 3} more" if len(refused) > 3 else ""
        raise StampError(f"{len(refused)} job files refused: " + "; ".join(refused[:3]) + more)
    lines = [f"{s.path.name} -> {s.new_key}.json: " + "; ".join(s.notes) for s in stamps]
    if dry_run or not stamps:
        return lines + [
            f"{len(stamps)} job files verified{' (dry run: nothing written)' * dry_run}"
        ]
    renamed = {}
    for s in stamps:
        city_world = world_fingerprint(_city(s.record))
        record = {
            **s.record,
            "key": s.new_key,
            "world": city_world.to_dict(),
            "world_stamp": {
                "command": "python -m leaderboard.stamp_world",
                "at_revision": head,
                "verified": list(s.notes),
                "old_key": s.record["key"],
            },
        }
        target = directory / f"{s.new_key}.json"
        target.write_text(json.dumps(record, indent=2, allow_nan=False) + "\n")
        if target != s.path:
            s.path.unlink()
        log = directory / f"{s.record['key']}{LOG_SUFFIX}"
        if log.is_file():
            log.rename(directory / f"{s.new_key}{LOG_SUFFIX}")
        renamed[s.record["key"]] = s.new_key
    lines.append(_restamp_manifest(directory, renamed))
    lines.append(_rewrite_tables(directory))
    lines.append(f"{len(stamps)} job files stamped and renamed")
    return lines


def _city(record: dict[str, Any]) -> str:
    from clue_gym.registration import CITY_OF_ID

    return CITY_OF_ID[record["job"]["env_id"]]


def _restamp_manifest(directory: Path, renamed: dict[str, str]) -> str:
    path = directory / "suite.json"
    if not path.is_file():
        return "no suite.json to update"
    manifest = json.loads(path.read_text())
    jobs = manifest.get("jobs", [])
    for job in jobs:
        job["key"] = renamed.get(job["key"], job["key"])
    from clue_gym.registration import CITY_OF_ID

    worlds = {j["env_id"]: world_fingerprint(CITY_OF_ID[j["env_id"]]).to_dict() for j in jobs}
    out = {k: v for k, v in manifest.items() if k != "jobs"} | {"worlds": worlds, "jobs": jobs}
    path.write_text(json.dumps(out, indent=2) + "\n")
    return (
        f"suite.json: {sum(j['key'] in renamed.values() for j in jobs)} keys renamed, worlds added"
    )


def _rewrite_tables(directory: Path) -> str:
    """``leaderboard.csv`` and ``.md`` as ``clue-gym report`` writes them: the suite's records
    in the suite's order (the shipped suite of the folder's name; else every job file)."""
    from leaderboard.aggregate import write_tables
    from leaderboard.runner import suite_records
    from leaderboard.suite import SuiteError, load_suite

    manifest_path = directory / "suite.json"
    manifest = json.loads(manifest_path.read_text()) if manifest_path.is_file() else {}
    name = str(manifest.get("name", directory.name))
    try:
        records = suite_records(load_suite(name), directory)
    except SuiteError:
        paths = sorted(p for p in directory.glob("*.json") if p.name != "suite.json")
        records = [r for p in paths if (r := read_record(p)) is not None]
    _, _, written = write_tables(records, directory, f"Leaderboard: suite {name}")
    return f"wrote {written['csv']} and {written['md']} ({len(records)} job files)"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folder", type=Path, help="a suite's results folder")
    p.add_argument("--allow-dirty", action="store_true", help="accept REV+dirty runs (see above)")
    p.add_argument("--replay", default="", help="AGENT,...: rerun their dirty jobs, compare")
    p.add_argument("--dry-run", action="store_true", help="verify only; write nothing")
    args = p.parse_args(argv)
    replay = tuple(a.strip() for a in args.replay.split(",") if a.strip())
    try:
        lines = stamp_folder(
            args.folder, allow_dirty=args.allow_dirty, replay=replay, dry_run=args.dry_run
        )
    except (StampError, FileNotFoundError) as error:
        print(f"stamp_world: refused, nothing written: {error}", file=sys.stderr)
        return 1
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
