"""The EnergyPlus-backed env (envs.energyplus.env): the RC env's interface, EnergyPlus's
numbers (equal to a batch replay of the same setpoints), clear refusals, nothing left behind."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from envs.energyplus.cosim import cosimulation_available
from envs.energyplus.runner import energyplus_available, find_epw, run_energyplus
from envs.energyplus.setpoints import SetpointSchedule
from envs.fingerprint import world_fingerprint, world_of

pytestmark = [
    pytest.mark.energyplus,
    pytest.mark.skipif(
        not (energyplus_available() and cosimulation_available()),
        reason="needs the energyplus extra (EnergyPlus and its Python API)",
    ),
]
ENV_ID = "CLUE-5Zone-Pittsburgh-EnergyPlus-v0"
START, DAYS = 7 * 96, 2  # Jan 8-9


@pytest.fixture(scope="module")
def actions() -> np.ndarray:
    rng = np.random.default_rng(11)
    raw = np.round(rng.uniform(15.0, 30.0, (DAYS * 96, 10)), 1)
    return raw.astype(np.float32)


def test_an_episode_equals_the_batch_replay_of_the_setpoints_it_sent(actions) -> None:
    env = gym.make(ENV_ID, period=("01-08", DAYS))
    obs, info = env.reset(seed=0)
    infos = [env.step(a)[4] for a in actions]
    env.close()
    # the env resolves a heating setpoint above the cooling one to their midpoint: replay that
    heat, cool = actions[:, :5].astype(float), actions[:, 5:].astype(float)
    mid = 0.5 * (heat + cool)
    applied = np.concatenate(
        [np.where(heat > cool, mid, heat), np.where(heat > cool, mid, cool)], axis=1
    )
    np.testing.assert_allclose(
        np.array([i["heating_setpoint"] for i in infos]), applied[:, :5], atol=1e-6
    )
    batch = run_energyplus(find_epw("Pittsburgh"), SetpointSchedule.from_actions(applied, START))
    window = slice(START, START + len(actions))
    zones = batch[[f"zone_temperature_{z}" for z in range(1, 6)]].to_numpy()[window]
    np.testing.assert_allclose(
        np.array([i["zone_temperature"] for i in infos]), zones, rtol=0, atol=1e-6
    )
    energy = np.array([float(i["energy_kwh"]) for i in infos])
    np.testing.assert_allclose(energy, batch["hvac_energy_kwh"].to_numpy()[window], atol=1e-6)
    # the observation's zone temperatures are the step's, the rest the RC env's
    rc_obs, _ = gym.make("CLUE-5Zone-Pittsburgh-v0", period=("01-08", DAYS)).reset(seed=0)
    zone = env.unwrapped.layout.groups["zone_temperature"]
    np.testing.assert_array_equal(np.delete(obs, np.r_[zone]), np.delete(rc_obs, np.r_[zone]))
    assert info["zone_temperature"] == pytest.approx(obs[zone], abs=1e-5)


def test_the_reward_and_the_violations_are_the_rc_env_s_rule_on_energyplus_s_numbers(
    actions,
) -> None:
    env = gym.make(ENV_ID, period=("01-08", 1))
    env.reset(seed=0)
    for a in actions[:96]:
        _, reward, _, _, info = env.step(a)
        low, high = float(info["comfort_low"]), float(info["comfort_high"])
        t = np.asarray(info["zone_temperature"])
        violation = np.maximum(low - t, 0) + np.maximum(t - high, 0)
        np.testing.assert_allclose(info["comfort_violation"], violation, atol=1e-9)
        w = 0.1 if np.any(info["occupied"]) else 1.0
        expected = -w * 1e-4 * float(info["power_w"]) - (1 - w) * violation.mean()
        assert reward == pytest.approx(expected, abs=1e-9)
        assert float(info["power_w"]) == pytest.approx(float(info["energy_kwh"]) * 4000.0)
        parts = float(info["heating_power_w"]) + float(info["cooling_power_w"])
        assert parts + float(info["fan_power_w"]) <= float(info["power_w"]) + 1e-6
        assert float(np.sum(info["zone_power_w"])) == pytest.approx(float(info["power_w"]))
        assert np.isfinite(info["zone_hvac_heat_w"]).all()
    env.close()


def test_its_world_is_energyplus_s_and_never_the_rc_world_s() -> None:
    world = world_of(ENV_ID)
    assert world.engine == "energyplus 25.2" and world.label.startswith("EnergyPlus 25.2 world")
    assert world.digest != world_fingerprint("Pittsburgh").digest
    assert world_of("CLUE-5Zone-Tucson-EnergyPlus-v0").digest != world.digest
    assert world.to_dict()["engine"] == "energyplus 25.2"
    assert "engine" not in world_fingerprint("Pittsburgh").to_dict()  # RC records unchanged


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"weather_noise": True}, "weather_noise=True: EnergyPlus reads its weather"),
        ({"building": "five_zone.toml"}, "runs the shipped 5ZoneAutoDXVAV epJSON"),
        ({"period": ("12-30", 5)}, "runs past Dec 31"),
    ],
)
def test_what_energyplus_cannot_do_is_refused_in_one_line(kwargs, match) -> None:
    with pytest.raises(ValueError, match=match) as error:
        gym.make(ENV_ID, **kwargs)
    assert "\n" not in str(error.value)


def test_a_broken_weather_file_is_a_clear_error(tmp_path) -> None:
    broken = tmp_path / "broken.epw"
    broken.write_text("LOCATION,Nowhere\nnot weather\n")
    with pytest.raises(ValueError, match="broken.epw"):
        gym.make(ENV_ID, weather=str(broken))


def test_reset_restarts_at_the_period_and_close_leaves_nothing(actions) -> None:
    env = gym.make(ENV_ID, period=("01-08", 1))
    first, _ = env.reset(seed=0)
    for a in actions[:10]:
        env.step(a)
    cosim = env.unwrapped._cosim
    folder, run = cosim._folder, cosim._run_greenlet
    again, _ = env.reset(seed=0)  # the old run is stopped and removed
    np.testing.assert_array_equal(first, again)
    assert run.dead and not folder.exists()
    cosim = env.unwrapped._cosim
    env.step(actions[0])
    env.close()  # mid-episode
    assert cosim._run_greenlet.dead and not cosim._folder.exists()
    with pytest.raises(NotImplementedError, match="no model of itself"):
        env.unwrapped.building_model()


def _one_day(city: str) -> np.ndarray:
    env = gym.make(f"CLUE-5Zone-{city}-EnergyPlus-v0", period=("01-08", 1))
    env.reset(seed=0)
    action = np.array([20.0] * 5 + [24.0] * 5, dtype=np.float32)
    temps = np.array([env.step(action)[4]["zone_temperature"] for _ in range(96)])
    env.close()
    return temps


def test_envs_in_parallel_processes_run_apart() -> None:
    import multiprocessing

    with multiprocessing.get_context("spawn").Pool(2) as pool:
        both = pool.map(_one_day, ["Pittsburgh", "Pittsburgh"])
    np.testing.assert_array_equal(both[0], both[1])  # each its own run and folder
    np.testing.assert_array_equal(both[0], _one_day("Pittsburgh"))
