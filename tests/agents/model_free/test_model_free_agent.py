"""Tiny trainings of each algorithm through the agent contract, the agent file and its errors."""

from __future__ import annotations

import io
import json
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from agents.model_free import (
    ALGOS,
    AgentFileError,
    ObsNormalizer,
    PickleRefusedError,
    SB3Agent,
    SB3Config,
    make_sb3_agent,
    train,
)
from agents.model_free.wrappers import UnitAction
from clue_gym.agent import Agent, SupportsSave
from clue_gym.harness import run_episodes
from envs import FiveZoneEnv
from envs.layout import SETPOINT_HIGH, SETPOINT_LOW

ENV_ID = "CLUE-5Zone-Pittsburgh-v0"
DAY = ("01-09", 1)


@pytest.fixture(scope="module")
def observations() -> np.ndarray:
    env = gym.make(ENV_ID, period=DAY)
    rows = [env.reset(seed=0)[0]]
    for _ in range(40):
        rows.append(env.step(np.full(10, 22.0, dtype=np.float32))[0])
    return np.stack(rows)


@pytest.mark.parametrize("algo", ALGOS)
def test_tiny_training_predicts_in_bounds_batched_or_not(trained, observations, algo) -> None:
    result = trained(algo)
    agent = result.agent
    assert isinstance(agent, Agent) and isinstance(agent, SupportsSave)
    assert result.timesteps >= 400 and result.steps_per_second > 0
    batch, state = agent.predict(observations)
    assert batch.shape == (len(observations), 10) and batch.dtype == np.float32
    assert np.all((batch >= SETPOINT_LOW) & (batch <= SETPOINT_HIGH))
    single, _ = agent.predict(observations[5])
    np.testing.assert_allclose(single, batch[5], rtol=1e-6)  # batched matmul: 1 ulp
    curve = result.curve
    assert {"train", "eval"} <= set(curve.source)
    assert curve.violation_rate.between(0, 1).all() and curve.timesteps.is_monotonic_increasing
    assert result.best_agent is not None


@pytest.mark.parametrize("algo", ALGOS)
def test_save_load_round_trip_gives_identical_actions(
    trained, observations, algo, tmp_path
) -> None:
    agent = trained(algo).agent
    agent.save(tmp_path / "agent")
    loaded = SB3Agent.load(tmp_path / "agent", allow_pickle=True)
    np.testing.assert_array_equal(agent.predict(observations)[0], loaded.predict(observations)[0])
    np.testing.assert_array_equal(agent.normalizer.mean, loaded.normalizer.mean)
    assert loaded.info.algo == algo and loaded.info.env_id == ENV_ID


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_evaluate_policy_and_the_harness_agree_on_the_episode_reward(trained, algo) -> None:
    agent = trained(algo).agent
    log = run_episodes(agent, gym.make(ENV_ID, period=DAY), seed=0, episodes=1)
    ours = float(log.reward.sum())
    # SB3 scoring our agent on the raw env ...
    sb3_agent, _ = evaluate_policy(
        agent, Monitor(gym.make(ENV_ID, period=DAY)), n_eval_episodes=1, deterministic=True
    )
    # ... and SB3 scoring the bare model on the env wrapped as in training.
    vec = VecNormalize(
        DummyVecEnv([lambda: Monitor(UnitAction(gym.make(ENV_ID, period=DAY)))]),
        training=False,
        norm_reward=False,
    )
    agent.normalizer.apply_to(vec)
    sb3_model, _ = evaluate_policy(agent.model, vec, n_eval_episodes=1, deterministic=True)
    assert ours == pytest.approx(sb3_agent, rel=1e-6)
    assert ours == pytest.approx(sb3_model, rel=1e-6)


def test_same_seed_same_agent(trained, tiny, observations) -> None:
    again = train(tiny("ppo"))
    np.testing.assert_array_equal(
        trained("ppo").agent.predict(observations)[0], again.agent.predict(observations)[0]
    )


def test_save_writes_the_run_folder(trained, tmp_path) -> None:
    result = trained("ppo")
    files = result.save(tmp_path)
    folder = tmp_path / "CLUE-5Zone-Pittsburgh-v0__ppo__0"
    assert files["agent"] == folder / "agent.zip" and files["best_agent"].is_file()
    assert files["policy"] == folder / "policy.npz"
    assert files["curve_png"].stat().st_size > 10_000
    curve = pd.read_csv(files["curve_csv"])
    assert list(curve.columns)[:3] == ["source", "timesteps", "episode_reward"]
    meta = json.loads(files["json"].read_text())
    assert meta["hyperparams"]["n_envs"] == 4 and meta["steps_per_second"] > 0
    assert meta["git_revision"] and meta["config"]["algo"] == "ppo"
    loaded = SB3Agent.load(folder)  # a run folder loads too: its policy file, nothing unpickled
    assert loaded.info.timesteps == result.timesteps and not loaded.has_model


def test_observation_of_the_wrong_size_is_a_clear_error(trained, observations) -> None:
    with pytest.raises(ValueError, match=r"must be \(199,\) or \(n_envs, 199\)"):
        trained("ppo").agent.predict(observations[:, :19])


# --------------------------------------------------------------------------- bad files


def test_missing_file(tmp_path) -> None:
    with pytest.raises(FileNotFoundError, match="no SB3 agent or policy file.*clue-gym train"):
        SB3Agent.load(tmp_path / "nothing.zip")


def test_not_a_zip(tmp_path) -> None:
    (tmp_path / "a.zip").write_text("hello")
    with pytest.raises(AgentFileError, match="not a zip archive"):
        SB3Agent.load(tmp_path / "a.zip")


def test_plain_sb3_model_is_named_as_such(trained, tmp_path) -> None:
    trained("ppo").agent.model.save(tmp_path / "plain.zip")
    with pytest.raises(AgentFileError, match="plain SB3 model.*ObsNormalizer.from_vec_normalize"):
        SB3Agent.load(tmp_path / "plain.zip")


def _rewrite(data: bytes, **members: bytes) -> bytes:
    out = io.BytesIO()
    with zipfile.ZipFile(io.BytesIO(data)) as src, zipfile.ZipFile(out, "w") as dst:
        for name in src.namelist():
            dst.writestr(name, members.get(name.replace(".", "_"), src.read(name)))
    return out.getvalue()


class _Touch:
    """A pickle that creates a file as it loads: what a crafted model.zip can carry."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (Path.touch, (self.marker,))


def test_a_crafted_agent_file_runs_nothing_unless_allowed(trained, tmp_path) -> None:
    import base64

    import cloudpickle

    marker = tmp_path / "ran"
    payload = base64.b64encode(cloudpickle.dumps(_Touch(marker))).decode()
    data = {"observation_space": {":type:": "x", ":serialized:": payload}}
    model = io.BytesIO()
    with zipfile.ZipFile(model, "w") as archive:
        archive.writestr("data", json.dumps(data))
    path = tmp_path / "crafted.zip"
    path.write_bytes(_rewrite(trained("ppo").agent.to_bytes(), model_zip=model.getvalue()))
    env = gym.make(ENV_ID, period=DAY)
    for load in (
        lambda: SB3Agent.load(path),
        lambda: SB3Agent.from_bytes(path.read_bytes()),
        lambda: make_sb3_agent(env, SB3Config(model=str(path)), "ppo"),
    ):
        with pytest.raises(PickleRefusedError, match="run code.*allow_pickle=True.*policy file"):
            load()
        assert not marker.exists(), "the crafted pickle ran"
    with pytest.raises(AgentFileError):  # opted in: SB3 unpickles, and the payload runs
        SB3Agent.load(path, allow_pickle=True)
    assert marker.exists(), "the test's payload is not a real one"


def test_wrong_format_damaged_model_and_mismatched_parts(trained, tmp_path) -> None:
    data = trained("ppo").agent.to_bytes()
    meta = json.loads(zipfile.ZipFile(io.BytesIO(data)).read("meta.json"))
    path = tmp_path / "bad.zip"
    path.write_bytes(_rewrite(data, meta_json=json.dumps({**meta, "format": "x/0"}).encode()))
    with pytest.raises(AgentFileError, match="has format 'x/0'.*retrain"):
        SB3Agent.load(path)
    path.write_bytes(_rewrite(data, model_zip=b"garbage"))
    with pytest.raises(AgentFileError, match="not a loadable SB3 ppo model"):
        SB3Agent.load(path, allow_pickle=True)
    path.write_bytes(_rewrite(data, meta_json=json.dumps({**meta, "algo": "dqn"}).encode()))
    with pytest.raises(AgentFileError, match="unknown algorithm 'dqn'"):
        SB3Agent.load(path)
    full = trained("ppo").agent.normalizer
    cut = ObsNormalizer(full.mean[:19], full.var[:19], full.count)
    path.write_bytes(_rewrite(data, normalization_npz=cut.to_bytes()))
    with pytest.raises(AgentFileError, match="mixes two trainings"):
        SB3Agent.load(path, allow_pickle=True)


def test_registry_factory_checks_algorithm_and_env(trained, tmp_path) -> None:
    path = tmp_path / "ppo.zip"
    trained("ppo").agent.save(path)
    env = gym.make(ENV_ID, period=DAY)
    with pytest.raises(PickleRefusedError, match="allow_pickle=true"):
        make_sb3_agent(env, SB3Config(model=str(path)), "ppo")
    trusted = SB3Config(model=str(path), allow_pickle=True)
    assert make_sb3_agent(env, trusted, "ppo").info.algo == "ppo"
    with pytest.raises(ValueError, match="holds a ppo agent; evaluate it with --agent ppo"):
        make_sb3_agent(env, trusted, "sac")
    small = gym.make(ENV_ID, period=DAY, forecast_steps=0)
    with pytest.raises(ValueError, match="same forecast_steps and shared_setpoints"):
        make_sb3_agent(small, trusted, "ppo")
    with pytest.raises(ValueError, match="needs an env made by gymnasium.make"):
        make_sb3_agent(FiveZoneEnv(period=DAY), SB3Config(), "ppo")
