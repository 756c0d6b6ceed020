"""Unit actions, random starting days, comfort statistics and the observation normaliser."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

import clue_gym  # noqa: F401  (registers the env ids)
from agents.model_free.normalization import ObsNormalizer
from agents.model_free.train import period_days, start_days
from agents.model_free.wrappers import (
    VIOLATION_TOLERANCE_K,
    ComfortStats,
    RandomStartEnv,
    UnitAction,
    unit_to_celsius,
)
from clue_gym.harness import run_episodes
from clue_gym.metrics import DEFAULT_TOLERANCE_K, compute_metrics

ENV_ID = "CLUE-5Zone-Pittsburgh-v0"


def test_unit_to_celsius_is_linear_clipped_float32() -> None:
    out = unit_to_celsius(np.array([-1.0, 0.0, 1.0, -3.0, 2.0, np.float32(0.5)]))
    np.testing.assert_allclose(out, [15.0, 22.5, 30.0, 15.0, 30.0, 26.25])
    assert out.dtype == np.float32
    env = UnitAction(gym.make(ENV_ID, period=("01-12", 1)))
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (10,), np.float32)
    env.reset(seed=0)
    *_, info = env.step(np.ones(10, dtype=np.float32))
    np.testing.assert_allclose(info["heating_setpoint"], 30.0)


def test_tolerance_is_the_harness_default() -> None:
    assert VIOLATION_TOLERANCE_K == DEFAULT_TOLERANCE_K


def test_period_days_and_held_out_start_days() -> None:
    assert period_days("year").tolist() == list(range(1, 366))
    assert period_days("feb").tolist() == list(range(32, 60))
    assert period_days("12-30:3").tolist() == [364, 365, 1]
    days = start_days("year", "02-01:14", 7)
    assert 25 in days and 26 not in days and 45 not in days and 46 in days
    assert len(days) == 365 - 14 - 6
    assert start_days("jan", "", 7).tolist() == list(range(1, 32))
    with pytest.raises(ValueError, match="widen train_period"):
        start_days("02-01:3", "02-01:14", 7)
    with pytest.raises(ValueError, match="MM-DD:DAYS"):
        period_days("02-30:3")


def test_random_start_env_draws_from_the_allowed_days() -> None:
    env = RandomStartEnv(ENV_ID, [10, 200], 1, {"forecast_steps": 0})
    assert env.observation_space.shape == (19,)
    seen = set()
    for seed in range(8):
        obs, info = env.reset(seed=seed)
        seen.add(info["start_day"])
        assert obs.shape == (19,)
    assert seen == {10, 200}
    first, _ = env.reset(seed=3)
    again, _ = env.reset(seed=3)
    np.testing.assert_array_equal(first, again)
    steps = 0
    truncated = False
    while not truncated:
        *_, truncated, info = env.step(np.full(10, 22.0, dtype=np.float32))
        steps += 1
    assert steps == 96 and info["start_day"] == env.start_day
    with pytest.raises(ValueError, match="period"):
        RandomStartEnv(ENV_ID, [1], 1, {"period": "jan"})
    with pytest.raises(ValueError, match="1..365"):
        RandomStartEnv(ENV_ID, [0], 1, {})


class Cool:
    """Heats to 19.5 °C: some occupied zone-steps fall below the band."""

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        return np.array([19.5] * 5 + [26.0] * 5, dtype=np.float32), state


def test_comfort_stats_match_the_harness_metrics() -> None:
    env = ComfortStats(gym.make(ENV_ID, period=("01-09", 2)))
    log = run_episodes(Cool(), env, seed=0, episodes=1)
    metrics = compute_metrics(log, step_hours=0.25, floor_area_m2=463.6)
    record = env.last_episode
    assert 0.0 < record["violation_rate_occupied"] < 1.0
    assert record["violation_rate"] == pytest.approx(metrics.violation_rate)
    assert record["violation_rate_occupied"] == pytest.approx(metrics.violation_rate_occupied)
    assert record["episode_energy_kwh"] == pytest.approx(metrics.energy_kwh)
    assert record["episode_days"] == 2.0


def test_normalizer_matches_vec_normalize_bit_for_bit() -> None:
    vec = VecNormalize(DummyVecEnv([lambda: gym.make(ENV_ID, period=("01-12", 1))]))
    vec.reset()
    for _ in range(50):
        vec.step(np.array([vec.action_space.sample()]))
    normalizer = ObsNormalizer.from_vec_normalize(vec)
    obs = vec.get_original_obs()
    rows = np.concatenate([obs, obs * 3.0 + 100.0]).astype(np.float32)
    np.testing.assert_array_equal(normalizer.normalize(rows), vec.normalize_obs(rows))
    again = ObsNormalizer.from_bytes(normalizer.to_bytes())
    np.testing.assert_array_equal(again.normalize(rows), normalizer.normalize(rows))
    bad = rows[:1].copy()
    bad[0, :3] = [np.nan, np.inf, -np.inf]
    out = normalizer.normalize(bad)
    assert out[0, 0] == 0.0 and out[0, 1] == 10.0 and out[0, 2] == -10.0
