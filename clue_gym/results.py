"""The result of an evaluation and its files: summary table, log CSV, JSON, one-day PNG.

Every file carries the full run config, the seed, the package version, the git revision and the
world the run simulated (``world``: :func:`envs.world_fingerprint`'s record; results of two
worlds are not comparable), so any row of a table can be rerun from its own file. The log CSV
is plain CSV (``pandas.read_csv(path)`` reads it as it is); its metadata is in the JSON beside
it with the same name (``<run>.json``); :func:`read_log` reads both back, and still reads the
CSVs of earlier versions, which carried the metadata in a first ``# clue-gym: {json}`` line.
"""

from __future__ import annotations

import dataclasses
import datetime as dt
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import Any

import pandas as pd
from matplotlib.figure import Figure

from agents.provenance import git_revision  # noqa: F401  (re-exported: harness, CLI)
from clue_gym.metrics import Comparison, Metrics, compare, compute_metrics
from envs.fingerprint import WorldFingerprint

__all__ = ["EvalResult", "git_revision", "package_version", "read_log"]

_CSV_MARK = "# clue-gym: "


@dataclass(frozen=True)
class EvalResult:
    """One evaluation: config, per-step log, summary metrics and the DefaultSchedule comparison.

    Attributes:
        run_name: ``{env_id}__{agent}__{period}__{seed}``.
        config: JSON-ready run config (agent, env id and kwargs, period, seed, episodes, ...).
        log: one row per step (``(n_steps, n_columns)``, see :func:`clue_gym.harness.run_episodes`).
        metrics: summary of ``log``.
        step_hours: step length, h.
        floor_area_m2: conditioned floor area, m².
        version: ``clue_gym.__version__`` at run time.
        git_revision: ``git rev-parse HEAD`` (``+dirty`` with uncommitted changes), or
            ``"unknown"`` outside a checkout.
        baseline: the DefaultSchedule's metrics on the same env, period and seeds, or None.
        comparison: ``metrics`` relative to ``baseline``, or None.
        world: the world the env simulated (``FiveZoneEnv.world``); None for an env that is
            not a clue-gym five-zone env.
    """

    run_name: str
    config: Mapping[str, Any]
    log: pd.DataFrame
    metrics: Metrics
    step_hours: float
    floor_area_m2: float
    version: str
    git_revision: str
    baseline: Metrics | None = None
    comparison: Comparison | None = None
    world: WorldFingerprint | None = None

    def with_baseline(self, baseline: Metrics) -> EvalResult:
        """A copy with ``baseline`` and the comparison against it attached."""
        return dataclasses.replace(
            self, baseline=baseline, comparison=compare(self.metrics, baseline)
        )

    def summary(self) -> dict[str, Any]:
        """Run identity, metrics and comparison as one flat mapping."""
        out: dict[str, Any] = {
            "run_name": self.run_name,
            "env_id": self.config.get("env_id", ""),
            "city": self.config.get("city", ""),
            "agent": self.config.get("agent", ""),
            "period": self.config.get("period", ""),
            "seed": self.config.get("seed", 0),
        }
        out.update(self.metrics.to_dict())
        if self.comparison is not None:
            out.update(self.comparison.to_dict())
        return out

    def to_frame(self) -> pd.DataFrame:
        """The summary as a one-row DataFrame indexed by ``run_name``."""
        return pd.DataFrame([self.summary()]).set_index("run_name")

    def per_episode(self) -> pd.DataFrame:
        """The metrics of each episode, one row per episode."""
        rows = []
        for episode, frame in self.log.groupby("episode", sort=True):
            metrics = compute_metrics(
                frame,
                step_hours=self.step_hours,
                floor_area_m2=self.floor_area_m2,
                tolerance=self.metrics.tolerance,
            )
            rows.append({"episode": episode, **metrics.to_dict()})
        return pd.DataFrame(rows).set_index("episode")

    def metadata(self) -> dict[str, Any]:
        """What every result file carries: run name, config, version, git revision, world."""
        return {
            "run_name": self.run_name,
            "config": dict(self.config),
            "clue_gym_version": self.version,
            "git_revision": self.git_revision,
            "world": self.world.to_dict() if self.world is not None else None,
        }

    def to_json(self, path: str | PathLike[str]) -> Path:
        """Write metadata, metrics, baseline, comparison and per-episode metrics as JSON."""
        payload = {
            **self.metadata(),
            "metrics": self.metrics.to_dict(),
            "baseline": self.baseline.to_dict() if self.baseline else None,
            "comparison": self.comparison.to_dict() if self.comparison else None,
            "per_episode": self.per_episode().reset_index().to_dict(orient="records"),
        }
        path = Path(path)
        path.write_text(json.dumps(_finite(payload), indent=2, allow_nan=False) + "\n")
        return path

    def to_csv(self, path: str | PathLike[str]) -> Path:
        """Write the per-step log as plain CSV; its metadata goes to the JSON beside it
        (``path`` with suffix ``.json``; :meth:`to_json` writes that file with the metrics)."""
        path = Path(path)
        self.log.to_csv(path, index=False)
        sidecar, metadata = path.with_suffix(".json"), _finite(self.metadata())
        if _metadata_of(sidecar) != json.loads(json.dumps(metadata)):  # keep to_json's file
            sidecar.write_text(json.dumps(metadata, indent=2) + "\n")
        return path

    def plot(
        self,
        path: str | PathLike[str] | None = None,
        *,
        day: str | dt.date | None = None,
        episode: int = 0,
    ) -> Figure:
        """The one-day analysis figure (see :func:`clue_gym.plots.plot_day`).

        Args:
            path: save a PNG there when given.
            day: the day to show; None: the first weekday of the log with occupancy.
            episode: which episode.
        """
        from clue_gym.plots import plot_day

        return plot_day(
            self.log,
            step_hours=self.step_hours,
            day=day,
            episode=episode,
            title=self.run_name,
            path=path,
        )

    def save(self, out_dir: str | PathLike[str], *, plot: bool = True) -> dict[str, Path]:
        """Write ``<run_name>.csv``, ``.json`` and (with ``plot``) ``.png`` into ``out_dir``."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        # the JSON first: to_csv then finds its metadata there and does not write it again
        json_path = self.to_json(out / f"{self.run_name}.json")
        files = {"csv": self.to_csv(out / f"{self.run_name}.csv"), "json": json_path}
        if plot:
            self.plot(out / f"{self.run_name}.png")
            files["png"] = out / f"{self.run_name}.png"
        return files


def read_log(path: str | PathLike[str]) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Read a log CSV written by :meth:`EvalResult.to_csv` and the metadata beside it (the
    ``.json`` of the same name): ``(log, metadata)``.

    Raises:
        ValueError: no metadata (neither the JSON beside it nor, as earlier versions wrote,
            a first ``# clue-gym:`` line): not a file :meth:`EvalResult.to_csv` wrote.
    """
    path = Path(path)
    with path.open() as handle:
        first = handle.readline()
        if first.startswith(_CSV_MARK):  # written before the metadata moved to the JSON
            return pd.read_csv(handle, parse_dates=["timestamp"]), json.loads(
                first[len(_CSV_MARK) :]
            )
    sidecar = path.with_suffix(".json")
    metadata = _metadata_of(sidecar)
    if metadata is None:
        raise ValueError(
            f"{path} has no metadata ({sidecar.name} beside it is missing or is not a "
            f"clue-gym result); it was not written by EvalResult.to_csv"
        )
    return pd.read_csv(path, parse_dates=["timestamp"]), metadata


_METADATA_KEYS = ("run_name", "config", "clue_gym_version", "git_revision", "world")


def _metadata_of(path: Path) -> dict[str, Any] | None:
    """The metadata part of a result JSON (:meth:`EvalResult.metadata`'s keys); None when the
    file is missing, not JSON or not a result's."""
    try:
        payload = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(payload, dict) or not all(k in payload for k in _METADATA_KEYS):
        return None
    return {k: payload[k] for k in _METADATA_KEYS}


def package_version() -> str:
    """``clue_gym.__version__`` (``"unknown"`` if the package does not define it)."""
    import clue_gym

    return str(getattr(clue_gym, "__version__", "unknown"))


def _finite(value: Any) -> Any:
    """JSON-safe copy: NaN and infinities become None (strict JSON has no NaN)."""
    if isinstance(value, Mapping):
        return {str(k): _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if hasattr(value, "item") and not isinstance(value, str):
        return _finite(value.item())
    return value
