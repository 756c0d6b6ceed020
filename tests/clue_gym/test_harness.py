"""The evaluation harness on a registered env (one-day periods keep it fast)."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping

import gymnasium as gym
import matplotlib.dates as mdates
import numpy as np
import pandas as pd
import pytest

import clue_gym
import envs
from agents import DefaultSchedule, SinergymRBC
from clue_gym.agent import Agent, SupportsLastDecision
from clue_gym.agents_registry import UnknownAgentError
from clue_gym.harness import EnvOptions, evaluate, parse_period
from clue_gym.metrics import DEFAULT_FLAG_E_STAR, compute_metrics
from clue_gym.results import read_log

ENV_ID = "CLUE-5Zone-Pittsburgh-v0"
DAY = ("01-09", 1)  # Wednesday, January 9: one day, 96 steps


@pytest.fixture(scope="module")
def env() -> gym.Env:
    env = gym.make(ENV_ID, period=DAY)
    yield env
    env.close()


@pytest.fixture(scope="module")
def rbc_result():
    return evaluate("sinergym-rbc", ENV_ID, period=DAY, seed=0)


class FlaggingAgent:
    """DefaultSchedule that reports a fallback on every other step (a SupportsLastDecision)."""

    def __init__(self, env: gym.Env) -> None:
        self.inner = DefaultSchedule.for_env(env)
        self.calls = 0
        self._last: dict[str, bool | float] | None = None

    @property
    def last_decision(self) -> Mapping[str, bool | float] | None:
        return self._last

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        self._last = {"fallback": self.calls % 2 == 0, "sigma": 0.1 * self.calls}
        self.calls += 1
        return self.inner.predict(observation, state, episode_start, deterministic)


class ArrayRecordAgent:
    """DefaultSchedule whose ``last_decision`` holds scalars, text, per-zone arrays and values
    the log cannot hold (a 2-D array, None, a list of text)."""

    def __init__(self, env: gym.Env) -> None:
        self.inner = DefaultSchedule.for_env(env)
        self.calls = 0
        self._last: dict[str, object] | None = None

    @property
    def last_decision(self) -> Mapping[str, object] | None:
        return self._last

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        t = self.calls
        self._last = {
            "fallback_reason": "filter" if t % 2 else "none",
            "e_star": np.float64(0.5),
            "dataset_points": 100 + t,
            "predicted_temperature": np.arange(5, dtype=float) + t,
            "flagged": np.array([t % 2 == 0, False, False, False, True]),
            "matrix": np.zeros((2, 2)),
            "nothing": None,
            "names": ["a", "b"],
        }
        self.calls += 1
        return self.inner.predict(observation, state, episode_start, deterministic)


def test_log_columns_and_metrics_consistent(rbc_result) -> None:
    log = rbc_result.log
    assert len(log) == 96 and set(log["episode"]) == {0}
    for column in [
        "timestamp",
        "step",
        "outdoor_temperature",
        "power_w",
        "energy_kwh",
        "reward",
        "energy_term",
        "comfort_term",
        "comfort_low",
        "comfort_high",
        "decision_ms",
        "clipped_actions",
        "zone_temperature_5",
        "heating_setpoint_1",
        "cooling_setpoint_5",
        "comfort_violation_3",
        "occupied_2",
        "action_heating_setpoint_1",
        "action_cooling_setpoint_5",
    ]:
        assert column in log, column
    assert str(log["timestamp"].iloc[0]).endswith("01-09 00:00:00")
    assert (log["decision_ms"] > 0).all()
    np.testing.assert_allclose(
        log["reward"], log["energy_term"] + log["comfort_term"], rtol=1e-9, atol=1e-9
    )
    m = rbc_result.metrics
    assert m.n_steps == 96 and m.energy_kwh == pytest.approx(log["energy_kwh"].sum())
    assert m.energy_kwh_per_m2 == pytest.approx(m.energy_kwh / 463.6, rel=1e-3)
    assert m.clipped_actions == 0 and math.isnan(m.fallback_rate)
    assert rbc_result.run_name == f"{ENV_ID}__sinergym-rbc__{rbc_result.config['period']}__0"


def test_baseline_comparison(rbc_result) -> None:
    assert rbc_result.baseline is not None and rbc_result.comparison is not None
    default = evaluate("default-schedule", ENV_ID, period=DAY, seed=0)
    assert default.baseline == default.metrics  # its own baseline, not run twice
    assert default.comparison.energy_ratio_vs_default == 1.0
    for name in ("energy_kwh", "discomfort_kh", "violation_rate_occupied", "cumulative_reward"):
        assert getattr(rbc_result.baseline, name) == getattr(default.metrics, name), name
    ratio = rbc_result.metrics.energy_kwh / default.metrics.energy_kwh
    assert rbc_result.comparison.energy_ratio_vs_default == pytest.approx(ratio)
    no_baseline = evaluate("sinergym-rbc", ENV_ID, period=DAY, baseline=False)
    assert no_baseline.comparison is None
    assert "energy_ratio_vs_default" in rbc_result.to_frame().columns


def test_same_seed_same_log(rbc_result) -> None:
    again = evaluate("sinergym-rbc", ENV_ID, period=DAY, seed=0, baseline=False)
    cols = [c for c in again.log.columns if c != "decision_ms"]
    assert again.log[cols].equals(rbc_result.log[cols])


@pytest.mark.parametrize("cls", [DefaultSchedule, SinergymRBC])
def test_sb3_evaluate_policy_runs_our_agents(env: gym.Env, cls) -> None:
    from stable_baselines3.common.evaluation import evaluate_policy

    agent = cls.for_env(env)
    mean, std = evaluate_policy(agent, env, n_eval_episodes=1, warn=False)
    ours = evaluate(agent, env, baseline=False).metrics.cumulative_reward
    assert math.isfinite(mean) and std == 0.0
    assert mean == pytest.approx(ours, rel=1e-6)


def test_sb3_model_runs_in_harness(env: gym.Env) -> None:
    torch = pytest.importorskip("torch")
    from stable_baselines3 import PPO

    torch.set_num_threads(1)
    model = PPO("MlpPolicy", env, n_steps=64, batch_size=32, seed=0, device="cpu")
    assert isinstance(model, Agent) and not isinstance(model, SupportsLastDecision)
    result = evaluate(model, env, baseline=False)
    assert result.config["agent"] == "ppo"
    assert result.metrics.n_steps == 96 and result.metrics.clipped_actions == 0


def test_last_decision_logged(env: gym.Env, tmp_path) -> None:
    result = evaluate(FlaggingAgent(env), env, baseline=False)
    result.plot(tmp_path / "fallback.png")  # the fallback shading path
    assert result.log["decision_fallback"].tolist()[:4] == [True, False, True, False]
    assert "decision_sigma" in result.log
    assert result.metrics.fallback_rate == pytest.approx(0.5)
    assert result.config["agent"] == "flagging-agent"


def test_array_valued_last_decision_is_flattened_per_zone(env: gym.Env) -> None:
    log = evaluate(ArrayRecordAgent(env), gym.wrappers.TimeLimit(env, 3), baseline=False).log
    decision = [c for c in log.columns if c.startswith("decision_") and c != "decision_ms"]
    assert decision == [
        "decision_fallback_reason",
        "decision_e_star",
        "decision_dataset_points",
        *(f"decision_predicted_temperature_{z}" for z in range(1, 6)),
        *(f"decision_flagged_{z}" for z in range(1, 6)),
    ]  # the 2-D array, None and the list of text are left out
    assert log["decision_fallback_reason"].tolist() == ["none", "filter", "none"]
    assert log["decision_dataset_points"].tolist() == [100, 101, 102]
    assert log["decision_predicted_temperature_1"].tolist() == [0.0, 1.0, 2.0]
    assert log["decision_predicted_temperature_5"].tolist() == [4.0, 5.0, 6.0]
    assert log["decision_flagged_1"].tolist() == [True, False, True]
    assert log["decision_flagged_5"].dtype == bool


def test_prediction_and_realised_temperature_share_a_row(env: gym.Env) -> None:
    """The oracle predicts with the true simulator, so its prediction of row t equals row t's
    zone_temperature (the step's end) up to float32: the columns are aligned, not shifted."""
    from agents.oracle import OracleConfig
    from clue_gym.agents_registry import make_agent

    agent = make_agent("oracle-mpc", env, OracleConfig(days=1, samples=16, horizon=3))
    result = evaluate(agent, gym.wrappers.TimeLimit(env, 3), baseline=False)
    log, m = result.log, result.metrics
    predicted = log[[f"decision_predicted_temperature_{z}" for z in range(1, 6)]].to_numpy()
    realised = log[[f"zone_temperature_{z}" for z in range(1, 6)]].to_numpy()
    np.testing.assert_allclose(predicted, realised, atol=1e-4)
    assert np.abs(predicted[:-1] - realised[1:]).max() > 0.01  # the next row is another time
    assert m.one_step_mae < 1e-4 and m.flag_n == 15 and m.flag_positives == 0
    assert math.isnan(m.flag_recall) and m.flag_accuracy == 1.0  # no filter, no large error


def test_clue_episode_reports_flag_quality_and_fallback_reasons() -> None:
    from agents.clue.agent import CLUEConfig
    from agents.planning.agent import FALLBACK_REASONS

    small = CLUEConfig(days=2, finetune_iterations=5, samples=32, horizon=4, inducing=16)
    result = evaluate("clue", ENV_ID, period=DAY, agent_config=small, baseline=False)
    m, log = result.metrics, result.log
    assert m.flag_n == 5 * 96 and math.isfinite(m.flag_accuracy)
    assert 0.0 <= m.flag_accuracy <= 1.0 and m.one_step_mae < 2.0
    # e* the agent reports (once it does), else the documented default
    assert m.flag_e_star == (small.e_star if "decision_e_star" in log else DEFAULT_FLAG_E_STAR)
    assert m.flag_count == log[[f"decision_flagged_{z}" for z in range(1, 6)]].to_numpy().sum()
    assert [r for r, _ in m.fallback_reason_rates] == [r for r in FALLBACK_REASONS if r != "none"]
    none_share = float((log["decision_fallback_reason"] == "none").mean())
    assert sum(rate for _, rate in m.fallback_reason_rates) + none_share == pytest.approx(1.0)
    assert m.fallback_rate == pytest.approx(1.0 - none_share)


def test_env_instance_gets_baseline_and_rejects_period(env: gym.Env) -> None:
    result = evaluate(SinergymRBC.for_env(env), env)
    assert result.comparison is not None
    assert result.config["env_kwargs"]["period"] == list(DAY)
    with pytest.raises(ValueError, match="pass the id instead"):
        evaluate(SinergymRBC.for_env(env), env, period="jan")
    with pytest.raises(ValueError, match="pass the id instead"):
        evaluate(SinergymRBC.for_env(env), env, env_options=EnvOptions(forecast_steps=4))


def test_env_instance_must_wrap_a_five_zone_env(env: gym.Env) -> None:
    other = gym.make("CartPole-v1")
    try:
        with pytest.raises(TypeError, match="FiveZoneEnv .*got CartPoleEnv"):
            evaluate(DefaultSchedule.for_env(env), other)
    finally:
        other.close()


def test_env_options_reach_the_env() -> None:
    result = evaluate(
        "sinergym-rbc",
        ENV_ID,
        period=DAY,
        env_options=EnvOptions(forecast_steps=4, shared_setpoints=True),
    )
    assert result.config["env_kwargs"]["forecast_steps"] == 4
    assert "action_heating_setpoint" in result.log and "action_heating_setpoint_1" not in result.log


def test_unknown_names_list_valid_ones() -> None:
    with pytest.raises(UnknownAgentError, match="default-schedule, sinergym-rbc"):
        evaluate("nope", ENV_ID, period=DAY)
    with pytest.raises(ValueError, match="CLUE-5Zone-Tucson-v0"):
        evaluate("sinergym-rbc", "CLUE-5Zone-Paris-v0", period=DAY)
    with pytest.raises(TypeError, match="predict"):
        evaluate(object(), ENV_ID, period=DAY)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("jan", "jan"),
        ("JUL", "jul"),
        ("year", "year"),
        ("01-09:1", ("01-09", 1)),
        (("06-01", 3), ("06-01", 3)),
    ],
)
def test_parse_period(text, expected) -> None:
    assert parse_period(text) == expected


@pytest.mark.parametrize("text", ["janu", "02-30:1", "01-09", "01-09:x", "13-01:2"])
def test_parse_period_errors_name_the_forms(text) -> None:
    with pytest.raises(ValueError, match="MM-DD:DAYS"):
        parse_period(text)


def test_files_carry_config_version_revision_and_world(rbc_result, tmp_path) -> None:
    files = rbc_result.save(tmp_path)
    assert sorted(p.suffix for p in files.values()) == [".csv", ".json", ".png"]
    assert all(p.name.startswith(rbc_result.run_name) for p in files.values())
    payload = json.loads(files["json"].read_text())
    assert payload["clue_gym_version"] == clue_gym.__version__
    assert payload["git_revision"]
    assert payload["config"]["seed"] == 0 and payload["config"]["env_id"] == ENV_ID
    assert payload["metrics"]["energy_kwh"] == pytest.approx(rbc_result.metrics.energy_kwh)
    assert payload["metrics"]["fallback_rate"] is None  # NaN is written as null
    world = envs.world_fingerprint("Pittsburgh")
    assert payload["world"]["digest"] == world.digest
    assert payload["world"]["label"] == str(world)
    log, meta = read_log(files["csv"])
    assert meta == json.loads(json.dumps(rbc_result.metadata()))
    assert meta["world"] == world.to_dict()
    assert len(log) == 96
    again = compute_metrics(log, step_hours=0.25, floor_area_m2=463.6)
    assert again.energy_kwh == pytest.approx(rbc_result.metrics.energy_kwh)
    assert again.discomfort_kh == pytest.approx(rbc_result.metrics.discomfort_kh)
    plain = pd.read_csv(files["csv"])  # as any CSV: no comment line to skip
    assert list(plain.columns) == list(rbc_result.log.columns) and len(plain) == 96
    legacy = tmp_path / "legacy.csv"  # the format before the metadata moved to the JSON
    legacy.write_text("# clue-gym: " + json.dumps(meta) + "\n" + files["csv"].read_text())
    assert read_log(legacy)[1] == meta
    alone = tmp_path / "alone.csv"
    alone.write_text(files["csv"].read_text())
    with pytest.raises(ValueError, match="alone.json beside it is missing"):
        read_log(alone)


def test_plot_day_selection(rbc_result, tmp_path) -> None:
    fig = rbc_result.plot(tmp_path / "day.png")
    assert (tmp_path / "day.png").stat().st_size > 10_000
    assert len(fig.axes) == 5 + 1 + 5  # zones, power, and a twin axis per zone
    with pytest.raises(ValueError, match="1991-01-09"):
        rbc_result.plot(day="1991-02-01")
    # the comfort band is shaded only over the steps zone 1 is occupied, to the minute
    log = rbc_result.log
    stamps = pd.to_datetime(log["timestamp"])
    occupied = stamps[log["occupied_1"].to_numpy(bool)]
    assert 0 < len(occupied) < len(log)
    (band,) = [c for c in fig.axes[0].collections if c.get_label().startswith("comfort band")]
    xs = np.concatenate([p.vertices[:, 0] for p in band.get_paths()])
    first = mdates.date2num(occupied.min())
    last = mdates.date2num(occupied.max() + pd.Timedelta(minutes=15))
    assert xs.min() == pytest.approx(first) and xs.max() == pytest.approx(last)


def test_a_bad_tolerance_fails_before_the_episode() -> None:
    with pytest.raises(ValueError, match="tolerance must be a finite number"):
        evaluate("default-schedule", "CLUE-5Zone-Pittsburgh-v0", tolerance=float("nan"))


def test_a_fault_scenario_wraps_the_env_and_is_recorded() -> None:
    two_days = ("01-14", 2)
    clean = evaluate("default-schedule", "CLUE-5Zone-Pittsburgh-v0", period=two_days)
    clamped = evaluate(
        "default-schedule",
        "CLUE-5Zone-Pittsburgh-v0",
        period=two_days,
        env_options=EnvOptions(faults="thermostat-clamped"),
    )
    assert clamped.config["faults"] == "thermostat-clamped" and "faults" not in clean.config
    assert clamped.metrics.energy_kwh != clean.metrics.energy_kwh  # the building ran it
    blind = evaluate(
        "default-schedule",
        "CLUE-5Zone-Pittsburgh-v0",
        period=two_days,
        env_options=EnvOptions(faults="temperature-stuck"),
    )
    assert blind.metrics.energy_kwh == clean.metrics.energy_kwh  # a schedule reads no sensor
    with pytest.raises(ValueError, match="unknown fault scenario 'fire'; known: temperature"):
        EnvOptions(faults="fire")


def test_the_banded_schedule_is_compared_with_the_schedule_not_with_itself() -> None:
    banded = evaluate("banded-schedule", ENV_ID, period=("07-09", 1), seed=0)
    schedule = evaluate("default-schedule", ENV_ID, period=("07-09", 1), seed=0)
    assert banded.comparison is not None and schedule.comparison is not None
    assert schedule.comparison.energy_ratio_vs_default == 1.0  # its own baseline
    ratio = banded.metrics.energy_kwh / schedule.metrics.energy_kwh
    assert banded.comparison.energy_ratio_vs_default == pytest.approx(ratio)
    assert ratio != 1.0  # holding the band in July costs energy the schedule does not spend
