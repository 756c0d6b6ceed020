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
    DETECTION_STEPS,
    STUCK_DETECTION_STEPS,
    SensorCheck,
    residual_scale_from_errors,
)
from envs import N_ZONES
from envs.rules import STEPS_PER_HOUR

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


# -- the shadow test and the end to end check: a small CLUE agent, Pittsburgh in April ----------
@pytest.fixture(scope="module")
def clue_agent():
    from agents.clue.agent import CLUEAgent, CLUEConfig
    from agents.data import collect

    small = CLUEConfig(days=2, finetune_iterations=5, samples=32, horizon=4, inducing=16)
    data = collect("Pittsburgh", days=2, before=("04-10", 1), seed=0)
    return CLUEAgent.from_dataset(data, small)


def _drive(agent, env, steps: int, corrupt=None) -> tuple[list, list, list]:
    """Run ``agent`` for ``steps`` steps; the observations it saw, the applied actions and its
    shadow residuals."""
    from agents.data import applied_action

    obs, _ = env.reset(seed=0)
    state, seen, actions, shadow = None, [], [], []
    for t in range(steps):
        o = obs if corrupt is None else corrupt(obs, t)
        action, state = agent.predict(o, state, np.array([t == 0]))
        seen.append(o)
        actions.append(applied_action(action))
        shadow.append(agent.shadow_error.copy())
        obs, *_ = env.step(action)
    return seen, actions, shadow


def test_the_shadow_residual_is_the_reading_less_the_chained_one_step_means(clue_agent) -> None:
    import copy

    import torch

    from agents.features import disturbance_horizon
    from envs import FiveZoneEnv

    agent = copy.deepcopy(clue_agent)
    n_s = agent.shadow_steps
    steps = n_s + 3
    seen, actions, shadow = _drive(agent, FiveZoneEnv("Pittsburgh", period=("04-10", 1)), steps)
    # D_B is unchanged over these steps (learning waits for the check), so the model is the
    # one that made the shadow predictions
    assert not np.isfinite(np.stack(shadow[:n_s])).any()
    temps = [agent.layout.get(o, "zone_temperature") for o in seen]
    for t in range(n_s, steps):
        state = torch.as_tensor(temps[t - n_s], dtype=torch.float32)[None]
        with torch.no_grad():
            for j in range(t - n_s, t):
                d = disturbance_horizon(seen[j], agent.forecast_steps, 1)[0]
                state, _ = agent.model.predict(
                    state, torch.as_tensor(actions[j])[None], torch.as_tensor(d).float(), 0
                )
        np.testing.assert_allclose(shadow[t], temps[t] - state[0].double().numpy(), atol=1e-5)


def test_a_bad_reading_breaks_the_chain_and_a_new_episode_empties_it(clue_agent) -> None:
    import copy

    from envs import FiveZoneEnv

    agent = copy.deepcopy(clue_agent)
    n_s, zones = agent.shadow_steps, agent.layout.groups["zone_temperature"]
    bad = 12

    def dropout(obs, t):
        obs = obs.copy()
        if t == bad:
            obs[np.arange(obs.size)[zones][2]] = np.nan
        return obs

    env = FiveZoneEnv("Pittsburgh", period=("04-10", 1))
    _, _, shadow = _drive(agent, env, bad + n_s + 3, dropout)
    shadow = np.stack(shadow)
    # zone 3 is skipped until its chain again starts at a good reading: n_s good steps after
    assert np.isfinite(shadow[n_s:bad, 2]).all()
    assert not np.isfinite(shadow[bad : bad + n_s + 1, 2]).any()
    assert np.isfinite(shadow[bad + n_s + 1 :, 2]).all()
    assert np.isfinite(shadow[n_s:, [0, 1, 3, 4]]).all()  # the other zones are not affected
    _, _, again = _drive(agent, env, n_s + 1)  # a new episode: nothing to chain from
    assert not np.isfinite(np.stack(again[:n_s])).any() and np.isfinite(again[n_s]).all()


def test_an_agent_with_a_model_per_decision_skips_the_shadow_test(clue_agent) -> None:
    import copy

    from envs import FiveZoneEnv

    class PerDecision(type(clue_agent)):  # as the oracle: a fresh model each decision
        def decision_model(self, observation):
            return self.model

    agent = copy.deepcopy(clue_agent)
    agent.__class__ = PerDecision
    n_s = agent.shadow_steps
    _, _, shadow = _drive(agent, FiveZoneEnv("Pittsburgh", period=("04-10", 1)), n_s + 4)
    assert not np.isfinite(np.stack(shadow)).any()
    assert not agent.shadow_check.upper.any() and not agent.shadow_check.lower.any()


#: (kind, magnitude °C/h, the bound in steps): each episode has the fault on three zones at
#: three times of the occupied day; the other two zones are clean. The bounds are the tuning's
#: (agents.planning.sensor_check): 29 of 30 drifts caught within 16 steps, 18 of 30 stuck
#: sensors within 32
FAULTY_DAYS = [("stuck", 0.0, STUCK_DETECTION_STEPS), ("drift", 1.0, DETECTION_STEPS)]
#: zone → the step its fault starts (08:00, 12:00, 16:00)
FAULT_STARTS = {1: 8 * STEPS_PER_HOUR, 3: 12 * STEPS_PER_HOUR, 5: 16 * STEPS_PER_HOUR}


@pytest.mark.parametrize(("kind", "magnitude", "within"), FAULTY_DAYS, ids=["stuck", "drift"])
def test_a_faulty_sensor_sends_its_zone_alone_to_the_fallback(
    clue_agent, kind, magnitude, within
) -> None:
    import copy

    from envs import FiveZoneEnv, SensorFault, SensorFaults

    agent = copy.deepcopy(clue_agent)
    env = SensorFaults(
        FiveZoneEnv("Pittsburgh", period=("04-10", 2)),
        [SensorFault(kind, zone=z, start=s, magnitude=magnitude) for z, s in FAULT_STARTS.items()],
    )
    schedule = agent.fallback  # the agent's safe controller (the banded schedule by default)
    faulty = np.array([z - 1 for z in FAULT_STARTS])
    clean = np.setdiff1d(np.arange(N_ZONES), faulty)
    obs, _ = env.reset(seed=0)
    state, records, planned_elsewhere = None, [], 0
    first_alarm: int | None = None  # transitions in D_B when the first fault was caught
    for t in range(max(FAULT_STARTS.values()) + within + 1):
        action, state = agent.predict(obs, state, np.array([t == 0]))
        record = agent.last_decision
        records.append(record)
        safe = schedule.predict(obs)[0]
        distrusted = np.flatnonzero(record["distrusted"])
        if len(distrusted):
            assert record["fallback_reason"] in ("sensor", "distrust")
            np.testing.assert_array_equal(action[distrusted], safe[distrusted])
            np.testing.assert_array_equal(action[distrusted + N_ZONES], safe[distrusted + N_ZONES])
            others = np.setdiff1d(np.arange(N_ZONES), distrusted)
            planned_elsewhere += int(np.any(action[others] != safe[others]))
        if first_alarm is None and record["distrusted"].any():
            first_alarm = agent.added
        obs, *_ = env.step(action)
    distrusted = np.stack([r["distrusted"] for r in records])
    assert not distrusted[:, clean].any(), "a clean zone was distrusted"
    for z, start in FAULT_STARTS.items():
        assert not distrusted[:start, z - 1].any(), f"zone {z} distrusted before its fault"
        hit = np.flatnonzero(distrusted[start:, z - 1])
        assert len(hit) and hit[0] <= within, (
            f"{kind} zone {z} from step {start}: distrusted "
            f"{'never' if not len(hit) else f'{hit[0]} steps after'}, bound {within}"
        )
    assert planned_elsewhere > 0  # the other zones kept planning while a zone fell back
    # no transition with a faulty reading (the first is number start − 1, counting from 0)
    # joined D_B before the fault was caught: it waited, and the distrust dropped it
    assert first_alarm is not None and first_alarm <= min(FAULT_STARTS.values()) - 1
