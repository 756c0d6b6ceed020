"""The world in the leaderboard: job keys, resume across worlds, stamping old job files."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

import envs
import envs.fingerprint as fp
from leaderboard.jobs import read_record
from leaderboard.runner import ignored_results, run_suite
from leaderboard.stamp_world import StampError, _tree, main, stamp_folder
from leaderboard.suite import Job, job_key, load_suite, select_jobs

ROOT = Path(__file__).resolve().parents[2]
PAPER = ROOT / "leaderboard" / "results" / "paper"
SIZING = "envs/buildings/site_sizing.toml"
CLEAN_REV = "7dc0a92ed61e00b1671524a1f9a1def16ca135be"  # the paper files' revision


def _git(*args: str) -> str:
    return subprocess.run(
        ["git", *args], cwd=ROOT, capture_output=True, text=True, check=False
    ).stdout.strip()


def _has(rev: str) -> bool:
    return bool(_git("rev-parse", "--verify", "--quiet", f"{rev}^{{commit}}"))


needs_history = pytest.mark.skipif(not _has(CLEAN_REV), reason="needs the repository's history")


def test_job_keys_differ_between_worlds(monkeypatch: pytest.MonkeyPatch) -> None:
    job = Job("episode", "default-schedule", "CLUE-5Zone-Pittsburgh-v0", "jan", 0)
    world = envs.world_fingerprint("Pittsburgh")
    assert job.world == world and job.key == job_key(job.spec(), world.digest)
    assert job.key.startswith("default-schedule__Pittsburgh__jan__s0__")
    assert job.key != job.key_in(None) != job.key_in("0" * 64)
    monkeypatch.setattr(fp, "KERNEL_VERSION", fp.KERNEL_VERSION + 1)
    assert job.world != world and job.key != job_key(job.spec(), world.digest)


def _legacy(record: dict) -> dict:
    """The record as written before World v1: no world, the spec-only key."""
    old = {k: v for k, v in record.items() if k != "world"}
    old["key"] = job_key(record["job"], None)
    return old


def test_resume_reruns_results_of_other_worlds_and_reuses_this_one(
    two_job_run, tmp_path: Path
) -> None:
    suite_path, results, _ = two_job_run
    suite = load_suite(str(suite_path))
    first, second = (read_record(results / "two" / f"{j.key}.json") for j in suite.jobs)
    folder = tmp_path / "two"
    folder.mkdir()
    stale = _legacy(first)  # written before World v1
    (folder / f"{stale['key']}.json").write_text(json.dumps(stale))
    other = {**second["world"], "digest": "f" * 64, "label": "world v1 · ffffffff"}
    moved = {**second, "world": other, "key": job_key(second["job"], other["digest"])}
    (folder / f"{moved['key']}.json").write_text(json.dumps(moved))
    assert ignored_results(folder, suite.jobs) == (
        ("record no world fingerprint (written before World v1)", 1),
        (f"are of world v1 · ffffffff, not of {suite.jobs[1].world.label}", 1),
    )
    summary = run_suite(suite, out=tmp_path, jobs=1, progress=False)
    assert (summary.skipped, summary.ok, summary.failed) == (0, 2, ())
    assert "resume ignored 2 finished results, their jobs run again" in summary.text()
    assert "1 record no world fingerprint" in summary.text()
    again = run_suite(suite, out=tmp_path, jobs=1, progress=False)
    assert (again.skipped, again.ok, again.ignored) == (2, 0, ())  # same world: reused


def test_a_file_at_the_key_with_another_world_is_not_finished(two_job_run, tmp_path) -> None:
    suite_path, results, _ = two_job_run
    suite = load_suite(str(suite_path))
    job = suite.jobs[0]
    record = read_record(results / "two" / f"{job.key}.json")
    folder = tmp_path / "two"
    folder.mkdir()
    record["world"] = {**record["world"], "digest": "e" * 64}
    (folder / f"{job.key}.json").write_text(json.dumps(record))
    # only that job (the other has no file at all): it runs again
    part = select_jobs(load_suite(str(suite_path)), (f"agent={job.agent}",))
    assert part.jobs == (job,)
    summary = run_suite(part, out=tmp_path, jobs=1, progress=False)
    assert (summary.skipped, summary.ok) == (0, 1) and summary.ignored[0][1] == 1


def test_syntax_trees_ignore_formatting_and_docstrings_only() -> None:
    base = _tree('def f(x):\n    """Doc."""\n    return x + 1\n')
    assert _tree("def f(x):  # a comment\n    return (x\n        + 1)\n") == base
    assert _tree('def f(x):\n    """Other doc."""\n    return x + 1\n') == base
    assert _tree("def f(x):\n    return x + 2\n") != base


def _paper_file(tmp_path: Path, agent: str = "clue", city: str = "Tucson") -> Path:
    """A copy of one committed paper job file, in the form it had before World v1."""
    # Any entry's file will do (relabelled ones included: their key and job were rewritten
    # together); the first by name, so that the test does not hang on one entry's label.
    path = sorted(PAPER.glob(f"{agent}__{city}__jan__s0__*.json"))[0]
    record = _legacy(json.loads(path.read_text()))
    record.pop("world_stamp", None)
    folder = tmp_path / "paper"
    folder.mkdir(exist_ok=True)
    target = folder / f"{record['key']}.json"
    target.write_text(json.dumps(record, indent=2))
    return target


@needs_history
def test_stamp_verifies_renames_and_writes_the_tables(tmp_path: Path, capsys) -> None:
    path = _paper_file(tmp_path)
    old = json.loads(path.read_text())
    old["git_revision"] = CLEAN_REV
    path.write_text(json.dumps(old))
    assert main([str(path.parent)]) == 0
    out = capsys.readouterr().out
    world = envs.world_fingerprint("Tucson")
    (new,) = [p for p in path.parent.glob("clue__*.json")]
    record = json.loads(new.read_text())
    assert not path.exists() and new.stem == record["key"] == job_key(old["job"], world.digest)
    assert record["world"] == world.to_dict() and record["world_stamp"]["old_key"] == old["key"]
    assert f"world files at {CLEAN_REV[:10]} = today's" in out and "1 job files stamped" in out
    md = (path.parent / "leaderboard.md").read_text()
    assert f"World: {world.label}" in md
    assert stamp_folder(path.parent) == ["0 job files verified"]  # stamped once


@needs_history
def test_stamp_refuses_a_revision_whose_world_files_differ(tmp_path: Path, capsys) -> None:
    sizing_added = _git("log", "--format=%H", "--diff-filter=A", "--", SIZING)
    before = _git("rev-parse", f"{sizing_added or CLEAN_REV}~1")
    path = _paper_file(tmp_path)
    record = json.loads(path.read_text())
    record["git_revision"] = before
    path.write_text(json.dumps(record))
    assert main([str(path.parent)]) == 1
    err = capsys.readouterr().err
    assert "refused, nothing written" in err and "it is of another world; rerun the job" in err
    assert "envs/buildings/site_sizing.toml" in err
    assert path.exists() and not (path.parent / "leaderboard.md").exists()


@needs_history
def test_stamp_refuses_dirty_and_unknown_revisions(tmp_path: Path) -> None:
    path = _paper_file(tmp_path, "default-schedule")
    record = json.loads(path.read_text())
    for revision, message in (
        (f"{CLEAN_REV}+dirty", r"uncommitted changes git does not hold.*--allow-dirty"),
        ("unknown", "records no git revision"),
        ("0" * 40, "is not in this repository"),
    ):
        path.write_text(json.dumps({**record, "git_revision": revision}))
        with pytest.raises(StampError, match=message):
            stamp_folder(path.parent, dry_run=True)
    path.write_text(json.dumps({**record, "git_revision": f"{CLEAN_REV}+dirty"}))
    (line, last) = stamp_folder(path.parent, allow_dirty=True, dry_run=True)
    assert "dirty run accepted (--allow-dirty)" in line and "dry run" in last


def test_stamp_needs_a_folder(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="no results folder"):
        stamp_folder(tmp_path / "nope")
    shutil.rmtree(tmp_path, ignore_errors=True)
