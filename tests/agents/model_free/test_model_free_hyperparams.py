"""Hyperparameters as data: the shipped YAML files, merging, validation, budget fitting."""

from __future__ import annotations

import dataclasses

import pytest

from agents.model_free.hyperparams import (
    ALGOS,
    HyperparamsError,
    PPOHyperparams,
    SACHyperparams,
    TD3Hyperparams,
    hyperparams_file,
    load_hyperparams,
)
from agents.model_free.train import fit_budget
from clue_gym.registration import ENV_IDS, RC_ENV_IDS


@pytest.mark.parametrize("algo", ALGOS)
def test_shipped_files_cover_every_env_and_build_sb3_kwargs(algo: str) -> None:
    import yaml

    data = yaml.safe_load(hyperparams_file(algo).read_text())
    assert "default" in data and set(RC_ENV_IDS) <= set(data)
    for env_id in RC_ENV_IDS:
        hp = load_hyperparams(algo, env_id)
        kwargs = hp.to_sb3_kwargs(10)
        assert kwargs["policy_kwargs"]["net_arch"] == list(hp.net_arch)
        assert "n_envs" not in kwargs and "normalize_reward" not in kwargs


def test_types() -> None:
    assert isinstance(load_hyperparams("ppo", ENV_IDS[0]), PPOHyperparams)
    assert isinstance(load_hyperparams("sac", ENV_IDS[0]), SACHyperparams)
    td3 = load_hyperparams("td3", ENV_IDS[0])
    assert isinstance(td3, TD3Hyperparams)
    assert td3.to_sb3_kwargs(2)["action_noise"]._sigma.shape == (2,)


def test_env_entry_overrides_default_and_unknown_env_gets_default(tmp_path) -> None:
    path = tmp_path / "sac.yaml"
    path.write_text("default:\n  batch_size: 64\n  net_arch: [32]\nMy-Env-v0:\n  batch_size: 8\n")
    assert load_hyperparams("sac", "My-Env-v0", path).batch_size == 8
    assert load_hyperparams("sac", "My-Env-v0", path).net_arch == (32,)
    assert load_hyperparams("sac", "Other-v0", path).batch_size == 64


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("default:\n  batch_sise: 64\n", "unknown key 'batch_sise'.*valid keys: n_envs"),
        ("default:\n  batch_size: 6.5\n", "batch_size must be"),
        ("default:\n  net_arch: 64\n", "net_arch must be"),
        ("default:\n  normalize_reward: 1\n", "normalize_reward must be"),
        ("default:\n  gamma: 1.5\n", "gamma"),
        ("default:\n  ent_coef: lots\n", "ent_coef must be"),
        ("My-Env-v0:\n  batch_size: 8\n", "'default' entry"),
        ("default: [1, 2]\n", "'default' entry"),
        ("default: {}\nMy-Env-v0: 3\n", "entry 'My-Env-v0' must be a mapping"),
        ("default: {\n", "cannot read"),
    ],
)
def test_bad_files_say_what_is_wrong(tmp_path, text: str, message: str) -> None:
    path = tmp_path / "sac.yaml"
    path.write_text(text)
    with pytest.raises(HyperparamsError, match=message):
        load_hyperparams("sac", "My-Env-v0", path)


def test_unknown_algorithm_and_missing_file(tmp_path) -> None:
    with pytest.raises(HyperparamsError, match="choose one of ppo, sac, td3"):
        load_hyperparams("dqn", ENV_IDS[0])
    with pytest.raises(HyperparamsError, match="cannot read"):
        load_hyperparams("sac", ENV_IDS[0], tmp_path / "missing.yaml")


def test_fit_budget_shrinks_only_what_a_small_budget_cannot_use() -> None:
    ppo = load_hyperparams("ppo", ENV_IDS[0])
    assert fit_budget(ppo, 10**6) == ppo
    small = fit_budget(ppo, 200)
    assert small.n_steps * small.n_envs <= 200 and small.batch_size == small.n_steps * 4
    sac = load_hyperparams("sac", ENV_IDS[0])
    assert fit_budget(sac, 300).learning_starts == 150
    assert fit_budget(sac, 10**6) == sac
    assert dataclasses.replace(sac, learning_starts=150) == fit_budget(sac, 300)


@pytest.mark.parametrize("algo", ALGOS)
def test_dataclass_defaults_are_the_shipped_default_entry(algo: str) -> None:
    shipped = load_hyperparams(algo, "Not-Listed-v0")
    assert shipped == type(shipped)()
