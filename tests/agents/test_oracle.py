"""The oracle MPC (an upper bound): its model is the env's own step, exactly."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch

import clue_gym  # noqa: F401  (registers the env ids)
from agents.oracle import OracleConfig, OracleMPC, SimulatorDynamics
from clue_gym.agent import SupportsSave
from clue_gym.agents_registry import agent_spec


@pytest.fixture
def env():
    env = gym.make("CLUE-5Zone-Pittsburgh-v0", period=("01-09", 1))
    obs, _ = env.reset(seed=0)
    for _ in range(30):
        obs, *_ = env.step(np.array([21.0] * 5 + [24.0] * 5, dtype=np.float32))
    env.observation = obs  # the env's current observation, for the planning test
    yield env
    env.close()


def test_one_step_prediction_is_the_env_step_exactly(env) -> None:
    rng = np.random.default_rng(0)
    actions = rng.uniform(15, 30, (3, 4, 10)).astype(np.float32)  # (steps, K, 10)
    model = SimulatorDynamics(env.unwrapped.building_model())
    state = torch.zeros(4, 5)
    predicted = [
        model.predict(state, torch.as_tensor(a), torch.zeros(9), t) for t, a in enumerate(actions)
    ]
    for k in range(4):
        twin = gym.make("CLUE-5Zone-Pittsburgh-v0", period=("01-09", 1))
        twin.reset(seed=0)
        for _ in range(30):
            twin.step(np.array([21.0] * 5 + [24.0] * 5, dtype=np.float32))
        for t in range(3):
            *_, info = twin.step(actions[t, k])
            mean, var = predicted[t]
            np.testing.assert_array_equal(
                mean[k].numpy(), info["zone_temperature"].astype(np.float32)
            )
            assert float(var.abs().max()) == 0.0
        twin.close()


def test_planning_leaves_the_env_untouched_and_is_marked_an_upper_bound(env) -> None:
    before = env.unwrapped.building_model()
    oracle = OracleMPC.for_env(env, OracleConfig(days=2, samples=16, horizon=4))
    obs = env.observation
    action, _ = oracle.predict(obs)
    after = env.unwrapped.building_model()
    assert after.k == before.k and np.array_equal(after.x, before.x)
    assert np.all((action >= 15) & (action <= 30)) and oracle.last_decision["sigma"] == 0.0
    assert not isinstance(oracle, SupportsSave)
    assert "UPPER BOUND" in agent_spec("oracle-mpc").description
    assert "upper bound" in (OracleMPC.__doc__ or "").lower()
    assert "upper bound" in repr(oracle)
