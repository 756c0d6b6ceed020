"""The DE-MBRL agent: planning, persistence, histories longer than one TMY year."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import clue_gym  # noqa: F401  (registers the env ids)
from agents.data import collect
from agents.de_mbrl import data as history
from agents.de_mbrl.agent import DEMBRLAgent, DEMBRLConfig

SMALL = DEMBRLConfig(days=2, epochs=3, hidden=(16,), samples=32, horizon=4)


@pytest.fixture(scope="module")
def data():
    return collect("Pittsburgh", days=2, before="jan", seed=0)


@pytest.fixture(scope="module")
def agent(data):
    return DEMBRLAgent.from_dataset(data, SMALL)


def test_plans_without_a_filter_and_reports_the_ensemble_sigma(agent, data) -> None:
    action, state = agent.predict(data.observations[50])
    assert action.shape == (10,) and np.all((action >= 15) & (action <= 30))
    record = agent.last_decision
    assert not record["fallback"] and record["n_trajectories"] == SMALL.samples
    assert record["threshold"] == float("inf") and record["sigma"] > 0.0
    assert state[0].shape == (1, SMALL.horizon, 10)


def test_save_load_round_trip_is_exact(agent, data, tmp_path) -> None:
    agent.save(tmp_path / "de.pt")
    loaded = DEMBRLAgent.load(tmp_path / "de.pt")
    obs = data.observations[::20]
    np.testing.assert_array_equal(agent.predict(obs)[0], loaded.predict(obs)[0])
    assert loaded.config == agent.config


def test_load_rejects_missing_and_foreign_files(tmp_path) -> None:
    with pytest.raises(FileNotFoundError, match="DEMBRLAgent.save"):
        DEMBRLAgent.load(tmp_path / "none.pt")
    (tmp_path / "junk.pt").write_text("not a model")
    with pytest.raises(ValueError, match="not a DE-MBRL agent file"):
        DEMBRLAgent.load(tmp_path / "junk.pt")


def test_training_is_seeded(data) -> None:
    a, b = (DEMBRLAgent.from_dataset(data, SMALL) for _ in range(2))
    obs = data.observations[10]
    np.testing.assert_array_equal(a.predict(obs)[0], b.predict(obs)[0])


def test_per_zone_layout_round_trips(data, tmp_path) -> None:
    import dataclasses

    agent = DEMBRLAgent.from_dataset(data, dataclasses.replace(SMALL, joint=False))
    assert agent.model.ensemble.zones == 5 and not agent.model.joint
    agent.save(tmp_path / "per_zone.pt")
    loaded = DEMBRLAgent.load(tmp_path / "per_zone.pt")
    obs = data.observations[::30]
    np.testing.assert_array_equal(agent.predict(obs)[0], loaded.predict(obs)[0])


def test_history_beyond_a_year_repeats_it_with_new_seeds(monkeypatch) -> None:
    monkeypatch.setattr(history, "YEAR_DAYS", 2)  # "a year" of 2 days keeps the test short
    env = gym.make("CLUE-5Zone-Pittsburgh-v0", period="feb")
    long = history.collect_history(env, 3, seed=4)
    last = collect(env, days=2, before="feb", seed=4)
    assert len(long) == 3 * 96
    np.testing.assert_array_equal(long.observations[96:], last.observations)  # ends at feb
    chunks = long.provenance["chunks"]
    assert [c["seed"] for c in chunks] == [5, 4]
    assert chunks[0]["env_kwargs"]["weather_noise"] is True
    assert chunks[0]["period"]["start_day_of_year"] == 31  # the day before the 2-day chunk
    env.close()


@pytest.mark.parametrize("month", ["jan", "jul"])
@pytest.mark.parametrize("days", [7, 183, 365, 1250])
def test_no_chunk_of_a_long_history_contains_an_evaluated_day(month: str, days: int) -> None:
    from agents.data import training_period
    from envs import parse_period

    start, steps, _ = parse_period(month)
    evaluated = {(start // 96 + d) % 365 for d in range(steps // 96)}  # 0-based days
    chunks = history.history_chunks(month, days)
    assert sum(chunks) == days and all(1 <= n <= 334 for n in chunks)
    for n in chunks:
        first, length = training_period(month, n)
        covered = {(first - 1 + d) % 365 for d in range(length)}
        assert not covered & evaluated
        assert (first - 1 + length) % 365 == start // 96  # ends the day before the period


@pytest.mark.gpu
def test_trains_and_plans_on_cuda(data) -> None:
    torch = pytest.importorskip("torch")
    if not torch.cuda.is_available():
        pytest.skip("no CUDA device")
    import dataclasses

    agent = DEMBRLAgent.from_dataset(data, dataclasses.replace(SMALL, device="cuda"))
    assert next(agent.model.ensemble.parameters()).device.type == "cuda"
    action, _ = agent.predict(data.observations[50])
    assert np.all((action >= 15) & (action <= 30))
