"""SB3 callbacks of training (they import SB3, so :mod:`agents.model_free.train` loads them
only when it trains)."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np
import pandas as pd
from stable_baselines3.common.callbacks import BaseCallback, EvalCallback

from agents.model_free.curves import COLUMNS
from envs.rules import STEPS_PER_DAY

__all__ = ["KeepBest", "LearningCurve", "RecordEval"]


class LearningCurve(BaseCallback):
    """Collects the learning-curve rows during ``model.learn`` (columns:
    :data:`agents.model_free.curves.COLUMNS`)."""

    def __init__(self) -> None:
        super().__init__(verbose=0)
        self.rows: list[dict[str, Any]] = []
        self._start = time.perf_counter()

    def _on_training_start(self) -> None:
        self._start = time.perf_counter()

    def _on_step(self) -> bool:
        for info in self.locals.get("infos", ()):
            if "episode" in info:
                self.rows.append(
                    self._row(
                        "train",
                        info["episode"]["r"],
                        info["episode"]["l"],
                        info,
                        float(info.get("start_day", np.nan)),
                    )
                )
        return True

    def record_eval(self, reward: float, steps: int, stats: dict[str, float] | None) -> None:
        """Add one evaluation (mean episode reward and length, ComfortStats' last record)."""
        self.rows.append(self._row("eval", reward, steps, stats or {}, np.nan))

    def _row(
        self, source: str, reward: float, steps: int, stats: Any, day: float
    ) -> dict[str, Any]:
        days = max(float(steps), 1.0) / STEPS_PER_DAY
        return {
            "source": source,
            "timesteps": int(self.num_timesteps),
            "episode_reward": float(reward),
            "episode_steps": int(steps),
            "reward_per_day": float(reward) / days,
            "violation_rate": float(stats.get("violation_rate", np.nan)),
            "violation_rate_occupied": float(stats.get("violation_rate_occupied", np.nan)),
            "energy_kwh_per_day": float(stats.get("episode_energy_kwh", np.nan)) / days,
            "start_day": day,
            "wall_seconds": time.perf_counter() - self._start,
        }

    def to_frame(self) -> pd.DataFrame:
        """The rows so far, in :data:`COLUMNS` order."""
        return pd.DataFrame(self.rows, columns=list(COLUMNS))


class RecordEval(BaseCallback):
    """``EvalCallback``'s ``callback_after_eval``: one ``eval`` row in the learning curve.

    Args:
        curve: the run's :class:`LearningCurve`.
        stats: the held-out env's :class:`~agents.model_free.wrappers.ComfortStats`.
        steps: steps of one held-out episode.
    """

    def __init__(self, curve: LearningCurve, stats: Any, steps: int) -> None:
        super().__init__(verbose=0)
        self.curve, self.stats, self.steps = curve, stats, int(steps)

    def _on_step(self) -> bool:
        parent = self.parent
        if not isinstance(parent, EvalCallback):
            raise TypeError(
                f"RecordEval reads the mean reward of its EvalCallback; pass it as "
                f"EvalCallback(callback_after_eval=...), not under {type(parent).__name__}"
            )
        self.curve.record_eval(parent.last_mean_reward, self.steps, self.stats.last_episode)
        return True


class KeepBest(BaseCallback):
    """``EvalCallback``'s ``callback_on_new_best``: keeps ``snapshot()`` in :attr:`best`.

    Args:
        snapshot: returns an independent agent of the current model and statistics.
    """

    def __init__(self, snapshot: Callable[[], Any]) -> None:
        super().__init__(verbose=0)
        self.snapshot = snapshot
        self.best: Any | None = None

    def _on_step(self) -> bool:
        self.best = self.snapshot()
        return True
