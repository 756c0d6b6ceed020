"""Run a suite's jobs on a local process pool or on Ray, resumably.

::

    from leaderboard.runner import run_suite
    from leaderboard.suite import load_suite

    summary = run_suite(load_suite("quick"), jobs=2)        # leaderboard/results/quick/
    print(summary.text()); raise SystemExit(summary.exit_code)

* **Resume.** A job whose ``<key>.json`` holds ``status: "ok"`` in the job's world is skipped
  (``resume=True``); failed jobs run again. Files are written atomically and named by the job's
  content hash, which covers the world's fingerprint, so killing the runner loses no finished
  job and a rerun makes no duplicate. A successful result of the same job from another world,
  or one that records no world (written before World v1), is treated as missing: the job runs
  again, and the summary says how many such files were ignored and why.
* **One runner per job.** A runner claims each job it runs with a lock file in the results
  folder (:mod:`leaderboard.locks`); a second runner on the same folder leaves the claimed
  jobs to the first and says so, and a killed runner's locks are taken over (its pid is gone).
  A local worker ends within a second of its runner's death, however the runner died, so no
  orphaned worker runs a dead runner's queue.
* **Failures.** A job that raises is recorded (``status: "failed"``, traceback) and the other
  jobs go on. A worker process that dies (e.g. out of memory) fails its job the same way.
* **Exit code** (:attr:`RunSummary.exit_code`): **1 only if every job of the suite failed**,
  i.e. after the run no job of the suite has a successful result (none ran successfully now
  and none was finished before); 0 otherwise, even when some jobs failed (the summary lists
  them; rerun to retry just those). A bad command line or suite file is exit code 2 (the CLI).
* **Local backend**: a ``spawn`` process pool of ``jobs`` workers. Each worker gets
  ``OMP/MKL/OPENBLAS_NUM_THREADS`` = ``max(1, cores // jobs)`` in its environment before it
  imports NumPy or torch, and sets ``torch.set_num_threads`` to the same, so the workers
  together never ask for more threads than there are cores. Workers write their own files.
* **Ray backend** (``pip install clue-gym[ray]``): one Ray task per job (one CPU, one torch
  thread each), at most ``jobs`` in flight, ``ray.init(address=ray_address or $RAY_ADDRESS)``
  (neither: a local Ray on this machine; an already initialised Ray is reused). Tasks return
  their outcome and the driver writes the files, so a cluster's workers need no shared disk,
  only clue-gym installed.
"""

from __future__ import annotations

import contextlib
import json
import multiprocessing
import os
import signal
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from leaderboard.estimate import CostModel, RunEstimate, format_seconds
from leaderboard.jobs import (
    FORMAT,
    JobOutcome,
    execute,
    is_finished,
    read_record,
    record_problem,
    record_world,
    settings_mismatch,
    store,
)
from leaderboard.locks import JobLocks
from leaderboard.suite import Job, Suite

__all__ = [
    "DEFAULT_OUT",
    "RunSummary",
    "available_cores",
    "estimate_suite",
    "execute_failed",
    "ignored_results",
    "run_suite",
    "left_out_text",
    "suite_records",
]

DEFAULT_OUT = Path("leaderboard/results")
"""Results root: suite ``S`` writes ``DEFAULT_OUT/S/``."""
_THREAD_VARS = (
    "OMP_NUM_THREADS",
    "MKL_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "NUMEXPR_NUM_THREADS",
    "VECLIB_MAXIMUM_THREADS",
)


@dataclass(frozen=True)
class RunSummary:
    """The outcome of :func:`run_suite`.

    Attributes:
        suite: the suite's name.
        directory: where its job files are.
        total: jobs in the suite.
        skipped: jobs already finished (resume).
        ok: jobs that ran and succeeded now.
        failed: ``(key, error)`` of jobs that ran and failed now.
        seconds: wall time of the run.
        job_seconds: ``(key, seconds)`` of the jobs that ran now, slowest first.
        ignored: ``(reason, count)``: successful results of pending jobs left aside because
            they are of another world or record none (:func:`ignored_results`).
        predicted_seconds: the wall time predicted at the start for the estimated jobs
            (:mod:`leaderboard.estimate`); None when no pending job could be estimated.
        elsewhere: unfinished jobs another live runner had claimed (:mod:`leaderboard.locks`),
            left to it.
        label_seconds: ``(label, jobs, seconds)`` of the jobs that ran now, by label, most
            time first: where the time went.
    """

    suite: str
    directory: Path
    total: int
    skipped: int
    ok: int
    failed: tuple[tuple[str, str], ...]
    seconds: float
    job_seconds: tuple[tuple[str, float], ...] = ()
    ignored: tuple[tuple[str, int], ...] = ()
    predicted_seconds: float | None = None
    elsewhere: int = 0
    label_seconds: tuple[tuple[str, int, float], ...] = ()

    @property
    def exit_code(self) -> int:
        """1 if every job of the suite failed (no successful result at all, and none left to
        another runner), else 0."""
        return 1 if self.total and self.ok + self.skipped + self.elsewhere == 0 else 0

    def text(self) -> str:
        """A few lines for the end of the run."""
        lines = [
            f"suite {self.suite}: {self.total} jobs, {self.skipped} already finished, "
            f"{self.ok} ran ok, {len(self.failed)} failed in {self.seconds:.0f} s"
            + (f", {self.elsewhere} left to another runner" if self.elsewhere else "")
            + f"; files in {self.directory}/"
        ]
        if self.ignored:
            lines.append(ignored_text(self.ignored))
        if self.predicted_seconds is not None:
            lines.append(
                f"  wall time predicted at the start: {format_seconds(self.predicted_seconds)} "
                f"(took {format_seconds(self.seconds)})"
            )
        if self.job_seconds:
            total = sum(t for _, t in self.job_seconds)
            slowest = ", ".join(f"{k} {t:.0f} s" for k, t in self.job_seconds[:3])
            lines.append(f"  job time {total:.0f} s in all; slowest: {slowest}")
        if self.label_seconds:
            share = sum(t for _, _, t in self.label_seconds) or 1.0
            where = ", ".join(
                f"{label} {format_seconds(t)} ({n} job{'s' * (n != 1)}, {100 * t / share:.0f} %)"
                for label, n, t in self.label_seconds
            )
            lines.append(f"  where the job time went: {where}")
        for key, error in self.failed:
            lines.append(f"  FAILED {key}: {error} (traceback in {key}.json)")
        return "\n".join(lines)


def available_cores() -> int:
    """CPU cores this process may use (the affinity mask where the OS has one)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # macOS, Windows
        return max(1, os.cpu_count() or 1)


def run_suite(
    suite: Suite,
    *,
    out: str | os.PathLike[str] = DEFAULT_OUT,
    jobs: int = 1,
    backend: Literal["local", "ray"] = "local",
    resume: bool = True,
    ray_address: str | None = None,
    progress: bool | None = None,
) -> RunSummary:
    """Run the suite's unfinished jobs; files go to ``out/<suite.name>/``.

    Args:
        suite: the loaded suite.
        out: the results root.
        jobs: local workers, or Ray tasks in flight (≥ 1).
        backend: ``"local"`` (process pool) or ``"ray"``.
        resume: skip jobs with a successful record; False reruns every job.
        ray_address: Ray cluster address; None reads ``RAY_ADDRESS``, else starts a local Ray.
        progress: tqdm bar over jobs (with ETA); None: the bar when stderr is a terminal, else
            one line per finished job on stdout; False: neither.

    Returns:
        The :class:`RunSummary` (its ``exit_code`` follows the rule in the module docstring).
    """
    if jobs < 1:
        raise ValueError(f"jobs must be >= 1, got {jobs}")
    directory = Path(out) / suite.name
    directory.mkdir(parents=True, exist_ok=True)
    _write_manifest(suite, directory)
    pending = [j for j in suite.jobs if not (resume and is_finished(directory, j))]
    ignored = ignored_results(directory, pending) if resume else ()
    if ignored and progress is not False:
        print(ignored_text(ignored), flush=True)
    locks = JobLocks(directory)
    with _terminate_as_exit():
        try:
            return _run_claimed(
                suite,
                out,
                directory,
                pending,
                locks,
                ignored,
                jobs,
                backend,
                resume,
                ray_address,
                progress,
            )
        finally:
            locks.release_all()


@contextlib.contextmanager
def _terminate_as_exit() -> Iterator[None]:
    """SIGTERM (``kill``, a scheduler's stop) ends the run as Ctrl-C does: as an exception, so
    the runner's ``finally`` drops its job locks and stops its workers, where the default
    action would end the process on the spot and leave its locks for the next run to judge
    stale. Only the main thread can set a handler; elsewhere this does nothing."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def stop(signum: int, frame: Any) -> None:
        raise SystemExit(128 + signum)

    previous = signal.signal(signal.SIGTERM, stop)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _run_claimed(
    suite: Suite,
    out: str | os.PathLike[str],
    directory: Path,
    unfinished: list[Job],
    locks: JobLocks,
    ignored: tuple[tuple[str, int], ...],
    jobs: int,
    backend: Literal["local", "ray"],
    resume: bool,
    ray_address: str | None,
    progress: bool | None,
) -> RunSummary:
    """:func:`run_suite` for the jobs this runner claims (:mod:`leaderboard.locks`)."""
    pending, elsewhere = [], []
    for job in unfinished:
        holder = locks.claim(job.key)
        if holder is not None:
            elsewhere.append(holder)
        elif resume and is_finished(directory, job):  # another runner finished it just now
            locks.release(job.key)
        else:
            pending.append(job)
    if elsewhere and progress is not False:
        holders = ", ".join(dict.fromkeys(elsewhere))
        print(
            f"  {len(elsewhere)} job{'s' * (len(elsewhere) != 1)} left to another runner on "
            f"this folder ({holders}): it is running them",
            flush=True,
        )
    workers = min(jobs, len(pending)) or 1
    estimate = RunEstimate(
        CostModel.from_folders(_record_folders(Path(out), directory)), pending, workers
    )
    if pending and progress is not False:
        print(estimate.text(), flush=True)
    t0 = time.perf_counter()
    bar = _bar(len(pending), suite.name, progress)
    ok, failed, times = 0, [], []
    by_label: dict[str, list[Any]] = {}

    def done(record: dict[str, Any]) -> None:
        nonlocal ok
        if record.get("seconds") is not None:
            times.append((record["key"], float(record["seconds"])))
            spent = by_label.setdefault(str(record.get("label") or record["key"]), [0, 0.0])
            spent[0] += 1
            spent[1] += float(record["seconds"])
        if record["status"] == "ok":
            ok += 1
        else:
            failed.append((record["key"], str(record.get("error"))))
        locks.release(record["key"])
        seconds = record.get("seconds")
        estimate.finished(record["key"], seconds)
        eta = _eta_text(estimate)
        _bar_status(bar, estimate, len(failed), refresh=False)
        bar.update(1)
        if bar.disable and progress is not False:  # no terminal: a line per job, not a bar
            took = f" in {seconds:.0f} s" if seconds is not None else ""
            left = f"; about {eta} left" if ok + len(failed) < len(pending) else ""
            print(
                f"[{ok + len(failed)}/{len(pending)}] {record['key']}: {record['status']}"
                f"{took}{left}",
                flush=True,
            )

    with bar, _refreshing(bar, lambda: _bar_status(bar, estimate, len(failed))):
        if pending:
            run = _run_local if backend == "local" else _run_ray
            run(pending, suite.name, directory, jobs, done, ray_address)
    return RunSummary(
        suite.name,
        directory,
        len(suite.jobs),
        len(suite.jobs) - len(unfinished),
        ok,
        tuple(failed),
        time.perf_counter() - t0,
        tuple(sorted(times, key=lambda item: -item[1])),
        ignored,
        estimate.work_seconds / workers if estimate.work_seconds > 0 else None,
        len(elsewhere),
        tuple(
            sorted(((k, int(n), float(t)) for k, (n, t) in by_label.items()), key=lambda i: -i[2])
        ),
    )


def estimate_suite(
    suite: Suite, *, out: str | os.PathLike[str] = DEFAULT_OUT, jobs: int = 1, resume: bool = True
) -> str:
    """The predicted work of the suite's jobs still to run, per label and in all (the lines
    ``clue-gym leaderboard --estimate`` prints); reads job files, writes nothing."""
    directory = Path(out) / suite.name
    pending = [
        j for j in suite.jobs if not (resume and directory.is_dir() and is_finished(directory, j))
    ]
    model = CostModel.from_folders(_record_folders(Path(out), directory))
    estimate = RunEstimate(model, pending, min(jobs, len(pending)) or 1)
    lines = []
    for label in dict.fromkeys(j.label for j in pending):
        group = [j for j in pending if j.label == label]
        seconds = [model.seconds(j) for j in group]
        known = [s for s in seconds if s is not None]
        each = f"{format_seconds(sum(known) / len(known))} each" if known else "no estimate"
        missing = len(group) - len(known)
        lines.append(
            f"  {label}: {len(group)} jobs, {sum(known) / 3600:.1f} worker-hours ({each}"
            + (f"; {missing} not estimated" if missing and known else "")
            + ")"
        )
    return "\n".join([*lines, estimate.text()])


def _record_folders(out: Path, directory: Path) -> list[Path]:
    """Where finished job files are read for the estimate: the run's folder, the other
    suites' folders under ``out``, and the committed results (when ``out`` is elsewhere)."""
    folders = [directory]
    for root in dict.fromkeys([out, DEFAULT_OUT]):
        if root.is_dir():
            folders += [p for p in sorted(root.iterdir()) if p.is_dir() and p != directory]
    return list(dict.fromkeys(folders))


def ignored_results(
    directory: str | os.PathLike[str], jobs: Sequence[Job]
) -> tuple[tuple[str, int], ...]:
    """Successful results in ``directory`` of ``jobs``' specs that resume does not reuse.

    A job file whose spec is one of ``jobs``' but whose world is not the job's (another
    fingerprint, or none: written before World v1) is of another world, and one that ran with
    other settings (:func:`leaderboard.jobs.settings_mismatch`: a default changed since) is
    stale: either way the job runs again.

    Returns:
        ``(reason, count)`` pairs, the most frequent first.
    """
    wanted = {_spec_text(job.spec()): job for job in jobs}
    reasons: dict[str, int] = {}
    for path in sorted(Path(directory).glob("*.json")):
        record = read_record(path)
        if record is None or record.get("status") != "ok" or not isinstance(record["job"], dict):
            continue
        job = wanted.get(_spec_text(record["job"]))
        if job is None:
            continue
        if record_problem(record) is not None:
            reason = "are malformed (`clue-gym report` names what is wrong)"
            reasons[reason] = reasons.get(reason, 0) + 1
            continue
        world, found = job.world, record_world(record)
        if found == world.digest:
            mismatch = settings_mismatch(record, job)
            if mismatch is not None:
                reason = "ran with other settings than the suite's today (a default changed)"
                reasons[reason] = reasons.get(reason, 0) + 1
            continue
        if found is None:
            reason = "record no world fingerprint (written before World v1)"
        else:
            label = (record.get("world") or {}).get("label") or found[:8]
            reason = f"are of {label}, not of {world.label}"
        reasons[reason] = reasons.get(reason, 0) + 1
    return tuple(sorted(reasons.items(), key=lambda item: -item[1]))


def ignored_text(ignored: Sequence[tuple[str, int]]) -> str:
    """One line: how many finished results resume ignored, and why."""
    total = sum(n for _, n in ignored)
    why = "; ".join(f"{n} {reason}" for reason, n in ignored)
    return (
        f"  resume ignored {total} finished result{'s' * (total != 1)}, their jobs run "
        f"again: {why} (stamp verified old files of another world with "
        f"`python -m leaderboard.stamp_world FOLDER`, or move them away)"
    )


def _spec_text(spec: dict[str, Any]) -> str:
    return json.dumps(spec, sort_keys=True)


def suite_records(
    suite: Suite, directory: str | os.PathLike[str], left_out: list[str] | None = None
) -> list[dict[str, Any]]:
    """The records of the suite's jobs found in ``directory``, in suite order, checked first.

    A malformed record (:func:`leaderboard.jobs.record_problem`) and one that ran with other
    settings than its job's today (:func:`leaderboard.jobs.settings_mismatch`) are left out,
    each appended to ``left_out`` (when given) as its key and why.
    """
    records = []
    for job in suite.jobs:
        record = read_record(Path(directory) / f"{job.key}.json")
        if record is None:
            continue
        problem = record_problem(record)
        mismatch = None if problem else settings_mismatch(record, job)
        if problem is None and mismatch is None:
            records.append(record)
        elif left_out is not None:
            why = f"malformed: {problem}" if problem else f"ran with other settings: {mismatch}"
            left_out.append(f"{job.key} ({why})")
    return records


def left_out_text(left_out: Sequence[str], suite: str) -> str:
    """One line: the results :func:`suite_records` left out of the tables, and why."""
    first = ", ".join(left_out[:2]) + (", ..." if len(left_out) > 2 else "")
    return (
        f"left out {len(left_out)} result{'s' * (len(left_out) != 1)} of the tables: {first}; "
        f"rerun them with `clue-gym leaderboard --suite {suite}` (it reruns malformed results "
        f"and those a changed default made stale), or move their files away"
    )


# --------------------------------------------------------------------------- local


def _run_local(
    pending: Sequence[Job],
    suite: str,
    directory: Path,
    jobs: int,
    done: Callable[[dict[str, Any]], None],
    ray_address: str | None,
) -> None:
    del ray_address
    workers = min(jobs, len(pending))
    threads = max(1, available_cores() // workers)
    context = multiprocessing.get_context("spawn")
    with _thread_env(threads):
        pool = ProcessPoolExecutor(
            max_workers=workers,
            mp_context=context,
            initializer=_init_worker,
            initargs=(threads, os.getpid()),
        )
        try:
            futures = {
                pool.submit(_execute_and_store, job, suite, str(directory)): job for job in pending
            }
            for future in as_completed(futures):
                try:
                    done(future.result())
                except Exception as error:  # the worker died: record it like a failure
                    done(_record_crash(futures[future], suite, directory, error))
        except BaseException:  # Ctrl-C or SIGTERM (_terminate_as_exit), wherever it lands
            _stop_workers(pool)
            raise
        pool.shutdown()


def _stop_workers(pool: ProcessPoolExecutor) -> None:
    """End a stopped run's workers now, the running jobs with them: waiting for the pool
    would wait for those jobs. Every worker this process started is ended, not only those
    the pool lists: a stop that lands while the pool starts a worker leaves that worker
    unlisted, waiting for work, and the interpreter's exit would join it for ever."""
    pool.shutdown(wait=False, cancel_futures=True)
    for process in multiprocessing.active_children():
        process.terminate()
    for process in multiprocessing.active_children():
        process.join(timeout=5)


def _init_worker(threads: int, runner_pid: int | None = None) -> None:
    """Worker start: the thread variables, before the job imports NumPy or torch, and a
    watch on the runner.

    torch takes its intra-op thread count from ``OMP_NUM_THREADS`` when it is imported, so
    the job's torch runs with ``threads`` threads (each record's ``torch_threads`` shows it);
    a process that already imported torch (a reused Ray worker) is set directly. A local
    worker ends within a second of its runner (``runner_pid``) dying, however it died
    (``kill -9`` included): a pool's workers otherwise outlive it and run its queue.
    """
    import sys
    import threading

    if runner_pid is not None:
        threading.Thread(target=_exit_with, args=(runner_pid,), daemon=True).start()

    for var in _THREAD_VARS:
        os.environ[var] = str(threads)
    torch = sys.modules.get("torch")
    if torch is not None:
        torch.set_num_threads(threads)


def _exit_with(runner_pid: int) -> None:
    """End this worker once its parent is no longer ``runner_pid`` (the runner died)."""
    while os.getppid() == runner_pid:
        time.sleep(1.0)
    os._exit(3)


def _execute_and_store(job: Job, suite: str, directory: str) -> dict[str, Any]:
    outcome = execute(job, suite)
    store(outcome, directory)
    return {k: outcome.record.get(k) for k in ("key", "label", "status", "error", "seconds")}


def _record_crash(job: Job, suite: str, directory: Path, error: BaseException) -> dict[str, Any]:
    outcome = execute_failed(job, suite, f"the worker running this job died: {error!r}")
    store(outcome, directory)
    return outcome.record


def execute_failed(job: Job, suite: str, message: str) -> JobOutcome:
    """A failed record for a job that could not report itself (its process died)."""
    from agents.provenance import git_revision

    return JobOutcome(
        {
            "format": FORMAT,
            "key": job.key,
            "suite": suite,
            "label": job.label,
            "sweep": {k: v for k, v in job.sweep},
            "job": job.spec(),
            "world": job.world.to_dict(),
            "status": "failed",
            "error": message,
            "traceback": None,
            "seconds": None,
            "git_revision": git_revision(),
        }
    )


@contextlib.contextmanager
def _thread_env(threads: int) -> Iterator[None]:
    """Set the thread variables in this process's environment (spawned workers inherit it)."""
    saved = {var: os.environ.get(var) for var in _THREAD_VARS}
    os.environ.update({var: str(threads) for var in _THREAD_VARS})
    try:
        yield
    finally:
        for var, value in saved.items():
            if value is None:
                os.environ.pop(var, None)
            else:
                os.environ[var] = value


# --------------------------------------------------------------------------- ray


def _ray_execute(job: Job, suite: str) -> JobOutcome:
    """The Ray task: one torch thread (Ray gives the task one CPU), then :func:`execute`."""
    _init_worker(1)
    return execute(job, suite)


def _run_ray(
    pending: Sequence[Job],
    suite: str,
    directory: Path,
    jobs: int,
    done: Callable[[dict[str, Any]], None],
    ray_address: str | None,
) -> None:
    try:
        import ray
    except ImportError:
        raise RuntimeError("the ray backend needs Ray: pip install 'clue-gym[ray]'") from None
    if not ray.is_initialized():
        ray.init(address=ray_address or os.environ.get("RAY_ADDRESS"), log_to_driver=False)
    task = ray.remote(num_cpus=1)(_ray_execute)
    queue = list(pending)
    running: dict[ray.ObjectRef, Job] = {}
    while queue or running:
        while queue and len(running) < jobs:
            job = queue.pop(0)
            running[task.remote(job, suite)] = job
        ready, _ = ray.wait(list(running), num_returns=1)
        for ref in ready:
            job = running.pop(ref)
            try:
                outcome = ray.get(ref)
            except Exception as error:  # the task's worker died
                outcome = execute_failed(job, suite, f"the Ray task died: {error!r}")
            store(outcome, directory)
            done(outcome.record)


# --------------------------------------------------------------------------- helpers


def _write_manifest(suite: Suite, directory: Path) -> None:
    """``suite.json``: the suite's source, description, ``--only`` criteria, the world of each
    env id and the job keys (with their specs) of this run."""
    manifest = {
        "name": suite.name,
        "description": suite.description,
        "source": str(suite.path),
        "only": list(suite.only),
        "worlds": {j.env_id: j.world.to_dict() for j in suite.jobs},
        "jobs": [
            {"key": j.key, "label": j.label, "sweep": dict(j.sweep), **j.spec()} for j in suite.jobs
        ],
    }
    tmp = directory / f".suite.json.tmp-{os.getpid()}"
    tmp.write_text(json.dumps(manifest, indent=2) + "\n")
    os.replace(tmp, directory / "suite.json")


def _eta_text(estimate: RunEstimate) -> str:
    left = estimate.remaining_at(time.monotonic())
    if left is None:
        return "unknown"
    return format_seconds(left) if left >= 1.0 else "overdue"  # running past the prediction


def _bar_status(bar: Any, estimate: RunEstimate, failed: int, refresh: bool = True) -> None:
    """The bar's postfix: jobs running, failed so far, and the ETA counting down."""
    bar.set_postfix(
        running=estimate.running(), failed=failed, eta=_eta_text(estimate), refresh=refresh
    )


@contextlib.contextmanager
def _refreshing(bar: Any, update: Callable[[], None], every: float = 1.0) -> Iterator[None]:
    """Call ``update`` every ``every`` seconds while the block runs (a visible bar only), so
    the ETA and the running jobs show from the first second, not from the first finished
    job."""
    if bar.disable:
        yield
        return
    stop = threading.Event()

    def loop() -> None:
        update()
        while not stop.wait(every):
            update()

    thread = threading.Thread(target=loop, daemon=True)
    thread.start()
    try:
        yield
    finally:
        stop.set()
        thread.join()


def _bar(total: int, desc: str, progress: bool | None) -> Any:
    import sys

    from tqdm.auto import tqdm

    disable = not sys.stderr.isatty() if progress is None else not progress
    # tqdm's own rate and remaining time are left out: the postfix carries the suite's ETA,
    # from its cost estimates, which tqdm's count of finished jobs cannot give early on
    return tqdm(
        total=total,
        desc=desc,
        unit="job",
        disable=disable,
        bar_format="{l_bar}{bar}| {n_fmt}/{total_fmt} [{elapsed}{postfix}]",
    )
