"""The Gymnasium contract of every registered id, and the env's arguments and errors."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from hypothesis import given, settings
from hypothesis import strategies as st
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import clue_gym
from envs import FiveZoneEnv, observation_layout, parse_period
from envs.layout import FORECAST_VARIABLES

SHORT = ("01-09", 1)


def _ids() -> list:
    """Every registered id; the EnergyPlus ones need the ``energyplus`` extra."""
    from envs.energyplus.cosim import cosimulation_available

    marks = [
        pytest.mark.energyplus,
        pytest.mark.skipif(not cosimulation_available(), reason="needs the energyplus extra"),
    ]
    return [
        pytest.param(i, marks=marks) if i in clue_gym.ENERGYPLUS_IDS else i
        for i in clue_gym.ENV_IDS
    ]


@pytest.fixture(scope="module")
def short_env() -> FiveZoneEnv:
    return FiveZoneEnv("Pittsburgh", period=SHORT)


@pytest.mark.parametrize("env_id", _ids())
def test_every_registered_id_passes_both_env_checkers(env_id):
    env = gym.make(env_id, period=SHORT)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # the [15, 30] °C action box is by design
        check_env(env.unwrapped, skip_render_check=False)
        sb3_check_env(env.unwrapped, warn=False)


@pytest.mark.parametrize("env_id", _ids())
def test_same_seed_same_trajectory(env_id):
    def rollout(seed: int, **kw) -> np.ndarray:
        env = gym.make(env_id, period=SHORT, **kw)
        obs, _ = env.reset(seed=seed)
        env.action_space.seed(seed)
        out = [obs]
        for _ in range(40):
            obs, r, *_ = env.step(env.action_space.sample())
            out.append(np.append(obs, r))
        return np.concatenate(out)

    np.testing.assert_array_equal(rollout(3), rollout(3))
    # EnergyPlus reads the EPW's weather itself: noise on its forecast only
    noisy = {"forecast_noise": True}
    if env_id not in clue_gym.ENERGYPLUS_IDS:
        noisy["weather_noise"] = True
    np.testing.assert_array_equal(rollout(3, **noisy), rollout(3, **noisy))
    assert not np.array_equal(rollout(3, **noisy), rollout(4, **noisy))


def test_seeds_change_nothing_without_noise():
    def first_obs(seed: int) -> np.ndarray:
        return FiveZoneEnv("Tucson", period=SHORT).reset(seed=seed)[0]

    np.testing.assert_array_equal(first_obs(0), first_obs(1))


def test_make_with_module_prefix_and_vector_modes():
    env = gym.make("clue_gym:CLUE-5Zone-NewYork-v0", period=SHORT)
    assert env.unwrapped.city == "NewYork"
    for mode in ("sync", "async"):
        venv = gym.make_vec(
            "CLUE-5Zone-Pittsburgh-v0", num_envs=2, vectorization_mode=mode, period=SHORT
        )
        obs, _ = venv.reset(seed=0)
        assert obs.shape == (2, env.observation_space.shape[0])
        obs, r, term, trunc, info = venv.step(venv.action_space.sample())
        assert np.isfinite(obs).all() and r.shape == (2,)
        venv.close()


def test_observation_layout_matches_the_env(short_env):
    obs, _ = short_env.reset(seed=0)
    layout = short_env.layout
    assert layout.names == observation_layout(20).names and obs.shape == (layout.dim,)
    assert layout.get(obs, "month") == 1 and layout.get(obs, "day_of_month") == 9
    assert layout.get(obs, "day_of_week") == 2  # 1991-01-09 was a Wednesday
    first = None
    futures = []
    for _ in range(21):
        obs2, _, _, _, info = short_env.step(short_env.action_space.sample())
        np.testing.assert_allclose(
            layout.get(obs2, "zone_temperature"), info["zone_temperature"], rtol=1e-6
        )
        futures.append(layout.get(obs2, "outdoor_temperature"))
        first = obs if first is None else first
    # A perfect forecast: step k ahead equals what the observation shows k steps later.
    np.testing.assert_allclose(
        layout.get(first, "forecast_outdoor_temperature"), futures[:20], rtol=1e-6
    )
    assert len(FORECAST_VARIABLES) * 20 == layout.groups["forecast"].stop - 19


def test_forecast_steps_zero_removes_the_forecast():
    env = FiveZoneEnv("Pittsburgh", period=SHORT, forecast_steps=0)
    assert env.reset(seed=0)[0].shape == (19,)


def test_periods_and_episode_length():
    assert parse_period("jan")[:2] == (0, 31 * 96)
    assert parse_period("jul")[:2] == (181 * 96, 31 * 96)
    assert parse_period(("12-25", 7))[:2] == (358 * 96, 7 * 96)
    assert parse_period("year")[1] == 35040
    for bad in ("january", ("13-01", 3), ("02-30", 1), ("01-01", 0), 5):
        with pytest.raises(ValueError):
            parse_period(bad)
    env = FiveZoneEnv("Pittsburgh", period=("12-31", 2))  # wraps into Jan 1
    env.reset(seed=0)
    n = 0
    trunc = False
    while not trunc:
        *_, trunc, info = env.step(env.action_space.sample())
        n += 1
    assert n == 192 and str(info["timestamp"]).startswith("1991-01-01T23:45")


def test_bad_actions_raise_and_leave_the_state_unchanged(short_env):
    short_env.reset(seed=0)
    short_env.step(short_env.action_space.sample())
    before = (short_env._sim.x.copy(), short_env._t, short_env._sim.k)
    for bad, words in (
        (np.full(10, np.nan, np.float32), "NaN"),
        (np.array([21] * 9 + [np.inf], np.float32), "infinity"),
        (np.zeros(2, np.float32), "shared_setpoints=True"),
        (np.zeros((1, 10), np.float32), "shape"),
        (np.array(["a"] * 10), "dtype"),
    ):
        with pytest.raises(ValueError, match=words):
            short_env.step(bad)
        assert np.array_equal(short_env._sim.x, before[0])
        assert (short_env._t, short_env._sim.k) == before[1:]


def test_out_of_range_actions_are_clipped_and_counted(short_env):
    short_env.reset(seed=0)
    _, _, _, _, info = short_env.step(np.array([10.0] * 5 + [35.0] * 4 + [22.0], np.float32))
    assert info["clipped_actions"] == 9 and info["clipped_actions_total"] == 9
    assert (info["heating_setpoint"] == 15.0).all() and (info["cooling_setpoint"][:4] == 30).all()
    _, _, _, _, info = short_env.step(np.array([25.0] * 5 + [20.0] * 5, np.float32))
    assert info["setpoint_conflicts"] == 5
    assert (info["heating_setpoint"] == 22.5).all() and (info["cooling_setpoint"] == 22.5).all()


def test_shared_setpoints_and_sinergym_reward():
    env = FiveZoneEnv("Pittsburgh", period=SHORT, shared_setpoints=True, reward="sinergym")
    env.reset(seed=0)
    assert env.action_space.shape == (2,)
    _, r, _, _, info = env.step(np.array([21.0, 24.0], np.float32))
    assert (info["heating_setpoint"] == 21.0).all() and (info["cooling_setpoint"] == 24.0).all()
    assert info["energy_weight"] == 0.5
    assert r == pytest.approx(info["energy_term"] + info["comfort_term"])
    assert info["energy_term"] == pytest.approx(-0.5 * 1e-4 * info["power_w"])


def test_reward_terms_follow_the_paper_weighting(short_env):
    short_env.reset(seed=0)
    seen = set()
    for _ in range(96):
        _, r, _, _, info = short_env.step(short_env.action_space.sample())
        w = 0.1 if info["occupied"].any() else 1.0
        assert info["energy_weight"] == w
        assert info["energy_term"] == pytest.approx(-w * 1e-4 * info["power_w"])
        assert info["comfort_term"] == pytest.approx(-(1 - w) * info["comfort_violation"].mean())
        assert r == pytest.approx(info["energy_term"] + info["comfort_term"])
        assert (info["comfort_low"], info["comfort_high"]) == (20.0, 23.5)
        assert info["energy_kwh"] == pytest.approx(info["power_w"] * 0.25 / 1000)
        assert info["zone_energy_kwh"].sum() == pytest.approx(info["energy_kwh"])
        seen.add(w)
    assert seen == {0.1, 1.0}
    summer = FiveZoneEnv("Pittsburgh", period=("06-01", 1))
    summer.reset(seed=0)
    info = summer.step(summer.action_space.sample())[4]
    assert (info["comfort_low"], info["comfort_high"]) == (23.0, 26.0)


def test_the_summer_band_follows_the_hemisphere_of_the_site() -> None:
    def band(env: FiveZoneEnv) -> tuple[float, float]:
        env.reset(seed=0)
        info = env.step(env.action_space.sample())[4]
        env.close()
        return info["comfort_low"], info["comfort_high"]

    sydney = FiveZoneEnv("Sydney", period=("01-15", 1))
    assert sydney.hemisphere == "south" and band(sydney) == (23.0, 26.0)  # January: summer
    assert band(FiveZoneEnv("Sydney", period=("07-15", 1))) == (20.0, 23.5)
    forced = FiveZoneEnv("Sydney", period=("01-15", 1), hemisphere="north")
    assert forced.hemisphere == "north" and band(forced) == (20.0, 23.5)
    assert FiveZoneEnv("Pittsburgh", period=("01-15", 1)).hemisphere == "north"
    with pytest.raises(ValueError, match="hemisphere must be one of 'auto', 'north', 'south'"):
        FiveZoneEnv("Sydney", hemisphere="equator")


def test_any_epw_path_and_clear_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        FiveZoneEnv(weather=tmp_path / "missing.epw")
    with pytest.raises(ValueError, match="reward"):
        FiveZoneEnv(reward="comfort")
    with pytest.raises(KeyError):
        FiveZoneEnv("Atlantis")


def test_render_rgb_array():
    env = FiveZoneEnv("Pittsburgh", period=SHORT, render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(30):
        env.step(env.action_space.sample())
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8
    assert frame.std() > 0


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(-100, 100, allow_nan=False, allow_infinity=False), min_size=10, max_size=10)
)
def test_random_actions_give_finite_results_within_bounds(values):
    env = _HYP_ENV
    if env._t >= env.n_steps - 1:
        env.reset(seed=0)
    obs, r, _, _, info = env.step(np.array(values, np.float32))
    assert np.isfinite(obs).all() and np.isfinite(r)
    for key in ("heating_setpoint", "cooling_setpoint"):
        assert (info[key] >= 15.0).all() and (info[key] <= 30.0).all()
    expected = sum(v < 15.0 or v > 30.0 for v in np.float32(values))
    assert info["clipped_actions"] == expected


_HYP_ENV = FiveZoneEnv("Tucson", period=("07-15", 1))
_HYP_ENV.reset(seed=0)


def test_native_vector_env_equals_gymnasium_sync_vector_env():
    kw = {"num_envs": 3, "period": ("01-09", 1)}
    native = gym.make_vec("CLUE-5Zone-Pittsburgh-v0", **kw)
    sync = gym.make_vec("CLUE-5Zone-Pittsburgh-v0", vectorization_mode="sync", **kw)
    assert type(native.unwrapped).__name__ == "FiveZoneVectorEnv"
    o1, _ = native.reset(seed=0)
    o2, _ = sync.reset(seed=0)
    np.testing.assert_array_equal(o1, o2)
    rng = np.random.default_rng(0)
    for _ in range(200):  # crosses the autoreset at step 96
        a = rng.uniform(14, 31, (3, 10)).astype(np.float32)
        o1, r1, _, t1, i1 = native.step(a)
        o2, r2, _, t2, i2 = sync.step(a)
        np.testing.assert_array_equal(o1, o2)
        np.testing.assert_allclose(r1, r2)
        np.testing.assert_array_equal(t1, t2)
        if "power_w" in i2:
            m = i2["_power_w"]
            np.testing.assert_allclose(i1["power_w"][m], i2["power_w"][m])
            np.testing.assert_allclose(i1["comfort_violation"][m], i2["comfort_violation"][m])
    with pytest.raises(ValueError, match="shape"):
        native.step(np.zeros((2, 10), np.float32))
