"""``envs.unwrap_five_zone``: the FiveZoneEnv inside Gymnasium's wrappers, or one clear error."""

from __future__ import annotations

import gymnasium as gym
import pytest

from envs import FiveZoneEnv, unwrap_five_zone

DAY = ("01-09", 1)


def test_returns_the_five_zone_env_inside_the_wrappers() -> None:
    env = gym.make("CLUE-5Zone-Pittsburgh-v0", period=DAY)
    try:
        assert env is not env.unwrapped  # gymnasium.make wraps it
        base = unwrap_five_zone(env)
        assert base is env.unwrapped and isinstance(base, FiveZoneEnv)
        assert unwrap_five_zone(base) is base
    finally:
        env.close()


def test_another_env_is_a_type_error() -> None:
    env = gym.make("CartPole-v1")
    try:
        with pytest.raises(TypeError, match="FiveZoneEnv .*got CartPoleEnv; make one with"):
            unwrap_five_zone(env)
    finally:
        env.close()


def test_an_env_id_is_a_type_error() -> None:
    with pytest.raises(TypeError, match="FiveZoneEnv .*got str; make one with"):
        unwrap_five_zone("CLUE-5Zone-Pittsburgh-v0")  # type: ignore[arg-type]  # the bad input
