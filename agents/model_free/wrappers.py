"""The Gymnasium side of training: unit actions, random starting days, comfort statistics.

* :class:`UnitAction` lets a policy act in [-1, 1]; :func:`unit_to_celsius` maps back to the
  env's °C setpoints. The trained :class:`~agents.model_free.agent.SB3Agent` calls the same
  function, so training and deployment cannot drift apart.
* :class:`RandomStartEnv` starts each episode on a random day drawn from a set of days of the
  TMY year, so a policy does not overfit one month.
* :class:`ComfortStats` adds the episode's comfort-violation rates and energy to the ``info``
  of its last step, beside :class:`stable_baselines3.common.monitor.Monitor`'s ``episode``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np

from envs.layout import SETPOINT_HIGH, SETPOINT_LOW
from envs.rules import DAYS_PER_YEAR, STEPS_PER_DAY

__all__ = [
    "VIOLATION_TOLERANCE_K",
    "ComfortStats",
    "RandomStartEnv",
    "UnitAction",
    "unit_to_celsius",
]

VIOLATION_TOLERANCE_K = 0.01
"""A zone-step violates comfort when more than this (K) outside the band: the harness's
default (``clue_gym.metrics.DEFAULT_TOLERANCE_K``, checked equal by the tests; ``agents`` does
not import ``clue_gym``)."""


def unit_to_celsius(action: np.ndarray) -> np.ndarray:
    """Setpoints in °C from actions in [-1, 1] (linear: -1 → 15 °C, 1 → 30 °C).

    Args:
        action: ``(..., action_dim)`` in [-1, 1]; values outside are clipped first.

    Returns:
        float32 setpoints of the same shape in [15, 30] °C.
    """
    unit = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
    celsius = SETPOINT_LOW + (unit + 1.0) * (0.5 * (SETPOINT_HIGH - SETPOINT_LOW))
    return np.clip(celsius, SETPOINT_LOW, SETPOINT_HIGH).astype(np.float32)


class UnitAction(gym.ActionWrapper):
    """The env's °C action space seen as ``Box(-1, 1)`` (SB3's advice for continuous actions)."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        space = env.action_space
        if not isinstance(space, gym.spaces.Box):
            raise TypeError(f"UnitAction expects a Box action space, got {space}")
        if not np.allclose(space.low, SETPOINT_LOW) or not np.allclose(space.high, SETPOINT_HIGH):
            raise ValueError(
                f"UnitAction expects the five-zone action space [{SETPOINT_LOW}, "
                f"{SETPOINT_HIGH}] °C, got {space}"
            )
        self.action_space = gym.spaces.Box(-1.0, 1.0, space.shape, np.float32)

    def action(self, action: np.ndarray) -> np.ndarray:
        return unit_to_celsius(action)


class RandomStartEnv(gym.Env):
    """Episodes of ``episode_days`` days starting on a random day of ``start_days``.

    Each reset draws a day from ``self.np_random`` (``info["start_day"]`` reports it at every
    step) and makes the env
    ``gymnasium.make(env_id, period=(day, episode_days), **env_kwargs)`` (about 0.14 s on this
    machine, warm-up included; caching all 365 would hold ~1 MB per day per env). The observation
    and action spaces are the wrapped env's.

    Args:
        env_id: a registered five-zone id.
        start_days: the 1-based days of the year an episode may start on, ``(n,)``.
        episode_days: days per episode.
        env_kwargs: further ``gymnasium.make`` keywords (forecast_steps, reward, ...), not
            ``period``.
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        env_id: str,
        start_days: Sequence[int] | np.ndarray,
        episode_days: int,
        env_kwargs: Mapping[str, Any],
    ) -> None:
        if "period" in env_kwargs:
            raise ValueError("RandomStartEnv chooses the period; drop 'period' from env_kwargs")
        self.start_days = np.asarray(start_days, dtype=int)
        days = self.start_days
        if days.size == 0 or days.min() < 1 or days.max() > DAYS_PER_YEAR:
            raise ValueError(
                f"start_days must be non-empty days in 1..{DAYS_PER_YEAR}, got {start_days}"
            )
        if episode_days < 1:
            raise ValueError(f"episode_days must be >= 1, got {episode_days}")
        self.env_id, self.episode_days = env_id, int(episode_days)
        self.env_kwargs = dict(env_kwargs)
        self.env = self._make(int(self.start_days[0]))
        self.observation_space = self.env.observation_space
        self.action_space = self.env.action_space
        self.start_day = int(self.start_days[0])

    def _make(self, day: int) -> gym.Env:
        return gym.make(
            self.env_id,
            period=(day, self.episode_days),
            disable_env_checker=True,
            **self.env_kwargs,
        )

    def reset(
        self, *, seed: int | None = None, options: dict | None = None
    ) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        day = int(self.np_random.choice(self.start_days))
        if day != self.start_day:  # the env of the previous episode's day is reused as is
            self.env.close()
            self.env = self._make(day)
            self.start_day = day
        obs, info = self.env.reset(seed=int(self.np_random.integers(2**31)), options=options)
        return obs, {**info, "start_day": self.start_day}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        info["start_day"] = self.start_day  # a fresh dict from the env at every step
        return obs, reward, terminated, truncated, info

    def close(self) -> None:
        self.env.close()


class ComfortStats(gym.Wrapper):
    """Adds the episode's comfort and energy totals to the ``info`` of its last step.

    Keys (floats): ``violation_rate`` (zone-steps with violation > ``tolerance``, over all
    zone-steps), ``violation_rate_occupied`` (over occupied zone-steps; NaN if none),
    ``episode_energy_kwh``, ``episode_days``. :attr:`last_episode` keeps the latest record.
    """

    KEYS = ("violation_rate", "violation_rate_occupied", "episode_energy_kwh", "episode_days")

    def __init__(self, env: gym.Env, tolerance: float = VIOLATION_TOLERANCE_K) -> None:
        super().__init__(env)
        self.tolerance = float(tolerance)
        self.last_episode: dict[str, float] | None = None
        self._zero()

    def _zero(self) -> None:
        self._steps = self._violations = self._occupied = self._occupied_violations = 0
        self._energy = 0.0

    def reset(self, **kwargs: Any) -> tuple[np.ndarray, dict]:
        self._zero()
        return self.env.reset(**kwargs)

    def step(self, action: np.ndarray) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        violating = np.asarray(info["comfort_violation"]) > self.tolerance
        occupied = np.broadcast_to(np.asarray(info["occupied"], dtype=bool), violating.shape)
        self._steps += violating.size
        self._violations += int(violating.sum())
        self._occupied += int(occupied.sum())
        self._occupied_violations += int((violating & occupied).sum())
        self._energy += float(info["energy_kwh"])
        if terminated or truncated:
            zone_steps = max(self._steps, 1)
            self.last_episode = {
                "violation_rate": self._violations / zone_steps,
                "violation_rate_occupied": (
                    self._occupied_violations / self._occupied if self._occupied else float("nan")
                ),
                "episode_energy_kwh": self._energy,
                "episode_days": zone_steps / violating.size / STEPS_PER_DAY,
            }
            info = {**info, **self.last_episode}
        return obs, reward, terminated, truncated, info
