"""The runner: CLI end to end (local backend), Ray, resume after a kill, failures, exit codes."""

from __future__ import annotations

import gzip
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from leaderboard.jobs import FORMAT, LOG_SUFFIX
from leaderboard.runner import RunSummary, run_suite
from leaderboard.suite import load_suite

ROOT = Path(__file__).resolve().parents[2]
TWO_JOBS = "  - agent: default-schedule\n  - agent: sinergym-rbc\n"  # as conftest's two_job_run
BAD_CLUE = (
    "  - agent: clue\n"
    "    options: {days: 2, prior: /nonexistent/prior.pt, samples: 8, horizon: 2}\n"
)


def job_files(folder: Path) -> list[Path]:
    return sorted(p for p in folder.glob("*.json") if p.name != "suite.json")


def test_two_job_suite_through_the_cli(two_job_run) -> None:
    suite, results, stdout = two_job_run
    folder = results / "two"
    files = job_files(folder)
    assert [p.name.split("__")[0] for p in files] == ["default-schedule", "sinergym-rbc"]
    for path in files:
        record = json.loads(path.read_text())
        assert record["format"] == FORMAT and record["status"] == "ok"
        assert record["git_revision"] and record["job"]["seed"] == 0
        assert record["config"]["agent"] == record["job"]["agent"]  # the full run config
        assert record["metrics"]["n_steps"] == 96 and record["comparison"] is not None
        log = pd.read_csv(folder / f"{record['key']}{LOG_SUFFIX}")
        assert len(log) == 96
        assert {"timestamp", "zone_temperature_5", "decision_ms", "occupied_1"} <= set(log)
    assert not list(folder.glob(".*tmp*"))  # atomic writes leave no temporary file
    assert (folder / "leaderboard.csv").is_file() and "## Pittsburgh, 01-07:1" in stdout
    assert "2 ran ok, 0 failed" in stdout


def test_only_runs_the_selected_jobs_into_the_suite_folder(
    two_job_run, clue_gym_main, tmp_path: Path
) -> None:
    suite, _, _ = two_job_run
    code, out, err = clue_gym_main(
        "leaderboard",
        "--suite",
        str(suite),
        "--out",
        str(tmp_path),
        "--jobs",
        "1",
        "--only",
        "agent=sinergym-rbc",
    )
    assert code == 0, err
    assert "(1 selected by --only)" in out
    assert [p.name.split("__")[0] for p in job_files(tmp_path / "two")] == ["sinergym-rbc"]
    _, out, _ = clue_gym_main(
        "leaderboard", "--suite", str(suite), "--out", str(tmp_path), "--jobs", "1"
    )
    assert "1 already finished, 1 ran ok" in out
    code, _, err = clue_gym_main(
        "leaderboard", "--suite", str(suite), "--out", str(tmp_path), "--only", "agent=nobody"
    )
    assert code == 2 and "selects none of the 2 jobs" in err


def test_report_regenerates_tables_and_figures(two_job_run, clue_gym) -> None:
    suite, results, _ = two_job_run
    run = clue_gym("report", "--suite", str(suite), "--out", str(results))
    assert run.returncode == 0, run.stderr
    assert (results / "two" / "leaderboard.md").read_text().strip() in run.stdout  # printed
    assert "columns: reward:" in run.stdout  # with its legend
    figures = results / "two" / "figures"
    for name in ("fig10_violations", "fig11_energy", "fig13_trajectory", "fig14_decision_time"):
        assert (figures / f"{name}.png").stat().st_size > 1000
    assert not (figures / "fig12_knob_sweep.png").exists()  # no e* sweep in this suite


def test_resume_runs_only_the_missing_job(two_job_run, tmp_path: Path) -> None:
    suite_path, results, _ = two_job_run
    folder = tmp_path / "two"
    folder.mkdir()
    kept, _ = job_files(results / "two")  # "pre-write" one finished job
    (folder / kept.name).write_bytes(kept.read_bytes())
    before = (folder / kept.name).stat().st_mtime_ns
    summary = run_suite(load_suite(str(suite_path)), out=tmp_path, jobs=1, progress=False)
    assert (summary.skipped, summary.ok, summary.failed) == (1, 1, ())
    assert (folder / kept.name).stat().st_mtime_ns == before
    assert len(job_files(folder)) == 2
    again = run_suite(load_suite(str(suite_path)), out=tmp_path, jobs=1, progress=False)
    assert (again.skipped, again.ok) == (2, 0) and again.exit_code == 0


def test_killed_runner_loses_nothing_and_duplicates_nothing(make_suite, tmp_path: Path) -> None:
    suite = make_suite("kill", TWO_JOBS + "  - agent: default-schedule\n    seeds: [1]\n")
    out = tmp_path / "results"
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    process = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "clue_gym",
            "leaderboard",
            "--suite",
            str(suite),
            "--jobs",
            "1",
            "--out",
            str(out),
        ],
        cwd=ROOT,
        env=env,
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    folder = out / "kill"
    deadline = time.monotonic() + 90
    while not job_files(folder) and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.05)
    os.killpg(process.pid, signal.SIGKILL)  # the runner and its workers, mid-suite
    process.wait()
    finished = {p.name: p.stat().st_mtime_ns for p in job_files(folder)}
    assert finished, "no job finished before the kill"
    summary = run_suite(load_suite(str(suite)), out=out, jobs=1, progress=False)
    assert summary.skipped == len(finished) and summary.ok == 3 - len(finished)
    after = {p.name: p.stat().st_mtime_ns for p in job_files(folder)}
    assert len(after) == 3 and all(after[name] == t for name, t in finished.items())


def _runner(suite: Path, out: Path) -> subprocess.Popen[bytes]:
    """``clue-gym leaderboard --suite SUITE --jobs 1`` in its own session, output dropped."""
    return subprocess.Popen(
        [sys.executable, "-m", "clue_gym", "leaderboard", "--suite", str(suite), "--jobs", "1"]
        + ["--out", str(out)],
        cwd=ROOT,
        env={**os.environ, "OMP_NUM_THREADS": "1"},
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )


def _wait_for(condition, seconds: float) -> bool:
    deadline = time.monotonic() + seconds
    while not condition() and time.monotonic() < deadline:
        time.sleep(0.05)
    return bool(condition())


def _children(pid: int) -> list[int]:
    """The pids whose parent is ``pid`` (Linux's /proc)."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            found.append(int(stat.parent.name))
    return found


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    return True


THREE_JOBS = TWO_JOBS + "  - agent: default-schedule\n    seeds: [1]\n"
# a first job of a minute or more here (30 days of history to fine-tune on), then two short
LONG_FIRST = "  - agent: clue\n    options: {days: 30}\n" + TWO_JOBS


def _runner_with_a_worker(make_suite, tmp_path: Path, name: str, entries: str = THREE_JOBS):
    """A runner on a three-job suite, once it has claimed every job and started a worker:
    ``(suite path, results root, results folder, process)``."""
    suite, out = make_suite(name, entries), tmp_path / "results"
    process = _runner(suite, out)
    folder = out / name
    assert _wait_for(lambda: len(list(folder.glob(".*.lock"))) == 3, 90), "no job claimed"
    assert _wait_for(lambda: _children(process.pid), 60), "no worker started"
    return suite, out, folder, process


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads Linux's /proc")
@pytest.mark.parametrize("stop", [signal.SIGKILL, signal.SIGTERM], ids=["kill-9", "kill"])
def test_a_stopped_runners_workers_end_with_it_and_its_locks_are_dropped_or_recovered(
    make_suite, tmp_path: Path, stop: signal.Signals
) -> None:
    """``kill -9`` on the runner alone orphans its pool's worker: the worker ends within a
    second and the next run takes the stale locks over. ``kill`` (SIGTERM, as a scheduler
    stops a job) ends the run as Ctrl-C does: its workers stop, the running job with them
    (its first job runs for a minute or more: the runner must not wait for it), and its
    locks go."""
    entries = LONG_FIRST if stop == signal.SIGTERM else THREE_JOBS
    suite, out, folder, process = _runner_with_a_worker(
        make_suite, tmp_path, stop.name.lower(), entries
    )
    os.kill(process.pid, stop)
    assert process.wait(timeout=30) != 0
    assert _wait_for(lambda: not _group_alive(process.pid), 10), "a worker outlived its runner"
    if stop == signal.SIGTERM:
        assert not list(folder.glob(".*.lock")), "the terminated runner left its locks"
        assert not job_files(folder), "the running job finished: the runner waited for it"
        return
    assert list(folder.glob(".*.lock")), "the killed runner's locks are left behind"
    summary = run_suite(load_suite(str(suite)), out=out, jobs=1, progress=False)
    assert summary.ok + summary.skipped == 3 and summary.elsewhere == 0  # stale: taken over
    assert not list(folder.glob(".*.lock")) and len(job_files(folder)) == 3


STOP_WHILE_A_WORKER_STARTS = """
import multiprocessing.context, sys, time
from leaderboard.runner import run_suite
from leaderboard.suite import load_suite

start = multiprocessing.context.SpawnProcess.start


def start_then_stop(process):
    start(process)
    time.sleep(5)  # the worker is up and waits for work; the pool has not listed it yet
    raise KeyboardInterrupt


if __name__ == "__main__":
    multiprocessing.context.SpawnProcess.start = start_then_stop
    run_suite(load_suite(sys.argv[1]), out=sys.argv[2], jobs=1, progress=False)
"""


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads Linux's /proc")
def test_a_stop_while_a_worker_starts_ends_that_worker_too(make_suite, tmp_path: Path) -> None:
    """Ctrl-C or ``kill`` can land after the pool started a worker and before it listed it
    (the first CI run of the SIGTERM test above hit it): that worker ends with the runner,
    where the interpreter's exit used to wait on it for ever."""
    script = tmp_path / "stop_while_a_worker_starts.py"
    script.write_text(STOP_WHILE_A_WORKER_STARTS)
    suite, out = make_suite("starting", THREE_JOBS), tmp_path / "results"
    process = subprocess.Popen(
        [sys.executable, str(script), str(suite), str(out)],
        cwd=ROOT,
        env={**os.environ, "OMP_NUM_THREADS": "1", "PYTHONPATH": str(ROOT)},
        start_new_session=True,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        assert process.wait(timeout=60) != 0
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
    assert _wait_for(lambda: not _group_alive(process.pid), 10), "a worker outlived its runner"
    assert not list((out / "starting").glob(".*.lock")) and not job_files(out / "starting")


def test_two_runners_on_one_folder_run_each_job_once(make_suite, tmp_path: Path) -> None:
    suite, out = make_suite("twice", THREE_JOBS), tmp_path / "results"
    first = _runner(suite, out)
    folder = out / "twice"
    try:
        assert _wait_for(lambda: len(list(folder.glob(".*.lock"))) == 3, 90), "no job claimed"
        second = run_suite(load_suite(str(suite)), out=out, jobs=1, progress=False)
        assert second.ok == 0 and second.elsewhere + second.skipped == 3
        assert second.exit_code == 0 and "left to another runner" in second.text()
        assert first.wait(timeout=300) == 0
    finally:
        if first.poll() is None:
            os.killpg(first.pid, signal.SIGKILL)
    records = [json.loads(p.read_text()) for p in job_files(folder)]
    assert len(records) == 3 and all(r["status"] == "ok" for r in records)
    assert not list(folder.glob(".*.lock"))


def test_failing_job_is_recorded_and_others_continue(make_suite, tmp_path: Path) -> None:
    suite = load_suite(str(make_suite("mixed", "  - agent: default-schedule\n" + BAD_CLUE)))
    summary = run_suite(suite, out=tmp_path, jobs=2, progress=False)
    assert summary.ok == 1 and len(summary.failed) == 1 and summary.exit_code == 0
    key, error = summary.failed[0]
    record = json.loads((tmp_path / "mixed" / f"{key}.json").read_text())
    assert record["status"] == "failed" and "no kernel prior at /nonexistent" in record["error"]
    assert "Traceback" in record["traceback"] and "FAILED" in summary.text()


def test_exit_code_is_nonzero_only_if_every_job_failed(make_suite, clue_gym_main) -> None:
    suite = make_suite("allbad", BAD_CLUE)
    code, out, err = clue_gym_main(
        "leaderboard", "--suite", str(suite), "--out", str(suite.parent / "r")
    )
    assert code == 1, out + err
    assert "1 failed" in out
    rule = [
        RunSummary("s", Path("."), total, skipped, ok, failed, 0.0).exit_code
        for total, skipped, ok, failed in [
            (2, 0, 0, (("a", ""), ("b", ""))),
            (2, 0, 1, (("a", ""),)),
            (2, 1, 0, (("a", ""),)),
            (2, 2, 0, ()),
            (0, 0, 0, ()),
        ]
    ]
    assert rule == [1, 0, 0, 0, 0]


def test_bad_suite_is_a_usage_error(make_suite, clue_gym_main) -> None:
    code, _, err = clue_gym_main(
        "leaderboard", "--suite", str(make_suite("typo", "  - agnt: clue\n"))
    )
    assert code == 2 and "did you mean 'agent'?" in err


def test_two_job_suite_on_a_local_ray(two_job_run, tmp_path: Path) -> None:
    ray = pytest.importorskip("ray")
    suite_path, results, _ = two_job_run
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        summary = run_suite(
            load_suite(str(suite_path)), out=tmp_path, jobs=2, backend="ray", progress=False
        )
    finally:
        ray.shutdown()
    assert (summary.ok, summary.failed) == (2, ())
    for local in job_files(results / "two"):
        remote = json.loads((tmp_path / "two" / local.name).read_text())
        expected = json.loads(local.read_text())["metrics"]
        same = [k for k in expected if not k.startswith("decision_ms")]  # times differ
        assert {k: remote["metrics"][k] for k in same} == {k: expected[k] for k in same}
        with gzip.open(tmp_path / "two" / f"{remote['key']}{LOG_SUFFIX}") as handle:
            assert len(pd.read_csv(handle)) == 96


def test_the_summary_says_where_the_job_time_went(make_suite, tmp_path) -> None:
    suite = load_suite(make_suite("where", THREE_JOBS))
    summary = run_suite(suite, out=tmp_path, jobs=1, progress=False)
    labels = {label: n for label, n, _ in summary.label_seconds}
    assert labels == {j.label: sum(k.label == j.label for k in suite.jobs) for j in suite.jobs}
    assert "where the job time went: " in summary.text()
    assert all(t > 0 for _, _, t in summary.label_seconds)


def test_the_suites_figures_list_picks_and_orders_the_bars(two_job_run, monkeypatch) -> None:
    from leaderboard import figures, report
    from leaderboard.runner import suite_records

    suite_path, results, _ = two_job_run
    records = suite_records(load_suite(str(suite_path)), results / "two")
    shown: list[list[str]] = []

    def capture(frame, *args, **kwargs):
        shown.append(list(dict.fromkeys(frame["label"])))

    monkeypatch.setattr(figures, "per_city_bars", capture)
    out = results / "two-figures"
    out.mkdir()
    report._figures(records, out)
    report._figures(records, out, ("sinergym-rbc",))
    report._figures(records, out, ("sinergym-rbc", "default-schedule"))
    assert shown[0:2] == [["default-schedule", "sinergym-rbc"]] * 2  # all, the file's order
    assert shown[2:4] == [["sinergym-rbc"]] * 2
    assert shown[4:6] == [["sinergym-rbc", "default-schedule"]] * 2
