"""Run one leaderboard job and write its files: ``<key>.json`` and ``<key>.log.csv.gz``.

:func:`execute` runs a :class:`~leaderboard.suite.Job` and never raises for the job's own
errors: a job that raises becomes a record with ``status: "failed"`` and its traceback.
:func:`store` writes the files, each atomically (a temporary file in the same folder, then
:func:`os.replace`), the log first and the JSON last: a JSON file exists only once its job
has finished, so a killed runner loses no finished job and leaves no half-written one.

The JSON record (format :data:`FORMAT`) holds the job's spec and label, ``status``, the
``world`` it ran on (:meth:`envs.fingerprint.WorldFingerprint.to_dict`; its digest is part of
the key), the full resolved config (for episodes the harness's run config, which names every
agent field), the git revision, version, host, torch threads, start and end time and, by kind:

* ``episode``: ``metrics``, ``baseline`` and ``comparison`` (:mod:`clue_gym.metrics`);
* ``uncertainty``: ``table``, the rows of :func:`agents.uncertainty_comparison.uncertainty_runs`
  for the job's seed (one per model);
* ``threshold``: ``table``, the rows of ``CLUEAgent.threshold_table()`` (one per e*), and the
  agent's ``epsilon`` per zone.
"""

from __future__ import annotations

import dataclasses
import datetime as dt
import gzip
import io
import json
import math
import os
import platform
import re
import time
import traceback
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from agents.planning.mppi import PlannerFields
from leaderboard.suite import Job

__all__ = [
    "FORMAT",
    "JobOutcome",
    "execute",
    "is_finished",
    "settings_mismatch",
    "read_record",
    "record_world",
    "store",
]

FORMAT = "clue-gym/leaderboard-job/1"
LOG_SUFFIX = ".log.csv.gz"
_LOG_COLUMNS = re.compile(
    r"^(episode|step|timestamp|reward|energy_kwh|power_w|outdoor_temperature|comfort_low|"
    r"comfort_high|decision_ms|decision_fallback|decision_fallback_reason|decision_e_star|"
    r"decision_dataset_points|decision_learn_ms|clipped_actions|setpoint_conflicts|"
    r"(zone_temperature|heating_setpoint|cooling_setpoint|occupied|comfort_violation|"
    r"decision_predicted_temperature|decision_predicted_sigma|decision_flagged|"
    r"decision_distrusted)_\d+)$"
)
"""The per-step columns kept: enough for the figures and to recompute every metric (the
flag's quality and the fallback reasons included, :mod:`clue_gym.metrics`), with the
predicted σ, the online dataset's size and the distrusted zones where the agent reports them."""


@dataclass(frozen=True)
class JobOutcome:
    """What a job produced: its JSON record and, for episodes, the gzipped compact log."""

    record: dict[str, Any]
    log_csv_gz: bytes | None = None


def execute(job: Job, suite: str = "") -> JobOutcome:
    """Run ``job``; its errors are caught and recorded (``status: "failed"``, traceback).

    Args:
        job: the job.
        suite: the suite's name, recorded in the file.
    """
    from agents.provenance import git_revision
    from clue_gym.results import package_version

    started, t0 = _now(), time.perf_counter()
    world = job.world.to_dict()
    payload: dict[str, Any] = {}
    log: bytes | None = None
    try:
        payload, log = _RUNNERS[job.kind](job)
        status, error, trace = "ok", None, None
    except (Exception, SystemExit) as exc:  # a failing job is data, not a runner crash
        status, error, trace = "failed", f"{type(exc).__name__}: {exc}", traceback.format_exc()
    record = {
        "format": FORMAT,
        "key": job.key,
        "suite": suite,
        "label": job.label,
        "sweep": {k: v for k, v in job.sweep},
        "job": job.spec(),
        "world": world,
        "status": status,
        "error": error,
        "traceback": trace,
        "seconds": time.perf_counter() - t0,
        "started": started,
        "finished": _now(),
        "git_revision": git_revision(),
        "clue_gym_version": package_version(),
        "host": platform.node(),
        "torch_threads": _torch_threads(),
        **payload,
    }
    return JobOutcome(_finite(record), log)


def store(outcome: JobOutcome, directory: str | os.PathLike[str]) -> Path:
    """Write the outcome's files into ``directory`` (log first, JSON last; each atomic).

    Returns:
        The JSON path.
    """
    folder = Path(directory)
    folder.mkdir(parents=True, exist_ok=True)
    key = outcome.record["key"]
    if outcome.log_csv_gz is not None:
        _atomic_write(folder / f"{key}{LOG_SUFFIX}", outcome.log_csv_gz)
    text = json.dumps(outcome.record, indent=2, allow_nan=False) + "\n"
    path = folder / f"{key}.json"
    _atomic_write(path, text.encode())
    return path


def read_record(path: str | os.PathLike[str]) -> dict[str, Any] | None:
    """A job file's record, or None if it is not a leaderboard job file."""
    try:
        record = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None
    return record if isinstance(record, dict) and record.get("format") == FORMAT else None


def record_world(record: dict[str, Any]) -> str | None:
    """The world digest a job record carries; None for one written before World v1."""
    world = record.get("world")
    digest = world.get("digest") if isinstance(world, dict) else None
    return digest if isinstance(digest, str) else None


#: The value a record that lacks a config field ran with, for fields added after records were
#: written (else the field's default today is taken): add a field here before changing its
#: default, so the records older than the field are judged by what they ran with.
FIELD_VALUES_BEFORE_ADDED: dict[str, Any] = {"fallback": "schedule", "band_sample": False}


#: The config fields only the MPPI planner reads (:class:`agents.planning.mppi.PlannerFields`):
#: they shape decisions, not a fitted model, so a fit job's record is not stale for them.
_PLANNER_ONLY = frozenset(f.name for f in dataclasses.fields(PlannerFields))


def settings_mismatch(record: dict[str, Any], job: Job) -> str | None:
    """Why a record of ``job``'s spec did not run with ``job``'s settings; None if it did.

    A job's key covers only the options its suite states that differ from the config's
    defaults, so after a default changes, an old file still carries the key. The record's
    config (``config.agent_config`` of an episode, ``config`` of a fit) is compared field by
    field with :meth:`Job.config`: a differing value is a mismatch; a field the record lacks
    was added after it ran and matches when the job has the value it ran with
    (:data:`FIELD_VALUES_BEFORE_ADDED`, else the field's default: a new field's default keeps
    the behaviour it had before). Records with no config (none are written so) are taken as
    they are.
    """
    config = record.get("config")
    if isinstance(config, dict) and job.kind == "episode":
        config = config.get("agent_config")
    if not isinstance(config, dict):
        return None
    config_now = job.config()
    wanted = _config_dict(config_now)
    defaults = _config_dict(type(config_now)())
    fixed = getattr(type(config_now), "FIXED", ())
    inert = getattr(type(config_now), "INERT", ())
    for name, value in wanted.items():
        if name == "seed":
            continue  # the seed is part of the key
        if job.kind != "episode" and name in _PLANNER_ONLY:
            continue  # a fit (Table 3's) never plans: the planner's fields cannot change it
        if name in fixed or name in inert:
            continue  # what defines the agent (clue-static's online=False), or what it never reads
        if name in config:
            if json.dumps(config[name], sort_keys=True) != json.dumps(value, sort_keys=True):
                return f"{name}={config[name]!r}, not {value!r}"
        else:
            before = FIELD_VALUES_BEFORE_ADDED.get(name, defaults[name])
            if json.dumps(value, sort_keys=True) != json.dumps(before, sort_keys=True):
                return f"no {name} (added since: it ran as {before!r}), not {value!r}"
    return None


#: The metrics every successful episode record carries, each a number: a record without them
#: would count as a seed with nothing to count, and a text in one would blank its column.
EPISODE_METRICS = (
    "n_steps",
    "cumulative_reward",
    "energy_kwh",
    "violation_rate_occupied",
    "violation_rate",
)


def record_problem(record: dict[str, Any]) -> str | None:
    """What makes a job file's record unfit for the tables (None: nothing).

    Checked before aggregation: ``status`` is ``ok`` or ``failed``, ``job`` a mapping, and a
    successful episode's ``metrics`` a mapping of numbers or nulls (an undefined value, such
    as a rule-based agent's fallback rate, or an occupied rate of a period never occupied)
    holding :data:`EPISODE_METRICS`.
    """
    if record.get("status") not in ("ok", "failed"):
        return f"status {record.get('status')!r} is neither 'ok' nor 'failed'"
    job = record.get("job")
    if not isinstance(job, dict):
        return "no 'job' mapping"
    if record["status"] != "ok" or job.get("kind", "episode") != "episode":
        return None
    metrics = record.get("metrics")
    if not isinstance(metrics, dict):
        return "a successful episode without a 'metrics' mapping"
    missing = [name for name in EPISODE_METRICS if name not in metrics]
    if missing:
        return f"metrics lack {', '.join(missing)}"
    for name, value in metrics.items():
        if value is not None and (isinstance(value, bool) or not isinstance(value, int | float)):
            return f"metric {name!r} is {value!r}, not a number"
    return None


def is_finished(directory: str | os.PathLike[str], job: Job) -> bool:
    """Whether ``directory`` holds a successful record of ``job`` in the job's world and with
    its settings (failed ones, malformed ones (:func:`record_problem`), ones of another world
    or with no world, and ones that ran with other settings (:func:`settings_mismatch`) run
    again)."""
    record = read_record(Path(directory) / f"{job.key}.json")
    return (
        record is not None
        and record.get("status") == "ok"
        and record_problem(record) is None
        and record_world(record) == job.world.digest
        and settings_mismatch(record, job) is None
    )


# --------------------------------------------------------------------------- the kinds


def _episode(job: Job) -> tuple[dict[str, Any], bytes]:
    from clue_gym.harness import EnvOptions, evaluate, parse_period
    from clue_gym.metrics import fault_detection_hours
    from envs.faults import scenario_onset

    result = evaluate(
        job.agent,
        job.env_id,
        period=parse_period(job.period),
        seed=job.seed,
        episodes=job.episodes,
        env_options=EnvOptions(faults=job.faults),
        agent_config=job.config(),
        tolerance=job.tolerance,
        baseline=job.baseline,
        progress=False,
    )
    metrics: dict[str, Any] = dict(result.metrics.to_dict())
    if job.faults is not None:  # the first episode's (each starts the fault the same way)
        first = result.log[result.log["episode"] == result.log["episode"].min()]
        start, zone = scenario_onset(job.faults)
        hours = fault_detection_hours(
            first.reset_index(drop=True), start, zone, float(result.config["step_hours"])
        )
        metrics["fault_detection_h"] = None if math.isnan(hours) else hours
    payload = {
        "run_name": result.run_name,
        "config": dict(result.config),
        "metrics": metrics,
        "baseline": result.baseline.to_dict() if result.baseline else None,
        "comparison": result.comparison.to_dict() if result.comparison else None,
    }
    return payload, compact_log(result.log)


def compact_log(log: Any) -> bytes:
    """The figure columns of a harness log as gzipped CSV (6 significant digits)."""
    columns = [c for c in log.columns if _LOG_COLUMNS.match(str(c))]
    buffer = io.BytesIO()
    with gzip.GzipFile(fileobj=buffer, mode="wb", mtime=0) as handle:
        handle.write(log[columns].to_csv(index=False, float_format="%.6g").encode())
    return buffer.getvalue()


def _uncertainty(job: Job) -> tuple[dict[str, Any], None]:
    from agents.uncertainty_comparison import uncertainty_runs

    config = job.config()
    frame = uncertainty_runs(job.city, job.period, config)
    return {"config": _config_dict(config), "table": frame.to_dict(orient="records")}, None


def _threshold(job: Job) -> tuple[dict[str, Any], None]:
    import gymnasium as gym

    import clue_gym  # noqa: F401  (registers the env ids)
    from clue_gym.agents_registry import make_agent
    from clue_gym.harness import parse_period

    config = job.config()
    env = gym.make(job.env_id, period=parse_period(job.period))
    try:
        agent = make_agent(job.agent, env, config)
        table = agent.threshold_table()  # type: ignore[attr-defined]
        paper = agent.threshold_table(paper=True)  # type: ignore[attr-defined]
    finally:
        env.close()
    return {
        "config": _config_dict(config),
        "epsilon": [float(e) for e in agent.epsilon],  # type: ignore[attr-defined]
        "table": table.to_dict(orient="records"),
        # the same held-out days through the paper's filter: the GP's σ and Eq. 11
        "table_paper": paper.to_dict(orient="records"),
    }, None


_RUNNERS = {"episode": _episode, "uncertainty": _uncertainty, "threshold": _threshold}


# --------------------------------------------------------------------------- helpers


def _config_dict(config: Any) -> dict[str, Any]:
    from agents.provenance import jsonable

    return jsonable(asdict(config))


def _atomic_write(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp.write_bytes(data)
    os.replace(tmp, path)


def _now() -> str:
    return dt.datetime.now(dt.UTC).isoformat(timespec="seconds")


def _torch_threads() -> int | None:
    import sys

    torch = sys.modules.get("torch")  # only report it where the job imported torch
    return int(torch.get_num_threads()) if torch is not None else None


def _finite(value: Any) -> Any:
    """JSON-safe copy: NaN and infinities become None, NumPy scalars Python ones."""
    if isinstance(value, dict):
        return {str(k): _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, str):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
