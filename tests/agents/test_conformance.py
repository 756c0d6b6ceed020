"""One conformance suite over every agent in the registry (``clue_gym.agents_registry``).

Each agent is built by its registered factory for the env, then checked for: the Agent
protocol, in-bounds float32 actions, batched vs unbatched predict shapes and values, NaN and
infinite observations (still a finite in-bounds action), determinism, and the save/load round
trip where the agent declares ``SupportsSave``.

Each agent is built once per env variant (module-scoped fixtures) and shared by the checks:
building is the expensive part (the model-based agents fit their models), and the checks only
call ``predict`` (which keeps no state between calls, as ``test_deterministic`` checks against a
freshly built agent) and ``save``.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np
import pytest

import clue_gym  # noqa: F401  (registers the env ids)
from clue_gym.agent import Agent, SupportsLastDecision, SupportsSave
from clue_gym.agents_registry import agent_names, agent_spec
from envs.layout import SETPOINT_HIGH, SETPOINT_LOW

DAY = ("01-12", 1)  # a Saturday: occupied morning, setback afternoon


def _energyplus_param():
    from envs.energyplus.cosim import cosimulation_available

    marks = [
        pytest.mark.energyplus,
        pytest.mark.skipif(not cosimulation_available(), reason="needs the energyplus extra"),
    ]
    return pytest.param(("CLUE-5Zone-Pittsburgh-EnergyPlus-v0", False), marks=marks)


@pytest.fixture(
    scope="module",
    params=[
        ("CLUE-5Zone-Pittsburgh-v0", False),
        ("CLUE-5Zone-Pittsburgh-v0", True),
        _energyplus_param(),
    ],
    ids=["per-zone", "shared", "energyplus"],
)
def env_and_observations(request):
    """A one-day env and its observations ``(96 + 32, obs_dim)`` (real, then sampled): the RC
    world per zone and shared, and EnergyPlus per zone."""
    env_id, shared = request.param
    env = gym.make(env_id, period=DAY, shared_setpoints=shared)
    obs, _ = env.reset(seed=0)
    rows = [obs]
    for _ in range(95):
        obs, *_ = env.step(env.action_space.sample())
        rows.append(obs)
    env.observation_space.seed(0)
    rows += [env.observation_space.sample() for _ in range(32)]
    yield env, np.stack(rows).astype(np.float32)
    env.close()


def action_dim(env: gym.Env) -> int:
    return int(env.action_space.shape[0])


def in_bounds(actions: np.ndarray) -> bool:
    return bool(
        np.isfinite(actions).all()
        and (actions >= SETPOINT_LOW).all()
        and (actions <= SETPOINT_HIGH).all()
    )


@dataclass
class Case:
    name: str
    agent: Agent
    env: gym.Env
    observations: np.ndarray
    _batch: np.ndarray | None = field(default=None, repr=False)

    def batch(self) -> np.ndarray:
        """The agent's deterministic actions for all observations, planned once per case."""
        if self._batch is None:
            self._batch, _ = self.agent.predict(self.observations, deterministic=True)
        return self._batch


@pytest.fixture(scope="module", params=agent_names())
def case(request, env_and_observations) -> Case:
    env, observations = env_and_observations
    spec = agent_spec(request.param)
    if request.param == "oracle-mpc" and "EnergyPlus" in env.unwrapped.spec.id:
        pytest.skip("the oracle plans with the RC world's simulator: no EnergyPlus model to copy")
    return Case(request.param, spec.make(env, spec.smoke_config()), env, observations)


def test_is_an_agent(case: Case) -> None:
    agent = case.agent
    assert isinstance(agent, Agent)


def test_in_bounds_and_shapes(case: Case) -> None:
    agent, env, observations = case.agent, case.env, case.observations
    batch = case.batch()
    assert batch.shape == (len(observations), action_dim(env)) and batch.dtype == np.float32
    assert in_bounds(batch)
    for i in (0, 30, 60, 100, 127):
        single, _ = agent.predict(observations[i], deterministic=True)
        assert single.shape == (action_dim(env),)
        # A network's float32 products may round differently for a batch of 128 and for one
        # row (BLAS picks other kernels): agree to 1e-4 °C, far below any setpoint effect.
        np.testing.assert_allclose(single, batch[i], rtol=1e-6, atol=1e-4)
        assert env.action_space.contains(single)


def test_episode_start_and_state_accepted(case: Case) -> None:
    agent, env, observations = case.agent, case.env, case.observations
    action, state = agent.predict(
        observations[:2], state=None, episode_start=np.array([True, False]), deterministic=True
    )
    assert action.shape == (2, action_dim(env))
    agent.predict(observations[:2], state=state, episode_start=np.array([False, False]))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_observation_gives_in_bounds_action(case: Case, bad: float) -> None:
    agent, observations = case.agent, case.observations
    every = np.full_like(observations[:1], bad)
    some = observations[40:44].copy()
    some[:, ::3] = bad
    for obs in (every, some, every[0]):
        action, _ = agent.predict(obs, deterministic=True)
        assert in_bounds(action), (bad, action)


def test_deterministic(case: Case) -> None:
    agent, env, observations = case.agent, case.env, case.observations
    first = case.batch()  # planned by an earlier check or now, on this agent
    second, _ = agent.predict(observations, deterministic=True)
    np.testing.assert_array_equal(first, second)
    spec = agent_spec(case.name)
    fresh, _ = spec.make(env, spec.smoke_config()).predict(observations, deterministic=True)
    np.testing.assert_array_equal(first, fresh)
    if isinstance(agent, SupportsLastDecision):
        record = agent.last_decision
        # scalars, or per-zone arrays the harness writes as <key>_1 .. <key>_5
        assert record is None or all(
            np.isscalar(v) or (isinstance(v, np.ndarray) and v.shape == (5,))
            for v in record.values()
        )


def test_save_load_round_trip(case: Case, tmp_path) -> None:
    agent, observations = case.agent, case.observations
    if not isinstance(agent, SupportsSave):
        # an agent that cannot be saved does not look as if it could (no half of the pair)
        assert not callable(getattr(agent, "save", None))
        assert not callable(getattr(type(agent), "load", None))
        return
    path = tmp_path / "agent"
    agent.save(path)
    load = type(agent).load
    # the file this test just wrote is trusted: an SB3 agent file loads only when told so
    trusted = {"allow_pickle": True} if "allow_pickle" in inspect.signature(load).parameters else {}
    loaded = load(path, **trusted)
    np.testing.assert_array_equal(case.batch(), loaded.predict(observations, deterministic=True)[0])


def test_an_empty_batch_gives_an_empty_batch(case: Case) -> None:
    action, _ = case.agent.predict(case.observations[:0], deterministic=True)
    assert action.shape == (0, action_dim(case.env)) and action.dtype == np.float32
