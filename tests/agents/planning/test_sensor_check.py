"""The sensor check: the CUSUM on synthetic residuals, and end to end in a CLUE agent, a stuck
or drifting sensor sends its zone (and only it) to the fallback with reason "distrust"."""

from __future__ import annotations

import math

import numpy as np
import pytest

from agents.planning.agent import FALLBACK_REASONS
from agents.planning.sensor_check import (
    DEFAULT_CUSUM_H,
    DEFAULT_CUSUM_K,
    SensorCheck,
    residual_scale_from_errors,
)
from envs import N_ZONES

ZERO, ONE = np.zeros(N_ZONES), np.ones(N_ZONES)


def _feed(check: SensorCheck, u: np.ndarray) -> np.ndarray:
    """Feed standardised residuals ``(n, 5)`` (σ = 1, r = 0); the distrust ``(n, 5)``."""
    return np.stack([check.update(row, ZERO, ONE, ZERO) for row in u])


def steps_to_detect(offset: float, k: float = DEFAULT_CUSUM_K, h: float = DEFAULT_CUSUM_H) -> int:
    """Steps of a constant standardised offset until S > h: S after n steps is n (offset − k)."""
    return math.floor(h / (offset - k)) + 1


def test_a_constant_offset_of_three_s_is_detected_in_the_computed_steps() -> None:
    n = steps_to_detect(3.0)
    for sign in (1.0, -1.0):
        check = SensorCheck()
        u = np.zeros((n + 5, N_ZONES))
        u[:, 2] = 3.0 * sign
        distrust = _feed(check, u)
        assert distrust[n - 1, 2] and not distrust[n - 2, 2]
        assert not distrust[:, [0, 1, 3, 4]].any()


def test_unit_noise_rarely_alarms() -> None:
    rng = np.random.default_rng(0)
    distrust = _feed(SensorCheck(), rng.standard_normal((4000, N_ZONES)))
    assert distrust.mean() < 0.01


def test_trust_returns_when_both_sums_are_back_at_zero_and_the_cap_bounds_it() -> None:
    check = SensorCheck()
    _feed(check, np.full((200, N_ZONES), 5.0))  # a long fault: the sums sit at the cap
    assert check.distrusted.all() and np.allclose(check.upper, check.cap * check.h)
    back = math.ceil(check.cap * check.h / check.k)  # agreeing readings (u = 0) from the cap
    distrust = _feed(check, np.zeros((back + 1, N_ZONES)))
    assert distrust[back - 2].all() and not distrust[back].any()


def test_missing_readings_or_predictions_leave_the_sums_unchanged() -> None:
    check = SensorCheck()
    _feed(check, np.full((2, N_ZONES), 2.0))
    before = check.upper.copy()
    check.update(np.full(N_ZONES, np.nan), ZERO, ONE, ZERO)
    check.update(ONE, np.full(N_ZONES, np.nan), ONE, ZERO)
    check.update(ONE * 9, ZERO, ONE, ZERO, valid=np.zeros(N_ZONES, bool))
    np.testing.assert_array_equal(check.upper, before)
    check.reset()
    assert not check.distrusted.any() and not check.upper.any()


def test_the_scale_adds_r_to_sigma() -> None:
    check = SensorCheck()
    check.update(np.full(N_ZONES, 0.5), ZERO, np.full(N_ZONES, 0.3), np.full(N_ZONES, 0.4))
    np.testing.assert_allclose(check.residual, 1.0)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"k": 0.0}, "k must be a finite number > 0"),
        ({"k": math.inf}, "k must be a finite number > 0"),
        ({"h": -1.0}, "h must be a number > 0"),
        ({"cap": 0.5}, "cap must be a finite number >= 1"),
    ],
)
def test_bad_knobs_are_value_errors(kwargs, message) -> None:
    with pytest.raises(ValueError, match=message):
        SensorCheck(**kwargs)


def test_residual_scale_from_errors() -> None:
    errors = np.stack([np.full(10, 0.3 * (z + 1)) for z in range(N_ZONES)])
    np.testing.assert_allclose(residual_scale_from_errors(errors), 0.3 * np.arange(1, 6))
    with pytest.raises(ValueError, match=r"errors must be \(5, n\)"):
        residual_scale_from_errors(np.zeros((4, 10)))


def test_distrust_sits_between_sensor_and_filter() -> None:
    i = FALLBACK_REASONS.index
    assert i("sensor") < i("distrust") < i("filter")


# -- end to end: a small CLUE agent, one April day of Pittsburgh (a tuning month) ---------------
#: (kind, start step, magnitude °C/h, steps within which zone 2 must be distrusted)
FAULTY_DAYS = [("stuck", 36, 0.0, 16), ("drift", 44, 2.0, 12)]


@pytest.fixture(scope="module")
def clue_agent():
    from agents.clue.agent import CLUEAgent, CLUEConfig
    from agents.data import collect

    small = CLUEConfig(days=2, finetune_iterations=5, samples=32, horizon=4, inducing=16)
    data = collect("Pittsburgh", days=2, before=("04-10", 1), seed=0)
    return CLUEAgent.from_dataset(data, small)


@pytest.mark.parametrize(
    ("kind", "start", "magnitude", "within"), FAULTY_DAYS, ids=["stuck", "drift"]
)
def test_a_faulty_sensor_sends_its_zone_alone_to_the_fallback(
    clue_agent, kind, start, magnitude, within
) -> None:
    from agents.rule_based import DefaultSchedule
    from envs import FiveZoneEnv, SensorFault, SensorFaults

    env = SensorFaults(
        FiveZoneEnv("Pittsburgh", period=("04-10", 1)),
        [SensorFault(kind, zone=2, start=start, magnitude=magnitude)],
    )
    schedule = DefaultSchedule()
    obs, _ = env.reset(seed=0)
    state, records, planned_elsewhere = None, [], 0
    for t in range(start + within + 4):
        action, state = clue_agent.predict(obs, state, np.array([t == 0]))
        record = clue_agent.last_decision
        records.append(record)
        safe = schedule.predict(obs)[0]
        if record["distrusted"][1]:
            assert record["fallback_reason"] == "distrust"
            assert action[1] == safe[1] and action[6] == safe[6]
            others = np.array([0, 2, 3, 4])
            planned_elsewhere += int(np.any(action[others] != safe[others]))
        obs, *_ = env.step(action)
    distrusted = np.stack([r["distrusted"] for r in records])
    assert not distrusted[:start].any(), "a false distrust before the fault"
    first = int(np.argmax(distrusted[:, 1]))
    assert distrusted[:, 1].any() and first <= start + within, (
        f"zone 2 distrusted at step {first if distrusted[:, 1].any() else None}, "
        f"fault from {start}, bound {start + within}"
    )
    assert not distrusted[:, [0, 2, 3, 4]].any()
    assert all(r["fallback_reason"] != "distrust" or r["distrusted"][1] for r in records)
    assert planned_elsewhere > 0  # the other zones kept planning while zone 2 fell back
