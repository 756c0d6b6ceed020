"""The policy file (.npz, no pickles): export → load round trips, its errors, pretrained lookup."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch

from agents.model_free import ALGOS, AgentFileError, SB3Agent, SB3Config, factory, make_sb3_agent
from agents.model_free.policy_file import FORMAT, export_policy, load_policy
from agents.provenance import jsonable

ENV_ID = "CLUE-5Zone-Pittsburgh-v0"
DAY = ("01-09", 1)
ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def observations() -> np.ndarray:
    env = gym.make(ENV_ID, period=DAY)
    env.action_space.seed(0)
    rows = [env.reset(seed=0)[0]]
    for _ in range(40):
        rows.append(env.step(env.action_space.sample())[0])
    return np.stack(rows)


@pytest.fixture(scope="module")
def ppo_file(trained, tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("policy") / "ppo.npz"
    export_policy(trained("ppo").agent, path)
    return path


def _members(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as npz:
        return {name: npz[name] for name in npz.files}


def _meta(members: dict[str, np.ndarray]) -> dict:
    return json.loads(str(members["meta"][()]))


def _write(path: Path, members: dict[str, np.ndarray], **meta_changes) -> Path:
    meta = {**_meta(members), **meta_changes}
    np.savez(path, **{**members, "meta": np.array(json.dumps(meta))})
    return path


@pytest.mark.parametrize("algo", ALGOS)
def test_export_load_gives_identical_actions(trained, observations, algo, tmp_path) -> None:
    agent = trained(algo).agent
    export_policy(agent, tmp_path / "policy.npz")
    loaded = load_policy(tmp_path / "policy.npz")
    assert not loaded.has_model and agent.has_model
    np.testing.assert_array_equal(agent.predict(observations)[0], loaded.predict(observations)[0])
    for i in (0, 17, 40):
        np.testing.assert_array_equal(
            agent.predict(observations[i])[0], loaded.predict(observations[i])[0]
        )
    torch.manual_seed(3)
    sampled = agent.predict(observations, deterministic=False)[0]
    torch.manual_seed(3)
    np.testing.assert_array_equal(sampled, loaded.predict(observations, deterministic=False)[0])
    assert loaded.policy.observation_space == agent.policy.observation_space
    assert loaded.policy.action_space == agent.policy.action_space
    fields = ("algo", "env_id", "env_kwargs", "timesteps")
    assert [getattr(loaded.info, f) for f in fields] == [getattr(agent.info, f) for f in fields]
    assert loaded.info.provenance == jsonable(dict(agent.info.provenance))
    members = _members(tmp_path / "policy.npz")
    meta = _meta(members)
    assert meta["format"] == FORMAT and meta["obs_dim"] == 199 and meta["action_dim"] == 10
    assert meta["provenance"]["git_revision"] == agent.info.provenance["git_revision"]
    params = {k.removeprefix("policy.") for k in members if k.startswith("policy.")}
    if algo == "ppo":
        assert params == set(agent.policy.state_dict())
        assert meta["policy"]["kwargs"]["activation_fn"] == "Tanh"
    else:
        assert params and all(k.startswith("actor.") for k in params)
    export_policy(loaded, tmp_path / "again.npz")  # a policy-backed agent re-exports
    np.testing.assert_array_equal(
        agent.predict(observations)[0], load_policy(tmp_path / "again.npz").predict(observations)[0]
    )


def test_sb3_agent_save_and_load_dispatch_on_npz(trained, observations, tmp_path) -> None:
    agent = trained("sac").agent
    agent.save(tmp_path / "sac.npz")
    loaded = SB3Agent.load(tmp_path / "sac.npz")
    assert not loaded.has_model and loaded.info.algo == "sac"
    np.testing.assert_array_equal(agent.predict(observations)[0], loaded.predict(observations)[0])
    with pytest.raises(TypeError, match=r"holds its policy alone.*export_policy"):
        loaded.save(tmp_path / "agent.zip")
    with pytest.raises(TypeError, match=r"agent.save\('NAME.npz'\)"):
        loaded.to_bytes()
    loaded.save(tmp_path / "again.npz")
    assert SB3Agent.load(tmp_path / "again.npz").info.algo == "sac"
    with pytest.raises(ValueError, match="ends in .npz.*name it policy.npz"):
        export_policy(agent, tmp_path / "policy.bin")


def _export_command(*args: str) -> subprocess.CompletedProcess[str]:
    """``python -m agents.model_free.policy_file ARGS`` from the repository root."""
    return subprocess.run(
        [sys.executable, "-m", "agents.model_free.policy_file", *args],
        cwd=ROOT,
        env={**os.environ, "OMP_NUM_THREADS": "1"},
        capture_output=True,
        text=True,
        timeout=180,
        check=False,
    )


def test_export_command_checks_the_actions(trained, tmp_path) -> None:
    trained("ppo").agent.save(tmp_path / "agent.zip")
    out = str(tmp_path / "ppo.npz")
    run = _export_command(
        "--model", str(tmp_path), "--out", out, "--observations", "16", "--allow-pickle"
    )
    assert run.returncode == 0, run.stderr
    assert " KB" in run.stdout and "max |Δ| = 0 °C (identical)" in run.stdout
    assert (tmp_path / "ppo.npz").is_file() and "Warning" not in run.stderr
    refused = _export_command("--model", str(tmp_path), "--out", str(tmp_path / "again.npz"))
    assert refused.returncode == 2 and "--allow-pickle" in refused.stderr.splitlines()[-1]
    assert not (tmp_path / "again.npz").exists()


# --------------------------------------------------------------------------- bad files


def test_missing_and_not_an_npz(tmp_path) -> None:
    with pytest.raises(FileNotFoundError, match="no policy file.*policy_file --model"):
        SB3Agent.load(tmp_path / "nothing.npz")
    (tmp_path / "text.npz").write_text("hello")
    with pytest.raises(AgentFileError, match="not a policy file: not an .npz archive"):
        SB3Agent.load(tmp_path / "text.npz")
    np.save(tmp_path / "one.npy", np.zeros(3))
    (tmp_path / "one.npy").rename(tmp_path / "one.npz")
    with pytest.raises(AgentFileError, match="single array"):
        load_policy(tmp_path / "one.npz")


def test_agent_zip_named_npz_and_other_npz(trained, tmp_path) -> None:
    (tmp_path / "agent.npz").write_bytes(trained("ppo").agent.to_bytes())
    with pytest.raises(AgentFileError, match="agent file.*rename it agent.zip"):
        load_policy(tmp_path / "agent.npz")
    (tmp_path / "stats.npz").write_bytes(trained("ppo").agent.normalizer.to_bytes())
    with pytest.raises(AgentFileError, match="no meta member.*not a policy file"):
        load_policy(tmp_path / "stats.npz")


def test_wrong_format_and_algorithm(ppo_file, tmp_path) -> None:
    members = _members(ppo_file)
    with pytest.raises(AgentFileError, match="has format 'x/0'.*re-export"):
        load_policy(_write(tmp_path / "a.npz", members, format="x/0"))
    with pytest.raises(AgentFileError, match="unknown algorithm 'dqn'"):
        load_policy(_write(tmp_path / "b.npz", members, algo="dqn"))
    with pytest.raises(AgentFileError, match="holds a 'ActorCriticPolicy' policy.*SACPolicy"):
        load_policy(_write(tmp_path / "c.npz", members, algo="sac"))
    with pytest.raises(AgentFileError, match="meta lacks or mistypes obs_dim"):
        load_policy(_write(tmp_path / "d.npz", members, obs_dim="199"))
    bad = {**members, "meta": np.array(b"{}")}
    np.savez(tmp_path / "e.npz", **bad)
    with pytest.raises(AgentFileError, match="unreadable meta"):
        load_policy(tmp_path / "e.npz")


def test_mismatched_shapes_and_keys(ppo_file, tmp_path) -> None:
    members = _members(ppo_file)
    cut = {**members, "normalizer.mean": members["normalizer.mean"][:19]}
    cut["normalizer.var"] = members["normalizer.var"][:19]
    with pytest.raises(AgentFileError, match="meta says obs_dim 199.*mixes two agents"):
        load_policy(_write(tmp_path / "a.npz", cut))
    with pytest.raises(AgentFileError, match="unexpected parameters.*policy.extra"):
        load_policy(_write(tmp_path / "b.npz", {**members, "policy.extra": np.zeros(2)}))
    with pytest.raises(AgentFileError, match="members a policy file does not: stray"):
        load_policy(_write(tmp_path / "c.npz", {**members, "stray": np.zeros(2)}))
    fewer = {k: v for k, v in members.items() if k != "policy.value_net.weight"}
    with pytest.raises(AgentFileError, match=r"missing parameters \['policy.value_net.weight'\]"):
        load_policy(_write(tmp_path / "d.npz", fewer))
    wide = _meta(members)["policy"]
    wide["kwargs"] = {**wide["kwargs"], "net_arch": [32, 32]}
    with pytest.raises(AgentFileError, match=r"shapes \(file, policy\) \{'policy.mlp_extractor"):
        load_policy(_write(tmp_path / "e.npz", members, policy=wide))
    odd = {**wide, "kwargs": {**wide["kwargs"], "activation_fn": "os.system"}}
    with pytest.raises(AgentFileError, match="'os.system' is not a torch.nn module"):
        load_policy(_write(tmp_path / "f.npz", members, policy=odd))


@pytest.mark.parametrize(
    ("member", "edit", "message"),
    [
        ("normalizer.mean", lambda a: np.where(np.arange(a.size) == 3, np.nan, a), "mean"),
        ("normalizer.var", lambda a: -a, "var"),
        ("normalizer.count", lambda a: np.array(0.0), "count"),
        ("normalizer.clip_obs", lambda a: np.array(np.inf), "clip_obs"),
        ("policy.value_net.weight", lambda a: a * np.nan, "not finite numbers"),
        ("observation_space.low", lambda a: a + np.inf, "low > high"),
    ],
)
def test_statistics_and_parameters_that_no_training_writes(
    ppo_file, tmp_path, member, edit, message
) -> None:
    members = _members(ppo_file)
    edited = {**members, member: edit(np.asarray(members[member]))}
    with pytest.raises(AgentFileError, match=message) as error:
        load_policy(_write(tmp_path / "bad.npz", edited))
    assert "re-export" in str(error.value) or "export it again" in str(error.value)


def test_sac_file_without_its_actor(trained, tmp_path) -> None:
    export_policy(trained("sac").agent, tmp_path / "sac.npz")
    members = _members(tmp_path / "sac.npz")
    fewer = {k: v for k, v in members.items() if k != "policy.actor.mu.weight"}
    with pytest.raises(AgentFileError, match=r"missing parameters \['policy.actor.mu.weight'\]"):
        load_policy(_write(tmp_path / "a.npz", fewer))


# --------------------------------------------------------------------------- pretrained


def test_pretrained_lookup(ppo_file, observations, monkeypatch, tmp_path) -> None:
    env = gym.make(ENV_ID, period=DAY)
    with pytest.raises(FileNotFoundError, match="no pretrained agent 'nosuch'.*shipped: "):
        make_sb3_agent(env, SB3Config(model="pretrained:nosuch"), "ppo")
    (tmp_path / "tiny_ppo.npz").write_bytes(ppo_file.read_bytes())
    monkeypatch.setattr(factory, "PRETRAINED_DIR", tmp_path)
    assert factory.pretrained_names() == ["tiny_ppo"]
    agent = make_sb3_agent(env, SB3Config(model="pretrained:tiny_ppo"), "ppo")
    np.testing.assert_array_equal(
        agent.predict(observations)[0], load_policy(ppo_file).predict(observations)[0]
    )
    with pytest.raises(FileNotFoundError, match="'nosuch'.*shipped: pretrained:tiny_ppo"):
        make_sb3_agent(env, SB3Config(model="pretrained:nosuch"), "ppo")
    with pytest.raises(FileNotFoundError, match=r"'\.\./tiny_ppo'"):
        factory.model_path("pretrained:../tiny_ppo")
    with pytest.raises(ValueError, match="holds a ppo agent; evaluate it with --agent ppo"):
        make_sb3_agent(env, SB3Config(model="pretrained:tiny_ppo"), "sac")


@pytest.mark.parametrize("name", ["ppo-pittsburgh", "sac-pittsburgh"])
def test_shipped_pretrained_policies_act_in_bounds(name: str) -> None:
    assert name in factory.pretrained_names()
    algo = name.split("-")[0]
    env = gym.make("CLUE-5Zone-Pittsburgh-v0", period=("01-07", 1))
    agent = make_sb3_agent(env, SB3Config(model=f"pretrained:{name}"), algo)
    obs, _ = env.reset(seed=0)
    for _ in range(8):
        action, _ = agent.predict(obs)
        assert action.shape == env.action_space.shape
        assert np.all((action >= 15.0) & (action <= 30.0))
        obs, *_ = env.step(action)
    assert agent.info.timesteps >= 40_000 and agent.info.env_id == "CLUE-5Zone-Pittsburgh-v0"
    env.close()
