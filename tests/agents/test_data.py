"""agents.data: training periods, the perturbed schedule, collection and the Dataset file."""

from __future__ import annotations

import dataclasses
import hashlib

import gymnasium as gym
import numpy as np
import pytest

import clue_gym  # noqa: F401  (registers the env ids)
from agents import DefaultSchedule
from agents.data import (
    Dataset,
    PerturbationConfig,
    PerturbedSchedule,
    applied_action,
    collect,
    env_period,
    history_limit,
    training_period,
)
from envs import FiveZoneEnv, observation_layout
from envs.variants import building_variant

ENV_ID = "CLUE-5Zone-Pittsburgh-v0"


@pytest.fixture(scope="module")
def week() -> Dataset:
    """The 7 days before January (Dec 25–31), perturbed, seed 0."""
    return collect(ENV_ID, days=7, seed=0)


def setpoint_pairs(data: Dataset) -> np.ndarray:
    """Distinct per-zone (heating, cooling) pairs ``(k, 2)``."""
    pairs = np.stack([data.actions[:, :5].ravel(), data.actions[:, 5:].ravel()], axis=-1)
    return np.unique(pairs, axis=0)


@pytest.mark.parametrize(
    ("period", "days", "expected"),
    [
        ("jan", 7, (359, 7)),  # Dec 25
        ("jan", 334, (32, 334)),  # Feb 1 - Dec 31: all the year but January
        ("feb", 7, (25, 7)),  # Jan 25
        ("jul", 30, (152, 30)),  # Jun 1
        (("03-01", 3), 2, (58, 2)),  # Feb 27
        ((5, 10), 5, (365, 5)),  # Jan 5 - 5 days = Dec 31
        ((1, 31), 334, (32, 334)),
    ],
)
def test_training_period(period, days, expected) -> None:
    assert training_period(period, days) == expected


@pytest.mark.parametrize("days", [0, -1, 366, 2.5, True])
def test_training_period_rejects_bad_days(days) -> None:
    with pytest.raises(ValueError, match="days"):
        training_period("jan", days)


@pytest.mark.parametrize(
    ("period", "days", "limit"),
    [("jan", 335, 334), ("jul", 365, 334), ("year", 1, 0), (("12-20", 20), 346, 345)],
)
def test_a_history_never_wraps_into_the_evaluated_days(period, days, limit) -> None:
    with pytest.raises(ValueError, match="wrap around the TMY year into the evaluated days"):
        training_period(period, days)
    assert history_limit(period) == limit


def test_training_period_rejects_bad_period() -> None:
    with pytest.raises(ValueError, match="unknown period"):
        training_period("janvier", 7)


def test_collected_week_is_dec_25_to_31(week: Dataset) -> None:
    layout = observation_layout(week.forecast_steps)
    assert len(week) == 672
    assert set(layout.get(week.observations, "month")) == {12.0}
    assert set(layout.get(week.observations, "day_of_month")) == set(range(25, 32))
    assert week.observations.shape == (672, layout.dim) and week.observations.dtype == np.float32
    assert week.actions.shape == (672, 10) and week.next_zone_temperature.shape == (672, 5)
    assert week.power_w.shape == week.reward.shape == (672,)
    p = week.provenance
    assert p["period"] == {"start_day_of_year": 359, "days": 7, "before": "jan"}
    assert p["env"] == ENV_ID and p["city"] == "Pittsburgh" and p["seed"] == 0
    assert p["agent"] == "PerturbedSchedule(DefaultSchedule)"
    assert p["perturbation"]["probability"] == 0.05 and len(p["building_sha256"]) == 64


def test_next_zone_temperature_is_the_next_observation(week: Dataset) -> None:
    np.testing.assert_array_equal(week.next_zone_temperature[:-1], week.zone_temperature[1:])
    np.testing.assert_array_equal(week.zone_temperature, week.observations[:, 14:19])


def test_perturbed_data_has_many_setpoint_pairs_the_schedule_few(week: Dataset) -> None:
    plain = collect(ENV_ID, days=2, perturb=False)
    assert len(setpoint_pairs(plain)) <= 3  # 21.1/23.9 occupied, 15/30 setback
    assert len(setpoint_pairs(week)) > 3
    assert np.all(week.actions >= 15.0) and np.all(week.actions <= 30.0)
    assert np.all(week.actions[:, :5] <= week.actions[:, 5:])


def test_collect_is_deterministic_per_seed() -> None:
    a, b = collect(ENV_ID, days=1, seed=3), collect(ENV_ID, days=1, seed=3)
    c = collect(ENV_ID, days=1, seed=4)
    for name in ("observations", "actions", "next_zone_temperature", "power_w", "reward"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert not np.array_equal(a.actions, c.actions)


class Constant:
    """Always the same (possibly invalid) action."""

    def __init__(self, action: list[float]) -> None:
        self.action = np.asarray(action, dtype=np.float32)

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        return self.action.copy(), state


def test_actions_are_the_applied_setpoints() -> None:
    """Clipped to [15, 30]; heating above cooling becomes the midpoint of both."""
    raw = [10.0, 22.0, 26.0, 20.0, 35.0, 24.0, 40.0, 22.0, 20.0, 32.0]
    data = collect(ENV_ID, Constant(raw), days=1, perturb=False)
    expected = [15.0, 22.0, 24.0, 20.0, 30.0, 24.0, 30.0, 24.0, 20.0, 30.0]
    np.testing.assert_allclose(data.actions, np.tile(expected, (96, 1)))
    np.testing.assert_allclose(applied_action(np.asarray(raw)), expected)


def test_shared_setpoints_are_expanded_to_ten() -> None:
    data = collect(
        ENV_ID,
        Constant([20.0, 25.0]),
        days=1,
        perturb=False,
        env_kwargs={"shared_setpoints": True, "forecast_steps": 0},
    )
    assert data.forecast_steps == 0 and data.observations.shape == (96, 19)
    np.testing.assert_allclose(data.actions, np.tile([20.0] * 5 + [25.0] * 5, (96, 1)))
    np.testing.assert_allclose(applied_action(np.array([[26.0, 24.0]])), [[25.0] * 10])


def test_collect_from_a_city_and_from_an_env_instance() -> None:
    city = collect("Chicago", days=1, env_kwargs={"forecast_steps": 4})
    assert city.provenance["city"] == "Chicago" and city.forecast_steps == 4
    env = gym.make(ENV_ID, period="jul", forecast_steps=4)
    assert env_period(env) == (182, 31)
    data = collect(env, days=1, before=env_period(env))
    assert set(observation_layout(4).get(data.observations, "month")) == {6.0}
    assert data.provenance["env_kwargs"] == {"city": "Pittsburgh", "forecast_steps": 4}
    env.close()


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"env_id": ENV_ID, "days": 0}, ValueError, "days"),
        ({"env_id": ENV_ID, "seed": -1}, ValueError, "seed"),
        ({"env_id": "CLUE-5Zone-Atlantis-v0"}, ValueError, "unknown env id or city"),
        ({"env_id": ENV_ID, "env_kwargs": {"period": "jan"}}, ValueError, "period"),
        ({"env_id": ENV_ID, "env_kwargs": {"colour": 1}}, ValueError, "colour"),
        ({"env_id": ENV_ID, "env_kwargs": {"city": "Tucson"}}, ValueError, "city"),
        ({"env_id": ENV_ID, "agent": PerturbedSchedule()}, ValueError, "perturb=False"),
        ({"env_id": 42}, TypeError, "env id"),
    ],
)
def test_collect_rejects_bad_arguments(kwargs, error, match) -> None:
    kwargs = {"days": 1, **kwargs}
    with pytest.raises(error, match=match):
        collect(**kwargs)


def test_collect_records_the_building_file(tmp_path) -> None:
    building = building_variant(0, directory=tmp_path)
    data = collect("Chicago", days=1, env_kwargs={"building": building})
    assert data.provenance["building"] == str(building)
    assert data.provenance["building_sha256"] == hashlib.sha256(building.read_bytes()).hexdigest()


def test_collect_needs_an_env_made_by_gymnasium() -> None:
    with pytest.raises(TypeError, match="gymnasium.make"):
        collect(FiveZoneEnv(period=("01-01", 1)), days=1)


def test_save_load_round_trip(week: Dataset, tmp_path) -> None:
    path = tmp_path / "week.data"  # the exact name is kept, no .npz appended
    week.save(path)
    loaded = Dataset.load(path)
    assert loaded == week
    assert loaded.provenance == week.provenance and loaded.forecast_steps == 20


def test_load_refuses_other_files(tmp_path) -> None:
    with pytest.raises(FileNotFoundError, match="collect"):
        Dataset.load(tmp_path / "missing.npz")
    other = tmp_path / "other.npz"
    np.savez(other, x=np.zeros(3))
    with pytest.raises(ValueError, match=r"not a Dataset file.*lacks.*collect"):
        Dataset.load(other)
    bare = tmp_path / "bare.npy"
    np.save(bare, np.zeros(3))
    with pytest.raises(ValueError, match="not a Dataset file"):
        Dataset.load(bare)
    text = tmp_path / "text.npz"
    text.write_text("hello")
    with pytest.raises(ValueError, match="not a Dataset file"):
        Dataset.load(text)


def test_concat(week: Dataset) -> None:
    both = Dataset.concat([week, week])
    assert len(both) == 2 * len(week) and both.provenance["rows"] == [672, 672]
    np.testing.assert_array_equal(both.actions[672:], week.actions)
    other = dataclasses.replace(week, observations=week.observations[:, :19], forecast_steps=0)
    with pytest.raises(ValueError, match="forecast_steps"):
        Dataset.concat([week, other])
    with pytest.raises(ValueError, match="at least one"):
        Dataset.concat([])


def test_dataset_checks_shapes(week: Dataset) -> None:
    with pytest.raises(ValueError, match="rows"):
        dataclasses.replace(week, reward=week.reward[:-1])
    with pytest.raises(ValueError, match="forecast_steps=4"):
        dataclasses.replace(week, forecast_steps=4)


def test_perturbed_schedule_single_and_batched() -> None:
    layout = observation_layout(20)
    obs = np.zeros((3, layout.dim), dtype=np.float32)
    obs[:, layout.index("month")] = 1
    obs[:, layout.index("day_of_month")] = 2
    obs[:, layout.index("hour")] = 12.0
    config = PerturbationConfig(probability=0.5)
    agent = PerturbedSchedule(config=config, seed=1)
    twin = PerturbedSchedule(config=config, seed=1)
    overridden = 0
    for _ in range(50):
        action, state = agent.predict(obs)
        assert action.shape == (3, 10) and state is None
        np.testing.assert_array_equal(action, twin.predict(obs)[0])
        assert np.all((action >= 15.0) & (action <= 30.0))
        assert np.all(action[:, 5:] - action[:, :5] >= 0.0)
        overridden += agent.last_decision["overridden_zones"]
    assert overridden > 0
    single, _ = agent.predict(obs[0])
    assert single.shape == (10,)
    calm = PerturbedSchedule(config=PerturbationConfig(probability=0.0))
    np.testing.assert_array_equal(calm.predict(obs)[0], DefaultSchedule().predict(obs)[0])


def test_perturbation_config_validates() -> None:
    with pytest.raises(ValueError, match="probability"):
        PerturbationConfig(probability=1.5)
    with pytest.raises(ValueError, match="min_steps"):
        PerturbationConfig(min_steps=5, max_steps=2)


def test_history_env_is_the_env_itself_or_its_rc_twin() -> None:
    import gymnasium as gym

    from agents.data import history_env
    from envs.energyplus.cosim import cosimulation_available

    rc = gym.make("CLUE-5Zone-Tucson-v0", period="jul", forecast_steps=4)
    assert history_env(rc, "env") is rc and history_env(rc, "rc") is rc
    with pytest.raises(ValueError, match="history_world must be one of env, rc"):
        history_env(rc, "energyplus")
    if not cosimulation_available():
        pytest.skip("the EnergyPlus half needs the energyplus extra")
    ep = gym.make("CLUE-5Zone-Tucson-EnergyPlus-v0", period="jul", forecast_steps=4)
    twin = history_env(ep, "rc")
    assert twin.unwrapped.spec.id == "CLUE-5Zone-Tucson-v0"
    assert twin.unwrapped.forecast_steps == 4 and twin.unwrapped.period_label == "jul"
    assert history_env(ep, "env") is ep
