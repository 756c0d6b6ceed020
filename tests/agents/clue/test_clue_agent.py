"""The CLUE agent: fallback behaviour, the confidence switch, persistence, threshold use."""

from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest

from agents.clue.agent import CLUEAgent, CLUEConfig, heldout_day_predictions
from agents.data import collect
from agents.rule_based import DefaultSchedule
from envs import FiveZoneEnv

# Static (online=False): these tests call predict out of order, which online CLUE would learn from.
SMALL = CLUEConfig(days=2, finetune_iterations=5, samples=32, horizon=4, inducing=16, online=False)


@pytest.fixture(scope="module")
def data():
    return collect("Pittsburgh", days=2, before="jan", seed=0)


@pytest.fixture(scope="module")
def agent(data):
    return CLUEAgent.from_dataset(data, SMALL)


@pytest.fixture(scope="module")
def observations():
    env = FiveZoneEnv(city="Pittsburgh", period=("01-09", 1))
    obs, _ = env.reset(seed=0)
    rows = [obs]
    for _ in range(40):
        obs, *_ = env.step(np.array([21.0] * 5 + [24.0] * 5, dtype=np.float32))
        rows.append(obs)
    return np.stack(rows)


def _schedule(obs):
    return DefaultSchedule().predict(obs)[0]


def test_plans_in_bounds_and_reports_its_decision(agent, observations) -> None:
    action, state = agent.predict(observations[30])
    assert action.shape == (10,) and np.all((action >= 15) & (action <= 30))
    assert (action[:5] <= action[5:] + 1e-6).all()
    record = agent.last_decision
    assert set(record) >= {"fallback", "n_trajectories", "sigma", "threshold", "decision_ms"}
    assert state[0].shape == (1, SMALL.horizon, 10)


@pytest.mark.parametrize("bad", ["nan", "ood"])
def test_bad_observations_get_the_fallback_not_an_exception(agent, observations, bad) -> None:
    obs = observations[30].copy()
    if bad == "nan":  # a shared reading (the weather): every zone acts with the schedule
        obs[5] = np.nan
        action, _ = agent.predict(obs)
        np.testing.assert_array_equal(action, _schedule(obs))
        assert agent.last_decision["fallback"]
        assert agent.last_decision["fallback_reason"] == "observation"
        # one zone's sensor: that zone alone acts with the schedule
        obs = observations[30].copy()
        obs[14] = np.nan
        action, _ = agent.predict(obs)
        assert action[0] == _schedule(obs)[0] and action[5] == _schedule(obs)[5]
        assert agent.last_decision["fallback_reason"] == "sensor"
        assert agent.last_decision["fallback_zones"] >= 1
    else:  # far outside the data: σ ≈ prior σ > ε, so every zone falls back
        obs[14:19] = 60.0
        action, _ = agent.predict(obs)
        assert np.all((action >= 15) & (action <= 30))
        assert agent.last_decision["fallback_zones"] == 5
        np.testing.assert_array_equal(action, _schedule(obs))


def test_zero_threshold_falls_back_everywhere_and_no_confidence_never(agent, observations) -> None:
    strict = CLUEAgent(agent.gp, agent.power, 0.0, agent.config)
    action, _ = strict.predict(observations[30])
    np.testing.assert_array_equal(action, _schedule(observations[30]))
    assert strict.last_decision["fallback_zones"] == 5
    blind = CLUEAgent(
        agent.gp, agent.power, 0.0, dataclasses.replace(agent.config, confidence=False)
    )
    blind.predict(observations[30])
    assert not blind.last_decision["fallback"]
    assert blind.last_decision["n_trajectories"] == SMALL.samples


def test_warm_start_travels_in_the_recurrent_state(agent, observations) -> None:
    twin = copy.deepcopy(agent)
    a1, state = agent.predict(observations[30], episode_start=np.array([True]))
    a2, _ = agent.predict(observations[31], state=state, episode_start=np.array([False]))
    a2_cold, _ = agent.predict(observations[31])
    assert not np.array_equal(a2, a2_cold)  # the plan carried over changes the decision
    # and the same calls give the same decisions (the agent's context, the previous setpoints
    # and error its error model reads, is part of what it carries between calls)
    b1, state = twin.predict(observations[30], episode_start=np.array([True]))
    b2, _ = twin.predict(observations[31], state=state, episode_start=np.array([False]))
    np.testing.assert_array_equal(a1, b1)
    np.testing.assert_array_equal(a2, b2)


def test_save_load_round_trip(agent, observations, tmp_path) -> None:
    agent.save(tmp_path / "clue.pt")
    loaded = CLUEAgent.load(tmp_path / "clue.pt")
    np.testing.assert_array_equal(agent.predict(observations)[0], loaded.predict(observations)[0])
    np.testing.assert_array_equal(loaded.epsilon, agent.epsilon)


def _sydney_epw() -> str:
    from envs.weather import city_epw

    return str(city_epw("Sydney"))


def test_the_hemisphere_sets_the_planning_band_and_fallback_and_is_saved(data, tmp_path) -> None:
    south = CLUEAgent.from_dataset(data, SMALL, hemisphere="south")
    margin = SMALL.comfort_margin
    assert south.reward.band(1) == pytest.approx((23.0 + margin, 26.0 - margin))  # summer
    assert south.reward.band(7) == pytest.approx((20.0 + margin, 23.5 - margin))
    assert south.fallback.hemisphere == "south"
    south.save(tmp_path / "south.pt")
    assert CLUEAgent.load(tmp_path / "south.pt").hemisphere == "south"
    import gymnasium as gym

    import clue_gym  # noqa: F401 - registers the env ids

    env = gym.make("CLUE-5Zone-Pittsburgh-v0", weather=_sydney_epw(), period=("01-09", 1))
    built = CLUEAgent.for_env(env, SMALL)
    env.close()
    assert built.hemisphere == "south" and built.reward.hemisphere == "south"


def test_load_rejects_missing_and_foreign_files(tmp_path) -> None:
    with pytest.raises(FileNotFoundError, match="CLUEAgent.save"):
        CLUEAgent.load(tmp_path / "none.pt")
    (tmp_path / "junk.pt").write_text("not a model")
    with pytest.raises(ValueError, match="not a CLUE agent file"):
        CLUEAgent.load(tmp_path / "junk.pt")


def test_threshold_comes_from_heldout_days(agent) -> None:
    errors, sigmas = heldout_day_predictions(agent.gp)
    assert errors.shape == sigmas.shape == (5, agent.gp.n)
    assert float(errors.mean()) > 0.0  # not the in-sample fit
    assert agent.epsilon.shape == (5,) and (agent.epsilon >= 0.0).all()


def test_config_validates() -> None:
    with pytest.raises(ValueError, match="kernel"):
        CLUEConfig(kernel="linear")
    with pytest.raises(ValueError, match="e_star"):
        CLUEConfig(e_star=0.0)
    with pytest.raises(ValueError, match="fallback must be one of"):
        CLUEConfig(fallback="off")


def test_the_banded_fallback_holds_the_occupied_band(agent) -> None:
    from agents.rule_based import BandedSchedule

    banded = CLUEAgent(
        agent.gp, agent.power, 0.0, dataclasses.replace(agent.config, fallback="banded")
    )
    assert isinstance(banded.fallback, BandedSchedule)
    env = FiveZoneEnv(city="Pittsburgh", period=("07-02", 1))  # a July Tuesday, ε = 0
    obs, _ = env.reset(seed=0)
    for _ in range(40):  # 10:00: occupied
        obs, *_ = env.step(_schedule(obs))
    action, _ = banded.predict(obs)
    assert banded.last_decision["fallback_zones"] == 5
    np.testing.assert_array_equal(action, BandedSchedule().predict(obs)[0])
    assert np.all(action[:5] >= 23.0)  # the schedule's 21.1 °C raised to the summer band


def test_threshold_table_lists_the_paper_e_stars(agent) -> None:
    table = agent.threshold_table()
    assert list(table["e_star"]) == [0.5, 1.0, 1.5, 2.0, 2.5, 3.0]
    assert ((table["accuracy"] >= 0) & (table["accuracy"] <= 1)).all()


@pytest.mark.gpu
def test_plans_on_cuda(data, observations) -> None:
    torch = pytest.importorskip("torch")
    if not torch.cuda.is_available():
        pytest.skip("no CUDA device")
    cpu = CLUEAgent.from_dataset(data, SMALL)
    gpu = CLUEAgent(cpu.gp, cpu.power, cpu.epsilon, dataclasses.replace(SMALL, device="cuda"))
    action, _ = gpu.predict(observations[30])
    assert np.all((action >= 15) & (action <= 30))


def test_the_deadband_power_model_prices_the_plans_and_is_saved(data, observations, tmp_path):
    from agents.planning.reward import DeadbandPowerModel

    agent = CLUEAgent.from_dataset(data, dataclasses.replace(SMALL, power_model="deadband"))
    assert isinstance(agent.power, DeadbandPowerModel) and (agent.power.zone >= 0).all()
    agent.save(tmp_path / "clue.pt")
    loaded = CLUEAgent.load(tmp_path / "clue.pt")
    assert isinstance(loaded.power, DeadbandPowerModel)
    np.testing.assert_array_equal(agent.predict(observations)[0], loaded.predict(observations)[0])
